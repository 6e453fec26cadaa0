"""The coupling (eqs. 33–37), each test exposing one way a coupling goes wrong (DESIGN.md §5):

- free fall in air at g: the solid's inertia counted once (twice gives g/2);
- the first frequency of a clamped beam in air equal to the EDEM beam's: the grid neither
  stiffens the solid (an incompressible solid region) nor adds to its inertia;
- the initial acceleration of a heavy disk in still water with the added mass C_a = 1 (and
  the confinement of the tank): a missing added mass gives 1.96 m/s², a doubled inertia 0.70;
- Archimedes' draft of floating bodies, and a neutrally buoyant body that stays put;
- a wall clamped on the floor holds still water without a leak and carries ½ ρ g h².
Every test prints its measured numbers; the tolerances sit near them.
"""
import math

import numpy as np
import pytest

from cipedem.testing import run_mpi
from tests.coupling import scenes

G = scenes.G


@pytest.mark.mpi
def test_free_fall_in_air_is_g():
    """Measured: a = 0.9946 g on 40² (air buoyancy 0.12 % and drag); within 1 %."""
    r = run_mpi(1, "tests.coupling.scenes:free_fall", n=40, end=0.15)
    t, v = r["t"], r["v"]
    a = -np.polyfit(t[t > 0.02], v[t > 0.02], 1)[0]
    print(f"free fall: a = {a:.4f} m/s² = {a / G:.5f} g (a doubled inertia gives 0.5 g); drift {float(r['drift']):.2e}")
    assert abs(a / G - 1.0) < 0.01
    assert abs(float(r["drift"])) < 1e-3


@pytest.mark.mpi
@pytest.mark.slow
def test_clamped_beam_in_air_has_the_dry_frequency():
    """Measured: 4.6686 Hz coupled against 4.7097 Hz for the EDEM beam alone (-0.87 %, of which
    the air's own added mass, ρ_air π L/4 per length against ρ_s H, is about -0.5 %); within 2 %."""
    wet = run_mpi(1, "tests.coupling.scenes:cantilever", coupled=True, n=60)
    dry = run_mpi(1, "tests.coupling.scenes:cantilever", coupled=False, n=60)
    f_wet, k_wet = scenes.first_frequency(wet["t"], wet["y"])
    f_dry, k_dry = scenes.first_frequency(dry["t"], dry["y"])
    print(f"first frequency: coupled {f_wet:.4f} Hz ({k_wet} crossings), EDEM alone {f_dry:.4f} Hz; "
          f"difference {100 * (f_wet / f_dry - 1):+.2f} %")
    assert k_wet >= 3 and k_dry >= 3
    assert abs(f_wet / f_dry - 1.0) < 0.02


def _initial_acceleration(r, steps=5):
    """Slope of the body's velocity over its first steps (t of a few ms, before any drag)."""
    t, v = r["t"][: steps + 1], r["v"][: steps + 1]
    return -np.polyfit(t, v, 1)[0]


@pytest.mark.mpi
@pytest.mark.slow
def test_heavy_disk_in_water_has_the_added_mass():
    """A disk of ρ_s = 1250, radius 25 mm at the centre of a 0.4 m box of water:
    a0 = g (ρ_s - ρ_l)/(ρ_s + C_a ρ_l), C_a = 1.025 for the box (the concentric-circle value of
    its area, scenes.confined_added_mass): 1.078 m/s².  The diffuse interface (fluid and solid
    share the velocity of a mixed face) adds a little added mass, first order in Δx/a:
    measured -6.3 / -4.7 / -3.7 % at 8 / 12 / 16 cells across the radius (160² / 240² / 320²);
    the test runs 320² (16 cells)."""
    r = run_mpi(2, "tests.coupling.scenes:added_mass", n=320, rho_s=1250.0, end=0.008)
    a0 = _initial_acceleration(r)
    Ca = scenes.confined_added_mass(0.025, 0.2)
    theory = G * 250.0 / (1250.0 + Ca * 1000.0)
    print(f"added mass: a0 = {a0:.4f} m/s², theory {theory:.4f} (C_a = {Ca:.4f}), {100 * (a0 / theory - 1):+.2f} %; "
          f"no added mass would give {G * 250 / 1250:.3f}, a doubled solid inertia {G * 250 / (2500 + Ca * 1000):.3f}")
    assert abs(a0 / theory - 1.0) < 0.05


