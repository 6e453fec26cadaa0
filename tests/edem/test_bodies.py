"""Packings and supports (docs/method.md §2): filled shapes, bonds at start, pinned and clamped."""
import math

import numpy as np
import pytest

from cipedem.edem import Body, DEMSolver, Material
from cipedem.edem.bodies import u_shape

from .scenes import SQRT3, layer_for

D = 0.01
MAT = Material(E=1.0e5, nu=0.25, density=1000.0, beta=1.05, damping_ratio=0.1)
BOX = ((0.0, 1.0), (0.0, 1.0))


def min_distance(x):
    d2 = np.sum((x[:, None, :] - x[None, :, :]) ** 2, axis=-1)
    np.fill_diagonal(d2, np.inf)
    return math.sqrt(d2.min())


def bond_counts(s):
    P = s.ps.pairs
    live = (P["kind"] == 1) & (P["state"] == 1)
    row = np.repeat(np.arange(s.ps.n), np.diff(P.ptr))
    return np.bincount(row, weights=live, minlength=s.ps.n), P["L0"][live]


@pytest.mark.parametrize("make, area", [
    (lambda: Body.rectangle(0.2, 0.2, 0.6, 0.4, D, MAT), 0.4 * 0.2),
    (lambda: Body.u_shape(0.2, 0.2, 0.4, 0.3, 0.08, 0.08, D, MAT), 0.4 * 0.3 - 0.24 * 0.22),
    (lambda: Body.inclined_plate((0.5, 0.5), 0.5, 0.06, math.radians(30), D, MAT), 0.5 * 0.06),
])
def test_hexagonal_fill_and_bonds(make, area):
    """Particle count ~ area/(sqrt(3)/2 d^2); neighbours at d; interior particles have 6 bonds."""
    b = make()
    s = DEMSolver(layer_for(BOX), BOX, [b], gravity=None)
    n_expected = area / (SQRT3 / 2 * D * D)
    counts, L0 = bond_counts(s)
    print(f"{b.n} particles (area/cell {n_expected:.0f}), bonds per particle: max {counts.max():.0f}, "
          f"mean {counts.mean():.2f}")
    assert abs(b.n / n_expected - 1.0) < 0.08
    assert abs(min_distance(b.x) / D - 1.0) < 1e-9
    assert counts.max() == 6 and np.all(np.abs(L0 / D - 1.0) < 1e-9)


def test_u_shape_is_hollow():
    b = Body.u_shape(0.2, 0.2, 0.4, 0.3, 0.08, 0.08, D, MAT)
    hollow = (b.x[:, 0] > 0.28 + 0.5 * D) & (b.x[:, 0] < 0.52 - 0.5 * D) & (b.x[:, 1] > 0.28 + 0.5 * D)
    assert not hollow.any()
    assert b.x[:, 1].max() > 0.45          # both arms reach up


def test_inclined_plate_lattice_follows_the_axis():
    ang = math.radians(30)
    b = Body.inclined_plate((0.5, 0.5), 0.5, 0.06, ang, D, MAT)
    # rows are parallel to the plate: coordinates across the axis take few distinct values
    across = -math.sin(ang) * (b.x[:, 0] - 0.5) + math.cos(ang) * (b.x[:, 1] - 0.5)
    rows = np.unique(np.round(across / (SQRT3 / 2 * D), 6))
    assert len(rows) == int(0.06 / (SQRT3 / 2 * D)) + 1 or len(rows) == int(0.06 / (SQRT3 / 2 * D))


@pytest.mark.parametrize("packing", ["square", "random"])
def test_loose_packings_do_not_overlap(packing):
    b = Body.granular(0.1, 0.1, 0.3, 0.3, D, MAT, packing=packing)
    assert min_distance(b.x) >= D * (1 - 1e-12)
    s = DEMSolver(layer_for(BOX), BOX, [b], gravity=None)
    assert s.count() == (0, 0)


def test_pinned_plate_swings_about_its_pin_and_clamped_base_holds():
    """A stiff horizontal plate pinned at its left end swings down under gravity about the
    pin like a rigid rod (theta = 3 g t^2/(4 L) while small), the pinned particle turning with
    it; a wall clamped at its base stays put."""
    stiff = Material(E=1.0e8, nu=0.25, density=1000.0, beta=2.0, damping_ratio=0.1)
    plate = Body.rectangle(0.3, 0.7, 0.6, 0.73, D, stiff, name="plate").pin((0.3, 0.71))
    wall = Body.rectangle(0.8, 0.0, 0.83, 0.2, D, MAT, name="wall").clamp(lambda x: x[:, 1] < 0.02)
    s = DEMSolver(layer_for(BOX), BOX, [plate, wall], walls=("bottom",))
    n_bonds = s.count()[0]
    pin = int(np.nonzero(plate.fixed == 2)[0][0])
    base = np.nonzero(wall.fixed == 1)[0] + plate.n
    t = 0.05
    s.substeps(int(t / s.dt_d))
    g = s.gather(("x", "theta"))
    L = plate.x[:, 0].max() - plate.x[pin, 0]
    sel = np.abs(plate.x[:, 1] - plate.x[pin, 1]) < 1e-9          # the pin's row
    far = np.argmax(np.where(sel, plate.x[:, 0], -1.0))
    rel = g["x"][far] - g["x"][pin]
    theta_plate = math.atan2(rel[1], rel[0])
    theta_rigid = -3.0 * 9.81 * (s.n_substeps * s.dt_d) ** 2 / (4.0 * (L + 0.5 * D))
    print(f"pin moved {np.abs(g['x'][pin] - plate.x[pin]).max():.2e} m; pin particle turned "
          f"{g['theta'][pin]:.4f} rad, plate {theta_plate:.4f} rad, rigid rod {theta_rigid:.4f} rad")
    assert s.count()[0] == n_bonds
    assert np.array_equal(g["x"][pin], plate.x[pin])
    assert abs(g["theta"][pin] / theta_plate - 1.0) < 0.1
    assert abs(theta_plate / theta_rigid - 1.0) < 0.1
    assert np.array_equal(g["x"][base], wall.x[base - plate.n])


def test_cell_mass_gives_the_body_its_density():
    """mass='cell': a hexagonal rectangle weighs rho times its area (to the edge rows)."""
    b = Body.rectangle(0.2, 0.2, 0.6, 0.4, D, MAT)
    s = DEMSolver(layer_for(BOX), BOX, [b], gravity=None, mass="cell")
    m_total = s.layer.sum(float(s.ps["m"][: s.ps.n].sum()))
    print(f"mass {m_total:.4f} kg/m, rho A = {MAT.density * 0.4 * 0.2:.4f} kg/m")
    assert abs(m_total / (MAT.density * 0.4 * 0.2) - 1.0) < 0.01
    with pytest.raises(ValueError, match="mass"):
        DEMSolver(layer_for(BOX), BOX, [b], mass="sphere")
