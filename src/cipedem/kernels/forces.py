"""Explicit forces of the non-advection phase: viscous stress (7), gravity, external force.

The paper's (1)/(7) write the viscous term for constant μ, μ∇²u + (μ/3)∇(∇·u).  With the
phase-dependent viscosity μ = Σ φ_I μ_I we use the stress-divergence form it comes from,

    ∇·τ,   τ = μ (∇u + ∇uᵀ) - (2/3) μ (∇·u) I,

which reduces to (1) for uniform μ and keeps the shear stress continuous across the
interface.  Normal stresses live at cell centres, shear stress at cell corners (μ there is
the mean of the four cells); gravity and the external force field (N/m³, cell centres,
filled by the fluid–solid coupling, eq. 35) are added on the faces.
"""
import numba as nb


@nb.njit(cache=True, fastmath=True, error_model="numpy")
def explicit_forces(u, v, mu, rho, dt, dx, dy, gx, gy, viscous, ub, vb, uo, vo):
    """u** = u* + Δt (∇·τ / ρ_f + g) on the u box (ub) and v box (vb)."""
    for j in range(ub[0], ub[1]):
        for i in range(ub[2], ub[3]):
            rf = 0.5 * (rho[j, i] + rho[j, i - 1])
            acc = gx
            if viscous:
                # normal stress at the centres either side of the face
                dE = (u[j, i + 1] - u[j, i]) / dx + (v[j + 1, i] - v[j, i]) / dy
                dW = (u[j, i] - u[j, i - 1]) / dx + (v[j + 1, i - 1] - v[j, i - 1]) / dy
                tE = 2.0 * mu[j, i] * (u[j, i + 1] - u[j, i]) / dx - 2.0 / 3.0 * mu[j, i] * dE
                tW = 2.0 * mu[j, i - 1] * (u[j, i] - u[j, i - 1]) / dx - 2.0 / 3.0 * mu[j, i - 1] * dW
                # shear stress at the corners above and below the face
                mN = 0.25 * (mu[j, i] + mu[j, i - 1] + mu[j + 1, i] + mu[j + 1, i - 1])
                mS = 0.25 * (mu[j, i] + mu[j, i - 1] + mu[j - 1, i] + mu[j - 1, i - 1])
                sN = mN * ((u[j + 1, i] - u[j, i]) / dy + (v[j + 1, i] - v[j + 1, i - 1]) / dx)
                sS = mS * ((u[j, i] - u[j - 1, i]) / dy + (v[j, i] - v[j, i - 1]) / dx)
                acc += ((tE - tW) / dx + (sN - sS) / dy) / rf
            uo[j, i] = u[j, i] + dt * acc
    for j in range(vb[0], vb[1]):
        for i in range(vb[2], vb[3]):
            rf = 0.5 * (rho[j, i] + rho[j - 1, i])
            acc = gy
            if viscous:
                dN = (u[j, i + 1] - u[j, i]) / dx + (v[j + 1, i] - v[j, i]) / dy
                dS = (u[j - 1, i + 1] - u[j - 1, i]) / dx + (v[j, i] - v[j - 1, i]) / dy
                tN = 2.0 * mu[j, i] * (v[j + 1, i] - v[j, i]) / dy - 2.0 / 3.0 * mu[j, i] * dN
                tS = 2.0 * mu[j - 1, i] * (v[j, i] - v[j - 1, i]) / dy - 2.0 / 3.0 * mu[j - 1, i] * dS
                mE = 0.25 * (mu[j, i] + mu[j - 1, i] + mu[j, i + 1] + mu[j - 1, i + 1])
                mW = 0.25 * (mu[j, i] + mu[j - 1, i] + mu[j, i - 1] + mu[j - 1, i - 1])
                sE = mE * ((u[j, i + 1] - u[j - 1, i + 1]) / dy + (v[j, i + 1] - v[j, i]) / dx)
                sW = mW * ((u[j, i] - u[j - 1, i]) / dy + (v[j, i] - v[j, i - 1]) / dx)
                acc += ((tN - tS) / dy + (sE - sW) / dx) / rf
            vo[j, i] = v[j, i] + dt * acc