@pytest.mark.mpi
@pytest.mark.slow
@pytest.mark.parametrize("rho_s", [500.0, 750.0])
def test_floating_bodies_settle_at_archimedes_draft(rho_s):
    """A 0.1 × 0.05 m body placed 5 mm above its draft settles (background damping 20/s on
    the body, which leaves the equilibrium unchanged); the mean draft over 1–2 s against
    ρ_s/ρ_l × height.  The still level beside the body is the one the liquid volume gives
    (V_l - W_b y_bottom)/(W_tank - W_b), free of the tank's sloshing.  Measured in a 0.3 m
    tank at 90 cells (15 across the body's height): ρ_s = 750 -0.48 % (at 10 cells in a 0.5 m
    tank: -2.4 %, 500: -1.0 %)."""
    r = run_mpi(2, "tests.coupling.scenes:floating", rho_s=rho_s, n=90, end=2.0, offset=0.005, damping=20.0,
                tank=0.3)
    t, y, H = r["t"], r["y"], float(r["height"])
    W_b = float(r["area"]) / H
    bottom = y - 0.5 * H
    level = (r["V_liquid"] - W_b * bottom) / (0.3 - W_b)
    draft = level - bottom
    late = t > 1.0
    err = (draft[late].mean() - rho_s / 1000.0 * H) / H
    print(f"rho_s = {rho_s}: draft {draft[late].mean():.5f} m, Archimedes {rho_s / 1000 * H:.5f} m, "
          f"error {100 * err:+.2f} % of the height; liquid drift {float(r['drift']):.2e}")
    assert abs(err) < 0.02
    assert abs(float(r["drift"])) < 5e-3


@pytest.mark.mpi
@pytest.mark.slow
def test_neutrally_buoyant_body_stays_put():
    """ρ_s = ρ_l, fully submerged: measured 1.6e-7 cells in 1 s (the bricks of the hexagonal
    packing tile the body, so its cells weigh exactly what the water they replace weighs)."""
    r = run_mpi(2, "tests.coupling.scenes:floating", rho_s=1000.0, n=100, end=1.0, submerged=True)
    move = np.abs(r["y"] - r["y"][0]).max() / (0.5 / 100)
    print(f"neutral body: largest displacement {move:.3g} cells in 1 s")
    assert move < 0.1


@pytest.mark.mpi
@pytest.mark.slow
def test_clamped_wall_holds_still_water():
    """Water 0.1 m deep held by a wall clamped on the floor: the liquid on the lee side stays
    at round-off (measured leak rate 2.6e-10 of the held volume per second), and the pressure
    difference across the wall integrates to ½ ρ g h² (measured -2.1 % on average over
    0.2–1 s, the wall and the water still ringing from the start)."""
    r = run_mpi(2, "tests.coupling.scenes:wall", n=80, end=1.0)
    t = r["t"]
    late = t > 0.2
    F0 = 0.5 * 1000.0 * G * 0.1 ** 2
    force = r["force"][late].mean() / F0 - 1.0
    leak = np.polyfit(t[late], r["V_lee"][late], 1)[0] / float(r["V_held"])
    print(f"wall: force {r['force'][late].mean():.3f} N/m against ½ρgh² = {F0:.3f} ({100 * force:+.2f} %), "
          f"lee volume {r['V_lee'][-1]:.2e} m², leak rate {leak:.2e} /s; on the free particles "
          f"{r['F_particles'][late].mean():.2f} N/m (the clamped base carries the rest)")
    assert abs(force) < 0.03
    assert abs(leak) < 1e-3


def _momentum_balance(r):
    """The per-step imbalance of the total x-momentum (fluid part + particles) against the
    walls' impulse F Δt (the step's end pressure acts over the step), relative to the body's
    initial momentum."""
    t, P, F = r["t"], r["P_fluid"] + r["P_particles"], r["F_wall"]
    imbalance = (np.diff(P) - F[1:] * np.diff(t)) / abs(r["P_particles"][0])
    return imbalance, (P[-1] - P[0]) / abs(r["P_particles"][0])


@pytest.mark.mpi
@pytest.mark.slow
@pytest.mark.parametrize("nprocs", [1, 2])
def test_thrown_body_momentum_changes_by_the_wall_forces_only(nprocs):
    """A disk (ρ_s = 1250, radius 20 mm) thrown at 0.5 m/s along x through a closed box full
    of water, free-slip walls, no gravity.  The walls' pressure takes the total momentum at
    once (the water cannot move as a whole) and then as the body slows; the total's change
    less the walls' impulse is what the coupling and the non-conservative CIP advection make.
    Measured on 60 × 30 cells to 0.3 s (33 steps), the same on 1 and 2 ranks: the total
    changes by -1.0589 of the body's initial momentum, the imbalance per step is 2.48e-3 at
    most and 7.4e-4 on average, summed -1.66e-2 (it accumulates: the CIP advection of u
    through the body's edge)."""
    r = run_mpi(nprocs, "tests.coupling.scenes:thrown", n=60, end=0.3)
    imbalance, change = _momentum_balance(r)
    print(f"{nprocs} rank(s): {len(imbalance)} steps, total momentum change {change:+.4f} of the body's, "
          f"imbalance per step: max {np.abs(imbalance).max():.2e}, mean {np.abs(imbalance).mean():.2e}, "
          f"summed {imbalance.sum():+.2e}")
    assert abs(change) > 0.9                   # the walls take the momentum: the test is not empty
    assert np.abs(imbalance).max() < 3e-3
    assert abs(imbalance.sum()) < 2e-2
