"""The largest stable EDEM sub-step of a bonded lattice, from the lattice itself.

The explicit update (eqs. 25-30) with the pore springs' dashpots on the last sub-step's
increment (eqs. 14, 17) is, linearised about the lattice at rest, the recursion

    M (x^{n+1} - 2 x^n + x^{n-1}) = -h^2 K x^n - h C (x^n - x^{n-1})

over the disks' (x, y, θ), with M = diag(m, m, I), K = Σ k_n b_n b_nᵀ + k_s b_s b_sᵀ and
C = Σ η_n b_n b_nᵀ + η_s b_s b_sᵀ summed over the pore springs: b_n picks the bond's normal
increment n·(u_i - u_j), b_s its shear increment t·(u_i - u_j) + a_i θ_i + a_j θ_j with
t = (-n_y, n_x) and the lever arms a_i = r_i L/(r_i + r_j) of
:func:`cipedem.kernels.edem_forces.pair_forces`, and η = c sqrt(m_i m_j/(m_i + m_j)) its
dashpots.  A mode x^n = λ^n φ leaves the unit circle through λ = -1 (the explicit scheme's
flip), where 4 M φ = (h^2 K + 2 h C) φ.  So the largest stable h is the smallest h at which
Q(h) = h^2 K + 2 h C - 4 M stops being negative definite; for every φ,

    h(φ) = (-c + sqrt(c^2 + 4 k m)) / k,   k = φᵀKφ, c = φᵀCφ, m = φᵀMφ,

is the root of φᵀQ(h)φ = 0, and h_crit = min over φ of h(φ).  For one mode of frequency ω
and damping ratio ξ this is the usual 2/ω (sqrt(1 + ξ^2) - ξ); here the shear and normal
dashpots need not be proportional to their springs (c_s/k_s ≠ c_n/k_n unless k_s = k_n), so
no modal damping ratio exists and the bound is found on the matrices.

:func:`critical_substep` alternates a power iteration on M^{-1/2}(h^2 K + 2 h C)M^{-1/2}
(its largest eigenvalue is 4 at h_crit) with h ← h(φ) of the vector found.  Every h(φ) is
at or above h_crit, so the iteration approaches it from above; the caller takes a fraction
of it.  Removing a bond lowers K and C (Cauchy interlacing), so a bound found on the intact
lattice holds after any breakage; constraints (clamps, pins, hinges) restrict φ to a
subspace and can only raise h_crit, so the free lattice's bound holds for a held body.
"""
import math

import numpy as np
from numba import njit


@njit(cache=True)
def bond_list(ptr, pj, x, r, m, c_n, c_s):
    """Each pore spring once (i < j): (i, j, n_x, n_y, a_i, a_j, η_n, η_s), from the rows
    ``ptr``/``pj`` of :func:`cipedem.kernels.edem_neighbours.create_bonds` (partners by
    index), the positions ``x``, radii ``r`` and masses ``m``; η = c sqrt(m_eff) as the
    force kernel's dashpots (``c_n``, ``c_s`` per unit sqrt(mass))."""
    n = ptr.shape[0] - 1
    w = 0
    for i in range(n):
        for q in range(ptr[i], ptr[i + 1]):
            if pj[q] > i:
                w += 1
    bi = np.empty(w, np.int64)
    bj = np.empty(w, np.int64)
    geo = np.empty((w, 6))
    w = 0
    for i in range(n):
        for q in range(ptr[i], ptr[i + 1]):
            j = pj[q]
            if j <= i:
                continue
            dx = x[j, 0] - x[i, 0]
            dy = x[j, 1] - x[i, 1]
            L = math.sqrt(dx * dx + dy * dy)
            sq = math.sqrt(m[i] * m[j] / (m[i] + m[j]))
            bi[w] = i
            bj[w] = j
            geo[w, 0] = dx / L
            geo[w, 1] = dy / L
            geo[w, 2] = r[i] * L / (r[i] + r[j])
            geo[w, 3] = r[j] * L / (r[i] + r[j])
            geo[w, 4] = c_n * sq
            geo[w, 5] = c_s * sq
            w += 1
    return bi, bj, geo


