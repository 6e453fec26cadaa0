"""Paper §3.2, the concave body and a group of grains falling into its hollow:
``cases/body_and_particles.py`` at its default resolution (60 × 44 cells, 312 bonded disks,
30 grains of d = 0.6 mm) to 1.5 s on 1 and on 2 ranks, through its command line.  70 s for the two
on the 2-core machine with another simulation running (2026-12-24).

What the run shows, and what of it does not depend on the rank count: the grains' impact
breaks the body (50 pore springs, the last at 0.0689 s on both rank counts), into 3 pieces of
3 disks or more; the heavy grains (ρ_p = 1500) splash about 4 mm above the surface at 0.17 s
and sink to the floor (all 30 at the end).  Where the body's pieces end does depend on it:
they have the water's density (ρ_s = 1000, the paper's) and drift with the sloshing water
(the tank's symmetric mode, period about 0.2 s, amplitude 2 mm), which amplifies round-off
about a hundredfold every 50 ms after the breakage.  The test prints that growth (the body's
centroid on the two rank counts at the common output times).  Measured: 4e-14 m apart at
0.05 s, 3e-11 m at 0.1 s, 4.5e-7 m at 0.15 s, 1.1e-5 m at 0.2 s, 1.2 mm at 1.5 s (with the
bonded body's divergence source taken from the particles' velocity without the previous
pressure the runs parted later: 1e-11 m at 0.1 s, 5e-7 m at 0.2 s, 6.4 mm at 1.5 s).  Where
the pieces end differs: on 1 rank none afloat and three suspended, on 2 ranks two afloat and
one suspended, none on the floor on either (earlier code ended with one piece on the floor on
2 ranks and none on 1; with the pressure tolerance 1e-10 instead of 1e-8 the 103-disk piece
ended on the floor on 1 rank).  So the counts afloat / suspended / on the floor are printed,
not compared between rank counts; asserted on each is what the density says: not every piece
sinks to the floor.

The agreement asserted between the rank counts: the broken springs and the pieces exactly
(the breakage ends at 0.069 s, when the runs agree to 1e-13 m, far below any spring's margin
to β), the grains on the floor exactly, the body's centroid at 0.1 s within the pressure
solve's tolerance accumulated over the steps (rtol N times the body's displacement by then:
measured 3.3e-11 m against 8.2e-9 m), and the splash (its peak at 0.175 s, when the runs
have parted) within what the runs' own separation allows (the grains' top apart on the two
rank counts by the output time after the peak, 4.4e-5 m at 0.2 s, plus the sampling of the
peak: measured 2.5e-5 m against 5.7e-5 m).
"""
import math

import numpy as np
import pytest

from cipedem.fluid.pressure import PressureSettings
from tests.cases.helpers import results, run_case, sensors

CELLS, W = 60, 0.04
DX = W / CELLS
RTOL = PressureSettings().rtol      # the pressure solve's relative tolerance (the scene's default, 1e-8)
KEYS = ("bonds_broken", "body_pieces", "pieces_afloat", "pieces_suspended", "pieces_on_bottom", "pieces_lowest_gap",
        "grains", "grains_on_floor", "grains_splash_above_surface", "peak_strain", "drift_max", "substeps_mean")


def _common_times(a, b):
    """Indices of the samples of two sensor tables taken at the same simulated time (the
    output times, where both runs land exactly)."""
    ta, tb = np.round(a["t"], 12), np.round(b["t"], 12)
    common = np.intersect1d(ta, tb)
    return common, np.searchsorted(ta, common), np.searchsorted(tb, common)


