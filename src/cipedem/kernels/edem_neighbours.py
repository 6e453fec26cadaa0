"""EDEM kernels: cell list, pair lists, element/pore spring forces, explicit integration.

Pure numba functions on local arrays (owned particles ``0:n`` first, ghosts ``n:n_total``
after) and scalars; no MPI, no objects (DESIGN.md §4.1).  Equation numbers are the seed
paper's (DESIGN.md §2.2).

Pair convention (paper eq. 12), seen from particle i towards partner j:
    n = (x_j - x_i)/L = (cos a_ij, sin a_ij),   s = (-sin a_ij, cos a_ij),
    dun = (dx_i - dx_j) . n                          (approach > 0)
    dus = (dx_i - dx_j) . s + (r_i dth_i + r_j dth_j)
(for a bond the lever arms are r_i L/(r_i + r_j), see ``pair_forces``).  Seen from j both
increments are bitwise the same numbers (n and the displacement difference change sign
exactly, a + b == b + a), so each side keeps its own copy of the accumulated shear force
e_s (eq. 16) and the copies never diverge; the normal elastic force e_n follows from the
distance, which is symmetric too.  The force on i is  -(f_n n + f_s s)  and its moment
-arm_i f_s  (eqs. 19-21); on j it is the exact negation.  Every owned particle sums its own pairs in the order of its CSR row (bonds by
partner gid, then contacts by partner gid, then walls), so the sums do not depend on how
particles are numbered locally or distributed over ranks.

Pair row layout (CSR over owned particles): ``kind`` 1 = pore spring (bond), 0 = element
spring (contact); ``state`` 1 = bond intact / contact touching; ``e_n``, ``e_s`` elastic
parts; ``L0`` natural length of a bond (0 for contacts); ``pgid`` partner global id;
``pj`` partner local index (valid only until the next migration).
"""
import math

import numpy as np
from numba import njit

# fixed flags
FREE = 0
CLAMPED = 1   # no translation, no rotation
PINNED = 2    # no translation, free rotation

# wall order in the wall arrays
WALL_LEFT, WALL_RIGHT, WALL_BOTTOM, WALL_TOP = 0, 1, 2, 3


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
def _sort_by_key(keys, vals, m):
    """Insertion sort of the first m entries of keys (with vals) - rows are short."""
    for a in range(1, m):
        k = keys[a]
        v = vals[a]
        b = a - 1
        while b >= 0 and keys[b] > k:
            keys[b + 1] = keys[b]
            vals[b + 1] = vals[b]
            b -= 1
        keys[b + 1] = k
        vals[b + 1] = v


@njit(cache=True)
def _candidates(i, x, r, gid, skin, x_lo, y_lo, ncx, ncy, h, start, order, keys, vals):
    """Partners j != i with |x_j - x_i| < r_i + r_j + skin; returns their count."""
    cx = min(int((x[i, 0] - x_lo) / h), ncx - 1)
    cy = min(int((x[i, 1] - y_lo) / h), ncy - 1)
    m = 0
    for jy in range(max(cy - 1, 0), min(cy + 2, ncy)):
        for jx in range(max(cx - 1, 0), min(cx + 2, ncx)):
            c = jy * ncx + jx
            for q in range(start[c], start[c + 1]):
                j = order[q]
                if gid[j] == gid[i]:
                    continue
                ddx = x[j, 0] - x[i, 0]
                ddy = x[j, 1] - x[i, 1]
                cut = r[i] + r[j] + skin
                if ddx * ddx + ddy * ddy < cut * cut:
                    if m < keys.shape[0]:
                        keys[m] = gid[j]
                        vals[m] = j
                    m += 1
    return m


@njit(cache=True)
def _sorted_candidates(i, x, r, gid, skin, x_lo, y_lo, ncx, ncy, h, start, order, keys, vals):
    """Candidates of particle i sorted by partner gid; the buffers grow when they are short.
    Returns (m, keys, vals) with the (possibly new) buffers."""
    m = _candidates(i, x, r, gid, skin, x_lo, y_lo, ncx, ncy, h, start, order, keys, vals)
    if m > keys.shape[0]:
        keys = np.empty(2 * m, np.int64)
        vals = np.empty(2 * m, np.int64)
        m = _candidates(i, x, r, gid, skin, x_lo, y_lo, ncx, ncy, h, start, order, keys, vals)
    _sort_by_key(keys, vals, m)
    return m, keys, vals


