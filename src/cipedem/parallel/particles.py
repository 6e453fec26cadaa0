"""Particles in the parallel layer: struct-of-arrays storage, migration and ghost layers.

Ownership follows the grid's rank subdomains: a rank owns the particles whose centres lie in
its block ``[x_lo, x_hi) x [y_lo, y_hi)`` (a particle outside the domain belongs to the
nearest block).  The four moves are LAMMPS's:

* :meth:`ParticleLayer.migrate` (LAMMPS "exchange"): drop the ghosts, send every particle that
  left its block to the new owner with all of its fields and its rows of the pair list;
* :meth:`ParticleLayer.build_ghosts` ("borders"): copy to each other rank the owned particles
  within ``width`` of that rank's block; ghosts are appended after the owned particles;
* :meth:`ParticleLayer.refresh_ghosts` ("forward"): resend the chosen fields of the same
  ghosts (positions, velocities) between rebuilds;
* reductions :meth:`sum`, :meth:`max`, :meth:`min`.

Canonical order: after a migration the owned particles are sorted by global id, and the ghosts
of a rank are sorted by global id as well.  So the local order of a particle's neighbours does
not depend on how many ranks there are, which the DEM relies on for bitwise-identical results.

Pair lists (per-particle variable-length lists, e.g. the partner id, accumulated spring
forces and a bond-intact flag) are stored in CSR form over the owned particles
(:class:`PairList`): rows ``ptr[i]:ptr[i+1]`` belong to owned particle ``i``.
"""
from __future__ import annotations

import math
from typing import Dict, Iterable, Optional, Sequence, Tuple

import numpy as np
from mpi4py import MPI

from ..kernels.rows import entry_runs, gather_runs_many, pack_rows, source_runs, unpack_rows, words
from .collectives import allmax, allmin, allsum

#: fields every particle set carries
BASE_FIELDS = {"gid": (np.int64, ()), "x": (np.float64, (2,))}


def _spec(fields):
    out = {}
    for name, s in fields.items():
        if isinstance(s, tuple):
            dt, shape = s
        else:
            dt, shape = s, ()
        out[name] = (np.dtype(dt), tuple(shape) if not isinstance(shape, int) else (shape,))
    return out


class PairList:
    """CSR pair list over the owned particles: ``ptr`` (n+1) and named columns (``gid`` first)."""

    def __init__(self, spec):
        self.spec = spec
        self.ptr = np.zeros(1, dtype=np.int64)
        self.cols = {k: np.zeros((0,) + shp, dtype=dt) for k, (dt, shp) in spec.items()}

    def __getitem__(self, name):
        return self.cols[name]

    def __setitem__(self, name, value):
        if value.shape[0] != self.ptr[-1]:
            raise ValueError(f"pair column {name!r} must have {self.ptr[-1]} rows, got {value.shape[0]}")
        self.cols[name] = value

    @property
    def m(self) -> int:
        return int(self.ptr[-1])

    def counts(self) -> np.ndarray:
        return np.diff(self.ptr)

    def rows_of(self, order: np.ndarray) -> np.ndarray:
        """Indices of the pair rows of particles ``order`` (in that order), concatenated."""
        c = self.counts()[order]
        starts = self.ptr[:-1][order]
        total = int(c.sum())
        if total == 0:
            return np.zeros(0, dtype=np.int64)
        offs = np.repeat(np.cumsum(c) - c, c)
        return np.repeat(starts, c) + (np.arange(total, dtype=np.int64) - offs)


