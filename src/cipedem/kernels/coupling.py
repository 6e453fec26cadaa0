"""Kernels of the fluid–solid coupling (docs/method.md §3, eqs. 33–36): particle ↔ grid transfers.

Weights.  A particle occupies the rectangle of its lattice cell, centred on it: d × √3/2 d
in a hexagonal packing (its rows of such bricks tile the body exactly), d × d in a square
one, 1.1 d × 1.1 d in a random one (at most a grid cell each way).  It deposits on each node
of a lattice (cell centres for φ_s and the solid density, x-faces and y-faces for the
solid's mass and momentum) the fraction of that rectangle inside the node's control volume:
area weighting with the particle's own size, so the inside of a body has φ_s = 1 exactly,
its edge is smeared over the particle size only (not over a cell as a cell-sized
cloud-in-cell kernel would), and φ_s is continuous as a particle crosses a face.  The weights are computed from the *global* origin, so they are bitwise the
same on every rank.  (Measured on the added-mass test: a cell-sized kernel makes a body's
edge a cell wider, which the mixture's shared velocity there turns into extra added mass.)  A weight that falls on a node
outside the domain is folded onto its mirror image inside (nothing deposited near a wall is
lost).  Faces
that carry no unknown for the coupling (a wall or inflow face, the high boundary node, a face
closed by a clamped support: ``active`` = 0) are dropped and the particle's remaining face
weights renormalised to 1, so every particle is coupled fully.  The deposit of a particle
quantity onto faces and the interpolation of a face quantity to the particles use the same
weights: the two transfers are exact transposes, which makes the momentum exchange equal and
opposite to round-off.

Arrays are local grid arrays with ghosts; ``i_off``, ``j_off`` are the global indices of local
node 0 (own start minus the ghost width); ``nx``, ``ny`` the global cell counts.
"""
import math

import numba as nb
import numpy as np


@nb.njit(cache=True, inline="always")
def _fold(k, n, on_wall):
    """Node k beyond the lattice 0..n-1 folded onto its mirror image (``on_wall``: nodes 0 and
    n - 1 lie on the walls, as the boundary faces do; else the walls are half a spacing beyond
    them, as for cell centres)."""
    if on_wall:
        if k < 0:
            return -k
        if k > n - 1:
            return 2 * (n - 1) - k
        return k
    if k < 0:
        return -1 - k
    if k > n - 1:
        return 2 * n - 1 - k
    return k


@nb.njit(cache=True, inline="always")
def _axis_weights(p, h, origin, spacing, n, on_wall):
    """Overlap weights along one axis of the particle's occupied interval [p - h/2, p + h/2]
    (h ≤ spacing) with the control volumes of a lattice whose node k sits at
    origin + k spacing (its volume is ± spacing/2 about it): at most two nodes, folded onto
    the lattice (:func:`_fold`).  Returns (count 1 or 2, k0, w0, k1, w1) as scalars: no array
    is allocated per particle."""
    lo = (p - 0.5 * h - origin) / spacing + 0.5
    k0 = int(math.floor(lo))
    k1 = int(math.floor(lo + h / spacing))
    if k1 <= k0:
        return 1, _fold(k0, n, on_wall), 1.0, 0, 0.0
    w0 = (k0 + 1.0 - lo) * spacing / h
    return 2, _fold(k0, n, on_wall), w0, _fold(k0 + 1, n, on_wall), 1.0 - w0


