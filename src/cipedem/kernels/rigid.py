"""Kernels of the rigid projection (:mod:`cipedem.rigid`): a rigid body's velocity as an unknown
of the pressure equation (6).

A face normal to ``axis`` is a face of rigid body k when only that body deposits on it
(M_k,f ≥ (1 - 1e-9) M_s,f > 0) and it is open.  There the solid part moves with the body,
u_s = J_f V, V = (V_x, V_y, ω) the body's velocity about its centre c and

    J_f = (1, 0, -ℓ_f) on an x-face,   J_f = (0, 1, ℓ_f) on a y-face,

ℓ_f the lever arm of the body's mass on the face (Σ W m (y - c_y) / M_k,f on an x-face,
Σ W m (x - c_x) / M_k,f on a y-face: the deposited rigid velocity is exactly J_f V).  The
fluid part's share r (:func:`_free_share`) moves on its own under -∂p/∂n/ρ_l,f; the rest of
it, 1 - r (the smear of the body's edge, and air), is tied to the body.  The face's volume flux is then a_f J_f V + r (1 - φ) u_l, the
rigid weight a_f = 1 - r (1 - φ) (φ the face's solid fraction).

Arrays are local grid arrays with ghosts; ``box`` = (j0, j1, i0, i1) the owned faces.
"""
import numba as nb
import numpy as np

from .coupling import _face_means, _weights, face_parts
from .edem_integration import RIGID

#: a face is rigid body k's when k's deposit is this close to the face's whole solid mass
OWN_SHARE = 1.0 - 1e-9


@nb.njit(cache=True)
def deposit_rigid_faces(axis, n, x, size, mass, fixed, group, h, cx, cy, x0, y0, dx, dy, nx, ny, i_off, j_off,
                        active, Mk, Lk):
    """Mk += Σ W m, Lk += Σ W m ℓ on the faces normal to ``axis`` for the owned particles of
    rigid group ``h`` (centre (cx, cy)): ℓ = y - c_y on x-faces, x - c_x on y-faces; the weights
    of :func:`cipedem.kernels.coupling.deposit_faces`."""
    FI = np.empty(16, np.int64)
    FJ = np.empty(16, np.int64)
    FW = np.empty(16)
    for p in range(n):
        if fixed[p] != RIGID or group[p] != h:
            continue
        lever = x[p, 1] - cy if axis == 0 else x[p, 0] - cx
        m = _weights(axis + 1, x[p, 0], x[p, 1], size[p, 0], size[p, 1], x0, y0, dx, dy, nx, ny, i_off, j_off,
                     active, FI, FJ, FW)
        for q in range(m):
            wm = FW[q] * mass[p]
            Mk[FJ[q], FI[q]] += wm
            Lk[FJ[q], FI[q]] += wm * lever


@nb.njit(cache=True, inline="always")
def _is_rigid_face(Mf, Mk, wf, j, i):
    m = Mk[j, i]
    return m > 0.0 and m >= OWN_SHARE * Mf[j, i] and wf[j, i] > 0.0


@nb.njit(cache=True, inline="always")
def _free_share(axis, rho, phi_s, rho_s, phi_l, j, i):
    """(r, φ, the fluid part's mass per volume (1 - φ) ρ_l,f, ρ_f) on face (j, i) of a rigid
    body: the fluid part's share that moves on its own, in both directions (the body's
    impermeability is then the cut cells' divergence constraint, as in Robinson-Mosher et al.
    2008), scaled down to 0 as the face goes from half to fully solid (its fluid part is the
    smear of the body's edge, not water beside it) and by the fluid part's liquid share (air
    beside a body is held to it: a light fluid part free to move ran at 2 m/s inside the body's
    top edge); 0 without a fluid part.  The free slip's own share
    (:func:`cipedem.kernels.coupling.slip_share`) also ties the share normal to the outline,
    n_n²: on a rigid body that moved the faces beyond its edge with it, up to a cell outside
    it, and the floating rectangle's impulsive added mass was 18.9 % high (B/T = 4, 20 cells,
    against 5.3 % with this share)."""
    rf, fs, ms = face_parts(axis, rho, phi_s, rho_s, j, i)
    ml = rf - ms
    r = 0.0
    if 0.0 < fs < 1.0 and ml > 0.0:
        fl, _ = _face_means(axis, phi_l, phi_l, j, i)
        r = min(1.0, 2.0 * (1.0 - fs)) * min(1.0, fl / (1.0 - fs))
    return r, fs, ml, rf


