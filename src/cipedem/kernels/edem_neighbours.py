"""EDEM neighbour search: cell lists, the pair lists of the owned particles, pore springs at start.

Pure numba functions on local arrays (owned particles ``0:n`` first, ghosts ``n:n_total``
after) and scalars; no MPI, no objects (docs/architecture.md, Layers).  Equation numbers are the seed
paper's (docs/method.md §2).

Pair row layout (CSR over the owned particles, :class:`cipedem.parallel.particles.PairList`):
``kind`` 1 = pore spring (bond), 0 = element spring (contact); ``state`` 1 = bond intact /
contact touching; ``e_n``, ``e_s`` the elastic parts of the spring forces; ``L0`` the natural
length of a bond (0 for contacts); ``gid`` the partner's global id.  Each row holds the
particle's bonds first, sorted by partner gid, then its contact candidates, sorted by
partner gid: every owned particle sums its forces in that order, which does not depend on
how particles are numbered locally or distributed over ranks (``kernels.edem_forces``).
Derived per row (rebuilt with the list, not migrated): ``partner`` the partner's local index,
``link`` for a contact entry the entry of the same partner's bond (-1 if none).
"""
import math

import numpy as np
from numba import njit

@njit(cache=True)
def cell_list(x, n_total, h):
    """Counting sort of particles ``0:n_total`` into square cells of side >= ``h``.

    The number of cells is capped near 4 n_total (cells grow instead), so a particle far
    away cannot make the grid huge.  Returns (x_lo, y_lo, ncx, ncy, h, start, order): the
    particles of cell c are ``order[start[c]:start[c+1]]`` in increasing local index.
    """
    x_lo = x[0, 0]
    x_hi = x[0, 0]
    y_lo = x[0, 1]
    y_hi = x[0, 1]
    for p in range(1, n_total):
        x_lo = min(x_lo, x[p, 0])
        x_hi = max(x_hi, x[p, 0])
        y_lo = min(y_lo, x[p, 1])
        y_hi = max(y_hi, x[p, 1])
    cap = 4.0 * n_total + 16.0
    if ((x_hi - x_lo) / h + 1.0) * ((y_hi - y_lo) / h + 1.0) > cap:
        h = max(h, math.sqrt((x_hi - x_lo) * (y_hi - y_lo) / cap),
                (x_hi - x_lo) / cap, (y_hi - y_lo) / cap)
    ncx = int((x_hi - x_lo) / h) + 1
    ncy = int((y_hi - y_lo) / h) + 1
    cell = np.empty(n_total, np.int64)
    start = np.zeros(ncx * ncy + 1, np.int64)
    for p in range(n_total):
        cx = min(int((x[p, 0] - x_lo) / h), ncx - 1)
        cy = min(int((x[p, 1] - y_lo) / h), ncy - 1)
        c = cy * ncx + cx
        cell[p] = c
        start[c + 1] += 1
    for c in range(ncx * ncy):
        start[c + 1] += start[c]
    fill = start[:-1].copy()
    order = np.empty(n_total, np.int64)
    for p in range(n_total):
        c = cell[p]
        order[fill[c]] = p
        fill[c] += 1
    return x_lo, y_lo, ncx, ncy, h, start, order


@njit(cache=True)
def cell_sorted(x, r, gid, order, rigid):
    """Copies of the particles' x, y, r, gid and rigid-body key in cell-list order
    (``order``): the candidate search then reads each cell's particles from contiguous
    memory."""
    nt = order.shape[0]
    xs = np.empty(nt)
    ys = np.empty(nt)
    rs = np.empty(nt)
    gs = np.empty(nt, np.int64)
    ks = np.empty(nt, np.int64)
    for q in range(nt):
        j = order[q]
        xs[q] = x[j, 0]
        ys[q] = x[j, 1]
        rs[q] = r[j]
        gs[q] = gid[j]
        ks[q] = rigid[j]
    return xs, ys, rs, gs, ks


# The search loops index with unsigned integers: numba wraps a negative signed index around
# (x[-1] is the last element), a select per access that also costs registers; these indices
# are never negative, and unsigned ones skip it (about a quarter of the search's time).
_U1 = np.uint64(1)


