"""Bilinear interpolation of MAC-grid fields at particle positions.

A field at location ``'c'``, ``'x'`` or ``'y'`` has its global node (I, J) at
``(x_origin + I dx, y_origin + J dy)``; local node (i, j) = (I - i_off, J - j_off).  The cell
and the weights are computed from the *global* origin, so a point gets bit-for-bit the same
weights on every rank, whatever the decomposition.  The value at a point is the bilinear
(tensor-product linear) interpolant of the four surrounding nodes, second-order accurate.
Points must lie within the local array's nodes (owned block plus ghosts).
"""
import numba as nb
import numpy as np


@nb.njit(cache=True)
def bilinear(a, x_origin, y_origin, dx, dy, i_off, j_off, x, out):
    """out[k] = bilinear interpolant of a[j, i] at x[k] = (x, y)."""
    ny, nx = a.shape
    for k in range(x.shape[0]):
        s = (x[k, 0] - x_origin) / dx
        t = (x[k, 1] - y_origin) / dy
        I = int(np.floor(s))
        J = int(np.floor(t))
        fs = s - I
        ft = t - J
        i = min(max(I - i_off, 0), nx - 2)
        j = min(max(J - j_off, 0), ny - 2)
        out[k] = ((1.0 - fs) * (1.0 - ft) * a[j, i] + fs * (1.0 - ft) * a[j, i + 1]
                  + (1.0 - fs) * ft * a[j + 1, i] + fs * ft * a[j + 1, i + 1])
    return out