@njit(cache=True)
def build_pairs(n, n_total, x, r, gid, skin,
                ptr, pgid, kind, state, e_n, e_s, L0):
    """Rebuild the pair rows of the owned particles from a cell list.

    Bonds (kind 1) of the old rows are kept while intact and their partner is present
    locally (a partner beyond the ghost layer is farther than any unbroken bond, checked at
    start-up, so its bond is broken: it is dropped and never revived).  Contacts (kind 0)
    are all partners within r_i + r_j + skin; their history (e_n, e_s, state) is carried
    over from the old row by partner gid (sorted merge).  ``link`` gives, for a contact
    entry, the entry of the same partner's bond in the row (-1 if none): the element spring
    of a bonded pair is off while that bond is intact, so a breaking bond needs no rebuild.

    Returns (ptr, pgid, pj, kind, state, e_n, e_s, L0, link, n_dropped_bonds).
    """
    if n_total == 0:
        return (np.zeros(n + 1, np.int64), np.zeros(0, np.int64), np.zeros(0, np.int64),
                np.zeros(0, np.int8), np.zeros(0, np.int8), np.zeros(0),
                np.zeros(0), np.zeros(0), np.zeros(0, np.int64), 0)
    rmax = 0.0
    for p in range(n_total):
        rmax = max(rmax, r[p])
    h = 2.0 * rmax + skin
    x_lo, y_lo, ncx, ncy, h, start, order = cell_list(x, n_total, h)
    # global id -> local index (dense map over the local id range)
    g_lo = gid[0]
    g_hi = gid[0]
    for p in range(n_total):
        g_lo = min(g_lo, gid[p])
        g_hi = max(g_hi, gid[p])
    lmap = np.full(g_hi - g_lo + 1, -1, np.int64)
    for p in range(n_total):
        lmap[gid[p] - g_lo] = p

    # candidates of all owned particles, gathered once, each row sorted by gid
    cap = max(8 * n + 64, ptr[n] + 64)
    cg = np.empty(cap, np.int64)
    cj = np.empty(cap, np.int64)
    cptr = np.zeros(n + 1, np.int64)
    keys = np.empty(64, np.int64)
    vals = np.empty(64, np.int64)
    m_tot = 0
    for i in range(n):
        m, keys, vals = _sorted_candidates(i, x, r, gid, skin, x_lo, y_lo, ncx, ncy, h, start,
                                           order, keys, vals)
        if m_tot + m > cap:
            cap = 2 * (m_tot + m)
            cg2 = np.empty(cap, np.int64)
            cj2 = np.empty(cap, np.int64)
            cg2[:m_tot] = cg[:m_tot]
            cj2[:m_tot] = cj[:m_tot]
            cg = cg2
            cj = cj2
        cg[m_tot:m_tot + m] = keys[:m]
        cj[m_tot:m_tot + m] = vals[:m]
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
    n_link = np.full(size, -1, np.int64)
    dropped = 0
    w = 0
    for i in range(n):
        # bonds: old rows hold them first, sorted by gid
        b0 = w
        q = ptr[i]
        while q < ptr[i + 1] and kind[q] == 1:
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
                    w += 1
                else:
                    dropped += 1
            q += 1
        b1 = w
        # contacts: candidates merged with the old contacts (q .. ptr[i+1], sorted by gid)
        bq = b0
        for a in range(cptr[i], cptr[i + 1]):
            g = cg[a]
            while bq < b1 and n_pgid[bq] < g:
                bq += 1
            # a bonded partner gets a contact entry too, linked to its bond: the element
            # spring is off while the pore spring holds and takes over once it breaks
            n_link[w] = bq if (bq < b1 and n_pgid[bq] == g) else -1
            while q < ptr[i + 1] and pgid[q] < g:
                q += 1
            n_pgid[w] = g
            n_pj[w] = cj[a]
            n_kind[w] = 0
            n_L0[w] = 0.0
            if q < ptr[i + 1] and pgid[q] == g:
                n_state[w] = state[q]
                n_en[w] = e_n[q]
                n_es[w] = e_s[q]
            else:
                n_state[w] = 0
                n_en[w] = 0.0
                n_es[w] = 0.0
            w += 1
        n_ptr[i + 1] = w
    return (n_ptr, n_pgid[:w].copy(), n_pj[:w].copy(), n_kind[:w].copy(),
            n_state[:w].copy(), n_en[:w].copy(), n_es[:w].copy(), n_L0[:w].copy(),
            n_link[:w].copy(), dropped)


