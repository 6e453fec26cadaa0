"""THINC: conservative, sharp transport of the liquid volume fraction (docs/method.md §1, eq. 3).

Xiao, Honma & Kono (2005, Int. J. Numer. Meth. Fluids 48:1023): inside the upwind cell the
volume fraction is the hyperbolic-tangent profile

    C(ξ) = ½ [1 + γ tanh(β (ξ - ξ_c))],   ξ ∈ [0, 1] the local coordinate,

with γ = ±1 the orientation of the interface along the sweep, β the sharpness and ξ_c fixed
by the cell mean.  The flux through a face over Δt is the exact integral of that profile
over the part of the upwind cell that crosses the face, so C stays sharp (about three
cells) and the update is in flux form: liquid is conserved to round-off.

The flux of each sweep is weighted by the interface orientation (WLIC, Yokoi 2007, J.
Comput. Phys. 226:1985): |n_x|/(|n_x|+|n_y|) of the THINC flux plus the rest as the flux of
an interface lying along the sweep (upwind), with the Youngs normal of the upwind cell.

Directional splitting (x then y, order alternating every step) with the Weymouth & Yue
(2010, J. Comput. Phys. 229:2853) divergence term C_c Δt ∂u_k/∂x_k, C_c = 1 where C > ½ at
the start of the step, keeps it exactly conservative for a discretely divergence-free
velocity and bounded in [0, 1] for Courant numbers ≤ ½.
"""
import math

import numba as nb

TINY = 1e-8


@nb.njit(cache=True, fastmath=True, error_model="numpy")
def _logcosh(x):
    a = abs(x)
    return a + math.log1p(math.exp(-2.0 * a)) - math.log(2.0)


@nb.njit(cache=True, fastmath=True, error_model="numpy")
def _flux_fraction(cm, cl, cr, c, beta):
    """Volume (per cell volume) leaving the upwind cell of mean ``cm`` through a face over Δt.

    ``c`` = |u| Δt / Δx ≥ 0, in the frame where the flow goes to +ξ: ``cl`` is the upstream
    neighbour, ``cr`` the downstream one (the caller mirrors the stencil for u < 0).
    """
    if cm < TINY or cm > 1.0 - TINY:
        return cm * c
    d = cr - cl
    if d == 0.0:
        return cm * c
    gamma = 1.0 if d > 0.0 else -1.0
    # ξ_c from the cell mean:  cosh(β - D)/cosh(D) = Q,  tanh D = (cosh β - Q)/sinh β
    Q = math.exp(beta * (2.0 * cm - 1.0) / gamma)
    t = (math.cosh(beta) - Q) / math.sinh(beta)
    if t >= 1.0:
        t = 1.0 - 1e-15
    elif t <= -1.0:
        t = -1.0 + 1e-15
    D = math.atanh(t)
    # integral over the last fraction c of the cell, ξ ∈ [1 - c, 1]
    f = 0.5 * (c + gamma / beta * (_logcosh(beta - D) - _logcosh(beta * (1.0 - c) - D)))
    if f < 0.0:
        f = 0.0
    if f > c:
        f = c
    return f


@nb.njit(cache=True, fastmath=True, error_model="numpy")
def _wx(C, j, i, dx, dy):
    """WLIC weight of the x-sweep, |n_x| / (|n_x| + |n_y|), Youngs normal of cell (j, i)."""
    nx = ((C[j + 1, i + 1] + 2.0 * C[j, i + 1] + C[j - 1, i + 1])
          - (C[j + 1, i - 1] + 2.0 * C[j, i - 1] + C[j - 1, i - 1])) / dx
    ny = ((C[j + 1, i + 1] + 2.0 * C[j + 1, i] + C[j + 1, i - 1])
          - (C[j - 1, i + 1] + 2.0 * C[j - 1, i] + C[j - 1, i - 1])) / dy
    s = abs(nx) + abs(ny)
    if s == 0.0:
        return 1.0
    return abs(nx) / s


@nb.njit(cache=True, fastmath=True, error_model="numpy")
def _flux_wlic(C, j, i, jl, il, jr, ir, c, beta, w):
    """WLIC flux (Yokoi 2007): w × THINC flux + (1 - w) × the flux of an interface parallel to the flow."""
    cm = C[j, i]
    return w * _flux_fraction(cm, C[jl, il], C[jr, ir], c, beta) + (1.0 - w) * cm * c