@nb.njit(cache=True)
def rigid_face_sums(axis, Mf, Mk, Lk, rho, phi_s, rho_s, phi_l, u_pre, wf, dV, j0, j1, i0, i1, out):
    """The tied fluid's part of body k's generalised mass and momentum on the owned faces
    normal to ``axis``: m_t = (1 - r) (ρ_f ΔV - M_s) per face (the fluid part's mass normal to
    the outline), out += (Σ m_t J_0², Σ m_t J_1², Σ m_t J_2², Σ m_t J_0 J_2, Σ m_t J_1 J_2,
    Σ m_t J u**) with u** the fluid's velocity before the exchange (``u_pre``)."""
    for j in range(j0, j1):
        for i in range(i0, i1):
            if not _is_rigid_face(Mf, Mk, wf, j, i):
                continue
            r, _, _, rf = _free_share(axis, rho, phi_s, rho_s, phi_l, j, i)
            mt = (1.0 - r) * max(rf * dV - Mf[j, i], 0.0)
            lever = Lk[j, i] / Mk[j, i]
            u = u_pre[j, i]
            if axis == 0:
                out[0] += mt
                out[2] += mt * lever * lever
                out[3] -= mt * lever
                out[5] += mt * u
                out[7] -= mt * lever * u
            else:
                out[1] += mt
                out[2] += mt * lever * lever
                out[4] += mt * lever
                out[6] += mt * u
                out[7] += mt * lever * u


@nb.njit(cache=True)
def rigid_face_set(axis, k, Mf, Mk, Lk, rho, phi_s, rho_s, phi_l, u_pre, wf, V, j0, j1, i0, i1, u, slip, beta,
                   gamma_l, gamma_s, share, a, al, owner):
    """On body k's faces normal to ``axis`` (owned): the tied part at the body's velocity
    J_f V (``V`` = V***, its velocity with the tied fluid's momentum), the free share r at the
    fluid's u**: the grid's (fluid part's) u = (1 - r) J_f V + r u**, the slip
    s = u - J_f V = r (u** - J_f V); the projection's coefficients γ_l = r/ρ_l,f (the free
    share's), γ_s = 0 (the solid part moves through V), β = w (1 - φ) γ_l; the rigid weight
    a = 1 - r (1 - φ), ``al`` = a ℓ and ``owner`` = k.  Faces of no rigid body keep everything
    (their a, al are not touched: zeroed by the caller)."""
    for j in range(j0, j1):
        for i in range(i0, i1):
            if not _is_rigid_face(Mf, Mk, wf, j, i):
                continue
            r, fs, ml, _ = _free_share(axis, rho, phi_s, rho_s, phi_l, j, i)
            lever = Lk[j, i] / Mk[j, i]
            uj = V[0] - lever * V[2] if axis == 0 else V[1] + lever * V[2]
            gl = r * (1.0 - fs) / ml if r > 0.0 else 0.0
            u[j, i] = (1.0 - r) * uj + r * u_pre[j, i]
            slip[j, i] = r * (u_pre[j, i] - uj)
            gamma_l[j, i] = gl
            gamma_s[j, i] = 0.0
            beta[j, i] = wf[j, i] * (1.0 - fs) * gl
            share[j, i] = r
            w = 1.0 - r * (1.0 - fs)
            a[j, i] = w
            al[j, i] = w * lever
            owner[j, i] = k


@nb.njit(cache=True)
def rigid_rows(ax, alx, ay, aly, wall_x, wall_y, dx, dy, G, nyl, nxl, E):
    """E (owned cells row-major, 3): the divergence of the body's rigid weights times its three
    velocity fields, e_c = D (a J) (the rigid part's flux divergence per unit V), from a, a ℓ
    on the faces (halo'd).  A face on a domain wall (``wall_x``/``wall_y`` = 1) carries no
    deposit and counts a = 0 (a ghost the halo filled there is not read): the wall's zero flux.  So a body moving towards a wall must push the water between out sideways, and
    one leaving it must draw water in, as potential flow does; taking the body's own velocity
    there instead (the solid's divergence beside a wall, :func:`cipedem.kernels.coupling.solid_divergence`)
    let a disk resting on the floor sink into it at the buoyancy's rate, the fluid force on it
    0.24 of its buoyancy, and took the pressure under a block 1.25 mm above the floor off it
    (it fell at 0.6 g)."""
    r = 0
    for j in range(G, G + nyl):
        for i in range(G, G + nxl):
            ow, oe = 1 - wall_x[j, i], 1 - wall_x[j, i + 1]
            os_, on = 1 - wall_y[j, i], 1 - wall_y[j + 1, i]
            E[r, 0] = (oe * ax[j, i + 1] - ow * ax[j, i]) / dx
            E[r, 1] = (on * ay[j + 1, i] - os_ * ay[j, i]) / dy
            E[r, 2] = -(oe * alx[j, i + 1] - ow * alx[j, i]) / dx + (on * aly[j + 1, i] - os_ * aly[j, i]) / dy
            r += 1


