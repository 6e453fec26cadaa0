"""Loose granular column collapse: stays stable and comes to rest (docs/method.md §2, docs/validation.md)."""
import numpy as np

from .scenes import granular_collapse


def test_granular_column_collapse_comes_to_rest():
    """450 disks (d = 2 mm, restitution 0.5, friction 0.5, dt = t_c/10) collapse onto the floor.

    Stable: no particle leaves the box, no overlap beyond 2 % of d, no NaN.  At rest: the
    kinetic energy falls by eight orders of magnitude from its peak within 1.25 s and the
    pile's front stops moving.
    """
    s = granular_collapse()
    d = 0.002
    ke, front = [], []
    for _ in range(40):
        s.substeps(500)
        ke.append(s.kinetic_energy())
        front.append(s.gather(("x",))["x"][:, 0].max())
    x = s.gather(("x",))["x"]
    ke = np.array(ke)
    print(f"KE peak {ke.max():.3e} J/m at chunk {ke.argmax()}, final {ke[-1]:.3e} J/m; "
          f"front {front[-1]:.5f} m; contacts {s.count()[1]}")
    assert np.all(np.isfinite(x))
    (x0, x1), (y0, y1) = (s.box[0], s.box[1]), (s.box[2], s.box[3])
    assert np.all((x[:, 0] > x0) & (x[:, 0] < x1) & (x[:, 1] > y0) & (x[:, 1] < y1))
    P = s.ps.pairs
    row = np.repeat(np.arange(s.ps.n), np.diff(P.ptr))
    L = np.linalg.norm(s.ps["x"][s.partner] - s.ps["x"][row], axis=1)
    assert (d - L).max() < 0.02 * d
    assert ke[-1] < 1e-8 * ke.max()
    assert abs(front[-1] - front[-10]) < 1e-6
