"""The coupling (eqs. 33–37), each test exposing one way a coupling goes wrong (docs/architecture.md, Conventions):

- free fall in air at g: the solid's inertia counted once (twice gives g/2);
- the first frequency of a clamped beam in air equal to the EDEM beam's: the grid neither
  stiffens the solid (an incompressible solid region) nor adds to its inertia;
- the initial acceleration of a heavy disk in still water with the added mass C_a = 1 (and
  the confinement of the tank): a missing added mass gives 1.96 m/s², a doubled inertia 0.70;
- Archimedes' draft of floating bodies, and a neutrally buoyant body that stays put;
- a wall clamped on the floor holds still water without a leak and carries ½ ρ g h².
The physics tests run over the three exchanges (``exchange``): the direct forcing (C_D → ∞),
the paper's finite drag (``"drag"``, eqs. 34–36) at C_D = 1 and the free slip along the
outline with each part's own density (``"slip"``), each with its own bound where they differ.
The ``test_drag_*`` tests are the drag's own: stable for any C_D Δt,
converging to the direct forcing as 1/C_D, restarts bit for bit.
Every test prints its measured numbers; the tolerances sit near them.
"""
import numpy as np
import pytest

from cipedem.testing import run_mpi
from tests.coupling import scenes

G = scenes.G
EXCHANGES = ("direct", "drag", "slip")


def _exchange(exchange):
    """The scenes' keywords of an exchange (the drag at C_D = 1)."""
    return dict(exchange=exchange, drag_coefficient=1.0)


@pytest.mark.mpi
@pytest.mark.parametrize("exchange", EXCHANGES)
def test_free_fall_in_air_is_g(exchange):
    """The solid's inertia counted once (the drag's slip is between the particles and the
    grid's fluid part, never a second copy of the solid; the paper's literal reading, with the
    grid's solid keeping its own momentum, would give 0.5 g at any C_D: not built).  Measured
    on 40²: a = 0.9942 g direct and slip, 0.99489 g drag (air buoyancy 0.12 % and drag); within 1 %."""
    r = run_mpi(1, "tests.coupling.scenes:free_fall", n=40, end=0.15, **_exchange(exchange))
    t, v = r["t"], r["v"]
    a = -np.polyfit(t[t > 0.02], v[t > 0.02], 1)[0]
    print(f"free fall, {exchange}: a = {a:.4f} m/s² = {a / G:.5f} g (a doubled inertia gives 0.5 g); "
          f"drift {float(r['drift']):.2e}")
    assert abs(a / G - 1.0) < 0.01
    assert abs(float(r["drift"])) < 1e-3


@pytest.mark.mpi
@pytest.mark.slow
@pytest.mark.parametrize("exchange", EXCHANGES[:2])
def test_clamped_beam_in_air_has_the_dry_frequency(exchange):
    """Measured against the EDEM beam alone (4.7097 Hz): direct -0.92 %, drag -0.77 % (4.6732
    Hz), of which the air's own added mass, ρ_air π L/4 per length against ρ_s H, is about
    -0.5 %; within 2 %.  Not run with the free slip: in air its slip share is 0 (it slips
    only where the fluid part is liquid), so it is the direct forcing (measured -0.91 %)."""
    wet = run_mpi(1, "tests.coupling.scenes:cantilever", coupled=True, n=60, **_exchange(exchange))
    dry = run_mpi(1, "tests.coupling.scenes:cantilever", coupled=False, n=60)
    f_wet, k_wet = scenes.first_frequency(wet["t"], wet["y"])
    f_dry, k_dry = scenes.first_frequency(dry["t"], dry["y"])
    print(f"{exchange}: first frequency coupled {f_wet:.4f} Hz ({k_wet} crossings), EDEM alone {f_dry:.4f} Hz; "
          f"difference {100 * (f_wet / f_dry - 1):+.2f} %")
    assert k_wet >= 3 and k_dry >= 3
    assert abs(f_wet / f_dry - 1.0) < 0.02


def _initial_acceleration(r, steps=5):
    """Slope of the body's velocity over its first steps (t of a few ms, before any drag)."""
    t, v = r["t"][: steps + 1], r["v"][: steps + 1]
    return -np.polyfit(t, v, 1)[0]