class ParticleSet:
    """Particles as a struct of arrays: owned first (``n``), then ghosts (``n_ghost``).

    ``fields`` maps names to a dtype or ``(dtype, trailing_shape)``; ``gid`` (int64) and ``x``
    ((2,), m) are always there.  ``pair_fields`` are the columns of the pair list besides the
    partner's ``gid``.
    """

    def __init__(self, comm=None, fields=None, pair_fields=None):
        self.comm = comm if comm is not None else MPI.COMM_WORLD
        spec = dict(BASE_FIELDS)
        spec.update(fields or {})
        self.spec = _spec(spec)
        pspec = {"gid": (np.int64, ())}
        pspec.update(pair_fields or {})
        self.pairs = PairList(_spec(pspec))
        self.data = {k: np.zeros((0,) + shp, dtype=dt) for k, (dt, shp) in self.spec.items()}
        self.n = 0
        self.n_ghost = 0
        # Rows kept free after the owned ones for the next ghosts (``append_ghosts``): each
        # field of a rearrangement is the start of a buffer this much longer (in ``_room``)
        self.ghost_room = 0
        self._room: Dict[str, np.ndarray] = {}

    @classmethod
    def empty(cls, comm=None, fields=None, pair_fields=None):
        return cls(comm, fields, pair_fields)

    # ---------------------------------------------------------------- access
    def __getitem__(self, name) -> np.ndarray:
        return self.data[name]

    def __setitem__(self, name, value):
        value = np.asarray(value)
        if value.shape[0] != self.n + self.n_ghost:
            raise ValueError(f"particle field {name!r} must have {self.n + self.n_ghost} rows")
        self.data[name] = value

    def __contains__(self, name):
        return name in self.data

    def add_field(self, name: str, dtype=np.float64, shape=()) -> None:
        """Declare a further field (zero for every particle, owned and ghost); it travels with
        its particle on migration and is written to checkpoints like the others."""
        if name in self.spec:
            raise ValueError(f"particle field {name!r} exists already")
        (dt, shp), = _spec({name: (dtype, shape)}).values()
        self.spec[name] = (dt, shp)
        self.data[name] = np.zeros((self.n + self.n_ghost,) + shp, dtype=dt)

    @property
    def names(self):
        return list(self.data)

    def owned(self, name) -> np.ndarray:
        return self.data[name][: self.n]

    @property
    def n_total(self) -> int:
        return self.n + self.n_ghost

    def drop_ghosts(self) -> None:
        if self.n_ghost:
            for k in self.data:
                self.data[k] = self.data[k][: self.n]
            self.n_ghost = 0

    def append_ghosts(self, rows: Dict[str, np.ndarray], order: np.ndarray, n_ghost: int) -> None:
        """Ghosts after the owned particles: row k takes ``rows[name][order[k]]`` of every
        field given, zero in the others; previous ghosts are dropped.  Into the free rows
        after the owned ones where the last rearrangement left them (``ghost_room``), so the
        owned rows are not copied; otherwise appended by concatenation."""
        self.drop_ghosts()
        n = self.n
        for k, v in self.data.items():
            buf = self._room.get(k)
            if buf is not None and v.base is buf and buf.shape[0] >= n + n_ghost:
                g = buf[n:n + n_ghost]
                if k in rows:
                    np.take(rows[k], order, axis=0, out=g)
                else:
                    g[...] = 0
                self.data[k] = buf[:n + n_ghost]
            else:
                g = rows[k][order] if k in rows else np.zeros((n_ghost,) + v.shape[1:], dtype=v.dtype)
                self.data[k] = np.concatenate((v, g))
        self.n_ghost = n_ghost
        # room for a quarter more ghosts at the next rebuild, and a few
        self.ghost_room = n_ghost + n_ghost // 4 + 64

    def append(self, **arrays) -> None:
        """Append owned particles (ghosts are dropped first).  Missing fields are zero.

        ``gid`` must be given; the global ids must be unique over all ranks (not checked here).
        """
        if "gid" not in arrays:
            raise ValueError("append needs 'gid' (global particle ids)")
        k = len(np.atleast_1d(arrays["gid"]))
        for name in arrays:
            if name not in self.spec:
                raise ValueError(f"append: unknown particle field {name!r}; declared: {list(self.spec)}")
        self.drop_ghosts()
        for name, (dt, shp) in self.spec.items():
            if name in arrays:
                v = np.array(np.broadcast_to(np.asarray(arrays[name], dtype=dt).reshape((-1,) + shp) if np.ndim(arrays[name]) else np.asarray(arrays[name], dtype=dt), (k,) + shp))
            else:
                v = np.zeros((k,) + shp, dtype=dt)
            self.data[name] = np.concatenate((self.data[name], v))
        # New particles have empty pair lists.
        self.pairs.ptr = np.concatenate((self.pairs.ptr, np.full(k, self.pairs.ptr[-1], dtype=np.int64)))
        self.n += k

    def set_pairs(self, ptr: np.ndarray, take: bool = False, **cols) -> None:
        """Replace the pair list: CSR ``ptr`` over the owned particles, columns by name.
        ``take``: the columns are new arrays that nobody else holds (the neighbour rebuild's),
        kept as they are where dtype and length are the column's, not copied."""
        ptr = np.asarray(ptr, dtype=np.int64)
        if ptr.shape != (self.n + 1,) or ptr[0] != 0 or np.any(np.diff(ptr) < 0):
            raise ValueError(f"pair ptr must be a non-decreasing array of length n+1 = {self.n + 1} from 0")
        m = int(ptr[-1])
        new = {}
        for name, (dt, shp) in self.pairs.spec.items():
            if name in cols:
                v = cols[name]
                if not (take and isinstance(v, np.ndarray) and v.dtype == dt and v.shape == (m,) + shp
                        and v.flags.c_contiguous and v.flags.writeable):
                    v = np.array(np.broadcast_to(np.asarray(v, dtype=dt), (m,) + shp))
            else:
                v = np.zeros((m,) + shp, dtype=dt)
            new[name] = v
        for name in cols:
            if name not in self.pairs.spec:
                raise ValueError(f"set_pairs: unknown pair column {name!r}")
        self.pairs.ptr = ptr
        self.pairs.cols = new

    def reorder(self, order: np.ndarray) -> None:
        """Keep owned particles ``order`` (a permutation or subset), with their pair rows."""
        self.rearrange(np.asarray(order, dtype=np.int64))

    def rearrange(self, source: np.ndarray, more: Optional[Dict[str, np.ndarray]] = None,
                  more_counts: Optional[np.ndarray] = None,
                  more_pairs: Optional[Dict[str, np.ndarray]] = None) -> None:
        """The owned particles become rows ``source`` (int64) of: the owned particles, then
        the ``more`` particles (every field, e.g. those received by a migration) with
        ``more_counts`` pair rows each in ``more_pairs`` (every column), CSR order.  Ghosts
        are dropped.  One block copy per run of consecutive rows of each field and pair column
        (``kernels.rows``)."""
        self.drop_ghosts()
        k = 0 if more is None else len(more_counts)
        m = len(source)
        self._room = {name: np.empty((m + self.ghost_room,) + a.shape[1:], dtype=a.dtype)
                      for name, a in self.data.items()}
        fields = {name: buf[:m] for name, buf in self._room.items()}
        runs = source_runs(source, self.n)
        _gather(self.data, more if k else None, runs, fields)
        P = self.pairs
        more_counts = np.zeros(0, np.int64) if not k else np.asarray(more_counts, dtype=np.int64)
        ptr_b = np.zeros(k + 1, np.int64)
        np.cumsum(more_counts, out=ptr_b[1:])
        ptr = np.zeros(len(source) + 1, np.int64)
        np.cumsum(np.concatenate((P.counts(), more_counts))[source], out=ptr[1:])
        cols = {name: np.empty((ptr[-1],) + a.shape[1:], dtype=a.dtype) for name, a in P.cols.items()}
        _gather(P.cols, more_pairs if k else None, entry_runs(runs, P.ptr, ptr_b, ptr), cols)
        self.data, self.n = fields, len(source)
        P.ptr, P.cols = ptr, cols

    def global_count(self) -> int:
        return allsum(self.comm, self.n)


