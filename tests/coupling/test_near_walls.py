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
@pytest.mark.parametrize("body", ["bonded", "rigid"])
@pytest.mark.parametrize("n", [120, 160, 320])
def test_light_disk_leaves_the_floor_with_the_added_mass_near_the_wall(n, body):
    """ρ_s = 500, R = 25 mm on the floor of a 0.4 m box of water, 7.5 / 10 / 20 cells across
    the radius.  Measured a0 (slope of v over the first 8 ms) against the wall value, the
    box's side walls adding ΔC_a = 0.025 (the concentric-circle confinement of the centred
    disk, scenes.confined_added_mass, an estimate): -9.5 / +0.4 / +0.2 % (-3.6 / +6.9 / +2.7 %
    with the bonded body's divergence source from the velocity without the previous pressure;
    +35 / +44 / +35 % with the wall's zero velocity in it); within 10 %, the issue's bound.  The
    lattice's gap to the floor (0.024 / 0 / 0.004 R) moves C_a between 1.94 and 2.31.  It then leaves the floor: by 60 ms
    its lowest particle has risen at least 0.9 × ½ a0 t² (the added mass falls as the gap
    opens, so it rises faster than that).  The rigid disk: -6.5 / +3.7 / +1.8 %, risen 0.90 /
    0.97 / 0.99 of ½ a0 t²."""
    r = run_mpi(1, "tests.coupling.scenes:disk_on_floor", n=n, rho_s=500.0, end=0.06, rigid=body == "rigid")
    t, v = r["t"], r["v"]
    early = t <= 0.008 + 1e-12
    a0 = np.polyfit(t[early], v[early], 1)[0]
    R_eq, gap = _gap(r)
    Ca = scenes.cylinder_near_wall_added_mass(R_eq, gap) + (scenes.confined_added_mass(0.025, 0.2) - 1.0)
    m, A = float(r["m"]), float(r["area"])
    theory = (RHO_W * A - m) * G / (m + Ca * RHO_W * A)
    far = (RHO_W * A - m) * G / (m + RHO_W * A)
    rise = float(r["y_bottom"][-1] - r["y_bottom"][0])
    print(f"{body} disk on the floor, {R_eq / float(r['dx']):.1f} cells per radius: gap {gap / R_eq:.4f} R, C_a {Ca:.3f}; "
          f"a0 = {a0:.4f} m/s², theory {theory:.4f} ({100 * (a0 / theory - 1):+.1f} %), far from walls {far:.4f}; "
          f"risen {rise * 1e3:.2f} mm by {t[-1]:.3f} s (½ a0 t² = {0.5 * theory * t[-1] ** 2 * 1e3:.2f} mm)")
    assert abs(a0 / theory - 1.0) < 0.10
    assert rise > 0.9 * 0.5 * theory * t[-1] ** 2


@pytest.mark.mpi
@pytest.mark.slow
@pytest.mark.parametrize("body, n, bound", [("bonded", 160, 0.02), ("bonded", 320, 0.015), ("rigid", 160, 0.025),
                                           ("rigid", 320, 0.015)])
def test_heavy_disk_resting_on_the_floor_feels_its_buoyancy(n, bound, body):
    """ρ_s = 2000, R = 25 mm resting on the floor of a 0.4 m box of water (10 / 20 cells across
    the radius): the fluid force on it, averaged over the last 40 % of the run once the disk
    has settled on its contact springs, against ρ_w g A (A the particles' area).  Measured
    +1.75 % / +1.14 % (+2.3 / +1.5 % with the divergence source from the velocity without the
    previous pressure; +8.0 % at 10 cells with the free-fall start-up pressure).  What is left is first order in Δx/R:
    on the faces at the body's edge the solid takes the share of the pressure force its *mass*
    has (what keeps both parts of a face moving together), where at rest it should be the share
    its volume has; a 1 % buoyancy needs about 30 cells per radius.  Bounds 2 % and 1.5 %.
    The rigid disk: +2.23 / +1.14 % (bounds 2.5 / 1.5 %)."""
    r = run_mpi(1, "tests.coupling.scenes:disk_on_floor", n=n, rho_s=2000.0, end=0.2 if n <= 160 else 0.1,
                rigid=body == "rigid")
    t, F = r["t"], r["F_y"]
    late = t > 0.6 * t[-1]
    B = RHO_W * G * float(r["area"])
    ratio = float(F[late].mean() / B)
    print(f"resting {body} disk, n = {n}: fluid force {ratio:.4f} of its buoyancy over t > {0.6 * t[-1]:.3f} s "
          f"(min {F[late].min() / B:.4f}, max {F[late].max() / B:.4f}); at t = 0 {F[0] / B:.4f}")
    assert abs(ratio - 1.0) < bound
