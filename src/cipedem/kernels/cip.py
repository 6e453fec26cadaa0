"""CIP advection kernels (docs/method.md §1, advection phase of eqs. 1, 3, 4).

The CIP scheme (Yabe, Ishikawa & Wang 1991; Yabe et al. 2001, J. Comput. Phys. 169:556)
advects a quantity f together with its gradient (fx, fy) by sampling, at the departure
point x - u Δt, the cubic Hermite polynomial of the upwind cell.  In 2D we use the unsplit
10-coefficient form ("type M"/"CIP2D"): with X, Y local coordinates from the node and D, E
the signed spacings to the upwind nodes,

    F(X, Y) = C30 X^3 + C21 X^2 Y + C12 X Y^2 + C03 Y^3 + C20 X^2 + C11 X Y + C02 Y^2
              + fx X + fy Y + f,

fitted to f, fx, fy at (0,0), (D,0), (0,E) and f at (D,E).  The advected gradient then gets
the non-advective part of its own equation,

    d(∇f)/dt = -(∇u)^T ∇f          (advection phase of ∂f/∂t + u·∇f = G),

and after the non-advection phase the gradient is corrected by the change of f
(``gradient_correction``:  ∇f += ∇(f^{n+1} - f*), Yabe et al. 2001 eq. 12).

All kernels act on local arrays a[j, i] with ghost cells on the index box
[j0, j1) x [i0, i1) chosen by the caller; they never look at boundaries.
"""
import numba as nb
import numpy as np


@nb.njit(cache=True, fastmath=True, error_model="numpy", inline="always")
def _cip_node(f, fx, fy, u, v, dt, dx, dy, j, i, bounded):
    """The CIP step at node (j, i): (f*, fx*, fy*).  ``bounded``: keep f* within the values at
    the four corners of the upwind cell, and where that acts take the cell's mean slope as the
    gradient instead of the cubic's."""
    # departure point to second order in time: the velocity at the midpoint of the
    # back-trajectory, x - ½ u Δt (bilinear), not at the node.  With the node velocity
    # alone a rotating flow samples off the circle (Zalesak's disk: -7 % area).
    sx = -0.5 * u[j, i] * dt / dx
    sy = -0.5 * v[j, i] * dt / dy
    ax = abs(sx)
    ay = abs(sy)
    ii = i + 1 if sx > 0.0 else i - 1
    jj = j + 1 if sy > 0.0 else j - 1
    w00 = (1.0 - ax) * (1.0 - ay)
    w10 = ax * (1.0 - ay)
    w01 = (1.0 - ax) * ay
    w11 = ax * ay
    uu = w00 * u[j, i] + w10 * u[j, ii] + w01 * u[jj, i] + w11 * u[jj, ii]
    vv = w00 * v[j, i] + w10 * v[j, ii] + w01 * v[jj, i] + w11 * v[jj, ii]
    si = 1 if uu >= 0.0 else -1
    sj = 1 if vv >= 0.0 else -1
    iu = i - si
    ju = j - sj
    D = -si * dx
    E = -sj * dy
    f0 = f[j, i]
    gx = fx[j, i]
    gy = fy[j, i]
    fi = f[j, iu]
    fj = f[ju, i]
    fij = f[ju, iu]
    # 1D cubic along x and along y (Hermite in the upwind cell)
    c30 = ((fx[j, iu] + gx) * D - 2.0 * (fi - f0)) / (D * D * D)
    c20 = (3.0 * (fi - f0) - (2.0 * gx + fx[j, iu]) * D) / (D * D)
    c03 = ((fy[ju, i] + gy) * E - 2.0 * (fj - f0)) / (E * E * E)
    c02 = (3.0 * (fj - f0) - (2.0 * gy + fy[ju, i]) * E) / (E * E)
    # cross terms from fy at (D,0), fx at (0,E) and f at (D,E)
    S = fij - fi - fj + f0
    c11 = (-S + (fy[j, iu] - gy) * E + (fx[ju, i] - gx) * D) / (D * E)
    c21 = (fy[j, iu] - gy - c11 * D) / (D * D)
    c12 = (fx[ju, i] - gx - c11 * E) / (E * E)
    X = -uu * dt
    Y = -vv * dt
    fv = (((c30 * X + c21 * Y + c20) * X + c11 * Y + gx) * X
          + ((c03 * Y + c12 * X + c02) * Y + gy) * Y + f0)
    ax = (3.0 * c30 * X + 2.0 * c21 * Y + 2.0 * c20) * X + (c12 * Y + c11) * Y + gx
    ay = (3.0 * c03 * Y + 2.0 * c12 * X + 2.0 * c02) * Y + (c21 * X + c11) * X + gy
    if bounded:
        lo = min(min(f0, fi), min(fj, fij))
        hi = max(max(f0, fi), max(fj, fij))
        if fv < lo or fv > hi:
            fv = lo if fv < lo else hi
            ax = (fi - f0) / D
            ay = (fj - f0) / E
    # non-advective part of the gradient equation: -(grad u)^T grad f
    dudx = (u[j, i + 1] - u[j, i - 1]) / (2.0 * dx)
    dudy = (u[j + 1, i] - u[j - 1, i]) / (2.0 * dy)
    dvdx = (v[j, i + 1] - v[j, i - 1]) / (2.0 * dx)
    dvdy = (v[j + 1, i] - v[j - 1, i]) / (2.0 * dy)
    return fv, ax - dt * (ax * dudx + ay * dvdx), ay - dt * (ax * dudy + ay * dvdy)


