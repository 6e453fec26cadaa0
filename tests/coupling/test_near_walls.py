"""Bodies in contact with a wall under water (issue: floating bodies and bodies near walls).

A body that touches the floor is where the grid's solid and the wall meet, and where two ways
of going wrong showed, each exposed here:

- a light disk released from the floor must leave it with the acceleration that buoyancy and
  the added mass *near the wall* give, a0 = (ρ_w A - m) g / (m + C_a ρ_w A), C_a = 2.29 at
  contact (the method of images, :func:`scenes.cylinder_near_wall_added_mass`), not the 1.0
  of a cylinder far from walls.  Before the fix the solid's divergence beside the floor took
  the floor's zero velocity for the solid's, so the body's bottom row was a volume source
  φ_s v/Δy: the space under it filled from nothing instead of from the sides and the disk rose
  35-44 % too fast (C_a ≈ 1.3 instead of 2.3), at every resolution.
- a disk denser than water resting on the floor must feel its buoyancy ρ_w g A.  Before the
  fix the start-up pressure let every body fall freely, so the pressure under a resting body
  carried part of its weight (1.50 B at t = 0), and a body held by a contact keeps whatever
  pressure it starts with (still 1.08 B after 0.3 s at 10 cells per radius).
- a flat body over a thin gap must leave the floor as potential flow's squeeze film allows,
  its added mass that of the panel solution (:mod:`tests.coupling.panel`: 7.99 kg/m for
  50 × 25 mm at 2.5 mm, eight times the body's mass; 12.6 kg/m at 1.25 mm).  The grid has one
  velocity per face, shared by the solid and the water beside it, so the liquid that has to
  run into a gap narrower than a cell or two runs in the faces the body's edge rows also
  cover, and the direct forcing holds it to the body's velocity: the gap fills too slowly and
  the body sticks.  Hence a flat body flush on a floor (no liquid under it) never leaves it at
  any resolution: potential theory's added mass is infinite there too, and a real body leaves
  because water is under it.

Each runs with the free slip (``exchange="slip"``, the default: the water beside a body
slides along its outline, each part of a shared face under its own density,
cipedem.exchange.FreeSlip) and the direct forcing (``exchange="direct"``); the free slip
halves the thin gap's error and brings the resting disk's buoyancy within 1 %.

Every test prints its measured numbers; the bounds sit near them.
"""
import math

import numpy as np
import pytest

from cipedem.testing import run_mpi
from tests.coupling import scenes

G = scenes.G
RHO_W = scenes.RHO_WATER


def _gap(r):
    """The lattice disk's gap to the floor: its centroid height less the radius of the circle
    of its area (0 if the lattice reaches lower, as it does at some resolutions)."""
    R_eq = math.sqrt(float(r["area"]) / math.pi)
    return R_eq, max(float(r["y"][0]) - R_eq, 0.0)


@pytest.mark.mpi
@pytest.mark.parametrize("n, body, exchange", [(n, "bonded", "slip") for n in (120, 160, 320)] + [(n, "rigid", "slip+rigid") for n in (120, 160, 320)]
                         + [(n, body, "direct") for n in (120, 160) for body in ("bonded", "rigid")])