@nb.njit(cache=True, inline="always")
def _weights(lattice, px, py, hx, hy, x0, y0, dx, dy, nx, ny, i_off, j_off, active, FI, FJ, FW):
    """The particle's weights on a lattice: 0 cell centres, 1 x-faces (x0 + I Δx, y_c),
    2 y-faces (x_c, y0 + J Δy), as local indices (FI, FJ) and weights FW; returns their count.

    On the centres: the overlap of the particle's occupied rectangle (hx × hy) with each cell.
    On a face: half the centre weights of the two cells it separates, so that a face's solid
    mass is exactly the mean of its two cells' — the same face mass the mixture density of
    the pressure equation (6) has (ρ_f = (ρ_P + ρ_W)/2), hence a solid-filled face is
    exactly the particles' (its mass share χ is 1).  Faces with ``active`` = 0 are dropped
    and the rest renormalised to 1 (0 nodes if none is active)."""
    mx, kx0, wx0, kx1, wx1 = _axis_weights(px, hx, x0 + 0.5 * dx, dx, nx, False)
    my, ky0, wy0, ky1, wy1 = _axis_weights(py, hy, y0 + 0.5 * dy, dy, ny, False)
    m = 0
    total = 0.0
    for a in range(my):
        for b in range(mx):
            w = (wx0 if b == 0 else wx1) * (wy0 if a == 0 else wy1)
            ci = (kx0 if b == 0 else kx1) - i_off
            cj = (ky0 if a == 0 else ky1) - j_off
            if lattice == 0:
                FI[m] = ci
                FJ[m] = cj
                FW[m] = w
                total += w
                m += 1
                continue
            for side in range(2):
                fi = ci + (side if lattice == 1 else 0)
                fj = cj + (side if lattice == 2 else 0)
                if active[fj, fi] == 0.0:
                    continue
                # merge with an entry of the same face (two cells share it)
                found = -1
                for q in range(m):
                    if FI[q] == fi and FJ[q] == fj:
                        found = q
                if found >= 0:
                    FW[found] += 0.5 * w
                else:
                    FI[m] = fi
                    FJ[m] = fj
                    FW[m] = 0.5 * w
                    m += 1
                total += 0.5 * w
    if lattice > 0 and total > 0.0:
        inv = 1.0 / total
        for q in range(m):
            FW[q] *= inv
    return m


@nb.njit(cache=True)
def deposit_centres(n, x, size, area, mass, x0, y0, dx, dy, nx, ny, i_off, j_off, A, M):
    """A += Σ w V_d, M += Σ w m at the cell centres (eq. 33), owned particles ``0:n`` only (the
    reverse halo adds what fell into ghost cells)."""
    FI = np.empty(4, np.int64)
    FJ = np.empty(4, np.int64)
    FW = np.empty(4)
    dummy = np.ones((1, 1))
    for p in range(n):
        m = _weights(0, x[p, 0], x[p, 1], size[p, 0], size[p, 1], x0, y0, dx, dy, nx, ny, i_off, j_off,
                     dummy, FI, FJ, FW)
        for q in range(m):
            i = FI[q]
            j = FJ[q]
            A[j, i] += FW[q] * area[p]
            M[j, i] += FW[q] * mass[p]


@nb.njit(cache=True)
def deposit_faces(axis, n, x, size, mass, vel, vel_wo, x0, y0, dx, dy, nx, ny, i_off, j_off,
                  active, Mf, Pf, Qf):
    """On the faces normal to ``axis``: Mf += Σ W m, Pf += Σ W m v, Qf += Σ W m v' for the
    owned particles (all of them: a clamped one deposits its zero velocity); v, v' the
    component ``axis`` of ``vel`` (the predicted velocity) and ``vel_wo`` (the same without the
    previous step's pressure)."""
    FI = np.empty(16, np.int64)
    FJ = np.empty(16, np.int64)
    FW = np.empty(16)
    for p in range(n):
        m = _weights(axis + 1, x[p, 0], x[p, 1], size[p, 0], size[p, 1], x0, y0, dx, dy, nx, ny, i_off, j_off,
                     active, FI, FJ, FW)
        for q in range(m):
            wm = FW[q] * mass[p]
            Mf[FJ[q], FI[q]] += wm
            Pf[FJ[q], FI[q]] += wm * vel[p, axis]
            Qf[FJ[q], FI[q]] += wm * vel_wo[p, axis]


@nb.njit(cache=True)
def gather_faces3(axis, n, x, size, x0, y0, dx, dy, nx, ny, i_off, j_off, active, qa, qb, qc, oa, ob, oc):
    """:func:`gather_faces` of three face fields at once (``qa``, ``qb``, ``qc`` into column
    ``axis`` of ``oa``, ``ob``, ``oc``): each particle's weights computed once, not three
    times; each sum in the same order, so the same bits."""
    FI = np.empty(16, np.int64)
    FJ = np.empty(16, np.int64)
    FW = np.empty(16)
    for p in range(n):
        m = _weights(axis + 1, x[p, 0], x[p, 1], size[p, 0], size[p, 1], x0, y0, dx, dy, nx, ny, i_off, j_off,
                     active, FI, FJ, FW)
        acc_a = 0.0
        acc_b = 0.0
        acc_c = 0.0
        for q in range(m):
            w = FW[q]
            acc_a += w * qa[FJ[q], FI[q]]
            acc_b += w * qb[FJ[q], FI[q]]
            acc_c += w * qc[FJ[q], FI[q]]
        oa[p, axis] = acc_a
        ob[p, axis] = acc_b
        oc[p, axis] = acc_c