@njit(cache=True)
def _block_buffers(start, w, n_total):
    """Work buffers (keys, positions) for :func:`_block_candidates` that hold any block of
    (2w+1) x (2w+1) cells: that many times the fullest cell, and never more than all
    particles.  One bound for the whole search instead of a check per particle."""
    occ = 0
    for c in range(start.shape[0] - 1):
        occ = max(occ, start[c + 1] - start[c])
    size = min(n_total, (2 * w + 1) ** 2 * occ)
    return np.empty(size, np.int64), np.empty(size, np.int64)


@njit(cache=True, inline='always')
def _block_candidates(xi, yi, ri, gi, ki, skin, cx, cy, w, ncx, ncy, start, sorted_, kb, qb):
    """Candidates of a particle at (xi, yi) of radius ri, gid gi and rigid-body key ki, sorted
    by gid.

    The partners q with gid != gi, not of the same rigid body (key ki >= 0: two disks of one
    rigid body never touch, their distance is fixed) and |x_q - x_i| < r_i + r_q + skin in
    the (2w+1) x (2w+1)
    block of cells around cell (cx, cy): their positions q in the cell-sorted copies
    ``sorted_`` (:func:`cell_sorted`) in qb[0:m] and their gids in kb[0:m], by increasing
    gid; returns m.  kb and qb must hold the whole block (:func:`_block_buffers`).

    The cells of a row of the block are adjacent in the cell list, so each row is one
    contiguous run of the cell-sorted copies.  Every particle of the run is written and the
    count advances only on a hit: no branch on the distance test, which comes out either
    way about as often (6 hits in 14 tests in a packing) and would be mispredicted.  The
    row is then sorted by insertion (stable; rows are short)."""
    xs, ys, rs, gs, ks = sorted_
    alone = ki < 0
    m = np.uint64(0)
    for jy in range(max(cy - w, 0), min(cy + w + 1, ncy)):
        c0 = jy * ncx + max(cx - w, 0)
        c1 = jy * ncx + min(cx + w, ncx - 1)
        for q in range(np.uint64(start[c0]), np.uint64(start[c1 + 1])):
            ddx = xs[q] - xi
            ddy = ys[q] - yi
            cut = ri + rs[q] + skin
            g = gs[q]
            kb[m] = g
            qb[m] = q
            m += np.uint64((ddx * ddx + ddy * ddy < cut * cut) & (g != gi) & (alone | (ks[q] != ki)))
    for a in range(_U1, m):
        k = kb[a]
        v = qb[a]
        b = a
        while b > 0 and kb[b - _U1] > k:
            kb[b] = kb[b - _U1]
            qb[b] = qb[b - _U1]
            b -= _U1
        kb[b] = k
        qb[b] = v
    return np.int64(m)