@pytest.mark.mpi
@pytest.mark.parametrize("exchange, end, bound", [
    pytest.param("direct", 0.008, 0.05, marks=pytest.mark.slow, id="direct"),   # measured -3.56 %
    pytest.param("drag", 0.006, 0.03, id="drag"),                                 # measured -2.27 %
    pytest.param("slip", 0.006, 0.03, id="slip"),                                 # measured -2.26 %
])
def test_heavy_disk_in_water_has_the_added_mass(exchange, end, bound):
    """A disk of ρ_s = 1250, radius 25 mm at the centre of a 0.4 m box of water:
    a0 = g (ρ_s - ρ_l)/(ρ_s + C_a ρ_l), C_a = 1.025 for the box (the concentric-circle value of
    its area, scenes.confined_added_mass): 1.078 m/s².  The diffuse interface (fluid and solid
    share the velocity of a mixed face) adds a little added mass, first order in Δx/a:
    measured -3.56 % (direct) at 16 cells across the radius (320², the test's grid; -2.54 %
    before the bonded body's divergence source was taken from the particles' own velocity,
    docs/validation.md).  With the drag (C_D = 1) the edge faces, part solid, let the water
    slip through the disk's outermost particles, so the excess is smaller: -2.27 % (-1.21 %
    before); with the free slip (the edge faces' water
    slips along the outline) -2.26 %."""
    r = run_mpi(2, "tests.coupling.scenes:added_mass", n=320, rho_s=1250.0, end=end, **_exchange(exchange))
    a0 = _initial_acceleration(r)
    Ca = scenes.confined_added_mass(0.025, 0.2)
    theory = G * 250.0 / (1250.0 + Ca * 1000.0)
    print(f"added mass, {exchange}: a0 = {a0:.4f} m/s², theory {theory:.4f} (C_a = {Ca:.4f}), "
          f"{100 * (a0 / theory - 1):+.2f} %; no added mass would give {G * 250 / 1250:.3f}, a doubled solid "
          f"inertia {G * 250 / (2500 + Ca * 1000):.3f}")
    assert abs(a0 / theory - 1.0) < bound


def draft_error(r, rho_s, label, tank=0.3):
    """The floating scene's mean draft over 1-2 s against Archimedes' ρ_s/ρ_l × height, as a
    fraction of the height (printed); the still level beside the body from the liquid volume."""
    t, y, H = r["t"], r["y"], float(r["height"])
    W_b = float(r["area"]) / H
    bottom = y - 0.5 * H
    level = (r["V_liquid"] - W_b * bottom) / (tank - W_b)
    draft = level - bottom
    late = t > 1.0
    err = (draft[late].mean() - rho_s / 1000.0 * H) / H
    print(f"{label}: draft {draft[late].mean():.5f} m, Archimedes {rho_s / 1000 * H:.5f} m, "
          f"error {100 * err:+.3f} % of the height; liquid drift {float(r['drift']):.2e}")
    return err


@pytest.mark.mpi
@pytest.mark.slow
@pytest.mark.parametrize("rho_s, exchange, bound, drift", [
    (rho_s, "drag", 1e-2, 1e-3) for rho_s in (500.0, 750.0)]
    + [(750.0, "direct", 2e-3, 5e-3), (500.0, "slip", 2e-3, 5e-5)])
# not run: the slip at 750 (measured -0.062 %), the direct forcing at 500 (-0.040 %): one density each is enough
def test_floating_bodies_settle_at_archimedes_draft(rho_s, exchange, bound, drift):
    """A 0.1 × 0.05 m body placed 5 mm above its draft settles (background damping 20/s on
    the body, which leaves the equilibrium unchanged); the mean draft over 1–2 s against
    ρ_s/ρ_l × height.  The still level beside the body is the one the liquid volume gives
    (V_l - W_b y_bottom)/(W_tank - W_b), free of the tank's sloshing.  Measured in a 0.3 m
    tank at 90 cells (15 across the body's height), direct: ρ_s = 750 -0.05 %, 500 -0.00 %
    (at 10 cells in a 0.5 m tank: -2.4 %, 500: -1.0 %); drag (C_D = 1): +0.09 % (500), -0.04 %
    (750), liquid drift -6.5e-6 and -4.1e-6 (direct -6.8e-6, -4.3e-6).  The drag's solid slips
    through the fluid at the body's edge, so the projection must leave the mixture's volume
    flux u - φ_s s divergence-free (s the slip, :func:`cipedem.kernels.coupling.slip_divergence`):
    without it ρ_s = 500 lost 0.51 % of the liquid volume by t = 1.06 s (the 0.5 % limit).
    On 2026-12-24: direct -0.040 % (500), -0.056 % (750), drift -1.7e-5 and -1.2e-5; the free
    slip -0.071 %, -0.062 %, drift -1.6e-5 and -9.1e-6.  The free slip's slip changes in the
    projection (each part its own density); without that change in the source the liquid
    drifted by -1.8e-3 (500) in 2 s, hence its bound 5e-5.
    Within the acceptance's 2 %, and within 0.2 % (direct, four times the measured error) or
    1 % (drag) so that a change that spoils it is seen."""
    r = run_mpi(2, "tests.coupling.scenes:floating", rho_s=rho_s, n=90, end=2.0, offset=0.005, damping=20.0,
                tank=0.3, **_exchange(exchange))
    err = draft_error(r, rho_s, f"{exchange}, rho_s = {rho_s}")
    assert abs(err) < 0.02
    assert abs(err) < bound
    assert abs(float(r["drift"])) < drift


