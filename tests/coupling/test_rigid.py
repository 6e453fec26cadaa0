"""Rigid bodies in the coupling: the coupling tests' scenes with ``Body(rigid=True)``.

A rigid body deposits on the grid like any body and takes the exchange (36) as the linear
and angular momentum its particles' increments carry (``DEMSolver.add_velocity``), so the
coupling's physics must hold for it as for the bonded lattice it replaces (the lattice's
bounds and measured values are in test_coupling.py): the solid's inertia counted once, the
exchange equal and opposite, the added mass, Archimedes' draft, restarts bit for bit.
"""
import numpy as np
import pytest

from cipedem.fluid import PressureSettings
from cipedem.testing import run_mpi
from tests.coupling import scenes
from tests.coupling.test_coupling import draft_error, restart_differences

G = scenes.G


@pytest.mark.mpi
def test_rigid_body_falls_in_air_at_g():
    """The square of test_free_fall_in_air_is_g, rigid: a within 1 % of g (air buoyancy
    0.12 % and drag).  Measured 0.99425 g (the lattice 0.9942 g)."""
    r = run_mpi(1, "tests.coupling.scenes:free_fall", n=40, end=0.15, rigid=True)
    t, v = r["t"], r["v"]
    a = -np.polyfit(t[t > 0.02], v[t > 0.02], 1)[0]
    print(f"rigid free fall: a = {a:.5f} m/s² = {a / G:.5f} g")
    assert abs(a / G - 1.0) < 0.01


@pytest.mark.mpi
@pytest.mark.parametrize("nprocs", [1, 2])
def test_rigid_body_exchange_is_equal_and_opposite(nprocs):
    """The thrown disk of test_exchange_is_equal_and_opposite, rigid: the exchange and the
    projection change the total momentum by the walls' pressure impulse only, to round-off
    (the body takes its particles' momentum change exactly).  Measured 1.8e-15 (1 rank) and
    1.6e-15 (2 ranks) of the body's momentum per step at most, in 12 steps (the lattice
    1.5e-13)."""
    r = run_mpi(nprocs, "tests.coupling.scenes:thrown_exchange", n=60, end=0.1, exchange="direct", rigid=True)
    imbalance = (r["after"] - r["before"] - r["impulse"]) / abs(float(r["P0"]))
    print(f"rigid, {nprocs} rank(s): {len(imbalance)} steps, exchange imbalance per step at most "
          f"{np.abs(imbalance).max():.2e} of the body's momentum; body velocity {r['v'][-1]:.4f} m/s at the end")
    assert np.abs(imbalance).max() < 1e-14
    assert r["v"][-1] < 0.3                    # the water took the body's momentum: the test is not empty


@pytest.mark.mpi
@pytest.mark.slow
def test_rigid_disk_in_water_has_the_added_mass():
    """The disk of test_heavy_disk_in_water_has_the_added_mass (ρ_s = 1250, radius 25 mm,
    320² on two ranks, direct forcing), rigid: a0 against g (ρ_s - ρ_l)/(ρ_s + C_a ρ_l),
    C_a = 1.025 for the box.  Measured -3.68 % (the lattice -3.56 %; bound 5 %)."""
    r = run_mpi(2, "tests.coupling.scenes:added_mass", n=320, rho_s=1250.0, end=0.008, rigid=True)
    t, v = r["t"][:6], r["v"][:6]
    a0 = -np.polyfit(t, v, 1)[0]
    Ca = scenes.confined_added_mass(0.025, 0.2)
    theory = G * 250.0 / (1250.0 + Ca * 1000.0)
    print(f"rigid added mass: a0 = {a0:.4f} m/s², theory {theory:.4f}, {100 * (a0 / theory - 1):+.2f} %")
    assert abs(a0 / theory - 1.0) < 0.05


@pytest.mark.mpi
@pytest.mark.slow
@pytest.mark.parametrize("rho_s", [500.0, 750.0])
def test_rigid_bodies_settle_at_archimedes_draft(rho_s):
    """The body of test_floating_bodies_settle_at_archimedes_draft (0.1 × 0.05 m, 5 mm above
    its draft, damping 20/s, 90 cells in a 0.3 m tank, two ranks), rigid: the mean draft over
    1-2 s against ρ_s/ρ_l × height, within the lattice's bound of 0.2 % of the height.
    Measured -0.13 / -0.10 % at ρ_s = 500 / 750 (the lattice -0.04 / -0.06 %)."""
    r = run_mpi(2, "tests.coupling.scenes:floating", rho_s=rho_s, n=90, end=2.0, offset=0.005, damping=20.0,
                tank=0.3, rigid=True)
    err = draft_error(r, rho_s, f"rigid, rho_s = {rho_s}")
    assert abs(err) < 2e-3
    assert abs(float(r["drift"])) < 5e-3


@pytest.mark.mpi
@pytest.mark.parametrize("exchange", ["direct", "slip+rigid"])
def test_rigid_body_restart_is_bit_identical(exchange):
    """The rigid group's state (its point, velocity, spin and turn) is in the checkpoint: the
    thrown rigid disk restarted mid-run ends bit for bit as the uninterrupted run."""
    r = run_mpi(1, "tests.coupling.scenes:thrown_restart", exchange=exchange, rigid=True)
    step, whole, bad = restart_differences(r, f"rigid ({exchange})")
    assert 0 < step < whole == int(r["again_step"])
    assert not bad


@pytest.mark.mpi
@pytest.mark.parametrize("exchange", ["direct", "slip+rigid"])
def test_rigid_body_on_1_and_2_ranks(exchange):
    """The thrown rigid disk (60 × 30 cells, to 0.1 s) on 1 and 2 ranks, the rank boundary
    through the disk's path; ``"slip+rigid"``: the free slip with the rigid projection
    (:mod:`cipedem.rigid`: the body's velocity an unknown of the pressure equation, its
    low-rank term on both ranks' rows).  The pressure solve stops at its relative tolerance (rtol = 1e-8,
    ``PressureSettings``) from iterates that depend on the partition, so each step's pressure
    force on the body differs by about rtol of itself between the rank counts and the
    differences add up: the body's momentum within 2 rtol per step of its initial momentum.
    Measured 1.7e-7 after 12 steps (bound 2.4e-7); the bonded lattice of the same disk, whose
    springs pass the differences around, 8.8e-6.  With the rigid projection the body takes its
    velocity from the solve itself (one sum of the pressure over its edge, not its particles'
    increments) and the rank counts' difference does not grow step by step: 9.9e-9 after 13
    steps (bound 2 rtol, 2e-8)."""
    rtol = PressureSettings().rtol            # the scene's (the default)
    r1 = run_mpi(1, "tests.coupling.scenes:thrown", n=60, end=0.1, exchange=exchange, rigid=True)
    r2 = run_mpi(2, "tests.coupling.scenes:thrown", n=60, end=0.1, exchange=exchange, rigid=True)
    P0 = abs(float(r1["P_particles"][0]))
    diff = float(np.abs(r1["P_particles"] - r2["P_particles"]).max()) / P0
    steps = len(r1["t"]) - 1
    print(f"rigid thrown disk ({exchange}), 1 vs 2 ranks: {steps} steps, particle momentum differs by {diff:.2e} of the "
          f"initial at most (bound 2 rtol a step: {2 * rtol * steps:.2e})")
    assert len(r1["t"]) == len(r2["t"])
    assert diff < 2 * rtol * (1 if exchange == "slip+rigid" else steps)