@njit(cache=True)
def _apply(bi, bj, geo, wn, ws, v, out):
    """out = (Σ w_n b_n b_nᵀ + w_s b_s b_sᵀ) v for per-bond weights w_n, w_s (scalars)."""
    out[:, :] = 0.0
    for b in range(bi.shape[0]):
        i = bi[b]
        j = bj[b]
        nx = geo[b, 0]
        ny = geo[b, 1]
        ai = geo[b, 2]
        aj = geo[b, 3]
        ux = v[i, 0] - v[j, 0]
        uy = v[i, 1] - v[j, 1]
        fn = wn[b] * (nx * ux + ny * uy)
        fs = ws[b] * (-ny * ux + nx * uy + ai * v[i, 2] + aj * v[j, 2])
        fx = fn * nx - fs * ny
        fy = fn * ny + fs * nx
        out[i, 0] += fx
        out[i, 1] += fy
        out[i, 2] += fs * ai
        out[j, 0] -= fx
        out[j, 1] -= fy
        out[j, 2] += fs * aj


@njit(cache=True)
def _quadratic_forms(bi, bj, geo, k_n, k_s, mass3, phi):
    """(φᵀKφ, φᵀCφ, φᵀMφ)."""
    k = 0.0
    c = 0.0
    for b in range(bi.shape[0]):
        i = bi[b]
        j = bj[b]
        nx = geo[b, 0]
        ny = geo[b, 1]
        ux = phi[i, 0] - phi[j, 0]
        uy = phi[i, 1] - phi[j, 1]
        gn = nx * ux + ny * uy
        gs = -ny * ux + nx * uy + geo[b, 2] * phi[i, 2] + geo[b, 3] * phi[j, 2]
        k += k_n * gn * gn + k_s * gs * gs
        c += geo[b, 4] * gn * gn + geo[b, 5] * gs * gs
    m = 0.0
    for p in range(phi.shape[0]):
        for d in range(3):
            m += mass3[p, d] * phi[p, d] * phi[p, d]
    return k, c, m


@njit(cache=True)
def critical_substep(bi, bj, geo, k_n, k_s, mass3, h0, min_iter, max_iter, rtol):
    """h_crit of the module docstring for a lattice of one material (springs ``k_n``,
    ``k_s``), the bonds of :func:`bond_list` and the masses ``mass3`` (n, 3) = (m, m, I);
    ``h0`` a first guess (any positive value); at least ``min_iter`` and at most ``max_iter``
    power-iteration sweeps, stopping when a round of 20 changes h by less than ``rtol``.
    Returns (h_crit, iterations, the last relative change of h)."""
    n = mass3.shape[0]
    s = np.empty((n, 3))
    for p in range(n):
        for d in range(3):
            s[p, d] = 1.0 / math.sqrt(mass3[p, d])
    # a fixed start with every component (a linear congruential sequence in [-1, 1])
    v = np.empty((n, 3))
    seed = 12345
    for p in range(n):
        for d in range(3):
            seed = (1103515245 * seed + 12345) % 2147483648
            v[p, d] = 2.0 * seed / 2147483648.0 - 1.0
    y = np.empty((n, 3))
    z = np.empty((n, 3))
    phi = np.empty((n, 3))
    nb = bi.shape[0]
    wn = np.empty(nb)
    ws = np.empty(nb)
    h = h0
    change = 1.0
    it = 0
    while it < max_iter:
        for b in range(nb):
            wn[b] = h * h * k_n + 2.0 * h * geo[b, 4]
            ws[b] = h * h * k_s + 2.0 * h * geo[b, 5]
        # power-iteration sweeps on M^-1/2 (h^2 K + 2 h C) M^-1/2 at this h
        for _ in range(20):
            nrm = 0.0
            for p in range(n):
                for d in range(3):
                    y[p, d] = s[p, d] * v[p, d]
            _apply(bi, bj, geo, wn, ws, y, z)
            for p in range(n):
                for d in range(3):
                    z[p, d] *= s[p, d]
                    nrm += z[p, d] * z[p, d]
            nrm = math.sqrt(nrm)
            if nrm == 0.0:
                return math.inf, it, 0.0
            for p in range(n):
                for d in range(3):
                    v[p, d] = z[p, d] / nrm
            it += 1
        for p in range(n):
            for d in range(3):
                phi[p, d] = s[p, d] * v[p, d]
        k, c, m = _quadratic_forms(bi, bj, geo, k_n, k_s, mass3, phi)
        h_new = (-c + math.sqrt(c * c + 4.0 * k * m)) / k
        change = abs(h_new - h) / h_new
        h = h_new
        # the power iteration's progress per round can be slow before it is converged: a
        # small change counts only after a few hundred sweeps
        if change < rtol and it >= min_iter:
            break
    return h, it, change