@nb.njit(cache=True)
def gather_faces(axis, n, x, size, x0, y0, dx, dy, nx, ny, i_off, j_off, active, qf, out):
    """out[p, axis] = Σ W q_f over the faces normal to ``axis`` (the transpose of
    :func:`deposit_faces`)."""
    FI = np.empty(16, np.int64)
    FJ = np.empty(16, np.int64)
    FW = np.empty(16)
    for p in range(n):
        out[p, axis] = 0.0
        m = _weights(axis + 1, x[p, 0], x[p, 1], size[p, 0], size[p, 1], x0, y0, dx, dy, nx, ny, i_off, j_off,
                     active, FI, FJ, FW)
        acc = 0.0
        for q in range(m):
            acc += FW[q] * qf[FJ[q], FI[q]]
        out[p, axis] = acc


@nb.njit(cache=True)
def solid_density(A, M, dV, rho_default, phi_s, rho_s):
    """φ_s = min(1, A/ΔV) (eq. 33, clipped) and the per-cell solid density ρ_s = M/(φ_s ΔV) (so
    φ_s ρ_s ΔV is the particles' mass even where φ_s is clipped), on every node of the arrays."""
    ny, nx = A.shape
    for j in range(ny):
        for i in range(nx):
            f = A[j, i] / dV
            if f > 1.0:
                f = 1.0
            phi_s[j, i] = f
            rho_s[j, i] = M[j, i] / (f * dV) if f > 1e-12 else rho_default


@nb.njit(cache=True)
def face_mixing(axis, u, rho, Mf, Qf, dV, j0, j1, i0, i1, visc, u_star, g, dt, chi_out):
    """Direct forcing (the C_D → ∞ limit of eqs. 34–35): on every face of the box with solid,
    the solid's share χ = M_s,f / (ρ_f ΔV) of u** takes the particles' mean velocity
    ū'_d = Q_f / M_s,f (their predicted velocity without the previous pressure), the rest keeps
    the fluid's: u** ← u** + χ (ū'_d - u**).  Also stores the fluid's viscous acceleration of
    the step, (u** - u*)/Δt - g, into ``visc`` (handed to the particles by the exchange)."""
    for j in range(j0, j1):
        for i in range(i0, i1):
            visc[j, i] = (u[j, i] - u_star[j, i]) / dt - g
            if axis == 0:
                rf = 0.5 * (rho[j, i] + rho[j, i - 1])
            else:
                rf = 0.5 * (rho[j, i] + rho[j - 1, i])
            m = Mf[j, i]
            if m <= 0.0:
                chi_out[j, i] = 0.0
                continue
            chi = m / (rf * dV)
            if chi > 1.0:
                chi = 1.0
            chi_out[j, i] = chi
            u[j, i] += chi * (Qf[j, i] / m - u[j, i])


@nb.njit(cache=True)
def deposit_face_sum(axis, n, x, size, qp, x0, y0, dx, dy, nx, ny, i_off, j_off, active, out):
    """out += Σ W q_p on the faces normal to ``axis`` for the owned particles, with the
    weights of :func:`deposit_faces` (the drag's projected lengths Σ W d_p, eq. 34)."""
    FI = np.empty(16, np.int64)
    FJ = np.empty(16, np.int64)
    FW = np.empty(16)
    for p in range(n):
        m = _weights(axis + 1, x[p, 0], x[p, 1], size[p, 0], size[p, 1], x0, y0, dx, dy, nx, ny, i_off, j_off,
                     active, FI, FJ, FW)
        for q in range(m):
            out[FJ[q], FI[q]] += FW[q] * qp[p]


@nb.njit(cache=True, inline="always")
def _face_means(axis, q1, q2, j, i):
    """The means of the cell arrays ``q1`` and ``q2`` over the two cells of the face (j, i)
    normal to ``axis`` (the face's mixture density and solid fraction)."""
    if axis == 0:
        return 0.5 * (q1[j, i] + q1[j, i - 1]), 0.5 * (q2[j, i] + q2[j, i - 1])
    return 0.5 * (q1[j, i] + q1[j - 1, i]), 0.5 * (q2[j, i] + q2[j - 1, i])