class GhostPlan:
    """What :meth:`ParticleLayer.build_ghosts` sent, so :meth:`refresh_ghosts` can resend it.

    ``buffers`` keeps, per tuple of refreshed fields, the preallocated send and receive
    buffers and the persistent requests of their messages (:meth:`refresh_buffers`), so a
    refresh allocates nothing; ``incoming`` and ``outgoing`` list the ranks it receives from
    and sends to, with each one's rows (rank, first, last).  :meth:`free` releases the
    requests (the plan is replaced at every neighbour rebuild).
    """

    def __init__(self, send_idx, send_counts, recv_counts, recv_perm, width):
        self.send_idx, self.send_counts = send_idx, send_counts
        self.recv_counts, self.recv_perm = recv_counts, recv_perm
        self.width = width
        self.buffers = {}
        so, ro = _starts(send_counts), _starts(recv_counts)
        self.incoming = [(int(r), int(ro[r]), int(ro[r] + recv_counts[r])) for r in np.nonzero(recv_counts)[0]]
        self.outgoing = [(int(r), int(so[r]), int(so[r] + send_counts[r])) for r in np.nonzero(send_counts)[0]]
        #: the first received row of each rank received from (it carries that rank's value)
        self.incoming_first = [a for _, a, _ in self.incoming]
        #: per tuple of refreshed fields: (owned count, the field arrays, their 2-D views and
        #: the buffers and requests) of the last refresh, reused while the arrays are the same
        self.refresh_kept = {}
        #: True (on every rank alike) when every rank sends ghosts to and receives ghosts from
        #: every other rank, so a value sent along with a refresh reaches all ranks
        #: (:meth:`ParticleLayer.refresh_ghosts` with ``value``; on one rank vacuously); set by
        #: ``build_ghosts``
        self.complete = False

    @property
    def n_ghost(self) -> int:
        return int(self.recv_counts.sum())

    def refresh_buffers(self, comm, ps: "ParticleSet", fields: Tuple[str, ...]):
        """(send, recv, requests) for refreshing ``fields``, all float64: one float64 row per
        ghost with the fields side by side and one column more, which carries the value of
        :meth:`ParticleLayer.refresh_ghosts`; one persistent message per neighbour rank."""
        got = self.buffers.get(fields)
        if got is None:
            c = 1 + sum(math.prod(ps.data[k].shape[1:]) for k in fields)
            send, recv = np.zeros((len(self.send_idx), c)), np.zeros((self.n_ghost, c))
            reqs = [comm.Recv_init([recv[a:b], MPI.DOUBLE], source=r, tag=_GHOST_TAG) for r, a, b in self.incoming]
            reqs += [comm.Send_init([send[a:b], MPI.DOUBLE], dest=r, tag=_GHOST_TAG) for r, a, b in self.outgoing]
            got = self.buffers[fields] = (send, recv, reqs)
        return got

    def free(self) -> None:
        """Release the persistent requests (the plan is not refreshed any more)."""
        for _, _, reqs in self.buffers.values():
            for q in reqs:
                q.Free()
        self.buffers = {}
        self.refresh_kept = {}