@pytest.mark.mpi
@pytest.mark.slow
@pytest.mark.parametrize("exchange, bound", [("direct", 1e-5), ("drag", 1e-3), ("slip", 1e-5)], ids=EXCHANGES)
def test_neutrally_buoyant_body_stays_put(exchange, bound):
    """ρ_s = ρ_l, fully submerged: measured 2.0e-10 cells in 1 s direct, 4.4e-10 drag, 3.7e-10 slip (the
    bricks of the hexagonal packing tile the body, so its cells weigh exactly what the water
    they replace weighs).  The acceptance's bound is a tenth of a cell; 1e-5 cells is the
    bound of this reading (a spurious force of 1e-9 of the weight would move it more)."""
    r = run_mpi(2, "tests.coupling.scenes:floating", rho_s=1000.0, n=100, end=1.0, submerged=True,
                **_exchange(exchange))
    move = np.abs(r["y"] - r["y"][0]).max() / (0.5 / 100)
    print(f"neutral body, {exchange}: largest displacement {move:.3g} cells in 1 s")
    assert move < 0.1
    assert move < bound


@pytest.mark.mpi
@pytest.mark.slow
@pytest.mark.parametrize("exchange", ["direct", "slip"])   # the drag (36 s, not run): -1.97 %, 6.5e-10 /s
def test_clamped_wall_holds_still_water(exchange):
    """Water 0.1 m deep held by a wall clamped on the floor: the liquid on the lee side stays
    at round-off (measured leak rate 5.2e-11 of the held volume per second direct, 2.2e-10
    drag, 3.9e-10 slip; the bound 1e-3, and 1e-8), and the pressure difference across the wall
    integrates to ½ ρ g h² (measured -2.12 % direct, -2.21 % drag, -2.26 % slip, on average over
    0.2–1 s, the wall and the water still ringing from the start; 2026-12-24, the same on the
    code before the slip became the default, ae32623: the -1.42 % and 1.2e-13 /s written here
    before were from an earlier state of the code)."""
    r = run_mpi(2, "tests.coupling.scenes:wall", n=80, end=1.0, **_exchange(exchange))
    t = r["t"]
    late = t > 0.2
    F0 = 0.5 * 1000.0 * G * 0.1 ** 2
    force = r["force"][late].mean() / F0 - 1.0
    leak = np.polyfit(t[late], r["V_lee"][late], 1)[0] / float(r["V_held"])
    print(f"wall, {exchange}: force {r['force'][late].mean():.3f} N/m against ½ρgh² = {F0:.3f} "
          f"({100 * force:+.2f} %), lee volume {r['V_lee'][-1]:.2e} m², leak rate {leak:.2e} /s; on the free "
          f"particles {r['F_particles'][late].mean():.2f} N/m (the clamped base carries the rest)")
    assert abs(force) < 0.03
    assert abs(leak) < 1e-3
    assert abs(leak) < 1e-8


def _momentum_balance(r):
    """The per-step imbalance of the total x-momentum (fluid part + particles) against the
    walls' impulse F Δt (the step's end pressure acts over the step), relative to the body's
    initial momentum."""
    t, P, F = r["t"], r["P_fluid"] + r["P_particles"], r["F_wall"]
    imbalance = (np.diff(P) - F[1:] * np.diff(t)) / abs(r["P_particles"][0])
    return imbalance, (P[-1] - P[0]) / abs(r["P_particles"][0])


@pytest.mark.mpi
@pytest.mark.slow
@pytest.mark.parametrize("exchange, nprocs, bound", [("direct", 1, 3e-3), ("direct", 2, 3e-3), ("drag", 1, 4e-3),
                                                     ("slip", 1, 3e-3)],
                         ids=["direct-1", "direct-2", "drag-1", "slip-1"])
