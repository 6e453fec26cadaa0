"""cipedem: CIP-EDEM fluid-structure interaction on PETSc."""