@nb.njit(cache=True, fastmath=True, error_model="numpy")
def advect_cip(f, fx, fy, u, v, dt, dx, dy, j0, j1, i0, i1, fo, fxo, fyo):
    """One CIP step of f (with gradient) by the velocity (u, v) sampled at f's own nodes.

    Writes f*, fx*, fy* to ``fo, fxo, fyo`` on the box; needs one ghost layer around it.
    """
    for j in range(j0, j1):
        for i in range(i0, i1):
            fo[j, i], fxo[j, i], fyo[j, i] = _cip_node(f, fx, fy, u, v, dt, dx, dy, j, i, False)


@nb.njit(cache=True, fastmath=True, error_model="numpy")
def advect_cip_bounded(f, fx, fy, u, v, dt, dx, dy, j0, j1, i0, i1, fo, fxo, fyo, mask):
    """:func:`advect_cip` with the new value kept within the values at the four corners of
    the upwind cell where ``mask`` is nonzero (the cubic of CIP can overshoot them next to a
    jump; repeated, an overshoot of a fast gas velocity next to slow liquid feeds itself).
    Where the bound acts the gradient is the upwind cell's mean slope instead of the cubic's."""
    for j in range(j0, j1):
        for i in range(i0, i1):
            fo[j, i], fxo[j, i], fyo[j, i] = _cip_node(f, fx, fy, u, v, dt, dx, dy, j, i, mask[j, i] != 0.0)


@nb.njit(cache=True, fastmath=True, error_model="numpy")
def gradient_correction(fx, fy, f_new, f_star, dx, dy, j0, j1, i0, i1):
    """∇f += ∇(f^{n+1} - f*) by central differences: the gradient follows the non-advection change."""
    for j in range(j0, j1):
        for i in range(i0, i1):
            fx[j, i] += ((f_new[j, i + 1] - f_star[j, i + 1]) - (f_new[j, i - 1] - f_star[j, i - 1])) / (2.0 * dx)
            fy[j, i] += ((f_new[j + 1, i] - f_star[j + 1, i]) - (f_new[j - 1, i] - f_star[j - 1, i])) / (2.0 * dy)


@nb.njit(cache=True, error_model="numpy")
def central_gradient(f, dx, dy, fx, fy):
    """Second-order central gradient of f on every node that has both neighbours (initial gradients)."""
    ny, nx = f.shape
    for j in range(1, ny - 1):
        for i in range(1, nx - 1):
            fx[j, i] = (f[j, i + 1] - f[j, i - 1]) / (2.0 * dx)
            fy[j, i] = (f[j + 1, i] - f[j - 1, i]) / (2.0 * dy)


@nb.njit(cache=True, error_model="numpy")
def staggered_velocities(u, v, uc, vc, vx, uy):
    """MAC velocities sampled at other nodes: (uc, vc) at centres, v at x-faces, u at y-faces.

    u lives on the left face of cell i, v on the bottom face of cell j (CONVENTIONS.md).
    Filled on every node with the neighbours it needs (all but the outermost ghost ring).
    """
    ny, nx = u.shape
    for j in range(1, ny - 1):
        for i in range(1, nx - 1):
            uc[j, i] = 0.5 * (u[j, i] + u[j, i + 1])
            vc[j, i] = 0.5 * (v[j, i] + v[j + 1, i])
            vx[j, i] = 0.25 * (v[j, i - 1] + v[j, i] + v[j + 1, i - 1] + v[j + 1, i])
            uy[j, i] = 0.25 * (u[j - 1, i] + u[j - 1, i + 1] + u[j, i] + u[j, i + 1])