@nb.njit(cache=True, inline="always")
def face_parts(axis, rho, phi_s, rho_s, j, i):
    """(ρ_f, φ_s,f, the solid's mass per volume φ ρ_s on the face) of face (j, i): the means of
    its two cells' (the fluid part's is ρ_f - φ ρ_s)."""
    rf, fs = _face_means(axis, rho, phi_s, j, i)
    if axis == 0:
        return rf, fs, 0.5 * (phi_s[j, i] * rho_s[j, i] + phi_s[j, i - 1] * rho_s[j, i - 1])
    return rf, fs, 0.5 * (phi_s[j, i] * rho_s[j, i] + phi_s[j - 1, i] * rho_s[j - 1, i])


@nb.njit(cache=True, inline="always")
def _start_face(u, u_star, Mf, g, dt, j, i, visc, chi_out, slip):
    """The relaxation laws' start on face (j, i): the fluid's viscous acceleration of the step
    into ``visc`` (as :func:`face_mixing`), no slip yet; returns the face's solid mass M_s
    (``chi_out`` = 0 where it has none)."""
    visc[j, i] = (u[j, i] - u_star[j, i]) / dt - g
    slip[j, i] = 0.0
    m = Mf[j, i]
    if m <= 0.0:
        chi_out[j, i] = 0.0
    return m


@nb.njit(cache=True, inline="always")
def _has_fluid_part(chi, m_l, m_face, fs):
    """Whether a face with solid (mass share ``chi``, fluid mass ``m_l`` of the face's
    ``m_face``, solid fraction ``fs``) has a fluid part that can move apart from the solid."""
    return chi < 1.0 and m_l > 1e-12 * m_face and fs < 1.0


@nb.njit(cache=True)
def face_drag(axis, u, rho, phi_s, Mf, Qf, Lf, c_drag, dV, j0, j1, i0, i1, visc, u_star, g, dt, chi_out, slip):
    """The paper's finite drag (34)-(35) between the fluid part of each face with solid and the
    particles on it, relaxed exactly over Δt; the direct forcing of :func:`face_mixing` is its
    limit C_D → ∞.

    On a face: the solid's mass M_s = Mf (the particles' deposit, mass share χ = M_s/(ρ_f ΔV)),
    the fluid part's mass M_l = ρ_f ΔV - M_s at velocity u** (the grid's), the particles' mean
    velocity ū'_d = Qf/M_s (without the previous pressure), the slip w = u** - ū'_d.  The drag
    on the particles, ½ ρ_l C_D L |w| w with L = Lf = Σ W d_p their projected length per unit
    depth and ρ_l = M_l/((1 - φ_s,f) ΔV) the fluid part's density (eq. 34 with ρ_l, which the
    paper leaves out, and L for the sphere's section π d²/4), and its reaction on the fluid part
    give dw/dt = -a |w| w, a = ½ ρ_l C_D L (1/M_l + 1/M_s), whose exact solution over Δt is
    w → r w with r = 1/(1 + a |w| Δt) ∈ (0, 1]: stable for any C_D and Δt, monotone, and the
    mass-weighted mean (1 - χ) u** + χ ū'_d (the face's momentum) is kept exactly.  The fluid
    part takes u** ← u** - χ (1 - r) w, the particles' share of the face ends at the grid's
    velocity less the remaining slip, ``slip`` = r w (:meth:`Coupling.exchange` subtracts it
    after the projection has given both the same pressure acceleration).  A face full of solid
    (M_l → 0) has a → ∞, r = 0: the direct forcing.  ``chi_out`` = χ (1 - r), the share of the
    particles' velocity the face took; ``visc`` as in :func:`face_mixing`."""
    for j in range(j0, j1):
        for i in range(i0, i1):
            m = _start_face(u, u_star, Mf, g, dt, j, i, visc, chi_out, slip)
            if m <= 0.0:
                continue
            rf, fs = _face_means(axis, rho, phi_s, j, i)
            chi = m / (rf * dV)
            w = u[j, i] - Qf[j, i] / m
            m_l = rf * dV - m
            if not _has_fluid_part(chi, m_l, rf * dV, fs):
                chi = 1.0
                r = 0.0
            else:
                rho_l = m_l / ((1.0 - fs) * dV)
                a = 0.5 * rho_l * c_drag * Lf[j, i] * (1.0 / m_l + 1.0 / m)
                r = 1.0 / (1.0 + a * abs(w) * dt)
            chi_out[j, i] = chi * (1.0 - r)
            u[j, i] -= chi * (1.0 - r) * w
            slip[j, i] = r * w


