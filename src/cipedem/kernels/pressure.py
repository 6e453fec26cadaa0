"""C-CUP pressure equation (6) on the MAC grid: CSR assembly, right-hand side, projection.

Equation (6), multiplied by -ΔV (ΔV = Δx Δy) so that the matrix is symmetric positive definite:

    Σ_faces (A_f / h_f) (p_P - p_N) / ρ_f  +  ΔV p_P / (K Δt²)  =  ΔV [p^n / (K Δt²) - ∇·u** / Δt],

with ρ_f = ½ (ρ_P + ρ_N) on each face, K = ρ C_s² the mixture bulk modulus (1/K = Σ φ_I / K_I)
and u** the velocity after advection and the explicit forces.  A neighbour outside the
domain (global index -1) is a wall/inflow/outflow face (∂p/∂n = 0: no term) unless the side
is Dirichlet (open to the atmosphere): then the ghost is 2 p_b - p_P, which adds
2 (A_f/h_f)/ρ_P to the diagonal and 2 (A_f/h_f) p_b / ρ_P to the right-hand side.
Periodic neighbours carry their wrapped global index and need nothing special.
Side order everywhere: 0 left (west), 1 right (east), 2 bottom (south), 3 top (north).
"""
import numba as nb
import numpy as np


@nb.njit(cache=True, error_model="numpy")
def csr_pattern(gidx, G, nyl, nxl):
    """Row pointer and global column indices of the 5-point stencil for the owned rows."""
    n = nyl * nxl
    indptr = np.zeros(n + 1, dtype=np.int32)
    cols = np.empty(5 * n, dtype=np.int32)
    k = 0
    r = 0
    for j in range(G, G + nyl):
        for i in range(G, G + nxl):
            for (jj, ii) in ((j - 1, i), (j, i - 1), (j, i), (j, i + 1), (j + 1, i)):
                c = gidx[jj, ii]
                if c >= 0:
                    cols[k] = c
                    k += 1
            r += 1
            indptr[r] = k
    return indptr, cols[:k].copy()


@nb.njit(cache=True, fastmath=True, error_model="numpy")
def assemble_values(rho, kinv, wx, wy, gidx, G, nyl, nxl, dx, dy, dt, dirichlet, vals):
    """Matrix values in the order of :func:`csr_pattern` (S, W, P, E, N where present).

    ``wx``/``wy`` are face weights on the x-/y-faces: 1 open, 0 closed by a fixed obstacle
    (a closed face is a wall inside the domain: no flux, no pressure coupling).
    """
    ax = dy / dx
    ay = dx / dy
    cdt = dx * dy / (dt * dt)
    k = 0
    for j in range(G, G + nyl):
        for i in range(G, G + nxl):
            rp = rho[j, i]
            diag = cdt * kinv[j, i]
            kdiag = -1
            for q in range(5):
                if q == 0:
                    jj, ii, a, side, w = j - 1, i, ay, 2, wy[j, i]
                elif q == 1:
                    jj, ii, a, side, w = j, i - 1, ax, 0, wx[j, i]
                elif q == 2:
                    kdiag = k
                    k += 1
                    continue
                elif q == 3:
                    jj, ii, a, side, w = j, i + 1, ax, 1, wx[j, i + 1]
                else:
                    jj, ii, a, side, w = j + 1, i, ay, 3, wy[j + 1, i]
                if gidx[jj, ii] >= 0:
                    c = a * 2.0 / (rp + rho[jj, ii]) * w
                    vals[k] = -c
                    diag += c
                    k += 1
                elif dirichlet[side]:
                    diag += 2.0 * a / rp
            vals[kdiag] = diag


@nb.njit(cache=True, fastmath=True, error_model="numpy")
def assemble_face_coefficients(beta_x, beta_y, rho, kinv, gidx, G, nyl, nxl, dx, dy, dt, dirichlet, vals):
    """Matrix values as :func:`assemble_values`, each face's w_f/ρ_f given: ``beta_x``/``beta_y``
    (m³/kg, 0 on closed faces), the volume flux's response to the pressure gradient where two
    parts of the mixture move apart (:func:`cipedem.kernels.coupling.slip_coefficients`).  A
    kernel of its own so that the one-inertia path stays as it was to the bit."""
    ax = dy / dx
    ay = dx / dy
    cdt = dx * dy / (dt * dt)
    k = 0
    for j in range(G, G + nyl):
        for i in range(G, G + nxl):
            diag = cdt * kinv[j, i]
            kdiag = k
            for (jj, ii, c) in ((j - 1, i, ay * beta_y[j, i]), (j, i - 1, ax * beta_x[j, i]), (j, i, 0.0),
                                (j, i + 1, ax * beta_x[j, i + 1]), (j + 1, i, ay * beta_y[j + 1, i])):
                if jj == j and ii == i:
                    kdiag = k
                    k += 1
                elif gidx[jj, ii] >= 0:
                    vals[k] = -c
                    diag += c
                    k += 1
            for side, outside in ((0, gidx[j, i - 1] < 0), (1, gidx[j, i + 1] < 0), (2, gidx[j - 1, i] < 0),
                                  (3, gidx[j + 1, i] < 0)):
                if outside and dirichlet[side]:
                    diag += 2.0 * (ax if side < 2 else ay) / rho[j, i]
            vals[kdiag] = diag