@njit(cache=True)
def build_pairs(n, n_total, x, r, gid, rigid, skin,
                ptr, pgid, kind, state, e_n, e_s, L0):
    """Rebuild the pair rows of the owned particles from a cell list.

    Bonds (kind 1) of the old rows are kept while intact and their partner is present
    locally (a partner beyond the ghost layer is farther than any unbroken bond, checked at
    start-up, so its bond is broken: it is dropped and never revived).  Contacts (kind 0)
    are all partners within r_i + r_j + skin but those of the same rigid body (``rigid``,
    the body's index or -1 per particle); their history (e_n, e_s, state) is carried
    over from the old row by partner gid (sorted merge).  ``link`` gives, for a contact
    entry, the entry of the same partner's bond in the row (-1 if none): the element spring
    of a bonded pair is off while that bond is intact, so a breaking bond needs no rebuild.

    Two passes.  First the candidates of every owned particle, each row sorted by partner
    gid (:func:`_block_candidates`), kept in one work array as their positions in the
    cell-sorted copies, from which the partner's gid and local index are read back (one
    int64 per candidate instead of two: fresh memory costs a page fault per 4 kB).  Then
    each row: the old bonds, then the candidates merged with the old contacts; the new
    columns are allocated once at their final size.

    Returns (ptr, pgid, pj, kind, state, e_n, e_s, L0, link, n_dropped_bonds).
    """
    if n_total == 0:
        return (np.zeros(n + 1, np.int64), np.zeros(0, np.int64), np.zeros(0, np.int64),
                np.zeros(0, np.int8), np.zeros(0, np.int8), np.zeros(0),
                np.zeros(0), np.zeros(0), np.zeros(0, np.int64), 0)
    rmax = 0.0
    for p in range(n_total):
        rmax = max(rmax, r[p])
    # cells of half the cut-off and a 5 x 5 block: it covers 6.25 cut-off^2 instead of the
    # 3 x 3 block's 9 around the circle's 3.14, so about 30 % fewer distance tests; the
    # candidates (the test is exact) and so the rows are the same.  If the cell list had to
    # grow its cells (a far particle), they may be wider than the cut-off: 5 x 5 covers that.
    cut = 2.0 * rmax + skin
    x_lo, y_lo, ncx, ncy, h, start, order = cell_list(x, n_total, 0.5 * cut)
    w = 2 if h < cut else 1
    sorted_ = cell_sorted(x, r, gid, order, rigid)
    gs = sorted_[3]
    # global id -> local index (dense map over the local id range)
    g_lo = gid[0]
    g_hi = gid[0]
    for p in range(n_total):
        g_lo = min(g_lo, gid[p])
        g_hi = max(g_hi, gid[p])
    lmap = np.full(g_hi - g_lo + 1, -1, np.int64)
    for p in range(n_total):
        lmap[gid[p] - g_lo] = p

    # candidates of all owned particles, each row sorted by gid: cell-sorted positions
    cap = max(8 * n + 64, ptr[n] + 64)
    cq = np.empty(cap, np.int64)
    cptr = np.zeros(n + 1, np.int64)
    kb, qb = _block_buffers(start, w, n_total)
    m_tot = 0
    for i in range(n):
        xi = x[i, 0]
        yi = x[i, 1]
        cx = min(int((xi - x_lo) / h), ncx - 1)
        cy = min(int((yi - y_lo) / h), ncy - 1)
        m = _block_candidates(xi, yi, r[i], gid[i], rigid[i], skin, cx, cy, w, ncx, ncy, start, sorted_,
                              kb, qb)
        if m_tot + m > cap:
            cap = 2 * (m_tot + m)
            cq2 = np.empty(cap, np.int64)
            cq2[:m_tot] = cq[:m_tot]
            cq = cq2
        for a in range(m):
            cq[m_tot + a] = qb[a]
        m_tot += m
        cptr[i + 1] = m_tot
    nb_old = 0
    for q in range(ptr[n]):
        if kind[q] == 1:
            nb_old += 1
    size = m_tot + nb_old
    n_ptr = np.zeros(n + 1, np.int64)
    n_pgid = np.empty(size, np.int64)
    n_pj = np.empty(size, np.int64)
    n_kind = np.empty(size, np.int8)
    n_state = np.empty(size, np.int8)
    n_en = np.empty(size)
    n_es = np.empty(size)
    n_L0 = np.empty(size)
    n_link = np.empty(size, np.int64)
    dropped = 0
    w = np.uint64(0)
    for i in range(n):
        # bonds: old rows hold them first, sorted by gid
        b0 = w
        q = np.uint64(ptr[i])
        q_end = np.uint64(ptr[i + 1])
        while q < q_end and kind[q] == 1:
            if state[q] == 1:
                g = pgid[q] - g_lo
                j = lmap[g] if 0 <= g < lmap.shape[0] else -1
                if j >= 0:
                    n_pgid[w] = pgid[q]
                    n_pj[w] = j
                    n_kind[w] = 1
                    n_state[w] = 1
                    n_en[w] = e_n[q]
                    n_es[w] = e_s[q]
                    n_L0[w] = L0[q]
                    n_link[w] = -1
                    w += _U1
                else:
                    dropped += 1
            q += _U1
        b1 = w
        # contacts: candidates merged with the old contacts (q .. ptr[i+1], sorted by gid)
        bq = b0
        for a in range(np.uint64(cptr[i]), np.uint64(cptr[i + 1])):
            c = np.uint64(cq[a])
            g = gs[c]
            while bq < b1 and n_pgid[bq] < g:
                bq += _U1
            # a bonded partner gets a contact entry too, linked to its bond: the element
            # spring is off while the pore spring holds and takes over once it breaks
            n_link[w] = np.int64(bq) if (bq < b1 and n_pgid[bq] == g) else -1
            while q < q_end and pgid[q] < g:
                q += _U1
            n_pgid[w] = g
            n_pj[w] = order[c]
            n_kind[w] = 0
            n_L0[w] = 0.0
            if q < q_end and pgid[q] == g:
                n_state[w] = state[q]
                n_en[w] = e_n[q]
                n_es[w] = e_s[q]
            else:
                n_state[w] = 0
                n_en[w] = 0.0
                n_es[w] = 0.0
            w += _U1
        n_ptr[i + 1] = w
    w = np.int64(w)
    if w == size:      # no bond dropped: the arrays are full, no copy
        return n_ptr, n_pgid, n_pj, n_kind, n_state, n_en, n_es, n_L0, n_link, dropped
    return (n_ptr, n_pgid[:w].copy(), n_pj[:w].copy(), n_kind[:w].copy(),
            n_state[:w].copy(), n_en[:w].copy(), n_es[:w].copy(), n_L0[:w].copy(),
            n_link[:w].copy(), dropped)


