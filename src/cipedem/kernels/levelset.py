"""Level-set kernels: smoothed Heaviside, reinitialisation, volume for the mass correction.

The liquid–gas interface is the zero level of ψ (ψ > 0 in the liquid), a signed distance.
The liquid phase function is the smoothed Heaviside of the paper's level-set treatment
(Sussman, Smereka & Osher 1994, J. Comput. Phys. 114:146):

    H_ε(ψ) = 0                                     ψ < -ε
           = ½ [1 + ψ/ε + sin(π ψ/ε)/π]            |ψ| ≤ ε
           = 1                                     ψ > ε

Reinitialisation solves ∂ψ/∂τ + S(ψ0)(|∇ψ| - 1) = 0 with Godunov's upwind gradient and the
Russo & Smereka (2000, J. Comput. Phys. 163:51) sub-cell fix next to the interface, which
keeps the zero level where it is.
"""
import math

import numba as nb
import numpy as np

from .mixture import mixture_at


@nb.njit(cache=True, fastmath=True, error_model="numpy")
def heaviside(psi, eps):
    """Smoothed Heaviside H_ε(ψ) (scalar)."""
    if psi < -eps:
        return 0.0
    if psi > eps:
        return 1.0
    return 0.5 * (1.0 + psi / eps + math.sin(math.pi * psi / eps) / math.pi)


@nb.njit(cache=True, fastmath=True, error_model="numpy")
def heaviside_prime(psi, eps):
    """dH_ε/dψ (scalar)."""
    if psi < -eps or psi > eps:
        return 0.0
    return 0.5 / eps * (1.0 + math.cos(math.pi * psi / eps))


@nb.njit(cache=True, fastmath=True, error_model="numpy")
def shifted_volume(psi, weight, shift, eps, j0, j1, i0, i1):
    """(Σ w H_ε(ψ+δ), Σ w H_ε'(ψ+δ)) over the box: value and derivative for Newton on δ."""
    vol = 0.0
    dvol = 0.0
    for j in range(j0, j1):
        for i in range(i0, i1):
            s = psi[j, i] + shift
            vol += weight[j, i] * heaviside(s, eps)
            dvol += weight[j, i] * heaviside_prime(s, eps)
    return vol, dvol


@nb.njit(cache=True, inline="always")
def _near_interface(psi0, j, i):
    """An interface cell: ψ0 changes sign with a neighbour."""
    p0 = psi0[j, i]
    return (p0 * psi0[j, i - 1] <= 0.0 or p0 * psi0[j, i + 1] <= 0.0
            or p0 * psi0[j - 1, i] <= 0.0 or p0 * psi0[j + 1, i] <= 0.0)


@nb.njit(cache=True, fastmath=True, error_model="numpy", inline="always")
def _subcell_fix(psi, psi0, j, i, dx, dy, dtau, h):
    """Russo–Smereka update of an interface cell: relax ψ to the distance ψ0/|∇ψ0|, which
    keeps the zero level where ψ0 put it."""
    p0, p = psi0[j, i], psi[j, i]
    gx = max(abs(psi0[j, i + 1] - psi0[j, i - 1]) * 0.5,
             abs(psi0[j, i + 1] - p0), abs(p0 - psi0[j, i - 1]), 1e-12 * h) / dx
    gy = max(abs(psi0[j + 1, i] - psi0[j - 1, i]) * 0.5,
             abs(psi0[j + 1, i] - p0), abs(p0 - psi0[j - 1, i]), 1e-12 * h) / dy
    dist = p0 / math.sqrt(gx * gx + gy * gy)
    sgn = 1.0 if p0 > 0.0 else (-1.0 if p0 < 0.0 else 0.0)
    return p - dtau / h * (sgn * abs(p) - dist)


@nb.njit(cache=True, fastmath=True, error_model="numpy", inline="always")
def _godunov(p, p0, a, b, c, d, dtau):
    """ψ - Δτ S(ψ0)(|∇ψ| - 1) with Godunov's upwind |∇ψ| from the one-sided differences
    a = D⁻x, b = D⁺x, c = D⁻y, d = D⁺y (Osher & Fedkiw 2003, eq. 7.4)."""
    if p0 > 0.0:
        g2 = (max(max(a, 0.0) ** 2, min(b, 0.0) ** 2)
              + max(max(c, 0.0) ** 2, min(d, 0.0) ** 2))
        return p - dtau * (math.sqrt(g2) - 1.0)
    g2 = (max(min(a, 0.0) ** 2, max(b, 0.0) ** 2)
          + max(min(c, 0.0) ** 2, max(d, 0.0) ** 2))
    return p + dtau * (math.sqrt(g2) - 1.0)


