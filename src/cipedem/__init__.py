"""cipedem: CIP-EDEM fluid-structure interaction with free surfaces, MPI-parallel on PETSc.

Importing the package initialises PETSc with the command line, so any PETSc option
(``-pressure_ksp_type gmres``, ``-log_view``...) given to a case script reaches the options
database before a solver is built.
"""
import sys as _sys

import petsc4py as _petsc4py

_petsc4py.init(_sys.argv)

__version__ = "0.1.0"
