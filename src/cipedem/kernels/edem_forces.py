"""EDEM spring forces: element springs (contacts), pore springs (bonds) and the domain walls.

Pure numba functions on local arrays (owned particles ``0:n`` first, ghosts after) and
scalars; no MPI, no objects (docs/architecture.md, Layers).  Equation numbers are the seed paper's
(docs/method.md §2).  The bundles passed to the kernels are named tuples of arrays:

:class:`PairTable`  the material pair table: 2-D arrays ``[a, b]`` over material indices
                    (stiffness k [N/m], dashpot factor c = 2 zeta sqrt(k) so that
                    eta = c sqrt(m_eff), friction mu, collapse coefficient beta), for the
                    element springs and, ``*_bond``, the pore springs
:class:`Pairs`      the pair rows of the owned particles (CSR, ``kernels.edem_neighbours``)
:class:`Walls`      the domain walls and each particle's wall-contact history

Pair convention (paper eq. 12), seen from particle i towards partner j:
    n = (x_j - x_i)/L = (cos a_ij, sin a_ij),   s = (-sin a_ij, cos a_ij),
    dun = (dx_i - dx_j) . n                          (approach > 0)
    dus = (dx_i - dx_j) . s + (r_i dth_i + r_j dth_j)
(for a bond the lever arms are r_i L/(r_i + r_j), see :func:`pair_forces`).  Seen from j
both increments are bitwise the same numbers (n and the displacement difference change sign
exactly, a + b == b + a), so each side keeps its own copy of the accumulated shear force
e_s (eq. 16) and the copies never diverge; the normal elastic force e_n follows from the
distance, which is symmetric too.  The force on i is  -(f_n n + f_s s)  and its moment
-arm_i f_s  (eqs. 19-21); on j it is the exact negation.  Because of that, a pair of two
owned particles is computed once, from the row of the lower local index (``Pairs.lead``),
which writes both copies of the history and both sides' shares (``Pairs.mirror``,
``Pairs.back``, :func:`pair_forces`); a pair with a ghost is computed on both ranks, one side
on each.
Every owned particle sums its own pairs in the order of its row (bonds by partner gid, then
contacts by partner gid, then the walls), so the sums do not depend on how particles are
numbered locally or distributed over ranks: a DEM-only run is bitwise the same on any number
of ranks.
"""
import math
from collections import namedtuple

from numba import njit

from . import bundles as _bundles

#: material pair table (``cipedem.edem.materials.pair_table`` builds it)
PairTable = namedtuple("PairTable", ("k_n", "k_s", "c_n", "c_s", "mu", "beta",
                                     "k_n_bond", "k_s_bond", "c_n_bond", "c_s_bond"))
#: pair rows of the owned particles: CSR ``ptr`` (n+1), then one entry per row
#: (``mirror``: the partner's entry of the same pair, -1 for a ghost partner; ``back`` (entries,
#: 3): each entry's share of its pair's force and moment; ``lead_ptr`` (n+1), ``lead``: the
#: entries this rank computes, by row; see :func:`pair_forces`)
Pairs = namedtuple("Pairs", ("ptr", "partner", "kind", "state", "e_n", "e_s", "L0", "link",
                             "mirror", "back", "lead_ptr", "lead"))
#: ``active`` int8[4] (left, right, bottom, top; 1 = contact wall), ``box`` (x_lo, x_hi,
#: y_lo, y_hi), and per particle and wall the contact ``state`` and elastic parts ``e_n``, ``e_s``
Walls = namedtuple("Walls", ("active", "box", "state", "e_n", "e_s"))

#: wall order in the wall arrays
WALL_LEFT, WALL_RIGHT, WALL_BOTTOM, WALL_TOP = 0, 1, 2, 3
#: pair kinds
CONTACT, BOND = 0, 1