@pytest.mark.slow
@pytest.mark.mpi
def test_s3_2_body_breaks_grains_splash_and_sink_on_1_and_2_ranks(tmp_path):
    r, s = {}, {}
    for n in (1, 2):
        out = tmp_path / f"ranks{n}"
        run_case(n, "body_and_particles", out)
        r[n], s[n] = results(out, "body_and_particles"), sensors(out, "body_and_particles")
        print(f"s3_2, {n} rank(s): " + ", ".join(f"{k} {r[n][k]}" for k in KEYS))

    for n, res in r.items():
        for k, v in res.items():
            if isinstance(v, float):
                assert math.isfinite(v), f"{n} ranks: {k} = {v}"
        assert abs(res["drift_max"]) < 0.005, f"{n} ranks: drift {res['drift_max']:.3e}"
        assert res["stages"] == "fluid + edem + coupling"
        assert res["bonds_broken"] >= 45                          # the grains' impact breaks it
        assert res["body_pieces"] >= 2                            # into several pieces
        assert res["grains_splash_above_surface"] > 0.003         # the grains splash above the surface
        assert res["grains_on_floor"] >= 27                       # the heavy grains sink to the floor
        assert res["pieces_suspended"] + res["pieces_afloat"] >= 1   # the body's pieces do not all sink

    # what the rank count does not change
    for k in ("bonds_broken", "body_pieces", "grains", "grains_on_floor"):
        assert r[1][k] == r[2][k], f"{k}: {r[1][k]} on 1 rank, {r[2][k]} on 2"

    # what it does: the pieces' drift amplifies round-off (printed; the counts above are not compared)
    a, b = s[1]["body"], s[2]["body"]
    common, ia, ib = _common_times(a, b)
    apart = np.hypot(a["x"][ia] - b["x"][ib], a["y"][ia] - b["y"][ib])
    at = {t: apart[np.argmin(np.abs(common - t))] for t in (0.05, 0.1, 0.15, 0.2, 0.5, 1.0, 1.5)}
    print("s3_2: the body's centroid on 1 and 2 ranks apart by " +
          ", ".join(f"{v:.1e} m at {t} s" for t, v in at.items()))
    broke = [float(tab["t"][np.nonzero(np.diff(tab["broken"]))[0][-1] + 1]) for tab in (s[1]["bonds"], s[2]["bonds"])]
    print(f"s3_2: the last spring breaks at {broke[0]:.6f} s (1 rank) and {broke[1]:.6f} s (2 ranks)")
    assert abs(broke[0] - broke[1]) < 1e-6    # at the same step (a step is about 2 ms)

    # the runs agree through the breakage: each step's pressure solve stops within its relative
    # tolerance RTOL, which the two rank counts (the multigrid's SSOR per rank) reach by different
    # iterates, so a force, and the body's displacement since the start, can differ by RTOL a
    # step, added up at most linearly: RTOL x steps x the displacement by then.  250 times the
    # measured, above the 3-100 aimed at: the solves stop below their tolerance, and their
    # errors partly cancel from step to step (but a square-root law, RTOL x sqrt(steps), is no
    # bound: the still tank's velocities on 1 and 2 ranks differ by more than it, test_ranks.py)
    k1 = int(np.argmin(np.abs(common - 0.1)))
    steps = int(a["step"][ia[k1]])
    moved = float(np.hypot(a["x"][ia[k1]] - a["x"][0], a["y"][ia[k1]] - a["y"][0]))
    bound = RTOL * steps * moved
    print(f"s3_2: centroid apart at 0.1 s {at[0.1]:.2e} m, bound RTOL x {steps} steps x {moved:.2e} m = "
          f"{bound:.2e} m (bound / measured {bound / at[0.1]:.0f})")
    assert at[0.1] < bound

    # the splash (the grains' highest centre after they reach the water, at about 0.17 s) comes
    # after the breakage, when the runs part: the largest of two curves differs by at most
    # their largest distance up to the peak, here the grains' top's on the two rank counts at the
    # first output time after it (the distance grows monotonically, a hundredfold in 50 ms),
    # plus what sampling the peak at different steps can miss, g dt^2 / 8 on each (dt the
    # longer step next to the peak); a bound, not an estimate, so only about twice the measured
    g, h = s[1]["grains"], s[2]["grains"]
    wet = int(np.nonzero(g["y_bottom"] < s[1]["level"]["eta_0"][0])[0][0])     # the grains reach the water
    k = wet + int(np.argmax(g["y_top"][wet:]))
    peak, dt = float(g["t"][k]), float(np.diff(g["t"][k - 1:k + 2]).max())
    tg, ig, ih = _common_times(g, h)
    after = int(np.searchsorted(tg, peak))
    top_apart = float(np.abs(g["y_top"][ig[:after + 1]] - h["y_top"][ih[:after + 1]]).max())
    bound = top_apart + 2 * 9.81 * dt ** 2 / 8
    d_splash = abs(r[1]["grains_splash_above_surface"] - r[2]["grains_splash_above_surface"])
    print(f"s3_2: splash (peak at {peak:.3f} s) differs by {d_splash:.2e} m between 1 and 2 ranks; bound: the "
          f"grains' top apart by {top_apart:.2e} m up to {tg[min(after, len(tg) - 1)]:.2f} s + g dt^2/4 "
          f"(dt {dt:.1e} s) = {bound:.2e} m (bound / measured {bound / d_splash:.1f}; a cell {DX:.1e} m)")
    assert d_splash < bound
