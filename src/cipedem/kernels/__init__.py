"""Pure numba kernels on local NumPy arrays with ghost cells (no MPI, no PETSc, no objects)."""
