"""The parallel layer: the only modules that communicate (DMDA halos, particle migration, reductions)."""