@nb.njit(cache=True, fastmath=True, error_model="numpy")
def sweep_x(C, u, cc, dt, dx, dy, beta, j0, j1, i0, i1, out):
    """x-sweep on the box: C* = C - ΔF/Δx + C_c Δt ∂u/∂x (u on the left faces)."""
    for j in range(j0, j1):
        fl = 0.0
        for i in range(i0, i1 + 1):
            # flux through the left face of cell i (between i-1 and i), positive to +x
            uf = u[j, i]
            c = abs(uf) * dt / dx
            if uf >= 0.0:
                w = _wx(C, j, i - 1, dx, dy)
                fr = _flux_wlic(C, j, i - 1, j, i - 2, j, i, c, beta, w)
            else:
                # upwind cell i seen in mirrored coordinates (leaving through its left face)
                w = _wx(C, j, i, dx, dy)
                fr = -_flux_wlic(C, j, i, j, i + 1, j, i - 1, c, beta, w)
            if i > i0:
                k = i - 1
                out[j, k] = C[j, k] - (fr - fl) + cc[j, k] * dt * (u[j, i] - u[j, k]) / dx
            fl = fr


@nb.njit(cache=True, fastmath=True, error_model="numpy")
def sweep_y(C, v, cc, dt, dx, dy, beta, j0, j1, i0, i1, out):
    """y-sweep on the box: C* = C - ΔG/Δy + C_c Δt ∂v/∂y (v on the bottom faces)."""
    for i in range(i0, i1):
        fl = 0.0
        for j in range(j0, j1 + 1):
            vf = v[j, i]
            c = abs(vf) * dt / dy
            if vf >= 0.0:
                w = 1.0 - _wx(C, j - 1, i, dx, dy)
                fr = _flux_wlic(C, j - 1, i, j - 2, i, j, i, c, beta, w)
            else:
                w = 1.0 - _wx(C, j, i, dx, dy)
                fr = -_flux_wlic(C, j, i, j + 1, i, j - 1, i, c, beta, w)
            if j > j0:
                k = j - 1
                out[k, i] = C[k, i] - (fr - fl) + cc[k, i] * dt * (v[j, i] - v[k, i]) / dy
            fl = fr


@nb.njit(cache=True, fastmath=True, error_model="numpy")
def indicator(C, cc):
    """C_c = 1 where C > ½ (Weymouth & Yue's divergence weight, frozen over the step)."""
    ny, nx = C.shape
    for j in range(ny):
        for i in range(nx):
            cc[j, i] = 1.0 if C[j, i] > 0.5 else 0.0


@nb.njit(cache=True, fastmath=True, error_model="numpy")
def clip01(C, j0, j1, i0, i1):
    for j in range(j0, j1):
        for i in range(i0, i1):
            if C[j, i] < 0.0:
                C[j, i] = 0.0
            elif C[j, i] > 1.0:
                C[j, i] = 1.0


@nb.njit(cache=True, fastmath=True, error_model="numpy")
def boundary_inflow(C, u, v, dt, dx, dy, G, nyl, nxl, sides):
    """Liquid volume (m² per unit depth) entering through this rank's physical boundary faces.

    Upwind fraction on each boundary face (exact for the 0/1 fractions of an inflow);
    ``sides`` flags (left, right, bottom, top) where this rank touches a physical boundary.
    """
    q = 0.0
    if sides[0]:
        for j in range(G, G + nyl):
            uf = u[j, G]
            q += uf * (C[j, G - 1] if uf > 0.0 else C[j, G]) * dt * dy
    if sides[1]:
        i = G + nxl
        for j in range(G, G + nyl):
            uf = u[j, i]
            q -= uf * (C[j, i - 1] if uf > 0.0 else C[j, i]) * dt * dy
    if sides[2]:
        for i in range(G, G + nxl):
            vf = v[G, i]
            q += vf * (C[G - 1, i] if vf > 0.0 else C[G, i]) * dt * dx
    if sides[3]:
        j = G + nyl
        for i in range(G, G + nxl):
            vf = v[j, i]
            q -= vf * (C[j - 1, i] if vf > 0.0 else C[j, i]) * dt * dx
    return q