# not run: the rigid slip without the rigid projection +0.1 / +6.7 / +3.2 %; the direct forcing at 320 (20 cells
# per radius)
def test_light_disk_leaves_the_floor_with_the_added_mass_near_the_wall(n, body, exchange):
    """ρ_s = 500, R = 25 mm on the floor of a 0.4 m box of water, 7.5 / 10 / 20 cells across
    the radius.  Measured a0 (slope of v over the first 8 ms) against the wall value, the
    box's side walls adding ΔC_a = 0.025 (the concentric-circle confinement of the centred
    disk, scenes.confined_added_mass, an estimate): -9.5 / +0.4 / +0.2 % (-3.6 / +6.9 / +2.7 %
    with the bonded body's divergence source from the velocity without the previous pressure;
    +35 / +44 / +35 % with the wall's zero velocity in it); within 10 %, the issue's bound.  The
    lattice's gap to the floor (0.024 / 0 / 0.004 R) moves C_a between 1.94 and 2.31.  It then leaves the floor: by 60 ms
    its lowest particle has risen at least 0.9 × ½ a0 t² (the added mass falls as the gap
    opens, so it rises faster than that).  The rigid disk: -6.5 / +3.7 / +1.8 %, risen 0.90 /
    0.97 / 0.99 of ½ a0 t².  With the free slip (``exchange="slip"``): bonded -2.7 / +3.7 /
    +1.5 %, rigid +0.1 / +6.7 / +3.2 %, risen 0.97-1.04 of ½ a0 t².  The rigid disk with the
    rigid projection (``"slip+rigid"``, :mod:`cipedem.rigid`): -0.8 / -0.9 / +2.5 %, risen 1.02 /
    0.97 / 1.05 of ½ a0 t²; without its wall fill (the volume the body leaves behind in the
    cells its lattice shares with the floor, where no water can reach,
    :func:`cipedem.kernels.rigid.rigid_wall_fill`) the wall's zero flux held it: -7.7 / -83 /
    -36 %."""
    r = run_mpi(1, "tests.coupling.scenes:disk_on_floor", n=n, rho_s=500.0, end=0.06, rigid=body == "rigid",
                exchange=exchange)
    t, v = r["t"], r["v"]
    early = t <= 0.008 + 1e-12
    a0 = np.polyfit(t[early], v[early], 1)[0]
    R_eq, gap = _gap(r)
    Ca = scenes.cylinder_near_wall_added_mass(R_eq, gap) + (scenes.confined_added_mass(0.025, 0.2) - 1.0)
    m, A = float(r["m"]), float(r["area"])
    theory = (RHO_W * A - m) * G / (m + Ca * RHO_W * A)
    far = (RHO_W * A - m) * G / (m + RHO_W * A)
    rise = float(r["y_bottom"][-1] - r["y_bottom"][0])
    print(f"{body} disk on the floor ({exchange}), {R_eq / float(r['dx']):.1f} cells per radius: gap {gap / R_eq:.4f} R, C_a {Ca:.3f}; "
          f"a0 = {a0:.4f} m/s², theory {theory:.4f} ({100 * (a0 / theory - 1):+.1f} %), far from walls {far:.4f}; "
          f"risen {rise * 1e3:.2f} mm by {t[-1]:.3f} s (½ a0 t² = {0.5 * theory * t[-1] ** 2 * 1e3:.2f} mm)")
    assert abs(a0 / theory - 1.0) < 0.10
    assert rise > 0.9 * 0.5 * theory * t[-1] ** 2


@pytest.mark.mpi
@pytest.mark.slow
@pytest.mark.parametrize("exchange, body, n, bound", [
    ("direct", "bonded", 160, 0.02), ("direct", "rigid", 160, 0.025),
    ("slip", "bonded", 320, 0.01), ("slip", "rigid", 320, 0.01),
    ("slip+rigid", "rigid", 160, 0.012), ("slip+rigid", "rigid", 320, 0.005)])
# not run: the slip at 10 cells per radius +1.51 / +1.78 %; the direct forcing at 20, +1.14 / +1.14 % (bounds 1.5 %)
def test_heavy_disk_resting_on_the_floor_feels_its_buoyancy(n, bound, body, exchange):
    """ρ_s = 2000, R = 25 mm resting on the floor of a 0.4 m box of water (10 / 20 cells across
    the radius): the fluid force on it, averaged over the last 40 % of the run once the disk
    has settled on its contact springs, against ρ_w g A (A the particles' area).  Measured
    +1.75 % / +1.14 % (+2.3 / +1.5 % with the divergence source from the velocity without the
    previous pressure; +8.0 % at 10 cells with the free-fall start-up pressure).  What is left is first order in Δx/R:
    on the faces at the body's edge the solid takes the share of the pressure force its *mass*
    has (what keeps both parts of a face moving together), where at rest it should be the share
    its volume has; a 1 % buoyancy needs about 30 cells per radius.  Bounds 2 % and 1.5 %.
    The rigid disk: +2.23 / +1.14 % (bounds 2.5 / 1.5 %).  The free slip gives the edge faces'
    solid its own density, so its share of the pressure force there is its volume's: bonded
    +1.51 / +0.79 %, rigid +1.78 / +0.90 %, within the 1 % of the issue at 20 cells per radius
    (bounds 2 / 1 %).  The rigid disk with the rigid projection (``"slip+rigid"``,
    :mod:`cipedem.rigid`: its share of the grid moves rigidly, its velocity an unknown of the
    pressure equation, so the pressure force is the one on its own faces): -0.93 / -0.22 %
    (bounds 1.2 / 0.5 %)."""
    r = run_mpi(1, "tests.coupling.scenes:disk_on_floor", n=n, rho_s=2000.0, end=0.2 if n <= 160 else 0.1,
                rigid=body == "rigid", exchange=exchange)
    t, F = r["t"], r["F_y"]
    late = t > 0.6 * t[-1]
    B = RHO_W * G * float(r["area"])
    ratio = float(F[late].mean() / B)
    print(f"resting {body} disk ({exchange}), n = {n}: fluid force {ratio:.4f} of its buoyancy over t > {0.6 * t[-1]:.3f} s "
          f"(min {F[late].min() / B:.4f}, max {F[late].max() / B:.4f}); at t = 0 {F[0] / B:.4f}")
    assert abs(ratio - 1.0) < bound