def test_thrown_body_momentum_changes_by_the_wall_forces_only(exchange, nprocs, bound):
    """A disk (ρ_s = 1250, radius 20 mm) thrown at 0.5 m/s along x through a closed box full
    of water, free-slip walls, no gravity.  The walls' pressure takes the total momentum at
    once (the water cannot move as a whole) and then as the body slows; the total's change
    less the walls' impulse is what the coupling and the non-conservative CIP advection make.
    Measured on 60 × 30 cells to 0.3 s (33 steps), the same on 1 and 2 ranks: the total
    changes by -1.0589 of the body's initial momentum, the imbalance per step is 2.48e-3 at
    most and 7.4e-4 on average, summed -1.66e-2 (it accumulates: the CIP advection of u
    through the body's edge).  The drag (C_D = 1, 1 rank; 2 ranks give the same to 3 digits):
    35 steps, the total changes by -1.0649, the imbalance per step is 3.17e-3 at most and
    5.7e-4 on average, summed +6.5e-3 (the direct forcing in the same run, 33 steps: 1.90e-3,
    7.2e-4, -1.67e-2).  The free slip (1 rank, 34 steps): -1.0567,
    2.13e-3, 8.0e-4, summed -1.88e-2.  The exchange itself is round-off (test_exchange_is_equal_and_opposite):
    the rest is the CIP advection of u through the body's edge."""
    r = run_mpi(nprocs, "tests.coupling.scenes:thrown", n=60, end=0.3, **_exchange(exchange))
    imbalance, change = _momentum_balance(r)
    print(f"{exchange}, {nprocs} rank(s): {len(imbalance)} steps, total momentum change {change:+.4f} of the body's, "
          f"imbalance per step: max {np.abs(imbalance).max():.2e}, mean {np.abs(imbalance).mean():.2e}, "
          f"summed {imbalance.sum():+.2e}")
    assert abs(change) > 0.9                   # the walls take the momentum: the test is not empty
    assert np.abs(imbalance).max() < bound
    assert abs(imbalance.sum()) < 2e-2


# --------------------------------------------- the exchanges, and the drag's finite C_D (34)-(36)

def _exchange_imbalance(r):
    """Per step: the change of the total x-momentum (fluid part + particles) from entering
    correct_momentum to leaving the exchange, less the walls' pressure impulse, relative to the
    body's initial momentum."""
    return (r["after"] - r["before"] - r["impulse"]) / abs(float(r["P0"]))


@pytest.mark.mpi
@pytest.mark.parametrize("exchange", EXCHANGES)
@pytest.mark.parametrize("nprocs", [1, 2])
def test_exchange_is_equal_and_opposite(nprocs, exchange):
    """The exchange (36) (with the drag, (34) on the fluid part (35) and its reaction on the
    particles), with the projection in between, changes the total momentum by the walls'
    pressure impulse only.  The disk of the momentum test (ρ_s = 1250, 0.5 m/s through still
    water), 60 × 30 cells to 0.1 s.  Measured, of the body's momentum per step, at most: direct
    1.5e-13 (1 rank) and 8.6e-14 (2 ranks) in 12 steps, the body slowing from 0.5 to 0.194 m/s;
    drag (C_D = 1) 1.8e-13 and 1.1e-13 in 13 steps, to 0.196 m/s; slip 1.6e-14 and 1.9e-14 in 12
    steps, to 0.2013 m/s on both."""
    r = run_mpi(nprocs, "tests.coupling.scenes:thrown_exchange", n=60, end=0.1, **_exchange(exchange))
    imbalance = _exchange_imbalance(r)
    print(f"{exchange}, {nprocs} rank(s): {len(imbalance)} steps, exchange imbalance per step at most "
          f"{np.abs(imbalance).max():.2e} of the body's momentum; body velocity {r['v'][-1]:.4f} m/s at the end")
    assert np.abs(imbalance).max() < 5e-12
    assert r["v"][-1] < 0.3                    # the water took the body's momentum: the test is not empty