@nb.njit(cache=True, fastmath=True, error_model="numpy")
def sweep_with_solid(C, L, V, V0, u, cc, s_half, dt, dx, dy, beta, j0, j1, i0, i1, L_out, V_out):
    """One THINC/WLIC sweep along the last axis of cells that hold a solid (docs/method.md §3).

    The transported quantity is the liquid volume fraction of the cell, L = φ_f C (φ_f the
    fluid fraction 1 - φ_s), and alongside it the fluid volume fraction V: through each face
    the fluid moves with the mixture velocity u, the upwind cell giving its fluid fraction
    (a face whose upwind cell is all solid passes no fluid) and its THINC interface shape:

        L* = L - (F_R - F_L) + C_c V⁰ Δt ∂u/∂x,   F = V_up · (THINC/WLIC flux fraction of C),
        V* = V - (G_R - G_L) +     V Δt ∂u/∂x,    G = V_up · u Δt / Δx,

    the Weymouth–Yue term C_c V⁰ Δt ∂u/∂x (C_c = 1 where C > ½, V⁰ the fluid fraction, both
    at the start of the step: the same weights in both sweeps, so that their two terms add
    up to C_c V⁰ Δt (∇·u - S) = 0) making the split step conservative for a divergence-free
    mixture velocity (with the second sweep weighting by the V the first one left, the liquid
    volume of a body sinking in water fell by 0.35 % in 0.5 s: measured on scene 3.1b, 40
    cells; with V⁰, by 1e-4 %); where a
    deforming solid leaves the velocity the divergence S (the coupling's source), each of the
    two sweeps takes S/2 (``s_half``) off ∂u/∂x, so the two compensate exactly what the
    fluid's fluxes do not balance and the liquid volume is conserved.  For a sweep along y
    pass the transposed arrays and swap dx, dy.  C (the liquid fraction of the
    fluid part, for the interface shape) must have its ghosts filled; L_out and V_out get the
    box."""
    for j in range(j0, j1):
        fl = 0.0
        gl = 0.0
        for i in range(i0, i1 + 1):
            uf = u[j, i]
            c = abs(uf) * dt / dx
            if uf >= 0.0:
                vf = V[j, i - 1]
                w = _wx(C, j, i - 1, dx, dy)
                fr = vf * _flux_wlic(C, j, i - 1, j, i - 2, j, i, c, beta, w)
                gr = vf * c
            else:
                vf = V[j, i]
                w = _wx(C, j, i, dx, dy)
                fr = -vf * _flux_wlic(C, j, i, j, i + 1, j, i - 1, c, beta, w)
                gr = -vf * c
            if i > i0:
                k = i - 1
                div = dt * ((u[j, i] - u[j, k]) / dx - s_half[j, k])
                L_out[j, k] = L[j, k] - (fr - fl) + cc[j, k] * V0[j, k] * div
                V_out[j, k] = V[j, k] - (gr - gl) + V[j, k] * div
            fl = fr
            gl = gr


@nb.njit(cache=True, fastmath=True, error_model="numpy")
def fraction_of_fluid(L, V, C, tiny, j0, j1, i0, i1):
    """C = L / V clipped to [0, 1] where the fluid volume V exceeds ``tiny``; elsewhere C keeps
    its value (a cell all solid keeps the liquid fraction it had, for when it opens again).
    Returns the liquid volume fraction removed by the clip (per cell volume, summed)."""
    lost = 0.0
    for j in range(j0, j1):
        for i in range(i0, i1):
            v = V[j, i]
            if v > tiny:
                c = L[j, i] / v
                if c > 1.0:
                    lost += L[j, i] - v
                    c = 1.0
                elif c < 0.0:
                    lost += L[j, i]
                    c = 0.0
                C[j, i] = c
            else:
                lost += L[j, i]
    return lost


@nb.njit(cache=True, fastmath=True, error_model="numpy")
def excess_volume(L, V, j0, j1, i0, i1):
    """Σ max(0, L - V) over the box: liquid beyond the cells' fluid volume."""
    e = 0.0
    for j in range(j0, j1):
        for i in range(i0, i1):
            d = L[j, i] - V[j, i]
            if d > 0.0:
                e += d
    return e


@nb.njit(cache=True, fastmath=True, error_model="numpy", inline="always")
def _interface(l, v):
    """Whether a cell of liquid volume ``l`` in fluid volume ``v`` (per cell volume) is an
    interface cell of the volume bookkeeping: V > 0.1 and 0.01 < L/V < 0.99."""
    if v > 0.1:
        c = l / v
        return 0.01 < c < 0.99
    return False


@nb.njit(cache=True, fastmath=True, error_model="numpy", inline="always")
def _surface_sum(L, V, j0, j1, i0, i1, room):
    """Σ over the interface cells (:func:`_interface`) of the free room V - L (``room``) or of
    the liquid L."""
    s = 0.0
    for j in range(j0, j1):
        for i in range(i0, i1):
            v = V[j, i]
            if _interface(L[j, i], v):
                s += (v - L[j, i]) if room else L[j, i]
    return s


