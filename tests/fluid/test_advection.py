"""CIP advection (DESIGN.md §2.1 step 1): convergence order on a smooth periodic profile.

f = sin(2πx) sin(2πy) carried by the uniform velocity (1, 1) once round the periodic unit
square (t = 1) at a fixed Courant number 0.4.  The unsplit CIP with its advected gradient is
third order in space; with Δt ∝ Δx the global error must fall with a fitted slope ≥ 2.7.
"""
import numpy as np
from cipedem.parallel.grid import Grid
from cipedem.parallel import boundary as bc
from cipedem.fluid.advection import CIPField, advect


def _error(n, courant=0.4):
    sides = {s: bc.Periodic() for s in bc.SIDES}
    g = Grid(None, n=(n, n), extent=((0, 1), (0, 1)), sides=sides)
    cf = CIPField(g, "f")
    X, Y = g.cell_centres()
    k = 2 * np.pi
    cf.f.a[...] = np.sin(k * X) * np.sin(k * Y)
    cf.fx.a[...] = k * np.cos(k * X) * np.sin(k * Y)
    cf.fy.a[...] = k * np.sin(k * X) * np.cos(k * Y)
    f0 = cf.f.a[g.interior].copy()
    u = np.ones(g.shape_local)
    nsteps = int(round(1.0 / (courant * g.dx)))
    dt = 1.0 / nsteps
    for _ in range(nsteps):
        g.halo(*cf.fields())
        advect(cf, u, u, dt)
    return g.max(float(np.abs(cf.f.a[g.interior] - f0).max()))


def test_cip_smooth_convergence_order():
    ns = [16, 32, 64, 128]
    errs = [_error(n) for n in ns]
    slope = -np.polyfit(np.log(ns), np.log(errs), 1)[0]
    print("CIP max errors", errs, "fitted order", slope)
    assert errs[-1] < 1e-4
    assert slope >= 2.7