@njit(cache=True, inline='always')
def _contact_law(first, overlap, en_old, es_old, dun, dus, kn, ks, eta_n, eta_s, mu, inv_dt):
    """Element spring (eqs. 13-18) with no tension and Coulomb friction.

    Normal elastic part e_n = k_n * overlap: the sum of the increments of (13) with the
    exact change of overlap instead of its first-order estimate dun, so a rotating pair
    does not drift (see :func:`pair_forces`).  The shear part accumulates k_s dus (16) from 0
    at the first touching step.  f_n = e_n + d_n is clipped at 0 (no tension).  If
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


@njit(cache=True, inline='always')
def _no_share(back, q, mq):
    """Entry q (and its mirror mq) exerts no force: its share is zero."""
    back[q, 0] = 0.0
    back[q, 1] = 0.0
    back[q, 2] = 0.0
    if mq >= 0:
        back[mq, 0] = 0.0
        back[mq, 1] = 0.0
        back[mq, 2] = 0.0


@njit(cache=True)
def pair_forces(n, x, dxp, dth, r, m, mat, pairs, table, walls, dt_dx, F, M):
    """Resultant spring force F and moment M on each owned particle (eqs. 12-21).

    Pore springs (bonds): e_n = k_n (L0 - L) about the natural length L0, e_s += k_s dus
    (16), in tension and compression; a bond whose length exceeds beta * L0 (eq. 31) breaks
    irreversibly (state -> 0, never acts again; eq. 32 holds only while intact).
    Normal parts (bonds and contacts) use the exact change of distance rather than
    accumulating the paper's first-order increment dun of (12-13): under a rigid rotation
    dun = -L (1 - cos dth) per step, so the accumulated form drifts by -k_n L Theta dth/2
    after a turn Theta: a spurious attraction that shrinks a spinning body (bonds 52 %
    shorter after 20 turns at 0.005 rad per step, tests/edem/test_breakage.py).
    Shear parts accumulate (16) as in the paper; e_s is a scalar along the current s, so it
    turns with the pair.  A bond's lever arms are r_i L/(r_i + r_j) (the paper's r_i for
    touching disks), so a rigidly rotating bonded pair with a gap carries no shear.
    Element springs (contacts): :func:`_contact_law`, off while the pair's bond (``link``)
    holds.  Dashpots d = eta du/dt (14, 17) with eta = c sqrt(m_eff), c from the table,
    m_eff = m_i m_j/(m_i + m_j); du is the last sub-step's increment, so dt is the length of
    that sub-step (``dt_dx``, the time over which dx and dth were taken).  Walls use the element spring with m_eff = m_i and the
    particle's own material.

    Two passes.  The first computes each pair once (module docstring: from the other side
    every number is bitwise the same, the force the exact negation): it runs over the
    entries this rank leads (``Pairs.lead``: all but those whose partner j < i is owned and
    has the mirror entry, ``kernels.edem_neighbours.lead_entries``), writes the history
    (state, e_n, e_s) of both copies and each side's share, the force and moment on i
    (f_x, f_y, -arm_i f_s) into ``back[q]`` and on j (-f_x, -f_y, -arm_j f_s) into
    ``back[mirror[q]]``.  An entry whose partner is a ghost (no mirror) is computed from its
    own side, on each rank.  ``back`` holds every entry's last share, zero for an entry that
    does not act (it is zeroed at each rebuild, and an entry that stops acting zeroes its
    share), so the pass writes nothing for an entry that neither acts nor did.  The second
    pass sums each owned row's shares in row order, then the walls: F and M are bitwise
    those of computing every pair from both sides (adding a zero share changes no sum: a
    sum started at +0.0 is never -0.0).

    Returns the number of bonds that broke in this call (counted on each side).
    """
    ptr, pj, kind, state, e_n, e_s, L0, link, mirror, back, lead_ptr, lead = pairs
    broken = 0
    inv_dt = 1.0 / dt_dx
    # one material (the usual granular scene): no partner's material to look up per entry
    single = table.k_n.shape[0] == 1
    for i in range(n):
        xi = x[i, 0]
        yi = x[i, 1]
        ri = r[i]
        mi = m[i]
        a = 0 if single else mat[i]
        for t in range(lead_ptr[i], lead_ptr[i + 1]):
            q = lead[t]
            j = pj[q]
            mq = mirror[q]
            if kind[q] == BOND:
                if state[q] == 0:
                    continue        # broken: its share was zeroed when it broke
            elif link[q] >= 0 and state[link[q]] == 1:
                continue            # element spring off while the pore spring holds
            ddx = x[j, 0] - xi
            ddy = x[j, 1] - yi
            L2 = ddx * ddx + ddy * ddy
            b = 0 if single else mat[j]
            if kind[q] == BOND:
                L = math.sqrt(L2)
                if L > table.beta[a, b] * L0[q]:
                    state[q] = 0
                    broken += 1
                    if mq >= 0:     # j's copy breaks in the same sub-step (same L)
                        state[mq] = 0
                        broken += 1
                    _no_share(back, q, mq)
                    continue
            else:
                rs = ri + r[j]
                if L2 >= rs * rs:
                    if state[q] != 0:   # separated: the history and the share end
                        state[q] = 0
                        e_n[q] = 0.0
                        e_s[q] = 0.0
                        if mq >= 0:
                            state[mq] = 0
                            e_n[mq] = 0.0
                            e_s[mq] = 0.0
                        _no_share(back, q, mq)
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
            rj = r[j]
            if kind[q] == BOND:
                # lever arms to the point dividing L in the ratio of the radii: a rigid
                # rotation of a bonded pair with a gap then leaves the shear spring unloaded
                arm_i = ri * L / (ri + rj)
                arm_j = rj * L / (rj + ri)
                dus = (ux * -ny + uy * nx) + (arm_i * dth[i] + arm_j * dth[j])
                en = table.k_n_bond[a, b] * (L0[q] - L)
                es = e_s[q] + table.k_s_bond[a, b] * dus
                fn = en + table.c_n_bond[a, b] * sq * dun * inv_dt
                fs = es + table.c_s_bond[a, b] * sq * dus * inv_dt
            else:
                arm_i = ri
                arm_j = rj
                dus = (ux * -ny + uy * nx) + (ri * dth[i] + rj * dth[j])
                en, es, fn, fs = _contact_law(state[q] == 0, ri + rj - L, e_n[q], e_s[q],
                                              dun, dus, table.k_n[a, b], table.k_s[a, b],
                                              table.c_n[a, b] * sq, table.c_s[a, b] * sq,
                                              table.mu[a, b], inv_dt)
                state[q] = 1
            e_n[q] = en
            e_s[q] = es
            cx = -fn * nx + fs * ny
            cy = -fn * ny - fs * nx
            back[q, 0] = cx
            back[q, 1] = cy
            back[q, 2] = -arm_i * fs
            if mq >= 0:
                # j's copy of the history and j's share, seen from j: n and the force change
                # sign exactly (x_i - x_j = -(x_j - x_i)), the lever arm is j's
                state[mq] = state[q]
                e_n[mq] = en
                e_s[mq] = es
                back[mq, 0] = -cx
                back[mq, 1] = -cy
                back[mq, 2] = -arm_j * fs
    _row_sums_and_walls(n, x, dxp, dth, r, m, mat, ptr, back, table, walls, inv_dt, F, M)
    return broken


@njit(cache=True, inline='always')
def _row_sums_and_walls(n, x, dxp, dth, r, m, mat, ptr, back, table, walls, inv_dt, F, M):
    """Second pass of :func:`pair_forces`: each owned row's pair shares in row order, then
    the domain walls (element springs with m_eff = m_i), into F and M."""
    w_active, box, w_state, w_en, w_es = walls
    for i in range(n):
        fx = 0.0
        fy = 0.0
        mz = 0.0
        for q in range(ptr[i], ptr[i + 1]):
            fx += back[q, 0]
            fy += back[q, 1]
            mz += back[q, 2]
        xi = x[i, 0]
        yi = x[i, 1]
        ri = r[i]
        a = mat[i]
        # domain walls: normal n points from the particle to the wall
        for wl in range(4):
            if w_active[wl] == 0:
                continue
            if wl == WALL_LEFT:
                gap = xi - box[0]
                nx = -1.0
                ny = 0.0
            elif wl == WALL_RIGHT:
                gap = box[1] - xi
                nx = 1.0
                ny = 0.0
            elif wl == WALL_BOTTOM:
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
            sq = math.sqrt(m[i])
            en, es, fn, fs = _contact_law(w_state[i, wl] == 0, overlap, w_en[i, wl],
                                          w_es[i, wl], dun, dus, table.k_n[a, a], table.k_s[a, a],
                                          table.c_n[a, a] * sq, table.c_s[a, a] * sq,
                                          table.mu[a, a], inv_dt)
            w_state[i, wl] = 1
            w_en[i, wl] = en
            w_es[i, wl] = es
            fx += -fn * nx + fs * ny
            fy += -fn * ny - fs * nx
            mz += -ri * fs
        F[i, 0] = fx
        F[i, 1] = fy
        M[i] = mz


@njit(cache=True)
def count_pairs(n, ptr, kind, state):
    """(intact bonds, touching contacts) over the owned rows (each pair counted per side)."""
    nb = 0
    nc = 0
    for q in range(ptr[n]):
        if state[q] == 1:
            if kind[q] == BOND:
                nb += 1
            else:
                nc += 1
    return nb, nc


@njit(cache=True)
def bonds_per_particle(n, ptr, kind, state, out):
    """Intact bonds of each owned particle into ``out`` (float, for the output records)."""
    for i in range(n):
        c = 0
        for q in range(ptr[i], ptr[i + 1]):
            if kind[q] == BOND and state[q] == 1:
                c += 1
        out[i] = c


# numba types these bundles in Python at every call unless told how (kernels/bundles.py)
_bundles.register(PairTable, Pairs, Walls)
