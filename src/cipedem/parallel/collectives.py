"""The collective operations of the output and the driver: counts and offsets over the ranks,
gathers and exchanges of rows, one value from rank 0, a barrier.

Output (:mod:`cipedem.io`) and the driver (:mod:`cipedem.simulation`) call these functions
and never MPI itself, so that the parallel layer is the only one that communicates.
``comm`` is an mpi4py communicator (``grid.comm``).
"""
from __future__ import annotations

from typing import Tuple

import numpy as np
from mpi4py import MPI


def offset_and_total(comm, n: int) -> Tuple[int, int]:
    """(offset of this rank, total) for ``n`` items per rank: the sum of ``n`` on the ranks
    before this one (an exclusive scan) and on all ranks."""
    off = comm.exscan(int(n), op=MPI.SUM)
    total = comm.allreduce(int(n), op=MPI.SUM)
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