@nb.njit(cache=True)
def slip_share(axis, rho, phi_s, phi_l, Mf, dV, j0, j1, i0, i1, share):
    """The share r of a face's slip that the fluid part keeps in the free-slip law: the
    squared component along the body's outline, r = n_t², of the face's direction (the outline's
    normal n = ∇φ_s/|∇φ_s| across the face, its two cells' difference and the mean of the four
    beside them along it), scaled down to 0 as the face goes from half to fully solid and by
    the fluid part's liquid share φ_l/(1 - φ_s) (air beside a body is not let slip: in the
    mixed cells it feels the body's pressure gradient, docs/method.md §3).  0 (the direct
    forcing) on faces without solid, full of solid, or inside the body (∇φ_s = 0)."""
    for j in range(j0, j1):
        for i in range(i0, i1):
            share[j, i] = 0.0
            m = Mf[j, i]
            if m <= 0.0:
                continue
            rf, fs = _face_means(axis, rho, phi_s, j, i)
            if not _has_fluid_part(m / (rf * dV), rf * dV - m, rf * dV, fs):
                continue
            if axis == 0:
                gn = phi_s[j, i] - phi_s[j, i - 1]
                gt = 0.25 * (phi_s[j + 1, i] + phi_s[j + 1, i - 1] - phi_s[j - 1, i] - phi_s[j - 1, i - 1])
            else:
                gn = phi_s[j, i] - phi_s[j - 1, i]
                gt = 0.25 * (phi_s[j, i + 1] + phi_s[j - 1, i + 1] - phi_s[j, i - 1] - phi_s[j - 1, i - 1])
            g2 = gn * gn + gt * gt
            if g2 > 0.0:
                # the fluid part of a face more than half solid is the smear of the body's edge,
                # not water beside it: its share of the slip goes to 0 with it
                fl, _ = _face_means(axis, phi_l, phi_l, j, i)
                share[j, i] = gt * gt / g2 * min(1.0, 2.0 * (1.0 - fs)) * min(1.0, fl / (1.0 - fs))


@nb.njit(cache=True)
def face_slip(axis, u, rho, Mf, Qf, share, dV, j0, j1, i0, i1, visc, u_star, g, dt, chi_out, slip):
    """Free slip along a body's outline (34)-(35): on every face with solid, the slip
    w = u** - ū'_d between the fluid part (the grid's u**) and the particles (ū'_d = Qf/M_s)
    loses its part normal to the outline and keeps the share r = ``share`` along it
    (:func:`slip_share`), the face's momentum (1 - χ) u** + χ ū'_d kept, χ = M_s/(ρ_f ΔV): the
    fluid part takes u** ← u** - χ (1 - r) w and ``slip`` = r w is left between the two.
    ``chi_out`` = χ (1 - r), ``visc`` as in :func:`face_mixing`."""
    for j in range(j0, j1):
        for i in range(i0, i1):
            m = _start_face(u, u_star, Mf, g, dt, j, i, visc, chi_out, slip)
            if m <= 0.0:
                continue
            rf, _ = _face_means(axis, rho, rho, j, i)
            chi = min(m / (rf * dV), 1.0)
            r = share[j, i]
            w = u[j, i] - Qf[j, i] / m
            chi_out[j, i] = chi * (1.0 - r)
            u[j, i] -= chi * (1.0 - r) * w
            slip[j, i] = r * w


