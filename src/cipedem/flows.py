"""Prescribed analytic flows on the MAC grid, for transport tests and tracer scenes."""
from __future__ import annotations

import numpy as np


def leveque_swirl(grid, u, v, period: float):
    """LeVeque's single-vortex deformation flow on the unit square (reverses at t = T/2).

        u =  sin²(πx) sin(2πy) cos(πt/T),   v = −sin²(πy) sin(2πx) cos(πt/T)

    Returns ``velocity(t)``, which fills ``u`` (x faces) and ``v`` (y faces), ghosts
    included.  Reference: R. J. LeVeque, SIAM J. Numer. Anal. 33 (1996) 627.
    """
    if not period > 0:
        raise ValueError(f"period must be > 0, got {period}")
    Xu, Yu = np.meshgrid(grid.xf, grid.yc)
    Xv, Yv = np.meshgrid(grid.xc, grid.yf)
    su = np.sin(np.pi * Xu) ** 2 * np.sin(2 * np.pi * Yu)
    sv = -np.sin(np.pi * Yv) ** 2 * np.sin(2 * np.pi * Xv)

    def velocity(t):
        c = np.cos(np.pi * t / period)
        u.a[...] = su * c
        v.a[...] = sv * c

    return velocity