@nb.njit(cache=True, fastmath=True, error_model="numpy")
def phase_properties(psi, phi_s, eps, rho_l, rho_g, rho_s, mu_l, mu_g, mu_s, K_l, K_g, K_s,
                     phi_l, rho, mu, kinv):
    """Phase functions and mixture properties on every node (ghosts included), the liquid
    from the level set: φ_l = (1 - φ_s) H_ε(ψ) (docs/method.md §1); mixture as
    :func:`cipedem.kernels.mixture.mixture_at` (ρ_s, K_s per cell)."""
    ny, nx = psi.shape
    for j in range(ny):
        for i in range(nx):
            mixture_at(j, i, phi_s[j, i], heaviside(psi[j, i], eps), rho_l, rho_g, rho_s[j, i],
                       mu_l, mu_g, mu_s, K_l, K_g, K_s[j, i], phi_l, rho, mu, kinv)


@nb.njit(cache=True, fastmath=True, error_model="numpy")
def fraction_from_levelset(psi, dx, dy, C):
    """Cell liquid fraction from a signed distance: the linear-interface estimate
    C = clip(½ + ψ / (|n_x| Δx + |n_y| Δy), 0, 1) with n the central-difference normal."""
    ny, nx = psi.shape
    for j in range(ny):
        for i in range(nx):
            gx = 0.0
            gy = 0.0
            if 0 < i < nx - 1:
                gx = (psi[j, i + 1] - psi[j, i - 1]) / (2.0 * dx)
            if 0 < j < ny - 1:
                gy = (psi[j + 1, i] - psi[j - 1, i]) / (2.0 * dy)
            gn = math.sqrt(gx * gx + gy * gy)
            if gn == 0.0:
                C[j, i] = 1.0 if psi[j, i] > 0.0 else 0.0
                continue
            h = (abs(gx) * dx + abs(gy) * dy) / gn
            c = 0.5 + (psi[j, i] / gn) / h
            C[j, i] = min(1.0, max(0.0, c))


@nb.njit(cache=True, fastmath=True, error_model="numpy")
def _minmod(a, b):
    if a * b <= 0.0:
        return 0.0
    return a if abs(a) < abs(b) else b


@nb.njit(cache=True, fastmath=True, error_model="numpy")
def reinit_step_eno2(psi, psi0, dx, dy, dtau, j0, j1, i0, i1, out):
    """One explicit sweep of the reinitialisation equation ∂ψ/∂τ = sign(ψ0)(1 - |∇ψ|): Godunov
    upwinding with second-order ENO one-sided differences away from the interface (Osher &
    Fedkiw 2003, §7.3) and the Russo–Smereka sub-cell fix next to it; needs two ghost
    layers.  Use inside TVD-RK2."""
    h = min(dx, dy)
    for j in range(j0, j1):
        for i in range(i0, i1):
            p0 = psi0[j, i]
            p = psi[j, i]
            if _near_interface(psi0, j, i):
                out[j, i] = _subcell_fix(psi, psi0, j, i, dx, dy, dtau, h)
                continue
            cxm = (psi[j, i - 2] - 2.0 * psi[j, i - 1] + p) / (dx * dx)
            cx0 = (psi[j, i - 1] - 2.0 * p + psi[j, i + 1]) / (dx * dx)
            cxp = (p - 2.0 * psi[j, i + 1] + psi[j, i + 2]) / (dx * dx)
            cym = (psi[j - 2, i] - 2.0 * psi[j - 1, i] + p) / (dy * dy)
            cy0 = (psi[j - 1, i] - 2.0 * p + psi[j + 1, i]) / (dy * dy)
            cyp = (p - 2.0 * psi[j + 1, i] + psi[j + 2, i]) / (dy * dy)
            a = (p - psi[j, i - 1]) / dx + 0.5 * dx * _minmod(cxm, cx0)
            b = (psi[j, i + 1] - p) / dx - 0.5 * dx * _minmod(cx0, cxp)
            c = (p - psi[j - 1, i]) / dy + 0.5 * dy * _minmod(cym, cy0)
            d = (psi[j + 1, i] - p) / dy - 0.5 * dy * _minmod(cy0, cyp)
            out[j, i] = _godunov(p, p0, a, b, c, d, dtau)
