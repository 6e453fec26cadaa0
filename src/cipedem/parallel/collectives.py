"""The collective operations of the solver, the output and the driver: the global sum,
maximum and minimum of a number or an array, counts and offsets over the ranks, gathers and
exchanges of rows, one value from rank 0, a barrier.

Every stage, sensor, writer and the driver reduce through :func:`allsum`, :func:`allmax`
and :func:`allmin` (the grid's and the particle layer's ``sum``/``max``/``min`` are these
bound to their communicator) and never call MPI themselves, so that the parallel layer is
the only one that communicates.  ``comm`` is an mpi4py communicator (``grid.comm``).
"""
from __future__ import annotations

import time
from typing import Dict, Tuple

import numpy as np
from mpi4py import MPI

#: how many reductions this process has entered (:func:`reductions`)
_entered = [0]


def allsum(comm, x, out=None):
    """Σ over the ranks of a number or an array (element-wise), the same on every rank.

    A number comes back as a Python number (int for integers and booleans), an array as a
    new C-ordered array, or summed in place when ``out is x``.  On one rank the value
    itself, without MPI's 30 µs a call.  On two ranks the sum is a + b whatever the order
    (addition commutes), so it is bitwise the same on either rank."""
    return _reduce(comm, x, MPI.SUM, out)


def allmax(comm, x):
    """max over the ranks of a number or an array (element-wise), the same on every rank; a
    NaN on any rank gives NaN (MPI's MAX, a comparison, keeps or drops a NaN by the order in
    which it meets it).  Types as :func:`allsum`."""
    return _reduce(comm, x, MPI.MAX)


def allmin(comm, x):
    """min over the ranks, as :func:`allmax` (a NaN on any rank gives NaN)."""
    return _reduce(comm, x, MPI.MIN)


def reductions() -> int:
    """How many of :func:`allsum`, :func:`allmax`, :func:`allmin` this process has entered
    (on one rank too): the count of global reductions per step of the scaling studies."""
    return _entered[0]


def cost() -> Dict[str, float]:
    """This process's CPU and wall time (s) and the global reductions it has entered so far:
    what a scaling study divides by the steps (the cost model of run/dam_break_scaling.py)."""
    return {"cpu": time.process_time(), "wall": time.perf_counter(), "reductions": reductions()}


def _reduce(comm, x, op, out=None):
    _entered[0] += 1
    scalar = np.isscalar(x) or np.ndim(x) == 0
    if comm.size == 1:
        if scalar:
            v = x.item() if hasattr(x, "item") else x
            return int(v) if op is MPI.SUM and isinstance(v, bool) else v     # as on several ranks
        return x if out is x else np.array(x, order="C")
    a = np.ascontiguousarray(x)
    kind = a.dtype.kind
    if scalar:
        a = np.array([a.item()], dtype=np.int64 if kind in "biu" else np.float64)
    if kind == "f" and op is not MPI.SUM:
        # NaN as the flag in a second half of the same message: the values' half carries
        # -inf (max) or +inf (min) there, the flag's half 1 (max) or -1 (min)
        sign = 1.0 if op is MPI.MAX else -1.0
        nan = np.isnan(a)
        both = np.concatenate((np.where(nan, -sign * np.inf, a), sign * nan))
        got = np.empty_like(both)
        comm.Allreduce(both, got, op=op)
        r = got[: a.size]
        r[got[a.size:] != 0] = np.nan
    elif out is x and not scalar:
        comm.Allreduce(MPI.IN_PLACE, a, op=op)
        return a
    else:
        r = np.empty_like(a)
        comm.Allreduce(a, r, op=op)
    if not scalar:
        return r.reshape(a.shape)
    v = r[0].item()
    return (bool(v) if op is not MPI.SUM else v) if kind == "b" else v


def offset_and_total(comm, n: int) -> Tuple[int, int]:
    """(offset of this rank, total) for ``n`` items per rank: the sum of ``n`` on the ranks
    before this one (an exclusive scan) and on all ranks."""
    off = comm.exscan(int(n), op=MPI.SUM)
    total = allsum(comm, int(n))
    return (off or 0) if comm.rank else 0, total


def exchange_rows(comm, send: np.ndarray, counts: np.ndarray, rcounts: np.ndarray) -> np.ndarray:
    """Rows of ``send`` (grouped by destination, ``counts`` per rank) to their ranks; this
    rank receives ``rcounts`` rows from each (an all-to-all of bytes)."""
    send = np.ascontiguousarray(send)
    row = int(np.prod(send.shape[1:], dtype=np.int64)) * send.dtype.itemsize
    recv = np.empty((int(rcounts.sum()),) + send.shape[1:], dtype=send.dtype)
    sb = send.view(np.uint8).reshape(-1) if send.size else np.zeros(0, np.uint8)
    rb = recv.view(np.uint8).reshape(-1) if recv.size else np.zeros(0, np.uint8)
    sc, rc = counts * row, rcounts * row
    comm.Alltoallv([sb, (sc, np.cumsum(sc) - sc), MPI.BYTE], [rb, (rc, np.cumsum(rc) - rc), MPI.BYTE])
    return recv


def gathered_rows(comm, a: np.ndarray, counts: np.ndarray) -> np.ndarray:
    """Every rank's int64 array ``a`` (``counts[r]`` items on rank r), concatenated in rank
    order, on every rank."""
    out = np.empty(int(counts.sum()), dtype=np.int64)
    comm.Allgatherv(np.ascontiguousarray(a, dtype=np.int64), [out, (counts, np.cumsum(counts) - counts)])
    return out


def exchanged_counts(comm, counts: np.ndarray) -> np.ndarray:
    """How many items each rank sends to this one, given how many this one sends to each."""
    received = np.zeros(comm.size, dtype=np.int64)
    comm.Alltoall(np.ascontiguousarray(counts, dtype=np.int64), received)
    return received


def from_root(comm, value):
    """Rank 0's ``value`` on every rank (what the others pass is ignored)."""
    return comm.bcast(value, root=0)


def gathered(comm, value) -> list:
    """Every rank's ``value``, in rank order, on every rank."""
    return comm.allgather(value)


def barrier(comm) -> None:
    """Wait until every rank is here (rank 0's renames are done before anyone reads)."""
    comm.Barrier()


def world_rank() -> int:
    """This process's rank in the whole job (a test's child runs before it has a grid)."""
    return MPI.COMM_WORLD.rank