@nb.njit(cache=True)
def slip_coefficients(axis, rho, phi_s, rho_s, wf, share, j0, j1, i0, i1, beta, gamma_l, gamma_s):
    """The pressure gradient's coefficients on faces where the fluid part slips along a body:
    each part is accelerated by its own density.

    On a face with solid fraction φ = φ_s,f, the solid part's density ρ_s,f = Σ φ_s ρ_s / Σ φ_s
    and the fluid part's ρ_l,f = Σ (ρ - φ_s ρ_s) / Σ (1 - φ_s) over its two cells (ρ the
    mixture's), so that ρ_f = (1 - φ) ρ_l,f + φ ρ_s,f.  The share r along the outline moves
    apart, each part under -∂p/∂n over its own density; the normal share 1 - r moves together,
    under -∂p/∂n / ρ_f.  Then, with the face weight w (0 closed):

        γ_l = (1 - r)/ρ_f + r/ρ_l,f     the fluid part's (the grid velocity's) coefficient,
        γ_s = (1 - r)/ρ_f + r/ρ_s,f     the solid part's (the particles'),
        β   = w [(1 - φ) γ_l + φ γ_s]   the volume flux's, (1 - φ) u_l + φ u_s: the matrix of (6).

    The face's momentum takes -Δt ∂p/∂n ΔV exactly ((1 - φ) ρ_l,f γ_l + φ ρ_s,f γ_s = 1).  With
    one density for both parts, as the direct forcing has, a light body's side faces gave
    their water -∇p/ρ_f + g ≠ 0 at rest, and, free to slip, it ran up the body at 0.58 m/s
    (docs/validation.md).  Where r = 0 all three are w/ρ_f, 1/ρ_f, 1/ρ_f (the direct forcing's)."""
    for j in range(j0, j1):
        for i in range(i0, i1):
            rf, fs, ms = face_parts(axis, rho, phi_s, rho_s, j, i)
            ml = rf - ms
            gl = 1.0 / rf
            gs = gl
            b = gl
            r = share[j, i]
            if r > 0.0 and 0.0 < fs < 1.0 and ms > 0.0 and ml > 0.0:
                gl = (1.0 - r) / rf + r * (1.0 - fs) / ml
                gs = (1.0 - r) / rf + r * fs / ms
                b = (1.0 - fs) * gl + fs * gs
            beta[j, i] = wf[j, i] * b
            gamma_l[j, i] = gl
            gamma_s[j, i] = gs


@nb.njit(cache=True)
def slip_projection(axis, p, Mf, gamma_l, gamma_s, dt, h, j0, j1, i0, i1, ds):
    """The change the projection makes to the slip between the fluid part and the solid when
    each is accelerated by its own density (:func:`slip_coefficients`):
    ``ds`` = s^{n+1} - s** = -Δt ∂p/∂n (γ_l - γ_s) on faces with solid, 0 elsewhere."""
    for j in range(j0, j1):
        for i in range(i0, i1):
            if Mf[j, i] <= 0.0:
                ds[j, i] = 0.0
                continue
            if axis == 0:
                dp = (p[j, i] - p[j, i - 1]) / h
            else:
                dp = (p[j, i] - p[j - 1, i]) / h
            ds[j, i] = -dt * dp * (gamma_l[j, i] - gamma_s[j, i])


@nb.njit(cache=True)
def face_pressure_acceleration_own(axis, p, gamma_s, h, j0, j1, i0, i1, out):
    """-γ_s ∂p/∂n on the faces normal to ``axis`` of the box: the pressure part of the solid's
    acceleration with its own inertia (:func:`slip_coefficients`), m/s²."""
    for j in range(j0, j1):
        for i in range(i0, i1):
            if axis == 0:
                out[j, i] = -(p[j, i] - p[j, i - 1]) / h * gamma_s[j, i]
            else:
                out[j, i] = -(p[j, i] - p[j - 1, i]) / h * gamma_s[j, i]


@nb.njit(cache=True, inline="always")
def _slip_flux(M, slip, phi_s, j, i, jw, iw):
    """φ_s,f s_f on a face with solid (φ_s,f the mean of its two cells'), 0 elsewhere."""
    if M[j, i] <= 0.0:
        return 0.0
    return 0.5 * (phi_s[j, i] + phi_s[jw, iw]) * slip[j, i]


@nb.njit(cache=True)
def slip_divergence(Mx, Sx, My, Sy, phi_s, dx, dy, j0, j1, i0, i1, out):
    """out += ∇·(φ_s,f s) on the cells of the box, s the slip the finite drag left
    (:func:`face_drag`: the particles move at u - s).  The mixture's volume flux through a face
    is (1 - φ_s,f) u + φ_s,f (u - s) = u - φ_s,f s, so the projection must leave
    ∇·u = S + ∇·(φ_s,f s) for the mixture to keep the solid's own divergence S: the grid's fluid
    part then makes room for a solid that slips into a cell (without it the floating body of
    tests/coupling lost 0.51 % of the liquid volume in 1 s at C_D = 1), and the THINC sweeps,
    which take the same source off ∇·u, stay conservative.  The slips must be halo'd."""
    for j in range(j0, j1):
        for i in range(i0, i1):
            fx = _slip_flux(Mx, Sx, phi_s, j, i + 1, j, i) - _slip_flux(Mx, Sx, phi_s, j, i, j, i - 1)
            fy = _slip_flux(My, Sy, phi_s, j + 1, i, j, i) - _slip_flux(My, Sy, phi_s, j, i, j - 1, i)
            out[j, i] += fx / dx + fy / dy


