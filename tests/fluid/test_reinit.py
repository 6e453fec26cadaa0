"""Level-set reinitialisation (TVD-RK2, ENO2, Russo–Smereka sub-cell fix; Osher & Fedkiw 2003
§7.3): a distorted level function of a circle (R = 0.3) relaxes to its signed distance without
moving the interface.  Pseudo-time 0.2 (≥ the band half-width 0.1).

Measured in the band |r - R| < 0.1: max |ψ - d| 6.03e-4 (64²), 1.78e-4 (128²), order 1.76;
mean ||∇ψ| - 1| 2.5e-3, 6.1e-4; no cell changes side."""
import numpy as np

from cipedem.fluid.levelset import LevelSet
from cipedem.parallel.grid import Grid

R = 0.3


def _reinit_error(n):
    g = Grid(n=(n, n), extent=((0, 1), (0, 1)))
    X, Y = g.cell_centres()
    r = np.hypot(X - 0.5, Y - 0.5)
    # same zero set as R - r, gradient magnitude between 0.3 and 2.1
    ls = LevelSet().build(g)
    ls.set((R - r) * (1.0 + 0.8 * (X - 0.5)) * (1.0 + 0.5 * np.sin(6.0 * Y)), np.full(g.shape_local, g.dx * g.dy))
    xc = (np.arange(n) + 0.5) / n
    rr = np.hypot(*np.meshgrid(xc - 0.5, xc - 0.5))
    band = np.abs(rr - R) < 0.1
    before = g.gather(ls.psi.f)
    ls.reinitialize(n_iter=int(round(0.2 / (0.5 / n))))
    after = g.gather(ls.psi.f)
    gy, gx = np.gradient(after, 1.0 / n)
    return (np.abs(after - (R - rr))[band].max(), np.abs(np.hypot(gx, gy) - 1.0)[band].mean(),
            np.array_equal(before > 0, after > 0))


def test_reinitialisation_restores_signed_distance():
    e64, grad64, same64 = _reinit_error(64)
    e128, grad128, same128 = _reinit_error(128)
    order = np.log2(e64 / e128)
    print(f"max |psi - d| in the band: {e64:.2e} (64^2), {e128:.2e} (128^2), order {order:.2f}; "
          f"mean ||grad psi| - 1|: {grad64:.1e}, {grad128:.1e}")
    assert same64 and same128          # no cell changes side of the interface
    assert e128 < 1.9e-4, f"128^2 max |psi - d| {e128:.3e} (measured 1.78e-4)"
    assert grad128 < 6.5e-4, f"128^2 mean ||grad psi| - 1| {grad128:.2e} (measured 6.1e-4)"
    assert 1.70 < order < 1.82, f"order {order:.3f} (measured 1.76)"
