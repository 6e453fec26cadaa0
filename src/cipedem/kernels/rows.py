"""Row gathers for the particle layer's struct-of-arrays storage (migration and reordering).

A particle field is an array of rows (one per particle, any dtype and trailing shape); the
layer moves whole rows.  NumPy's fancy indexing of a 2-D array (``a[idx]`` with a trailing
axis) takes a slow general path, 10x a 1-D gather of the same bytes, so the layer views each
row as a few unsigned machine words (:func:`words`) and these kernels copy words.  No MPI,
no objects (DESIGN.md §4.1).
"""
import math

import numpy as np
from numba import njit


def words(a: np.ndarray) -> np.ndarray:
    """(rows, w) view of ``a`` (C-contiguous) with each row as w unsigned words of the widest
    size (8, 4, 2 or 1 bytes) that divides the row's bytes."""
    key = (a.dtype, a.shape[1:])
    got = _WORDS.get(key)
    if got is None:
        per_row = math.prod(a.shape[1:])
        row = a.dtype.itemsize * per_row
        dt = next(t for t in (np.uint64, np.uint32, np.uint16, np.uint8) if row % np.dtype(t).itemsize == 0)
        got = _WORDS[key] = (per_row, dt)
    return a.reshape(a.shape[0], got[0]).view(got[1])


_WORDS = {}   # (dtype, trailing shape) -> (elements per row, word type): words() is per field


@njit(cache=True)
def gather_rows(a, b, source, out):
    """``out[p] = a[source[p]]`` where ``source[p] < len(a)``, else ``b[source[p] - len(a)]``:
    the rows of ``a`` followed by the rows of ``b``, in the order ``source`` (word views).
    One word column at a time: a loop over a row's few words is 4x slower."""
    na = a.shape[0]
    for c in range(a.shape[1]):
        for p in range(source.shape[0]):
            s = source[p]
            if s < na:
                out[p, c] = a[s, c]
            else:
                out[p, c] = b[s - na, c]


@njit(cache=True)
def gather_rows_many(a, b, source, out):
    """:func:`gather_rows` for several fields at once: ``a``, ``b`` and ``out`` are tuples of
    word views of one word type (one call instead of one per field)."""
    for f in range(len(a)):
        gather_rows(a[f], b[f], source, out[f])


@njit(cache=True)
def segment_source(ptr_a, ptr_b, source, ptr_out):
    """For CSR rows (pair lists) what :func:`gather_rows`'s ``source`` is for fields: the
    entry ``e`` of ``a`` or ``len(a) + e`` of ``b`` that each entry of the rows of the
    particles ``source`` comes from, where particle ``s < len(ptr_a) - 1`` has the entries
    ``ptr_a[s]:ptr_a[s+1]`` of ``a`` and a later one those of ``b`` by ``ptr_b``; the rows go
    to ``ptr_out[p]:ptr_out[p+1]``."""
    na = ptr_a.shape[0] - 1
    m_a = ptr_a[na]
    entry = np.empty(ptr_out[source.shape[0]], np.int64)
    for p in range(source.shape[0]):
        s = source[p]
        q = ptr_out[p]
        if s < na:
            for e in range(ptr_a[s], ptr_a[s + 1]):
                entry[q] = e
                q += 1
        else:
            for e in range(ptr_b[s - na], ptr_b[s - na + 1]):
                entry[q] = m_a + e
                q += 1
    return entry


@njit(cache=True)
def pack_rows(fields, idx, send):
    """``send[k]`` = the rows ``idx[k]`` of every field of ``fields`` (a tuple of 2-D float
    views) side by side, in their order: a ghost refresh's message, one call."""
    c0 = 0
    for f in range(len(fields)):
        a = fields[f]
        w = a.shape[1]
        for c in range(w):
            for k in range(idx.shape[0]):
                send[k, c0 + c] = a[idx[k], c]
        c0 += w


@njit(cache=True)
def unpack_rows(recv, perm, first, fields):
    """The inverse of :func:`pack_rows` into rows ``first + k`` of the fields: row k takes
    the received row ``perm[k]`` (the ghosts' order)."""
    c0 = 0
    for f in range(len(fields)):
        a = fields[f]
        w = a.shape[1]
        for c in range(w):
            for k in range(perm.shape[0]):
                a[first + k, c] = recv[perm[k], c0 + c]
        c0 += w
