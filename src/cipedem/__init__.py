"""cipedem: CIP-EDEM fluid-structure interaction with free surfaces, MPI-parallel on PETSc.

Importing the package initialises PETSc with the command line, so any PETSc option
(``-pressure_ksp_type gmres``, ``-log_view``...) given to a case script reaches the options
database before a solver is built, and installs the hook that turns an exception on any
rank into an abort of every rank (:mod:`cipedem.parallel.abort`).  Debian's petsc4py lives under its PETSc directory
(``PETSC_DIR``, docs/architecture.md, Environment); without the variable (the ``cipedem`` command in a shell that
did not source run/env.sh) its default place is used.
"""
import os as _os
import sys as _sys

_PETSC_DIR = _os.environ.setdefault("PETSC_DIR", "/usr/lib/petscdir/petsc3.18/x86_64-linux-gnu-real")
_site = _os.path.join(_PETSC_DIR, "lib", "python3", "dist-packages")
if _os.path.isdir(_site) and _site not in _sys.path:
    _sys.path.append(_site)

import petsc4py as _petsc4py  # noqa: E402

_petsc4py.init(_sys.argv)

# an exception on one rank ends every rank (no hang in a collective the others wait in)
from .parallel import abort as _abort  # noqa: E402

_abort.install()

__version__ = "0.1.0"