@njit(cache=True)
def create_bonds(n, n_total, x, r, gid, body, bonded, tol):
    """Pore springs at start: partners of the same bonded body with L <= (r_i+r_j)(1+tol).

    Returns (ptr, pgid, L0) with rows sorted by partner gid; L0 = initial distance (the
    natural length, DESIGN.md §2.2).  The distance test is symmetric, so both ends of a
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
    keys = np.empty(64, np.int64)
    vals = np.empty(64, np.int64)
    ptr = np.zeros(n + 1, np.int64)
    out_g = np.empty(16 * n + 16, np.int64)
    out_L = np.empty(16 * n + 16)
    w = 0
    for i in range(n):
        if bonded[i]:
            m, keys, vals = _sorted_candidates(i, x, r, gid, skin, x_lo, y_lo, ncx, ncy, h, start,
                                               order, keys, vals)
            for a in range(m):
                j = vals[a]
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


@njit(cache=True, inline='always')
def _contact_law(first, overlap, en_old, es_old, dun, dus, kn, ks, eta_n, eta_s, mu, inv_dt):
    """Element spring (eqs. 13-18) with no tension and Coulomb friction.

    Normal elastic part e_n = k_n * overlap: the sum of the increments of (13) with the
    exact change of overlap instead of its first-order estimate dun, so a rotating pair
    does not drift (see ``pair_forces``).  The shear part accumulates k_s dus (16) from 0 at
    the first touching step.  f_n = e_n + d_n is clipped at 0 (no tension).  If
    |e_s + d_s| > mu f_n the contact slides: the elastic part is set to the Coulomb bound
    and the dashpot is off.
    """
    en = kn * overlap
    if first:
        es = 0.0
    else:
        es = es_old + ks * dus
    fn = en + eta_n * dun * inv_dt
    if fn < 0.0:
        fn = 0.0
    fs = es + eta_s * dus * inv_dt
    fmax = mu * fn
    if abs(fs) > fmax:
        fs = math.copysign(fmax, fs)
        es = fs
    return en, es, fn, fs


@njit(cache=True)
def pair_forces(n, x, dxp, dth, r, m, mat, ptr, pj, kind, state, e_n, e_s, L0, link,
                kn_c, ks_c, cn_c, cs_c, mu_c, kn_b, ks_b, cn_b, cs_b, beta_b,
                walls, box, w_state, w_en, w_es, dt, F, M):
    """Resultant force and moment on each owned particle (eqs. 12-21).

    Pore springs (bonds): e_n = k_n (L0 - L) about the natural length L0, e_s += k_s dus
    (16), in tension and compression; a bond whose length exceeds beta * L0 (eq. 31) breaks
    irreversibly (state -> 0, never acts again; eq. 32 holds only while intact).
    Normal parts (bonds and contacts) use the exact change of distance rather than
    accumulating the paper's first-order increment dun of (12-13): under a rigid rotation
    dun = -L (1 - cos dth) per step, so the accumulated form drifts by -k_n L Theta dth/2
    after a turn Theta: a spurious attraction that shrinks a spinning body (bonds 52 %
    shorter after 20 turns at 0.005 rad per step, tests/solid/test_breakage.py).
    Shear parts accumulate (16) as in the paper; e_s is a scalar along the current s, so it
    turns with the pair.  A bond's lever arms are r_i L/(r_i + r_j) (the paper's r_i for
    touching disks), so a rigidly rotating bonded pair with a gap carries no shear.
    Element springs (contacts): ``_contact_law``, off while the pair's bond (``link``) holds.
    Dashpots d = eta du/dt (14, 17) with
    eta = c sqrt(m_eff), c = 2 zeta sqrt(k) from the tables, m_eff = m_i m_j/(m_i+m_j).
    Walls (box = x_lo, x_hi, y_lo, y_hi; walls[w] != 0 when active) use the element spring
    with m_eff = m_i and the particle's own material.

    Returns the number of bonds that broke in this call (counted on each side).
    """
    broken = 0
    inv_dt = 1.0 / dt
    for i in range(n):
        fx = 0.0
        fy = 0.0
        mz = 0.0
        xi = x[i, 0]
        yi = x[i, 1]
        ri = r[i]
        mi = m[i]
        a = mat[i]
        for q in range(ptr[i], ptr[i + 1]):
            if kind[q] == 1:
                if state[q] == 0:
                    continue
            elif link[q] >= 0 and state[link[q]] == 1:
                continue  # element spring off while the pore spring holds
            j = pj[q]
            ddx = x[j, 0] - xi
            ddy = x[j, 1] - yi
            L2 = ddx * ddx + ddy * ddy
            b = mat[j]
            if kind[q] == 1:
                L = math.sqrt(L2)
                if L > beta_b[a, b] * L0[q]:
                    state[q] = 0
                    broken += 1
                    continue
            else:
                rs = ri + r[j]
                if L2 >= rs * rs:
                    if state[q] != 0:   # separated: the history ends
                        state[q] = 0
                        e_n[q] = 0.0
                        e_s[q] = 0.0
                    continue
                L = math.sqrt(L2)
            inv_L = 1.0 / L
            nx = ddx * inv_L
            ny = ddy * inv_L
            ux = dxp[i, 0] - dxp[j, 0]
            uy = dxp[i, 1] - dxp[j, 1]
            dun = ux * nx + uy * ny
            mj = m[j]
            sq = math.sqrt(mi * mj / (mi + mj))
            if kind[q] == 1:
                # lever arms to the point dividing L in the ratio of the radii: a rigid
                # rotation of a bonded pair with a gap then leaves the shear spring unloaded
                rj = r[j]
                arm_i = ri * L / (ri + rj)
                dus = (ux * -ny + uy * nx) + (arm_i * dth[i] + rj * L / (rj + ri) * dth[j])
                en = kn_b[a, b] * (L0[q] - L)
                es = e_s[q] + ks_b[a, b] * dus
                e_n[q] = en
                e_s[q] = es
                fn = en + cn_b[a, b] * sq * dun * inv_dt
                fs = es + cs_b[a, b] * sq * dus * inv_dt
                fx += -fn * nx + fs * ny
                fy += -fn * ny - fs * nx
                mz += -arm_i * fs
                continue
            else:
                dus = (ux * -ny + uy * nx) + (ri * dth[i] + r[j] * dth[j])
                en, es, fn, fs = _contact_law(state[q] == 0, ri + r[j] - L, e_n[q], e_s[q],
                                              dun, dus, kn_c[a, b], ks_c[a, b],
                                              cn_c[a, b] * sq, cs_c[a, b] * sq,
                                              mu_c[a, b], inv_dt)
                state[q] = 1
                e_n[q] = en
                e_s[q] = es
            fx += -fn * nx + fs * ny
            fy += -fn * ny - fs * nx
            mz += -ri * fs
        # domain walls: normal n points from the particle to the wall
        for wl in range(4):
            if walls[wl] == 0:
                continue
            if wl == 0:
                gap = xi - box[0]
                nx = -1.0
                ny = 0.0
            elif wl == 1:
                gap = box[1] - xi
                nx = 1.0
                ny = 0.0
            elif wl == 2:
                gap = yi - box[2]
                nx = 0.0
                ny = -1.0
            else:
                gap = box[3] - yi
                nx = 0.0
                ny = 1.0
            overlap = ri - gap
            if overlap <= 0.0:
                if w_state[i, wl] != 0:
                    w_state[i, wl] = 0
                    w_en[i, wl] = 0.0
                    w_es[i, wl] = 0.0
                continue
            ux = dxp[i, 0]
            uy = dxp[i, 1]
            dun = ux * nx + uy * ny
            dus = (ux * -ny + uy * nx) + ri * dth[i]
            sq = math.sqrt(mi)
            en, es, fn, fs = _contact_law(w_state[i, wl] == 0, overlap, w_en[i, wl],
                                          w_es[i, wl], dun, dus, kn_c[a, a], ks_c[a, a],
                                          cn_c[a, a] * sq, cs_c[a, a] * sq, mu_c[a, a], inv_dt)
            w_state[i, wl] = 1
            w_en[i, wl] = en
            w_es[i, wl] = es
            fx += -fn * nx + fs * ny
            fy += -fn * ny - fs * nx
            mz += -ri * fs
        F[i, 0] = fx
        F[i, 1] = fy
        M[i] = mz
    return broken


@njit(cache=True)
def integrate(n, x, v, theta, omega, dxp, dth, F, M, f_ext, m, inertia, fixed,
              gx, gy, gamma, dt, x_build):
    """Explicit update (eqs. 22-30): velocity first, then the displacement increment.

    a = (F + f_ext)/m + g (22-23), alpha = M/I (24); v += a dt (25-27) with an optional
    mass-proportional background damping gamma [1/s] applied implicitly,
    v <- (v + a dt)/(1 + gamma dt) (stable for any gamma, zero at rest, so it does not
    change a static solution); dx = v dt, dth = omega dt (28-30).
    Supports (fixed != 0) translate with their prescribed velocity v (zero unless set);
    clamped ones do not rotate, pinned ones rotate freely.
    Returns the largest squared displacement since the last neighbour build.
    """
    damp = 1.0 / (1.0 + gamma * dt)
    d2max = 0.0
    for i in range(n):
        f = fixed[i]
        if f == 0:
            ax = (F[i, 0] + f_ext[i, 0]) / m[i] + gx
            ay = (F[i, 1] + f_ext[i, 1]) / m[i] + gy
            vx = (v[i, 0] + ax * dt) * damp
            vy = (v[i, 1] + ay * dt) * damp
            v[i, 0] = vx
            v[i, 1] = vy
        else:
            # supports move with their prescribed velocity (zero unless set)
            vx = v[i, 0]
            vy = v[i, 1]
        dxp[i, 0] = vx * dt
        dxp[i, 1] = vy * dt
        x[i, 0] += dxp[i, 0]
        x[i, 1] += dxp[i, 1]
        ex = x[i, 0] - x_build[i, 0]
        ey = x[i, 1] - x_build[i, 1]
        d2max = max(d2max, ex * ex + ey * ey)
        if f == 1:
            omega[i] = 0.0
            dth[i] = 0.0
            continue
        w = (omega[i] + M[i] / inertia[i] * dt) * damp
        omega[i] = w
        dth[i] = w * dt
        theta[i] += dth[i]
    return d2max


@njit(cache=True)
def kinetic_energy(n, v, omega, m, inertia):
    """Translational plus rotational kinetic energy of the owned particles (per unit depth)."""
    e = 0.0
    for i in range(n):
        e += 0.5 * m[i] * (v[i, 0] * v[i, 0] + v[i, 1] * v[i, 1]) \
            + 0.5 * inertia[i] * omega[i] * omega[i]
    return e


@njit(cache=True)
def count_pairs(n, ptr, kind, state):
    """(intact bonds, touching contacts) over the owned rows (each pair counted per side)."""
    nb = 0
    nc = 0
    for q in range(ptr[n]):
        if state[q] == 1:
            if kind[q] == 1:
                nb += 1
            else:
                nc += 1
    return nb, nc
