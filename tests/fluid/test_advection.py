"""CIP advection (docs/method.md §1): convergence order on a smooth periodic profile, and
the bounded CIP of the fluid's velocities (:func:`cipedem.kernels.cip.advect_cip_bounded`).

f = sin(2πx) sin(2πy) carried by the uniform velocity (1, 1) once round the periodic unit
square (t = 1) at a fixed Courant number 0.4.  The unsplit CIP with its advected gradient is
third order in space.  Measured max errors on 16², 32², 64², 128²:
plain   1.80e-2, 2.37e-3, 3.00e-4, 3.76e-5, fitted order 2.97;
bounded (the velocities' scheme) 7.11e-2, 2.14e-2, 6.68e-3, 2.12e-3, fitted order 1.69: the
limiter clips the cubic at every extremum of the profile, and the max-norm error there
falls at less than second order (the price of the bound, 56 times the plain error on 128²).
A step profile carried by the bounded scheme stays inside [0, 1] to round-off (the plain
cubic overshoots by about 10 %).
"""
import numpy as np
import pytest

from cipedem.fluid.advection import CIPField, advect
from cipedem.parallel import boundary as bc
from cipedem.parallel.grid import Grid


def _carry(n, f0, fx0, fy0, bounded, courant=0.4, turns=1.0):
    sides = {s: bc.Periodic() for s in bc.SIDES}
    g = Grid(n=(n, n), extent=((0, 1), (0, 1)), sides=sides)
    cf = CIPField(g, "f", bounded=bounded)
    X, Y = g.cell_centres()
    cf.f.a[...], cf.fx.a[...], cf.fy.a[...] = f0(X, Y), fx0(X, Y), fy0(X, Y)
    start = cf.f.a[g.interior].copy()
    u = np.ones(g.shape_local)
    nsteps = int(round(turns / (courant * g.dx)))
    dt = turns / nsteps
    for _ in range(nsteps):
        g.halo(*cf.fields())
        advect(cf, u, u, dt)
    return g, start, cf.f.a[g.interior].copy()


K = 2 * np.pi


def _smooth_error(n, bounded):
    g, start, end = _carry(n, lambda X, Y: np.sin(K * X) * np.sin(K * Y),
                           lambda X, Y: K * np.cos(K * X) * np.sin(K * Y),
                           lambda X, Y: K * np.sin(K * X) * np.cos(K * Y), bounded)
    return g.max(float(np.abs(end - start).max()))


NS = [16, 32, 64, 128]


def test_cip_smooth_convergence_order():
    """Plain CIP: measured 3.76e-5 on 128², fitted order 2.97."""
    errs = [_smooth_error(n, bounded=False) for n in NS]
    slope = -np.polyfit(np.log(NS), np.log(errs), 1)[0]
    print(f"plain CIP max errors {errs}, fitted order {slope:.3f}")
    assert errs[-1] < 3.9e-5, f"128^2 error {errs[-1]:.3e} (measured 3.76e-5)"
    assert 2.92 < slope < 3.02, f"fitted order {slope:.3f} (measured 2.97)"


def test_bounded_cip_smooth_convergence_order():
    """Bounded CIP (the fluid's velocities): measured errors and order in BOUNDED_SMOOTH."""
    errs = [_smooth_error(n, bounded=True) for n in NS]
    slope = -np.polyfit(np.log(NS), np.log(errs), 1)[0]
    print(f"bounded CIP max errors {errs}, fitted order {slope:.3f}")
    err128, order = BOUNDED_SMOOTH
    assert errs[-1] < 1.05 * err128, f"128^2 error {errs[-1]:.3e} (measured {err128:.3e})"
    assert abs(slope - order) < 0.05, f"fitted order {slope:.3f} (measured {order:.2f})"


#: bounded CIP on the smooth profile: 128² max error and fitted order as measured
#: (7.11e-2, 2.14e-2, 6.68e-3, 2.12e-3 on 16²..128²: the limiter flattens every extremum)
BOUNDED_SMOOTH = (2.124e-3, 1.69)


@pytest.mark.parametrize("bounded", [False, True])
def test_step_profile_bounds(bounded):
    """A square pulse (0/1) carried round once on 64²: the bounded scheme keeps [0, 1] to
    round-off (measured overshoot 0); the plain cubic overshoots (measured in the message)."""
    def pulse(X, Y):
        return ((np.abs(X - 0.5) < 0.2) & (np.abs(Y - 0.5) < 0.2)).astype(float)

    zero = lambda X, Y: np.zeros_like(X)   # noqa: E731
    g, start, end = _carry(64, pulse, zero, zero, bounded)
    over = max(g.max(float(end.max())) - 1.0, -g.min(float(end.min())))
    print(f"{'bounded' if bounded else 'plain'} CIP, square pulse: overshoot {over:.3e}")
    if bounded:
        assert over <= 1e-14, f"overshoot {over:.3e}"
    else:
        assert over > 0.05, f"overshoot {over:.3e}: the plain cubic should overshoot"


