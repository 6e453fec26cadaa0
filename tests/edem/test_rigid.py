"""Rigid bodies (``Body(rigid=True)``): one body in x, y and θ, no lattice.

The block of :func:`tests.edem.scenes.rigid_block` (50 × 24 mm, 880 disks) is thrown and
spun above the floor, falls, hits the floor and bounces.  In flight its motion is the
ballistic one of the scheme, drift then kick (x += Δt v, v += Δt g), in one sub-step per
step; at the floor it agrees with a stiff bonded lattice of the same disks; on two ranks
(the block on the rank boundary, and a bed of grains under it) it is bitwise the one-rank
run.
"""
import numpy as np
import pytest

from cipedem.testing import run_mpi

from .scenes import rigid_block

G = 9.81


def test_rigid_body_flies_ballistically_in_one_substep_per_step():
    """Before it nears the floor (the first 0.12 s), the centre of mass follows the
    drift-kick parabola y_n = y_0 - g Δt² n (n - 1)/2 (x at 0.3 m/s), the block turns at its
    initial 2 rad/s, its disks keep their distances, and each step is one sub-step (nothing
    it could touch is near: DEMSolver.substep_for)."""
    dt = 1e-3
    r = rigid_block(end=0.12, dt=dt)
    n = np.arange(1, len(r["t"]) + 1)
    y_exact = r["centre"][0, 1] - G * dt * dt * (n * (n - 1) / 2.0)
    x_exact = r["centre"][0, 0] + 0.3 * dt * (n - 1)
    err_y = float(np.abs(r["centre"][:, 1] - y_exact).max())
    err_x = float(np.abs(r["centre"][:, 0] - x_exact).max())
    spin = r["omega"][r["mine"]]
    print(f"rigid flight over {len(n)} steps: centre error x {err_x:.3g} m, y {err_y:.3g} m; spin "
          f"{spin.min():.15g} .. {spin.max():.15g} rad/s; sub-steps per step {r['n_d'].min()} .. {r['n_d'].max()}")
    assert err_x < 1e-14 and err_y < 1e-14
    assert np.all(np.abs(spin - 2.0) < 1e-12)   # the spin taken from the disks' velocities, to rounding
    assert r["n_d"].max() == 1


def test_guided_rigid_body_moves_along_its_guide_only():
    """The thrown, spinning block of the test above on vertical guides (``moves="y"``): its
    sway and spin are held at 0 from the start (the guide takes the initial (0.3, 0) m/s and
    2 rad/s), it falls on the same drift-kick parabola, and after hitting the floor it bounces
    straight up, slower than it hit."""
    dt = 1e-3
    r = rigid_block(end=0.2, dt=dt, moves="y")
    n = np.arange(1, len(r["t"]) + 1)
    flight = r["t"] <= 0.12
    y_exact = r["centre"][0, 1] - G * dt * dt * (n * (n - 1) / 2.0)
    err_y = float(np.abs(r["centre"][flight, 1] - y_exact[flight]).max())
    sway = float(np.abs(r["centre"][:, 0] - r["centre"][0, 0]).max())
    u = float(np.abs(r["velocity"][:, 0]).max())
    spin = float(np.abs(r["omega"][r["mine"]]).max())
    k = int(np.argmin(r["centre"][:, 1]))
    impact, up = float(-r["velocity"][:k, 1].min()), float(r["velocity"][k:, 1].max())
    print(f"guided rigid block: flight error y {err_y:.3g} m, sway {sway:.3g} m, |u| {u:.3g} m/s, |ω| {spin:.3g} rad/s "
          f"over {len(n)} steps; impact at {impact:.4f} m/s, rebound {up:.4f} m/s (restitution {up / impact:.3f})")
    assert err_y < 1e-14
    assert sway == 0.0 and u == 0.0 and spin == 0.0
    assert 0.0 < up < impact   # it bounced, and the contacts' damping took energy (measured 0.934)


@pytest.mark.slow
def test_rigid_body_bounces_as_the_stiff_lattice_tends_to():
    """The same block as a bonded lattice of E = 100 MPa and 1 GPa, and rigid: the centre's
    largest upward speed after the impact.  The lattice's rebound tends to the rigid body's as
    it stiffens (its elastic waves give back part of the impact): measured rigid 1.0469 m/s in
    794 sub-steps (its contact rule, timestep.rigid_contact_bound; 1.0437 and 1.0426 m/s at
    sub-steps 4 and 16 times smaller), lattice 1.0964 (+4.7 %) and 1.0596 m/s (+1.2 %);
    a lattice of E = 1 MPa, whose deformation takes a part in the impact, 0.919 m/s.  (Moving
    drift-then-kick through the contact, a forward Euler step of its springs, the rigid block
    rebounded at 1.088 m/s: the contact rule's sub-steps are kick-then-drift.)"""
    rigid = rigid_block(rigid=True, end=0.17)
    k = int(np.argmin(rigid["centre"][:, 1]))
    up_rigid = float(rigid["velocity"][k:, 1].max())
    ups = {}
    for E in (1e8, 1e9):
        stiff = rigid_block(rigid=False, E=E, end=0.17)
        ups[E] = float(stiff["velocity"][k:, 1].max())
    fall = float(rigid["velocity"][k - 10, 1])
    print(f"impact at {-fall:.4f} m/s: rebound rigid {up_rigid:.4f} m/s ({int(rigid['substeps'])} sub-steps), lattice "
          + ", ".join(f"E = {E:.0e}: {u:.4f} m/s ({100 * (u / up_rigid - 1):+.2f} %)" for E, u in ups.items()))
    assert abs(ups[1e9] / up_rigid - 1.0) < abs(ups[1e8] / up_rigid - 1.0)   # the stiffer, the closer
    assert abs(ups[1e9] / up_rigid - 1.0) < 0.02


@pytest.mark.mpi
def test_rigid_body_bitwise_on_1_and_2_ranks():
    """The block spans the rank boundary and lands on a bed of loose grains (contacts between
    a rigid body and another body, the group's sums over ranks, the sub-step chosen per step
    from every rank's gaps): the particles' x, v, ω bitwise the same on 1 and 2 ranks."""
    r1 = run_mpi(1, "tests.edem.scenes:rigid_block", grains=True, end=0.2)
    r2 = run_mpi(2, "tests.edem.scenes:rigid_block", grains=True, end=0.2)
    diffs = {k: float(np.abs(r1[k] - r2[k]).max()) for k in ("x", "v", "omega", "centre")}
    print(f"1 vs 2 ranks after {len(r1['t'])} steps ({int(r1['substeps'])} sub-steps): {diffs}")
    assert int(r1["substeps"]) == int(r2["substeps"])
    for k, d in diffs.items():
        assert d == 0.0, k