@nb.njit(cache=True, fastmath=True, error_model="numpy")
def add_body_force(uo, vo, rho, fcx, fcy, dt, ub, vb):
    """u** += Δt f_f / ρ_f for a force density f (N/m³) given at the cell centres, averaged
    onto the faces."""
    for j in range(ub[0], ub[1]):
        for i in range(ub[2], ub[3]):
            uo[j, i] += dt * 0.5 * (fcx[j, i] + fcx[j, i - 1]) / (0.5 * (rho[j, i] + rho[j, i - 1]))
    for j in range(vb[0], vb[1]):
        for i in range(vb[2], vb[3]):
            vo[j, i] += dt * 0.5 * (fcy[j, i] + fcy[j - 1, i]) / (0.5 * (rho[j, i] + rho[j - 1, i]))


@nb.njit(cache=True, fastmath=True, error_model="numpy")
def hold_solid(u, v, wx, wy, ub, vb):
    """Fixed obstacle: velocities on closed faces (weight 0) are zero, u_f *= w_f."""
    for j in range(ub[0], ub[1]):
        for i in range(ub[2], ub[3]):
            u[j, i] *= wx[j, i]
    for j in range(vb[0], vb[1]):
        for i in range(vb[2], vb[3]):
            v[j, i] *= wy[j, i]


@nb.njit(cache=True, fastmath=True, error_model="numpy")
def flow_stats(u, v, uc, vc, rho, phi_l, phi_s, dx, dy, j0, j1, i0, i1):
    """(max|u|, max|v|, kinetic energy, liquid volume, solid volume) over the owned cells."""
    um = 0.0
    vm = 0.0
    ke = 0.0
    vl = 0.0
    vs = 0.0
    dv = dx * dy
    for j in range(j0, j1):
        for i in range(i0, i1):
            a = abs(u[j, i])
            if a > um:
                um = a
            b = abs(v[j, i])
            if b > vm:
                vm = b
            ke += 0.5 * rho[j, i] * (uc[j, i] ** 2 + vc[j, i] ** 2) * dv
            vl += phi_l[j, i] * dv
            vs += phi_s[j, i] * dv
    return um, vm, ke, vl, vs


@nb.njit(cache=True, fastmath=True, error_model="numpy")
def viscous_nu_max(mu, rho, j0, j1, i0, i1):
    """The largest kinematic viscosity the viscous stencil of :func:`explicit_forces` applies
    on a face of the box: the largest μ it reads there (the two cells' and the two corners')
    over the face's ρ_f.  For the explicit limit Δt ≤ 0.2 h²/ν: the phases' max μ / min ρ
    is far too strict where water meets air (a face of air next to water sees a corner μ of
    at most (μ_w + 3 μ_a)/4, not μ_w)."""
    m = 0.0
    for j in range(j0, j1):
        for i in range(i0, i1):
            # x-face (j, i): cells (j, i-1), (j, i); corners above and below
            rf = 0.5 * (rho[j, i] + rho[j, i - 1])
            mN = 0.25 * (mu[j, i] + mu[j, i - 1] + mu[j + 1, i] + mu[j + 1, i - 1])
            mS = 0.25 * (mu[j, i] + mu[j, i - 1] + mu[j - 1, i] + mu[j - 1, i - 1])
            mm = max(max(mu[j, i], mu[j, i - 1]), max(mN, mS))
            if mm / rf > m:
                m = mm / rf
            # y-face (j, i): cells (j-1, i), (j, i); corners right and left
            rf = 0.5 * (rho[j, i] + rho[j - 1, i])
            mE = 0.25 * (mu[j, i] + mu[j - 1, i] + mu[j, i + 1] + mu[j - 1, i + 1])
            mW = 0.25 * (mu[j, i] + mu[j - 1, i] + mu[j, i - 1] + mu[j - 1, i - 1])
            mm = max(max(mu[j, i], mu[j - 1, i]), max(mE, mW))
            if mm / rf > m:
                m = mm / rf
    return m