def test_bounded_kernel_without_mask_is_the_plain_kernel():
    """One node step (``cip._cip_node``) serves both kernels: with an all-zero mask the bounded
    kernel's f* is the plain one's bit for bit, its gradients to round-off (fastmath contracts
    the two paths' products differently: measured 1.4e-14 of 190, as before the two kernels
    shared their node step); with a full mask every f* lies within the values around its node
    (a random field and velocity, Courant numbers up to ~0.5)."""
    from cipedem.kernels import cip
    rng = np.random.default_rng(7)
    ny, nx = 23, 31
    f, fx, fy = (rng.standard_normal((ny, nx)) for _ in range(3))
    u, v = (4.0 * rng.standard_normal((ny, nx)) for _ in range(2))
    box = (1, ny - 1, 1, nx - 1)
    plain, none, full = ([np.zeros((ny, nx)) for _ in range(3)] for _ in range(3))
    cip.advect_cip(f, fx, fy, u, v, 0.005, 0.05, 0.04, *box, *plain)
    cip.advect_cip_bounded(f, fx, fy, u, v, 0.005, 0.05, 0.04, *box, *none, np.zeros((ny, nx)))
    cip.advect_cip_bounded(f, fx, fy, u, v, 0.005, 0.05, 0.04, *box, *full, np.ones((ny, nx)))
    same = np.array_equal(plain[0].view(np.uint8), none[0].view(np.uint8))
    grad = max(float(np.abs(a - b).max() / np.abs(a).max()) for a, b in zip(plain[1:], none[1:]))
    # the corners of any cell around a node bound its upwind cell's: the 3 x 3 neighbourhood
    win = np.lib.stride_tricks.sliding_window_view(f, (3, 3))
    lo, hi = win.min(axis=(2, 3)), win.max(axis=(2, 3))
    inner = full[0][1:-1, 1:-1]
    over = max(float((inner - hi).max()), float((lo - inner).max()))
    clipped = int(np.sum(plain[0][1:-1, 1:-1] != inner))
    print(f"bounded with no mask: f* bitwise the plain kernel's: {same}, gradients within {grad:.1e}; with a "
          f"full mask {clipped} of {inner.size} nodes clipped, largest excursion beyond the neighbourhood {over:.1e}")
    assert same and grad < 1e-15
    assert clipped > 0 and over <= 0.0


def test_interface_cells_of_the_volume_bookkeeping():
    """The THINC volume bookkeeping's kernels share one interface test (V > 0.1, 0.01 < L/V <
    0.99): the room and the liquid of the interface cells sum to their fluid volume, and
    moving liquid to the surface or taking it from there changes interface cells only (and
    clears every excess L > V)."""
    from cipedem.kernels import thinc
    rng = np.random.default_rng(3)
    ny, nx, G = 20, 26, 3
    V = rng.random((ny, nx))
    L = V * np.clip(1.3 * rng.random((ny, nx)) - 0.1, 0.0, 1.2)
    box = (G, ny - G, G, nx - G)
    own = (slice(G, ny - G), slice(G, nx - G))
    c = np.divide(L, V, out=np.zeros_like(L), where=V > 0)
    surface = (V > 0.1) & (c > 0.01) & (c < 0.99)
    room, liquid = thinc.surface_room(L, V, *box), thinc.surface_liquid(L, V, *box)
    total = float(V[own][surface[own]].sum())
    moved, taken = L.copy(), L.copy()
    thinc.move_excess_to_surface(moved, V, 0.37, *box)
    thinc.take_from_surface(taken, V, 0.29, *box)
    untouched = ~surface[own] & (L[own] <= V[own])
    print(f"{int(surface[own].sum())} interface cells: room {room:.6f} + liquid {liquid:.6f} = "
          f"{room + liquid:.6f}, their volume {total:.6f}")
    assert abs(room + liquid - total) < 1e-12 * total
    assert np.array_equal(moved[own][untouched], L[own][untouched]) and np.all(moved[own] <= V[own])
    assert np.array_equal(taken[own][~surface[own]], L[own][~surface[own]])
    assert np.allclose(taken[own][surface[own]], 0.71 * L[own][surface[own]], rtol=1e-15, atol=0)