def _block_lift_off(gap, cells_per_beam, rho_s=800.0, exchange="direct"):
    """(measured a0, a0 of the panel solution's added mass) of :func:`scenes.block_near_floor`."""
    from tests.coupling import panel
    B, H, L = 0.05, 0.025, 0.4
    n = int(round(cells_per_beam * L / B))
    r = run_mpi(1, "tests.coupling.scenes:block_near_floor", n=n, gap=gap, rho_s=rho_s, exchange=exchange)
    window = r["t"] > 0.004
    a0 = np.polyfit(r["t"][window], r["v"][window], 1)[0]
    added = panel.added_mass(panel.rectangle(0.5 * L - 0.5 * B, gap, 0.5 * L + 0.5 * B, gap + H),
                             min(0.25 * gap, 2.5e-4), tank=(0.0, L, L))
    F = (RHO_W - rho_s) * G * B * H
    a0_ref = F / (float(r["mass"]) + added)
    print(f"flat block ({exchange}) {gap * 1e3:.3f} mm above the floor ({gap / float(r['dx']):.2f} cells), {cells_per_beam} cells "
          f"across the beam: a0 {a0:.4f} m/s² against {a0_ref:.4f} with the panel's added mass {added:.3f} kg/m "
          f"({100 * (a0 / a0_ref - 1):+.1f} %)")
    return a0 / a0_ref - 1.0


@pytest.mark.mpi
# the direct forcing (not run since the slip is the default): docstring
@pytest.mark.parametrize("exchange", ["slip", "slip+rigid"])
def test_flat_block_lifts_off_a_resolved_gap_with_the_squeeze_films_added_mass(exchange):
    """A rigid block 50 × 25 mm, ρ_s = 800, released 2.5 mm (1 / 2 / 3 cells at 20 / 40 / 60
    cells across its beam) above the floor of a 0.4 m box of water: its acceleration over
    4-12 ms against buoyancy over its mass plus the panel solution's added mass near the floor
    (7.99 kg/m).  Measured -12.9 / -8.5 / -4.8 % (direct), -10.1 / -6.7 / -3.5 % (free slip):
    once the gap holds two cells the liquid runs in as potential flow says, within 10 %, and
    better with each cell.  With the rigid projection (``"slip+rigid"``, :mod:`cipedem.rigid`:
    the block's share of the grid moves rigidly, its velocity an unknown of the pressure
    equation) +1.4 / -0.3 / -0.8 %: the squeeze film's added mass from one cell in the gap on
    (bound 2 % at all three; the errors are at the level of the fit over 4-12 ms, so no order
    between them is asserted)."""
    errors = [_block_lift_off(0.0025, n, exchange=exchange) for n in (20, 40, 60)]
    if exchange == "slip+rigid":
        assert all(abs(e) < 0.02 for e in errors)
        return
    assert all(abs(e) < 0.10 for e in errors[1:])
    assert abs(errors[2]) < abs(errors[1]) < abs(errors[0])


@pytest.mark.mpi
# the direct forcing (not run since the slip is the default): -47 / -20 / -30 % at 0.5 / 1 / 1.5 cells, one
# velocity per face held to the body's
@pytest.mark.parametrize("exchange", [
    pytest.param("slip", marks=pytest.mark.xfail(
        reason="with the free slip the gap's water runs along the body but the gap is still under two cells: "
               "measured -19.6 / -18.7 / -11.6 % at 0.5 / 1 / 1.5 cells", strict=True)),
    "slip+rigid"])
