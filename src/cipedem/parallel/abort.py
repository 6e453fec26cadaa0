"""One rank's unhandled exception ends every rank: no run hangs in a collective
call that the failing rank will never reach.

:func:`install` replaces ``sys.excepthook``: the failing rank prints its traceback and calls
``MPI_Abort`` on ``COMM_WORLD``, which ends every rank of the job within a second.  When the
error is collective (bad input raises on every rank), rank 0's message is the one printed:
the other ranks wait ``grace`` seconds before printing, and rank 0's abort ends them first.
On one rank the exception ends the process as Python's own hook would (exit status 1).
Exits by ``sys.exit`` (a stop by a limit, status 3) are not exceptions and pass through.
"""
from __future__ import annotations

import sys
import time
import traceback

_installed = False


def world_rank() -> int:
    """This process's rank in COMM_WORLD (0 when run without mpiexec)."""
    from mpi4py import MPI
    return MPI.COMM_WORLD.rank


def world_bcast(obj):
    """``obj`` of rank 0 on every rank of COMM_WORLD (itself without mpiexec): for a decision
    one rank takes on the file system (the output folder's lock) before any grid exists."""
    from mpi4py import MPI
    comm = MPI.COMM_WORLD
    return obj if comm.size == 1 else comm.bcast(obj, root=0)


def install(grace: float = 1.0) -> None:
    """Install the hook once per process (idempotent)."""
    global _installed
    if _installed:
        return
    from mpi4py import MPI
    comm = MPI.COMM_WORLD
    if comm.size == 1:
        _installed = True
        return
    def hook(kind, value, tb):
        if comm.rank != 0:
            time.sleep(grace)          # rank 0's message first when every rank failed
        text = "".join(traceback.format_exception(kind, value, tb))
        sys.stderr.write(f"[rank {comm.rank} of {comm.size}] {text}"
                         f"[rank {comm.rank}] aborting every rank (MPI_Abort)\n")
        sys.stderr.flush()
        sys.stdout.flush()
        comm.Abort(1)

    sys.excepthook = hook
    _installed = True