class ParticleLayer:
    """Migration, ghost layers and reductions for particles over the grid's rank blocks.

    ``edges_x`` and ``edges_y`` are the breakpoints of the rank blocks (length px+1 and py+1);
    ranks are numbered x-fastest like the DMDA (rank = ix + px * iy).
    """

    def __init__(self, comm, edges_x: Sequence[float], edges_y: Sequence[float]):
        self.comm = comm if comm is not None else MPI.COMM_WORLD
        self.edges_x = np.asarray(edges_x, dtype=float)
        self.edges_y = np.asarray(edges_y, dtype=float)
        self.px, self.py = len(self.edges_x) - 1, len(self.edges_y) - 1
        if self.px * self.py != self.comm.size:
            raise ValueError(f"edges give {self.px}x{self.py} blocks for {self.comm.size} ranks")
        r = self.comm.rank
        ix, iy = r % self.px, r // self.px
        self.box = ((self.edges_x[ix], self.edges_x[ix + 1]), (self.edges_y[iy], self.edges_y[iy + 1]))
        self._boxes = [((self.edges_x[q % self.px], self.edges_x[q % self.px + 1]),
                        (self.edges_y[q // self.px], self.edges_y[q // self.px + 1]))
                       for q in range(self.comm.size)]

    @classmethod
    def from_grid(cls, grid) -> "ParticleLayer":
        if any(grid.periodic):
            raise ValueError("particles on a periodic grid are not supported: the particle layer has no periodic images")
        return cls(grid.comm, grid.edges_x, grid.edges_y)

    @property
    def local(self) -> bool:
        """One rank: every particle's neighbours are its own, so the ghost refresh, the
        exchanges and the reductions return what they are given, and work between them may
        run in one go (the EDEM's sub-steps up to a neighbour rebuild)."""
        return self.comm.size == 1

    @property
    def rank0(self) -> bool:
        """Whether this is rank 0, the one that creates the particles (migration spreads them)."""
        return self.comm.rank == 0

    @property
    def max_ghost_width(self) -> float:
        """The widest a ghost layer, with its migration margin, may be (m): the narrowest rank
        block, beyond which it would reach past the neighbour; inf on one rank, which has no
        neighbour to reach past."""
        if self.local:
            return math.inf
        return float(min(np.diff(self.edges_x).min(), np.diff(self.edges_y).min()))

    def owner_of(self, x: np.ndarray) -> np.ndarray:
        """Rank owning each position ``x`` (n, 2)."""
        ix = np.searchsorted(self.edges_x[1:-1], x[:, 0], side="right")
        iy = np.searchsorted(self.edges_y[1:-1], x[:, 1], side="right")
        return (ix + self.px * iy).astype(np.int64)

    def set_edges(self, edges_x: Sequence[float], edges_y: Optional[Sequence[float]] = None) -> None:
        """Move the block breakpoints (load balancing of a particle-only scene; a scene with a
        grid keeps the grid's blocks).  The next :meth:`migrate` sends particles to their new
        owners."""
        ex = np.asarray(edges_x, dtype=float)
        ey = self.edges_y if edges_y is None else np.asarray(edges_y, dtype=float)
        if len(ex) != self.px + 1 or len(ey) != self.py + 1 or np.any(np.diff(ex) <= 0) or np.any(np.diff(ey) <= 0):
            raise ValueError("set_edges: need increasing breakpoints for the same block layout")
        self.edges_x, self.edges_y = ex, ey
        r = self.comm.rank
        ix, iy = r % self.px, r // self.px
        self.box = ((ex[ix], ex[ix + 1]), (ey[iy], ey[iy + 1]))
        self._boxes = [((ex[q % self.px], ex[q % self.px + 1]), (ey[q // self.px], ey[q // self.px + 1]))
                       for q in range(self.comm.size)]

    def balance_x(self, x: np.ndarray, min_width: float, tolerance: float = 0.05, bins: int = 4096) -> bool:
        """Move the x breakpoints (blocks in x only, ``py == 1``) so that every block holds
        about the same number of the particles at ``x`` (the owned centres of every rank),
        each block at least ``min_width`` wide, when the fullest block holds more than
        (1 + tolerance) times the mean.  Collective (a reduction of the block counts, and of
        a histogram when they move); every rank sets the same edges.  Returns whether they
        moved (the next :meth:`migrate` moves the particles).  For particle-only scenes: a
        scene with a grid keeps the grid's blocks."""
        if self.px == 1:
            return False
        if self.py != 1:
            raise ValueError("balance_x: needs blocks in x only (py = 1)")
        lo, hi = float(self.edges_x[0]), float(self.edges_x[-1])
        # the blocks' counts first (px numbers): the histogram's reduction only when they move
        per_block = self.sum(np.bincount(np.searchsorted(self.edges_x[1:-1], x[:, 0], side="right"),
                                         minlength=self.px).astype(np.int64))
        total = int(per_block.sum())
        if total == 0 or per_block.max() <= (1.0 + tolerance) * total / self.px:
            return False
        w = (hi - lo) / bins
        k = np.clip(((x[:, 0] - lo) / w).astype(np.int64), 0, bins - 1) if len(x) else np.zeros(0, np.int64)
        hist = self.sum(np.bincount(k, minlength=bins).astype(np.int64))
        cum = np.cumsum(hist)
        edges = [lo]
        for q in range(1, self.px):
            b = int(np.searchsorted(cum, q * total / self.px))
            e = lo + (b + 1) * w
            e = min(max(e, edges[-1] + min_width), hi - (self.px - q) * min_width)
            edges.append(e)
        edges.append(hi)
        edges = np.array(edges)
        if np.any(np.diff(edges) < min_width):
            return False
        self.set_edges(edges)
        return True

    # ------------------------------------------------------------ migration
    def migrate(self, ps: ParticleSet, tally: int = 0, margin: float = 0.0) -> int:
        """Send every owned particle to the rank whose block holds its centre (in place).

        Ghosts are dropped.  All fields and the particle's pair-list rows travel with it, in
        one message per rank (the particles' rows of every field packed side by side, then
        their pair rows), after one exchange of the counts; particles that stay are not sent.
        On return the owned particles are sorted by global id.  ``tally``: an integer of this
        rank's that travels with the counts; returns the sum over ranks (the neighbour
        rebuild's count of removed particles, without a reduction of its own).

        ``margin`` (m): a particle whose centre lies at most this far outside this rank's
        block stays (a ghost layer of the other ranks must then be ``margin`` wider).  When
        one lies farther, every one farther than half of it goes, so that the moves come in
        batches and most calls move nothing: no rank's rows are then rearranged.
        """
        ps.drop_ghosts()
        size = self.comm.size
        if size == 1:
            _sort_by_gid(ps)
            return int(tally)
        x = ps.data["x"][: ps.n]
        dest = self.owner_of(x)
        if margin > 0.0:
            (xl, xh), (yl, yh) = self.box
            outside = np.maximum(np.maximum(xl - x[:, 0], x[:, 0] - xh), np.maximum(yl - x[:, 1], x[:, 1] - yh))
            limit = 0.5 * margin if np.any(outside > margin) else margin
            dest[outside <= limit] = self.comm.rank
        leave = np.nonzero(dest != self.comm.rank)[0]
        order = leave[np.argsort(dest[leave], kind="stable")]
        pcount = ps.pairs.counts()
        # per rank: particles, pair rows, the tally, and how many this rank sends in all
        sc = np.empty((size, 4), np.int64)
        sc[:, 0] = np.bincount(dest[leave], minlength=size)
        sc[:, 1] = np.bincount(dest[order], weights=pcount[order], minlength=size)
        sc[:, 2] = tally
        sc[:, 3] = len(leave)
        rc = np.empty_like(sc)
        self.comm.Alltoall(sc, rc)
        if not rc[:, 3].any():
            # no rank sends a particle (most calls with a margin): nothing to exchange
            _sort_by_gid(ps)
            return int(rc[:, 2].sum())
        names, pnames = list(ps.data), list(ps.pairs.cols)
        rows = _pack([ps.data[k][order] for k in names] + [pcount[order]])
        sent = ps.pairs.rows_of(order)
        prows = _pack([ps.pairs.cols[k][sent] for k in pnames])
        got, pgot = self._exchange_two(rows, prows, sc[:, 0], sc[:, 1], rc[:, 0], rc[:, 1])
        parts = _unpack(got, [ps.data[k] for k in names] + [pcount])
        rpcount = parts.pop()
        pparts = _unpack(pgot, [ps.pairs.cols[k] for k in pnames])
        if len(order) or len(rpcount):
            # the particles that stay, then the ones received, sorted by gid, in one pass
            recv = dict(zip(names, parts))
            stay = np.nonzero(dest == self.comm.rank)[0]
            source = np.concatenate((stay, np.arange(ps.n, ps.n + len(rpcount), dtype=np.int64)))
            source = source[np.argsort(np.concatenate((ps.data["gid"][stay], recv["gid"])), kind="stable")]
            ps.rearrange(source, recv, rpcount, dict(zip(pnames, pparts)))
        else:
            _sort_by_gid(ps)
        return int(rc[:, 2].sum())

    # ---------------------------------------------------------------- ghosts
    def build_ghosts(self, ps: ParticleSet, width: float, fields: Optional[Iterable[str]] = None) -> GhostPlan:
        """Append as ghosts the other ranks' particles within ``width`` (m) of this block.

        ``fields`` (default: all) are copied, in one message; the others are zero on ghosts.
        Previous ghosts are dropped first.  Ghosts are sorted by global id.  Returns the plan
        for :meth:`refresh_ghosts`.
        """
        if width < 0:
            raise ValueError(f"ghost width must be >= 0, got {width}")
        ps.drop_ghosts()
        names = list(ps.data) if fields is None else list(dict.fromkeys(["gid", "x", *fields]))
        size, me = self.comm.size, self.comm.rank
        if size == 1:
            plan = GhostPlan(np.zeros(0, np.int64), np.zeros(1, np.int64), np.zeros(1, np.int64),
                             np.zeros(0, np.int64), width)
            plan.complete = True       # no other rank: a value sent along returns as it came
            return plan
        x = ps.data["x"][: ps.n]
        idx, counts = [], np.zeros(size, dtype=np.int64)
        for q in range(size):  # loop over ranks, vectorised over particles
            if q == me:
                continue
            (xl, xh), (yl, yh) = self._boxes[q]
            dx = np.maximum(np.maximum(xl - x[:, 0], x[:, 0] - xh), 0.0)
            dy = np.maximum(np.maximum(yl - x[:, 1], x[:, 1] - yh), 0.0)
            sel = np.nonzero(dx * dx + dy * dy <= width * width)[0]
            idx.append(sel)
            counts[q] = len(sel)
        send_idx = np.concatenate(idx).astype(np.int64) if idx else np.zeros(0, np.int64)
        rcounts = self._alltoall_counts(counts)
        got = _unpack(self._exchange(_pack([ps.data[k][send_idx] for k in names]), counts, rcounts),
                      [ps.data[k] for k in names])
        recv = dict(zip(names, got))
        perm = np.argsort(recv["gid"], kind="stable")
        plan = GhostPlan(send_idx, counts, rcounts, perm, width)
        both = {r for r, _, _ in plan.incoming} & {r for r, _, _ in plan.outgoing}
        if size == 2:      # what one rank sends the other receives: both see the same two counts
            plan.complete = len(both) == 1
        else:
            plan.complete = bool(allmin(self.comm, int(len(both) == size - 1)))
        ps.append_ghosts(recv, perm, plan.n_ghost)
        return plan

    def refresh_ghosts(self, ps: ParticleSet, plan: GhostPlan, fields: Iterable[str],
                       value: Optional[float] = None) -> Optional[float]:
        """Resend ``fields`` of the ghosts of ``plan`` (same particles, new values).

        All fields travel in one message per neighbour rank.  Float64 fields (the DEM's x,
        dx, dth every sub-step) go through buffers and persistent requests kept in the plan,
        packed and unpacked by one numba call each (``kernels.rows``); other dtypes are
        packed as raw bytes.

        ``value`` (float fields only, ``plan.complete``): one float that travels along to the
        same ranks, in the same round of messages; returns the largest of this rank's and the
        received values, which is then the global maximum (the DEM's rebuild decision without
        a reduction of its own).  NaN counts as the largest.
        """
        if self.comm.size == 1:
            return value
        names = fields if type(fields) is tuple else tuple(fields)
        if value is not None and not plan.complete:
            raise ValueError("refresh_ghosts: a value needs a complete plan (every rank a neighbour)")
        n, ng = ps.n, plan.n_ghost
        arrays = [ps.data[k] for k in names]
        # every sub-step of the DEM: the checks and views hold as long as the fields are the
        # same array objects, so they are kept with the plan (35 -> 24 us a call)
        kept = plan.refresh_kept.get(names)
        if kept is None or kept[0] != n or not all(a is b for a, b in zip(arrays, kept[1])):
            if not all(a.dtype == np.float64 for a in arrays):
                if value is not None:
                    raise ValueError("refresh_ghosts: a value travels with float64 fields only")
                got = _unpack(self._exchange(_pack([a[plan.send_idx] for a in arrays]),
                                             plan.send_counts, plan.recv_counts), arrays)
                for a, v in zip(arrays, got):
                    a[n:n + ng] = v[plan.recv_perm]
                return None
            if n + ng == 0:        # nothing to send or receive (and so no value: not complete)
                return None
            if not all(a.flags.c_contiguous for a in arrays):   # else reshape would copy
                raise ValueError(f"refresh_ghosts: fields {names} must be contiguous arrays (they are written in place)")
            send, recv, reqs = plan.refresh_buffers(self.comm, ps, names)
            views = tuple(a.reshape(n + ng, -1) for a in arrays)
            kept = plan.refresh_kept[names] = (n, tuple(arrays), views, send, recv, reqs)
        _, _, views, send, recv, reqs = kept
        pack_rows(views, plan.send_idx, send)
        if value is not None:
            send[:, -1] = value
        # point to point, persistent: a rank with no ghost to send or receive (a body wholly
        # inside one block) does not wait for the others, as in an Alltoallv
        if reqs:
            MPI.Prequest.Startall(reqs)
            MPI.Request.Waitall(reqs)
        unpack_rows(recv, plan.recv_perm, n, views)
        if value is None:
            return None
        top = float(value)
        if top != top:                          # NaN counts as the largest
            return math.inf
        for i in plan.incoming_first:           # each neighbour's value
            got = float(recv[i, -1])
            if got != got:
                return math.inf
            if got > top:
                top = got
        return top

    # ------------------------------------------------------------ reductions
    def sum(self, x):
        """:func:`~cipedem.parallel.collectives.allsum` on this layer's communicator."""
        return allsum(self.comm, x)

    def max(self, x):
        """:func:`~cipedem.parallel.collectives.allmax` on this layer's communicator (NaN wins)."""
        return allmax(self.comm, x)

    def min(self, x):
        """:func:`~cipedem.parallel.collectives.allmin` on this layer's communicator (NaN wins)."""
        return allmin(self.comm, x)

    def sum_slots(self, buf: np.ndarray) -> np.ndarray:
        """In-place global sum of ``buf`` where each entry is nonzero on one rank at most
        (slots of particles, filled by their owner): the result is exact, so it is the same
        on any rank count."""
        return allsum(self.comm, buf, out=buf)

    def gather(self, ps: ParticleSet, names: Iterable[str]) -> Dict[str, np.ndarray]:
        """All owned particles of every rank, sorted by global id (tests and diagnostics)."""
        out = {}
        gid = np.concatenate(self.comm.allgather(ps.data["gid"][: ps.n]))
        order = np.argsort(gid, kind="stable")
        out["gid"] = gid[order]
        for k in names:
            out[k] = np.concatenate(self.comm.allgather(ps.data[k][: ps.n]))[order]
        return out

    def allgather_rows(self, rows: np.ndarray) -> np.ndarray:
        """Every rank's ``rows`` (any length, same trailing shape and dtype) concatenated in
        rank order, on every rank (end-of-run analyses, e.g. the bonds of a broken body)."""
        return np.concatenate(self.comm.allgather(np.ascontiguousarray(rows)))

    def allgather_row(self, row: np.ndarray) -> np.ndarray:
        """(size, len(row)) float array of every rank's ``row`` (buffer-based)."""
        row = np.ascontiguousarray(row, dtype=np.float64)
        out = np.empty((self.comm.size, len(row)))
        self.comm.Allgather(row, out)
        return out

    # ------------------------------------------------------------- plumbing
    def _alltoall_counts(self, counts: np.ndarray) -> np.ndarray:
        r = np.zeros_like(counts)
        self.comm.Alltoall(counts, r)
        return r

    def _exchange_two(self, a: np.ndarray, b: np.ndarray, ca, cb, ra, rb):
        """Alltoallv of the rows of two (rows, bytes) uint8 arrays in one message per rank:
        rank q gets ``ca[q]`` rows of ``a`` then ``cb[q]`` rows of ``b`` (from this rank's
        blocks in rank order); ``ra``, ``rb`` the rows received from each.  Returns both."""
        wa, wb = a.shape[1], b.shape[1]
        oa, ob = _starts(ca), _starts(cb)
        send = np.concatenate([np.concatenate((a[oa[q]:oa[q] + ca[q]].reshape(-1), b[ob[q]:ob[q] + cb[q]].reshape(-1)))
                               for q in range(self.comm.size)])          # a loop over ranks
        sc, rc = ca * wa + cb * wb, ra * wa + rb * wb
        recv = np.empty(int(rc.sum()), np.uint8)
        self.comm.Alltoallv([send, (sc, _starts(sc)), MPI.BYTE], [recv, (rc, _starts(rc)), MPI.BYTE])
        ro = _starts(rc)
        got_a = [recv[ro[q]:ro[q] + ra[q] * wa] for q in range(self.comm.size)]
        got_b = [recv[ro[q] + ra[q] * wa:ro[q] + rc[q]] for q in range(self.comm.size)]
        return np.concatenate(got_a).reshape(-1, wa), np.concatenate(got_b).reshape(-1, wb)

    def _exchange(self, send: np.ndarray, counts: np.ndarray, rcounts: np.ndarray) -> np.ndarray:
        """Alltoallv of the rows of ``send`` (any dtype and trailing shape), ``counts`` rows per rank."""
        send = np.ascontiguousarray(send)
        row = math.prod(send.shape[1:]) * send.dtype.itemsize
        recv = np.empty((int(rcounts.sum()),) + send.shape[1:], dtype=send.dtype)
        sb = send.view(np.uint8).reshape(-1) if send.size else np.zeros(0, np.uint8)
        rb = recv.view(np.uint8).reshape(-1) if recv.size else np.zeros(0, np.uint8)
        sc, rc = counts * row, rcounts * row
        self.comm.Alltoallv([sb, (sc, _starts(sc)), MPI.BYTE], [rb, (rc, _starts(rc)), MPI.BYTE])
        return recv


def _sort_by_gid(ps: ParticleSet) -> None:
    """Put the owned particles in global-id order if they are not (migration's promise)."""
    gid = ps.data["gid"][: ps.n]
    if ps.n > 1 and np.any(gid[1:] < gid[:-1]):
        ps.reorder(np.argsort(gid, kind="stable"))


def _gather(arrays, more, runs, out) -> None:
    """``out[name]`` = rows of ``arrays[name]`` followed by ``more[name]`` (or nothing) by
    ``runs`` (``kernels.rows.source_runs``), for every name: one numba call per word type."""
    groups = {}
    for name, a in arrays.items():
        wa = words(a)
        wb = wa[:0] if more is None else words(np.ascontiguousarray(more[name], dtype=a.dtype))
        g = groups.setdefault(wa.dtype, ([], [], []))
        g[0].append(wa)
        g[1].append(wb)
        g[2].append(words(out[name]))
    for a, b, o in groups.values():
        gather_runs_many(tuple(a), tuple(b), runs, tuple(o))


def _row_bytes(a: np.ndarray) -> int:
    return a.dtype.itemsize * math.prod(a.shape[1:])   # (np.prod: 15 us a call, 3 per field per rebuild)


def _pack(arrays) -> np.ndarray:
    """Rows of several arrays (same length, any dtypes) side by side as one (k, bytes) array."""
    k = len(arrays[0]) if arrays else 0
    parts = [np.ascontiguousarray(a).view(np.uint8).reshape(k, _row_bytes(a)) for a in arrays]
    return np.concatenate(parts, axis=1) if parts else np.zeros((k, 0), np.uint8)


def _unpack(packed: np.ndarray, like) -> list:
    """Inverse of :func:`_pack`: arrays with the dtypes and trailing shapes of ``like``."""
    out, col, k = [], 0, packed.shape[0]
    for a in like:
        w = _row_bytes(a)
        block = np.ascontiguousarray(packed[:, col:col + w])
        out.append(block.view(a.dtype).reshape((k,) + a.shape[1:]))
        col += w
    return out


_GHOST_TAG = 7301   # the ghost refresh's point-to-point messages


def _starts(counts: np.ndarray) -> np.ndarray:
    return (np.cumsum(counts) - counts).astype(np.int64)