@nb.njit(cache=True, fastmath=True, error_model="numpy")
def surface_room(L, V, j0, j1, i0, i1):
    """Σ of the free room V - L of the interface cells (0.01 < L/V < 0.99, V > 0.1)."""
    return _surface_sum(L, V, j0, j1, i0, i1, True)


@nb.njit(cache=True, fastmath=True, error_model="numpy")
def surface_liquid(L, V, j0, j1, i0, i1):
    """Σ L of the interface cells (0.01 < L/V < 0.99, V > 0.1)."""
    return _surface_sum(L, V, j0, j1, i0, i1, False)


@nb.njit(cache=True, fastmath=True, error_model="numpy")
def move_excess_to_surface(L, V, fraction, j0, j1, i0, i1):
    """Remove every cell's excess L - V > 0 and add to each interface cell ``fraction`` of
    its free room (``fraction`` = total excess / total room, global), so the liquid volume
    is conserved: what a solid displaced and the grid's fluxes did not move goes where
    incompressible liquid displaced by a solid goes, to the free surface."""
    for j in range(j0, j1):
        for i in range(i0, i1):
            v = V[j, i]
            l = L[j, i]
            if l > v:
                L[j, i] = v
            elif _interface(l, v):
                L[j, i] = l + fraction * (v - l)


@nb.njit(cache=True, fastmath=True, error_model="numpy")
def fill_opened(L, V_new, V_trans, C, j0, j1, i0, i1):
    """Where the redefined fluid volume exceeds the one the grid's fluxes brought
    (V_new > V_trans: the solid left the cell faster than the fluid came in), fill the
    difference with the neighbours' fluid: L += (V_new - V_trans) c̄, c̄ the neighbours' liquid
    fraction weighted by their fluid volume.  Returns the liquid volume added (per cell
    volume, summed); C and V_new need one ghost layer."""
    added = 0.0
    for j in range(j0, j1):
        for i in range(i0, i1):
            gap = V_new[j, i] - V_trans[j, i]
            if gap <= 1e-12:
                continue
            w = 0.0
            c = 0.0
            for (jj, ii) in ((j - 1, i), (j + 1, i), (j, i - 1), (j, i + 1)):
                v = V_new[jj, ii]
                w += v
                c += v * C[jj, ii]
            if w > 0.0:
                d = gap * c / w
                L[j, i] += d
                added += d
    return added


@nb.njit(cache=True, fastmath=True, error_model="numpy")
def take_from_surface(L, V, fraction, j0, j1, i0, i1):
    """Remove ``fraction`` of the liquid of every interface cell (the liquid a solid's wake
    took, given back by the free surface)."""
    for j in range(j0, j1):
        for i in range(i0, i1):
            if _interface(L[j, i], V[j, i]):
                L[j, i] -= fraction * L[j, i]


@nb.njit(cache=True, fastmath=True, error_model="numpy")
def boundary_flux(C, V, weighted, u, dt, dx, dy, beta, j0, j1, i0, i1, low, high):
    """Liquid volume (per cell volume, positive into the domain) crossing the faces i0 (when
    ``low``) and i1 (when ``high``) of the rows j0..j1 in one sweep along the last axis: the
    same WLIC fluxes :func:`sweep_x` uses there, so the count matches the transport exactly.
    ``weighted`` (for :func:`sweep_with_solid`): each face's flux times its upwind cell's
    fluid fraction V, as that sweep moves it (a solid crossing an outflow side passes its own
    volume, not liquid); otherwise V is not read.  For a sweep along y pass the transposed
    arrays and swap dx, dy."""
    q = 0.0
    for j in range(j0, j1):
        for side in range(2):
            if (side == 0 and not low) or (side == 1 and not high):
                continue
            i = i0 if side == 0 else i1
            uf = u[j, i]
            c = abs(uf) * dt / dx
            if uf >= 0.0:
                w = _wx(C, j, i - 1, dx, dy)
                f = _flux_wlic(C, j, i - 1, j, i - 2, j, i, c, beta, w)
                if weighted:
                    f *= V[j, i - 1]
            else:
                w = _wx(C, j, i, dx, dy)
                f = -_flux_wlic(C, j, i, j, i + 1, j, i - 1, c, beta, w)
                if weighted:
                    f *= V[j, i]
            q += f if side == 0 else -f
    return q