@nb.njit(cache=True)
def rigid_wall_fill(ax, alx, ay, aly, rx, ry, wall_x, wall_y, phi_s, V, dx, dy, G, nyl, nxl, source):
    """source += the volume a rigid body moving away from a domain wall at ``V`` (its velocity
    now) leaves behind in a cell beside the wall whose fluid cannot reach it: t φ_s J V·n / h,
    t = 1 - the largest free share r of the cell's other faces (``rx``, ``ry``: r on the
    body's faces).  A gap the grid resolves (a fluid part free to move, r = 1) fills through
    the faces; one it does not (the cells the lattice shares with the wall, r = 0) fills as
    the body leaves it.  Only away from the wall: towards it the water is pushed out through
    the faces by the pressure (a body at rest keeps its buoyancy)."""
    for j in range(G, G + nyl):
        for i in range(G, G + nxl):
            f = phi_s[j, i]
            if f <= 0.0:
                continue
            t = 1.0 - max(max(rx[j, i], rx[j, i + 1]), max(ry[j, i], ry[j + 1, i]))
            if t <= 0.0:
                continue
            if wall_x[j, i] != 0 and ax[j, i + 1] > 0.0:
                w = V[0] - alx[j, i + 1] / ax[j, i + 1] * V[2]
                if w > 0.0:
                    source[j, i] += t * f * w / dx
            if wall_x[j, i + 1] != 0 and ax[j, i] > 0.0:
                w = V[0] - alx[j, i] / ax[j, i] * V[2]
                if w < 0.0:
                    source[j, i] -= t * f * w / dx
            if wall_y[j, i] != 0 and ay[j + 1, i] > 0.0:
                w = V[1] + aly[j + 1, i] / ay[j + 1, i] * V[2]
                if w > 0.0:
                    source[j, i] += t * f * w / dy
            if wall_y[j + 1, i] != 0 and ay[j, i] > 0.0:
                w = V[1] + aly[j, i] / ay[j, i] * V[2]
                if w < 0.0:
                    source[j, i] -= t * f * w / dy


@nb.njit(cache=True)
def rigid_face_change(axis, k, owner, share, Mk, Lk, dV, j0, j1, i0, i1, u, change):
    """After the projection, on body k's faces: the body's change ΔV = V^{n+1} - V*** moves the
    tied part of the fluid with it, u += (1 - r) J_f ΔV, and the slip s = u - J_f V by
    ``change`` -= r J_f ΔV (the free share's own change is the projection's, already in
    ``change``)."""
    for j in range(j0, j1):
        for i in range(i0, i1):
            if owner[j, i] != k:
                continue
            lever = Lk[j, i] / Mk[j, i]
            dj = dV[0] - lever * dV[2] if axis == 0 else dV[1] + lever * dV[2]
            r = share[j, i]
            u[j, i] += (1.0 - r) * dj
            change[j, i] -= r * dj


@nb.njit(cache=True, inline="always")
def _rigid_arm(p, x, fixed, group, points, groups_of):
    """(k, x - c) of particle p of rigid body k = groups_of[group[p]] (its centre c), k = -1 for
    a particle of no rigid body."""
    if fixed[p] != RIGID:
        return -1, 0.0, 0.0
    h = group[p]
    k = groups_of[h]
    return k, x[p, 0] - points[h, 0], x[p, 1] - points[h, 1]


@nb.njit(cache=True)
def rigid_particle_sums(n, x, m, inertia, fixed, group, f, points, groups_of, out):
    """Per rigid body (``groups_of[h]`` = its index k, -1 for other groups), over the owned
    particles: out[k] += (Σ m, Σ (m |x - c|² + I_p), Σ m |x - c|², Σ f_x, Σ f_y,
    Σ (x - c) × f) for the force ``f`` (n, 2)."""
    for p in range(n):
        k, rx, ry = _rigid_arm(p, x, fixed, group, points, groups_of)
        if k < 0:
            continue
        r2 = rx * rx + ry * ry
        out[k, 0] += m[p]
        out[k, 1] += m[p] * r2 + inertia[p]
        out[k, 2] += m[p] * r2
        out[k, 3] += f[p, 0]
        out[k, 4] += f[p, 1]
        out[k, 5] += rx * f[p, 1] - ry * f[p, 0]


@nb.njit(cache=True)
def rigid_particle_acceleration(n, x, fixed, group, points, groups_of, acc, out):
    """out[p] = A + α' × (x - c) for the owned particles of rigid body k = groups_of[group[p]],
    ``acc[k]`` = (A_x, A_y, α'): a rigid field of acceleration (m/s²)."""
    for p in range(n):
        k, rx, ry = _rigid_arm(p, x, fixed, group, points, groups_of)
        if k < 0:
            continue
        out[p, 0] = acc[k, 0] - acc[k, 2] * ry
        out[p, 1] = acc[k, 1] + acc[k, 2] * rx
