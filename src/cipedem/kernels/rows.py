"""Row gathers for the particle layer's struct-of-arrays storage (migration and reordering).

A particle field is an array of rows (one per particle, any dtype and trailing shape); the
layer moves whole rows.  NumPy's fancy indexing of a 2-D array (``a[idx]`` with a trailing
axis) takes a slow general path, 10x a 1-D gather of the same bytes, so the layer views each
row as a few unsigned machine words (:func:`words`), cuts the gather into runs of
consecutive rows (:func:`source_runs`, :func:`entry_runs`) and these kernels copy blocks of
words.  No MPI, no objects (docs/architecture.md, Layers).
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
def source_runs(source, na):
    """The row gather ``out[p] = (a followed by b)[source[p]]`` as runs of consecutive rows:
    (m, 3) rows (first source row, first destination row, length), a run never crossing
    from ``a`` (rows < ``na``) into ``b``.  A migration keeps most rows in order (a few
    leave, a few arrive), so a gather is a few block copies."""
    runs = np.empty((source.shape[0], 3), np.int64)
    r = -1
    for p in range(source.shape[0]):
        if p == 0 or source[p] != source[p - 1] + 1 or source[p] == na:
            r += 1
            runs[r, 0] = source[p]
            runs[r, 1] = p
            runs[r, 2] = 0
        runs[r, 2] += 1
    return runs[:r + 1]


@njit(cache=True)
def entry_runs(runs, ptr_a, ptr_b, ptr_out):
    """The runs of :func:`source_runs` carried to CSR rows (pair lists): particle ``s <
    len(ptr_a) - 1`` has the entries ``ptr_a[s]:ptr_a[s+1]`` of ``a``, a later one those of
    ``b`` by ``ptr_b``; the rows go to ``ptr_out[p]:ptr_out[p+1]``.  A run of consecutive
    particles is a run of consecutive entries (empty runs dropped)."""
    na = ptr_a.shape[0] - 1
    out = np.empty((runs.shape[0], 3), np.int64)
    m = 0
    for r in range(runs.shape[0]):
        s, d, k = runs[r, 0], runs[r, 1], runs[r, 2]
        if s < na:
            e0 = ptr_a[s]
            e1 = ptr_a[s + k]
        else:
            e0 = ptr_a[na] + ptr_b[s - na]
            e1 = ptr_a[na] + ptr_b[s - na + k]
        if e1 > e0:
            out[m, 0] = e0
            out[m, 1] = ptr_out[d]
            out[m, 2] = e1 - e0
            m += 1
    return out[:m]


@njit(cache=True)
def gather_runs(a, b, runs, out):
    """``out`` = rows of ``a`` followed by ``b`` by the runs of :func:`source_runs` (word
    views, C-contiguous): one block copy per run."""
    na = a.shape[0]
    w = a.shape[1]
    fa = a.reshape(a.size)
    fb = b.reshape(b.size)
    fo = out.reshape(out.size)
    # slice assignment, not a loop of words: numba lowers it to a block copy (4x faster
    # than the loop, which LLVM does not vectorise across possibly aliased arrays)
    for r in range(runs.shape[0]):
        s, d, k = runs[r, 0], runs[r, 1], runs[r, 2]
        o = d * w
        if s < na:
            i = s * w
            fo[o:o + k * w] = fa[i:i + k * w]
        else:
            i = (s - na) * w
            fo[o:o + k * w] = fb[i:i + k * w]


@njit(cache=True)
def gather_runs_many(a, b, runs, out):
    """:func:`gather_runs` for several fields at once: ``a``, ``b`` and ``out`` are tuples of
    word views of one word type (one call instead of one per field)."""
    for f in range(len(a)):
        gather_runs(a[f], b[f], runs, out[f])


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