@njit(cache=True)
def mirror_entries(n, ptr, pj, kind, pgid, gid):
    """For each entry q of row i whose partner j is owned too, the entry of row j of the same
    kind whose partner is i (``mirror``; -1 for a ghost partner, or if row j has no such
    entry).  The relation is symmetric (a bond is in both rows, a contact candidate
    |x_j - x_i| < r_i + r_j + skin holds from both sides bitwise), so ``mirror`` is an
    involution; ``kernels.edem_forces.pair_forces`` then computes each owned pair once.

    Row j's entries of one kind are sorted by partner gid, and the rows i < j that look for
    their entry in row j come in increasing local index, mostly increasing gid too (local
    order follows gid unless migration reordered it): a cursor per row and kind walks
    forward, and goes back to the start of the block when a gid comes out of order, so the
    search is linear in the row's length in the usual case and correct in any case."""
    mirror = np.full(ptr[n], -1, np.int64)
    cur_b = np.empty(n, np.int64)        # cursors into row j's bonds (kind 1, first) ...
    cur_c = np.empty(n, np.int64)        # ... and into its contacts (kind 0, after)
    end_b = np.empty(n, np.int64)
    for j in range(n):
        b = ptr[j]
        while b < ptr[j + 1] and kind[b] == 1:
            b += 1
        cur_b[j] = ptr[j]
        cur_c[j] = b
        end_b[j] = b
    for i in range(n):
        gi = gid[i]
        for q in range(np.uint64(ptr[i]), np.uint64(ptr[i + 1])):
            j = pj[q]
            if j >= n or j <= i:
                continue
            if kind[q] == 1:
                lo = np.uint64(ptr[j])
                hi = np.uint64(end_b[j])
                c = np.uint64(cur_b[j])
            else:
                lo = np.uint64(end_b[j])
                hi = np.uint64(ptr[j + 1])
                c = np.uint64(cur_c[j])
            if c > lo and pgid[c - _U1] >= gi:     # out of gid order: search the block again
                c = lo
            while c < hi and pgid[c] < gi:
                c += _U1
            if c < hi and pgid[c] == gi:
                mirror[q] = c
                mirror[c] = q
                c += _U1
            if kind[q] == 1:
                cur_b[j] = c
            else:
                cur_c[j] = c
    return mirror


@njit(cache=True)
def lead_entries(n, ptr, pj, mirror):
    """The entries this rank computes (``kernels.edem_forces.pair_forces``), row by row: every
    entry except those whose pair is computed from the partner's row (``mirror`` >= 0 and
    partner j < i).  Returns (``lead_ptr`` (n+1), ``lead``): row i's computed entries are
    ``lead[lead_ptr[i]:lead_ptr[i+1]]``, in row order.  Every entry is either computed here
    or the mirror of one that is, so the force pass writes every entry's share."""
    lead_ptr = np.zeros(n + 1, np.int64)
    lead = np.empty(ptr[n], np.int64)
    w = 0
    for i in range(n):
        for q in range(ptr[i], ptr[i + 1]):
            if not (mirror[q] >= 0 and pj[q] < i):
                lead[w] = q
                w += 1
        lead_ptr[i + 1] = w
    return lead_ptr, lead[:w]