@pytest.mark.mpi
def test_drag_is_stable_for_any_cd_dt():
    """The relaxation is exact (w → w/(1 + a|w|Δt)), so no C_D Δt makes it overshoot: the thrown
    disk with C_D = 1e15 ends where the direct forcing does, and with
    C_D = 1e-6 (the drag gone: only the projection ties the solid's edge to the fluid) stays
    bounded; both balance momentum to round-off.  Measured: with 1e15 (C_D Δt up to 1e13 s), 12
    steps as the direct forcing, body velocity 0.193424 m/s as the direct forcing's, the largest
    difference over the run 2.3e-6 m/s (the pressure solver's tolerance: a round-off difference
    changes its iterations), imbalance 1.1e-13; with 1e-6, 0.2077 m/s at the end, imbalance
    1.1e-13."""
    direct = run_mpi(1, "tests.coupling.scenes:thrown_exchange", n=60, end=0.1, exchange="direct")
    stiff = run_mpi(1, "tests.coupling.scenes:thrown_exchange", n=60, end=0.1, exchange="drag",
                    drag_coefficient=1e15)
    soft = run_mpi(1, "tests.coupling.scenes:thrown_exchange", n=60, end=0.1, exchange="drag",
                   drag_coefficient=1e-6)
    dt = np.diff(np.concatenate([[0.0], stiff["t"]]))
    diff = np.abs(np.interp(direct["t"], stiff["t"], stiff["v"]) - direct["v"]).max()
    print(f"C_D = 1e15 (C_D Δt up to {1e15 * dt.max():.1e} s): {len(stiff['t'])} steps (direct {len(direct['t'])}), "
          f"body velocity {stiff['v'][-1]:.6f} m/s (direct {direct['v'][-1]:.6f}), largest difference {diff:.2e} m/s, "
          f"imbalance {np.abs(_exchange_imbalance(stiff)).max():.1e}; C_D = 1e-6: {soft['v'][-1]:.4f} m/s, "
          f"imbalance {np.abs(_exchange_imbalance(soft)).max():.1e}")
    for r in (stiff, soft):
        assert np.all(np.isfinite(r["v"])) and np.all(np.abs(r["v"]) <= 0.5 + 1e-12)
        assert np.abs(_exchange_imbalance(r)).max() < 5e-12
    assert diff < 5e-5


@pytest.mark.mpi
def test_drag_converges_to_the_direct_forcing():
    """C_D → ∞ is the direct forcing: the initial acceleration a0 of the heavy disk in water
    (the added-mass scene at 160², 8 cells across the radius) approaches the direct one as 1/C_D
    (the slip a step leaves, w/(1 + a|w|Δt) ≈ 1/(aΔt) once aΔt|w| ≫ 1).  Measured (to 6 ms,
    2026-12-25): a0_direct = 1.00426 m/s², a0 - a0_direct = 1.875e-3, 2.087e-4, 2.057e-5 m/s² at
    C_D = 1e4, 1e5, 1e6, fitted order 0.980 (1.01942 m/s², 1.51e-3, 1.57e-4, 1.54e-5, 1.00 in an
    older code)."""
    a_direct = _initial_acceleration(run_mpi(1, "tests.coupling.scenes:added_mass", n=160, end=0.006))
    C = np.array([1e4, 1e5, 1e6])
    diffs = np.array([_initial_acceleration(run_mpi(1, "tests.coupling.scenes:added_mass", n=160, end=0.006,
                                                    exchange="drag", drag_coefficient=c)) - a_direct for c in C])
    order = -np.polyfit(np.log(C), np.log(np.abs(diffs)), 1)[0]
    print(f"a0 direct {a_direct:.5f} m/s²; drag - direct at C_D = {', '.join(f'{c:.0e}' for c in C)}: "
          f"{', '.join(f'{d:.3e}' for d in diffs)} m/s², fitted order {order:.3f}")
    assert np.all(np.abs(diffs[1:]) < np.abs(diffs[:-1]))
    assert abs(order - 1.0) < 0.2


@pytest.mark.mpi
@pytest.mark.parametrize("exchange", ["drag", "slip"])
def test_slip_restart_is_bit_identical(exchange):
    """The drag and the free slip keep no state of their own (the slip is the grid's and the
    particles' velocities, both in the checkpoint; the free slip's face coefficients are
    recomputed every step before use): the thrown disk (the drag at C_D = 1) restarted from
    its checkpoint at step 9 of 13 (slip: 9 of 12) ends bit for bit as the uninterrupted run
    (velocities, pressure, particles)."""
    r = run_mpi(1, "tests.coupling.scenes:thrown_restart", exchange=exchange, drag_coefficient=1.0)
    step, whole, bad = restart_differences(r, exchange)
    assert 0 < step < whole == int(r["again_step"])
    assert not bad


def restart_differences(r, label):
    """The checkpoint's step, the run's steps and which of the ends' velocities, pressure and
    particles differ by a bit between :func:`scenes.thrown_restart`'s two runs (printed)."""
    step, whole = int(r["checkpoint_step"]), int(r["whole_step"])
    bad = [k for k in ("u", "v", "p", "px", "pv")
           if not np.array_equal(r[f"whole_{k}"].view(np.uint8), r[f"again_{k}"].view(np.uint8))]
    print(f"{label} restart: checkpoint at step {step} of {whole}; differ: {bad or 'nothing'}")
    return step, whole, bad
