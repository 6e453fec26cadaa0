"""PETSc options given on the command line that nothing used.

PETSc takes any ``-name value`` silently: a typo (``-pressure_ksp_rtoll 1e-3``) or an option
of a solver the scene does not build would otherwise change nothing and say nothing.  At the
end of a run the driver asks PETSc which options under the project's prefixes were never
queried (``PetscOptionsUsed``, the test behind PETSc's own ``-options_left``) and prints them.
petsc4py does not wrap ``PetscOptionsUsed``; it is called in the PETSc library petsc4py
loaded (found in the process's memory map, so it is the same options database).
"""
from __future__ import annotations

import ctypes
from typing import List, Sequence

#: the options prefixes of the project's PETSc objects (the pressure solver's KSP and PC)
PREFIXES = ("pressure_",)

_lib = None


def petsc_library():
    """The PETSc shared library petsc4py loaded (ctypes), or False if it cannot be found:
    for the few PETSc calls petsc4py 3.18 does not wrap (the same library, so the same
    options database and objects)."""
    global _lib
    if _lib is None:
        with open("/proc/self/maps") as fh:
            path = next((line.split()[-1] for line in fh if "libpetsc" in line and ".so" in line), None)
        _lib = ctypes.CDLL(path) if path else False
    return _lib


def unused(prefixes: Sequence[str] = PREFIXES) -> List[str]:
    """The options set under ``prefixes`` that nothing has queried, as ``-name`` (empty if
    the PETSc library cannot be found: nothing is claimed then)."""
    from petsc4py import PETSc
    lib = petsc_library()
    if not lib:
        return []
    out = []
    for name in sorted(PETSc.Options().getAll()):
        if name.startswith(tuple(prefixes)):
            flag = ctypes.c_int(0)
            if lib.PetscOptionsUsed(None, name.encode(), ctypes.byref(flag)) == 0 and not flag.value:
                out.append("-" + name)
    return out


def given(argv: Sequence[str] = None, prefixes: Sequence[str] = PREFIXES) -> dict:
    """The PETSc options under ``prefixes`` on the command line, ``{'-name': 'value'}`` ('' for
    a flag): recorded in a checkpoint, so that a resumed run can say in its output file which
    solver settings it changed."""
    import sys
    argv = list(sys.argv[1:] if argv is None else argv)
    out = {}
    for k, a in enumerate(argv):
        if a.startswith("-") and not a.startswith("--") and a[1:].startswith(tuple(prefixes)):
            nxt = argv[k + 1] if k + 1 < len(argv) else None
            value = nxt if nxt is not None and (not nxt.startswith("-") or _number(nxt)) else ""
            out[a] = value
    return out


def _number(text: str) -> bool:
    try:
        float(text)
    except ValueError:
        return False
    return True