@nb.njit(cache=True, fastmath=True, error_model="numpy")
def project_face_coefficients(u, v, p, wx, wy, gamma_x, gamma_y, dt, dx, dy, ub, vb):
    """u -= Δt γ_x ∂p/∂x on the u box, v likewise (:func:`project` with each face's 1/ρ_f given,
    ``gamma_x``/``gamma_y`` in m³/kg: the grid velocity's, the fluid part's where it slips);
    closed faces (weight 0) keep u = 0."""
    for j in range(ub[0], ub[1]):
        for i in range(ub[2], ub[3]):
            u[j, i] = wx[j, i] * (u[j, i] - dt * gamma_x[j, i] * (p[j, i] - p[j, i - 1]) / dx)
    for j in range(vb[0], vb[1]):
        for i in range(vb[2], vb[3]):
            v[j, i] = wy[j, i] * (v[j, i] - dt * gamma_y[j, i] * (p[j, i] - p[j - 1, i]) / dy)


@nb.njit(cache=True, fastmath=True, error_model="numpy")
def rhs_values(p_old, kinv, rho, u, v, source, has_source, gidx, G, nyl, nxl, dx, dy, dt, dirichlet,
               p_bound, b):
    """Right-hand side of (6) for the owned rows (same order as the matrix rows).

    With ``has_source`` the divergence the projection is to leave in a cell is ``source``
    (1/s): ∇·u^{n+1} = S instead of 0 (the coupling's solid dilatation rate)."""
    ax = dy / dx
    ay = dx / dy
    dv = dx * dy
    r = 0
    for j in range(G, G + nyl):
        for i in range(G, G + nxl):
            div = (u[j, i + 1] - u[j, i]) / dx + (v[j + 1, i] - v[j, i]) / dy
            if has_source:
                div -= source[j, i]
            val = dv * (p_old[j, i] * kinv[j, i] / (dt * dt) - div / dt)
            rp = rho[j, i]
            if gidx[j, i - 1] < 0 and dirichlet[0]:
                val += 2.0 * ax * p_bound[0] / rp
            if gidx[j, i + 1] < 0 and dirichlet[1]:
                val += 2.0 * ax * p_bound[1] / rp
            if gidx[j - 1, i] < 0 and dirichlet[2]:
                val += 2.0 * ay * p_bound[2] / rp
            if gidx[j + 1, i] < 0 and dirichlet[3]:
                val += 2.0 * ay * p_bound[3] / rp
            b[r] = val
            r += 1


@nb.njit(cache=True, fastmath=True, error_model="numpy")
def project(u, v, p, rho, wx, wy, dt, dx, dy, ub, vb):
    """u -= Δt ∂p/∂x / ρ_f on the u box, v likewise on the v box (boxes = (j0, j1, i0, i1)).

    Faces closed by a fixed obstacle (weight 0) keep u = 0.
    """
    for j in range(ub[0], ub[1]):
        for i in range(ub[2], ub[3]):
            u[j, i] = wx[j, i] * (u[j, i] - dt * 2.0 / (rho[j, i] + rho[j, i - 1]) * (p[j, i] - p[j, i - 1]) / dx)
    for j in range(vb[0], vb[1]):
        for i in range(vb[2], vb[3]):
            v[j, i] = wy[j, i] * (v[j, i] - dt * 2.0 / (rho[j, i] + rho[j - 1, i]) * (p[j, i] - p[j - 1, i]) / dy)


@nb.njit(cache=True, error_model="numpy")
def closed_faces(phi_s, threshold, wx, wy):
    """Face weights of a fixed obstacle: 0 on a face next to a cell with φ_s ≥ threshold, else 1."""
    ny, nx = phi_s.shape
    for j in range(ny):
        for i in range(nx):
            wx[j, i] = 1.0
            wy[j, i] = 1.0
            if phi_s[j, i] >= threshold or (i > 0 and phi_s[j, i - 1] >= threshold):
                wx[j, i] = 0.0
            if phi_s[j, i] >= threshold or (j > 0 and phi_s[j - 1, i] >= threshold):
                wy[j, i] = 0.0


@nb.njit(cache=True, fastmath=True, error_model="numpy")
def divergence_max(u, v, dx, dy, j0, j1, i0, i1):
    """max |∇·u| over the box of cells."""
    m = 0.0
    for j in range(j0, j1):
        for i in range(i0, i1):
            d = abs((u[j, i + 1] - u[j, i]) / dx + (v[j + 1, i] - v[j, i]) / dy)
            if d > m:
                m = d
    return m