@njit(cache=True)
def create_bonds(n, n_total, x, r, gid, body, bonded, tol):
    """Pore springs at start: partners of the same bonded body with L <= (r_i+r_j)(1+tol).

    Returns (ptr, pgid, L0) with rows sorted by partner gid; L0 = initial distance (the
    natural length, docs/method.md §2).  The distance test is symmetric, so both ends of a
    pair create the bond.
    """
    if n_total == 0:
        return np.zeros(n + 1, np.int64), np.zeros(0, np.int64), np.zeros(0)
    rmax = 0.0
    for p in range(n_total):
        rmax = max(rmax, r[p])
    skin = 2.0 * rmax * tol
    h = 2.0 * rmax + skin
    x_lo, y_lo, ncx, ncy, h, start, order = cell_list(x, n_total, h)
    no_key = np.full(n_total, -1, np.int64)
    sorted_ = cell_sorted(x, r, gid, order, no_key)
    keys, qs = _block_buffers(start, 1, n_total)
    ptr = np.zeros(n + 1, np.int64)
    out_g = np.empty(16 * n + 16, np.int64)
    out_L = np.empty(16 * n + 16)
    w = 0
    for i in range(n):
        if bonded[i]:
            cx = min(int((x[i, 0] - x_lo) / h), ncx - 1)
            cy = min(int((x[i, 1] - y_lo) / h), ncy - 1)
            m = _block_candidates(x[i, 0], x[i, 1], r[i], gid[i], -1, skin, cx, cy, 1, ncx, ncy,
                                  start, sorted_, keys, qs)
            for a in range(m):
                j = order[qs[a]]
                if body[j] != body[i] or not bonded[j]:
                    continue
                ddx = x[j, 0] - x[i, 0]
                ddy = x[j, 1] - x[i, 1]
                L = math.sqrt(ddx * ddx + ddy * ddy)
                if L <= (r[i] + r[j]) * (1.0 + tol):
                    if w >= out_g.shape[0]:
                        out_g = np.concatenate((out_g, np.empty(out_g.shape[0], np.int64)))
                        out_L = np.concatenate((out_L, np.empty(out_L.shape[0])))
                    out_g[w] = keys[a]
                    out_L[w] = L
                    w += 1
        ptr[i + 1] = w
    return ptr, out_g[:w].copy(), out_L[:w].copy()


@njit(cache=True)
def worst_overlap(n, x, r, body, fraction):
    """The deepest overlap between disks of *different* bodies (start-up check).

    Returns (count, i, j, depth): the number of pairs of different bodies overlapping by
    more than ``fraction`` times the smaller radius, and the deepest of them (i = j = -1 if
    none).  Disks of one body may overlap a little (a settled packing read back).
    """
    if n == 0:
        return 0, -1, -1, 0.0
    rmax = 0.0
    for p in range(n):
        rmax = max(rmax, r[p])
    x_lo, y_lo, ncx, ncy, h, start, order = cell_list(x, n, 2.0 * rmax)
    count = 0
    wi = -1
    wj = -1
    worst = 0.0
    for i in range(n):
        cx = min(int((x[i, 0] - x_lo) / h), ncx - 1)
        cy = min(int((x[i, 1] - y_lo) / h), ncy - 1)
        for jy in range(max(cy - 1, 0), min(cy + 2, ncy)):
            for jx in range(max(cx - 1, 0), min(cx + 2, ncx)):
                c = jy * ncx + jx
                for q in range(start[c], start[c + 1]):
                    j = order[q]
                    if j <= i or body[j] == body[i]:
                        continue
                    ddx = x[j, 0] - x[i, 0]
                    ddy = x[j, 1] - x[i, 1]
                    depth = r[i] + r[j] - math.sqrt(ddx * ddx + ddy * ddy)
                    if depth > fraction * min(r[i], r[j]):
                        count += 1
                        if depth > worst:
                            worst = depth
                            wi = i
                            wj = j
    return count, wi, wj, worst