@nb.njit(cache=True)
def face_increment_slip(u, Mf, Pf, slip, j0, j1, i0, i1, out):
    """ũ_f - slip_f - ū_d,f on faces with solid (:func:`face_increment` less the slip the finite
    drag left between the particles and the fluid part), 0 elsewhere."""
    for j in range(j0, j1):
        for i in range(i0, i1):
            m = Mf[j, i]
            out[j, i] = u[j, i] - slip[j, i] - Pf[j, i] / m if m > 0.0 else 0.0


@nb.njit(cache=True)
def face_pressure_acceleration(axis, p, rho, dx, j0, j1, i0, i1, out):
    """-∂p/∂n / ρ_f on the faces normal to ``axis`` of the box (the pressure part of the fluid's
    acceleration, m/s²)."""
    for j in range(j0, j1):
        for i in range(i0, i1):
            if axis == 0:
                out[j, i] = -(p[j, i] - p[j, i - 1]) / dx * 2.0 / (rho[j, i] + rho[j, i - 1])
            else:
                out[j, i] = -(p[j, i] - p[j - 1, i]) / dx * 2.0 / (rho[j, i] + rho[j - 1, i])


@nb.njit(cache=True)
def face_increment(u, Mf, Pf, j0, j1, i0, i1, out):
    """ũ_f - ū_d,f on faces with solid (the grid's change of the solid's velocity over the
    non-advection phase), 0 elsewhere."""
    for j in range(j0, j1):
        for i in range(i0, i1):
            m = Mf[j, i]
            out[j, i] = u[j, i] - Pf[j, i] / m if m > 0.0 else 0.0


@nb.njit(cache=True)
def solid_divergence(u, v, Mx, Qx, My, Qy, wall_x, wall_y, phi_s, dx, dy, j0, j1, i0, i1, out):
    """The divergence the projection leaves in each cell of the box: φ_s ∇·w, w the solid's
    own velocity on the faces (Q/M, the particles' deposited velocity; where a face carries
    no solid, the face's u**).  A fully solid cell keeps the divergence its particles' motion
    has (an elastic body changes its area: the grid must not make it incompressible); the
    fluid part stays incompressible.  Never more than what the particles' velocity has, so
    the exchange cannot feed divergence back into them.

    A face on a domain wall (``wall_x``/``wall_y`` = 1) carries no deposit, but the solid
    beside it moves with its particles, not with the wall: there w is the solid's velocity
    on the cell's opposite face, so a body lifting off a floor (or sliding along a side wall)
    has no divergence from the wall's zero velocity.  Taking the wall's 0 there made the
    bottom row of a rising body a source φ_s v/Δy, the volume under it created instead of
    drawn in from the sides, and the pressure under it unrelated to the water's."""
    for j in range(j0, j1):
        for i in range(i0, i1):
            f = phi_s[j, i]
            if f <= 0.0:
                out[j, i] = 0.0
                continue
            wl = Qx[j, i] / Mx[j, i] if Mx[j, i] > 0.0 else u[j, i]
            wr = Qx[j, i + 1] / Mx[j, i + 1] if Mx[j, i + 1] > 0.0 else u[j, i + 1]
            wb = Qy[j, i] / My[j, i] if My[j, i] > 0.0 else v[j, i]
            wt = Qy[j + 1, i] / My[j + 1, i] if My[j + 1, i] > 0.0 else v[j + 1, i]
            if wall_x[j, i] != 0 and Mx[j, i + 1] > 0.0:
                wl = wr
            if wall_x[j, i + 1] != 0 and Mx[j, i] > 0.0:
                wr = wl
            if wall_y[j, i] != 0 and My[j + 1, i] > 0.0:
                wb = wt
            if wall_y[j + 1, i] != 0 and My[j, i] > 0.0:
                wt = wb
            out[j, i] = f * ((wr - wl) / dx + (wt - wb) / dy)