def test_flat_block_lifts_off_a_thin_gap_with_the_squeeze_films_added_mass(exchange):
    """The block above at 1.25 mm above the floor (0.5 / 1 / 1.5 cells at 20 / 40 / 60 cells
    across the beam; the panel's added mass 12.6 kg/m), the target: within 10 % at three
    resolutions.  Measured -47 / -20 / -30 %: not convergent in the cell, since what the gap
    lets through depends on how the body's edge rows fill the cells it shares with them.
    Letting the fluid part of those faces slip along the body (forcing only the normal
    velocity, ``exchange="slip"``, each part of a face under its own density) gives -19.6 /
    -18.7 / -11.6 %, and -58 % at 0.625 mm and 20 cells (direct -71 %).  The rigid projection
    (``"slip+rigid"``, :mod:`cipedem.rigid`): +0.5 / -0.4 / +1.1 % (bound 2 %); at 0.625 mm
    +2.8 / +0.5 % at 0.5 / 0.75 cells (40 / 60 cells across the beam) and -56 % at a quarter
    cell (20: the gap lies inside the cells the block's lattice shares with the floor)."""
    errors = [_block_lift_off(0.00125, n, exchange=exchange) for n in (20, 40, 60)]
    assert all(abs(e) < (0.02 if exchange == "slip+rigid" else 0.10) for e in errors)


def test_panel_solution_meets_closed_forms():
    """The potential-flow panel solution the lift-off tests take their added mass from
    (:mod:`tests.coupling.panel`), against closed forms: a circle far from walls
    (C_a = 1; measured +0.17 % with 800 panels), a circle near the floor (the method of images,
    measured within 0.3 % at gaps of R, R/10, R/50), a rectangle B/H = 2 across its beam (C_A =
    1.36 of DNV-RP-H103; measured 1.364), and a flat rectangle's approach to the squeeze film
    (2/3) ρ b³/h as its gap h closes: the squeeze film's share of the added mass grows
    towards 1 (measured 0.66 / 0.78 at h = 1.25 / 0.625 mm; the ends' flow adds 4.3 / 4.8 kg/m)."""
    from tests.coupling import panel
    R = 0.025

    def circle(yc, n=800):
        return [(R * math.cos(2 * math.pi * k / n), yc + R * math.sin(2 * math.pi * k / n)) for k in range(n)]

    far = panel.added_mass(circle(10.0), 1.0) / (RHO_W * math.pi * R * R)
    print(f"panel: circle far from walls C_a = {far:.5f}")
    assert abs(far - 1.0) < 0.0025
    for gap in (R, 0.1 * R, 0.02 * R):
        Ca = panel.added_mass(circle(R + gap), 1.0) / (RHO_W * math.pi * R * R)
        images = scenes.cylinder_near_wall_added_mass(R, gap)
        print(f"panel: circle {gap / R:g} R above the floor C_a = {Ca:.4f}, images {images:.4f} "
              f"({100 * (Ca / images - 1):+.2f} %)")
        assert abs(Ca / images - 1.0) < 0.005
    B, H = 0.05, 0.025
    C_A = panel.added_mass(panel.rectangle(-0.5 * B, 10.0, 0.5 * B, 10.0 + H), 2.5e-4) / (RHO_W * math.pi * (0.5 * B) ** 2)
    print(f"panel: rectangle B/H = 2 across its beam C_A = {C_A:.4f} (DNV 1.36)")
    assert abs(C_A - 1.36) < 0.006
    share = []
    for h in (0.00125, 0.000625):
        a = panel.added_mass(panel.rectangle(-0.5 * B, h, 0.5 * B, h + H), 0.25 * h)
        squeeze = 2.0 / 3.0 * RHO_W * (0.5 * B) ** 3 / h
        share.append(squeeze / a)
        print(f"panel: flat rectangle {h * 1e3:g} mm above the floor a = {a:.3f} kg/m, squeeze film {squeeze:.3f} "
              f"({share[-1]:.3f} of it)")
    assert 0.6 < share[0] < share[1] < 1.0
