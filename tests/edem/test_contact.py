"""Element springs: binary normal impact (restitution) and the wall contact (docs/validation.md)."""
import math

import numpy as np
import pytest

from cipedem.clock import Clock
from cipedem.edem import Body, DEMSolver, Material, restitution
from cipedem.edem.bodies import rectangle
from cipedem.edem.materials import damping_ratio_for_restitution, restitution_overlap

from .scenes import layer_for

D = 0.01


def disk(x, y, mat, v):
    return Body(rectangle(x - 0.6 * D, y - 0.6 * D, x + 0.6 * D, y + 0.6 * D), D, mat,
                bonded=False, packing="square", origin=(x - 0.5 * D, y - 0.5 * D), velocity=v)


def impact(zeta, steps_per_contact=100):
    mat = Material(k_n=1.0e5, k_s=2.0e4, density=1000.0, damping_ratio=zeta, friction=0.5)
    box = ((0.0, 0.3), (0.0, 0.1))
    bodies = [disk(0.10, 0.05, mat, (1.0, 0.0)), disk(0.13, 0.05, mat, (-1.0, 0.0))]
    m = bodies[0].material.density * math.pi * (0.5 * D) ** 2
    t_c = math.pi / math.sqrt(mat.k_n / (0.5 * m))   # undamped contact duration
    s = DEMSolver(layer_for(box), box, bodies, walls=(), gravity=None, dt_d=t_c / steps_per_contact)
    s.substeps(int(0.03 / s.dt_d))
    g = s.gather(("x", "v"))
    assert s.count()[1] == 0, "the disks must have separated"
    return (g["v"][1, 0] - g["v"][0, 0]) / 2.0


@pytest.mark.parametrize("zeta", [0.05, 0.2, 0.4])
def test_restitution_binary_impact(zeta):
    """Head-on impact of two equal disks at +-1 m/s: e within 2 % of the no-tension formula.

    dt = t_c/100 (t_c = pi sqrt(m_eff/k_n)).  The dashpot of eq. (14) sees the previous
    step's relative displacement, so the restitution converges at first order in dt
    (``test_restitution_first_order_in_dt``); at t_c/50 the error at zeta = 0.4 is 3.4 %.
    """
    e = impact(zeta)
    e_theory = restitution(zeta)
    print(f"zeta {zeta}: e = {e:.5f}, no-tension theory {e_theory:.5f} "
          f"(error {100 * (e / e_theory - 1):+.2f} %), exp(-zeta pi/sqrt(1-zeta^2)) = "
          f"{restitution_overlap(zeta):.5f}")
    assert abs(e / e_theory - 1.0) < 0.02


def test_restitution_first_order_in_dt():
    """Halving dt halves the restitution error (first-order explicit dashpot, eq. 14)."""
    err = [abs(impact(0.2, n) / restitution(0.2) - 1.0) for n in (50, 100, 200)]
    order = np.log2(np.array(err[:-1]) / np.array(err[1:]))
    print("restitution errors", err, "observed orders", order)
    assert np.all((order > 0.9) & (order < 1.3))


def test_damping_ratio_for_restitution_inverts():
    for e in (0.3, 0.5, 0.9):
        assert abs(restitution(damping_ratio_for_restitution(e)) - e) < 1e-10


def test_wall_bounce_and_friction_roll():
    """A disk dropped on the floor bounces with the same restitution as a pair at m_eff = m."""
    zeta = 0.2
    mat = Material(k_n=1.0e5, k_s=2.0e4, density=1000.0, damping_ratio=zeta, friction=0.5)
    box = ((0.0, 0.1), (0.0, 0.1))
    b = disk(0.05, 0.0051, mat, (0.0, -1.0))
    m = mat.density * math.pi * (0.5 * D) ** 2
    t_c = math.pi / math.sqrt(mat.k_n / m)
    s = DEMSolver(layer_for(box), box, [b], walls=("bottom",), gravity=None, dt_d=t_c / 50)
    s.substeps(int(3 * t_c / s.dt_d))
    v = s.gather(("v",))["v"][0]
    assert abs(v[1] / restitution(zeta) - 1.0) < 0.02
    assert v[0] == 0.0


def test_sliding_disk_rolls_at_two_thirds():
    """A disk launched sliding (1 m/s, no spin) on a frictional floor: Coulomb friction
    slows it and spins it up until it rolls without slipping at v0/(1 + I/(m r^2)) = 2/3 v0."""
    mat = Material(k_n=1.0e5, k_s=5.0e4, density=1000.0, damping_ratio=0.3, friction=0.5)
    box = ((0.0, 1.0), (0.0, 0.1))
    b = disk(0.05, 0.5 * D - 1e-5, mat, (1.0, 0.0))
    s = DEMSolver(layer_for(box), box, [b], walls=("bottom",))
    s.substeps(int(3 * 1.0 / (3 * 0.5 * 9.81) / s.dt_d))          # three times the sliding time
    g = s.gather(("v", "omega"))
    v, w = g["v"][0, 0], g["omega"][0]
    print(f"v = {v:.8f} m/s, -omega r = {-w * 0.5 * D:.8f} m/s")
    assert abs(v - 2.0 / 3.0) < 1e-6 and abs(v + w * 0.5 * D) < 1e-9


def test_restitution_with_varying_substeps():
    """advance(dt_c) over fluid steps of changing length (N_d and dt_d chosen per step):
    the dashpot divides each displacement by the dt that produced it, so e is unchanged."""
    zeta = 0.2
    mat = Material(k_n=1.0e5, k_s=2.0e4, density=1000.0, damping_ratio=zeta, friction=0.5)
    box = ((0.0, 0.3), (0.0, 0.1))
    bodies = [disk(0.10, 0.05, mat, (1.0, 0.0)), disk(0.13, 0.05, mat, (-1.0, 0.0))]
    m = mat.density * math.pi * (0.5 * D) ** 2
    t_c = math.pi / math.sqrt(mat.k_n / (0.5 * m))
    s = DEMSolver(layer_for(box), box, bodies, walls=(), gravity=None, dt_d=t_c / 100)
    rng = np.random.default_rng(3)
    clock = Clock()
    while clock.t < 0.03:
        dt = rng.uniform(0.3, 3.0) * t_c / 100
        s.advance(dt, clock)
        clock.tick(dt)
    g = s.gather(("v",))
    e = (g["v"][1, 0] - g["v"][0, 0]) / 2.0
    print(f"e = {e:.5f} with varying sub-steps, theory {restitution(zeta):.5f}")
    assert abs(e / restitution(zeta) - 1.0) < 0.02
