"""Scene 3.4 of the paper: a uniform flow against an upright elastic wall,
``cases/flow_upright_wall.py`` run through its command line.

The scene tests run the case on coarser grids than its default 180 cells, on 1 and on 2 ranks
(one run of each per session, the same assertions on each): 3.4a on
150 cells (Δx = 0.8 mm, 860 disks) to t = 0.6 s (the breaker is 1 column wide on 120 cells,
7 on 150, 12 on 180), 3.4b on 120 cells (Δx = 1 mm, 560 disks) to its full 1.5 s; they assert
what the paper describes, with bounds near the values measured on those grids (MEASURED
below, printed by each test; about 30 s and 25 s on 1 rank, 63 s and 45 s on 2 with another
suite running, 2026-12-24):

- 3.4a (clamped): the wall's top moves downstream and the wall tilts; the free surface
  behind it overturns (a column with liquid above gas above liquid, above the solid) soon
  after the start and within a few centimetres of the wall; it holds (peak strain below the
  pore springs' β - 1 = 1: no spring broke).
- 3.4b (free): the wall's lowest point rises off the bottom, it is carried downstream and
  leaves through the outflow (all its disks removed and counted); the surface never
  overturns and its range at the gauges behind the wall stays a fraction of 3.4a's.
- both: the liquid volume drift (the in/outflow counted) under 0.5 %, no NaN, EDEM
  sub-stepping inside the fluid step, the coupled stages.

The 1 and 2 rank comparison (30 steps of each at 120 cells, the measured numbers and the
last record's fields; coupled runs agree to round-off for a few steps, then a threshold of
the liquid bookkeeping amplifies it) is the registry's entry ``flow_upright_wall-a/b``
(tests/cases/registry.py, with the bounds' derivation; tests/cases/test_ranks.py).
"""
import math

import pytest

from tests.scenes.runs import RANK_IDS, RANKS, scene_run

CELLS = {"a": 150, "b": 120}
#: measured on CELLS, 1 rank (a: to 0.6 s; b: to 1.5 s); lengths in m, times in s; with the free
#: slip, the default exchange (2026-12-24; 2 ranks: the same to the printed digits, but b's surface
#: range 0.887 mm): a tip 7.225 mm, tilt 29.16 deg, first overturning 0.2074 s at 60.4 mm, range
#: 5.575 mm; b lift 4.83 mm, carried 67.8 mm, leaves at 1.03 s, range 0.892 mm, tilt 73.8 deg.
#: With the direct forcing (``--exchange direct``, 2 ranks): a tip 7.73 mm, tilt 31.62 deg,
#: overturning 0.2025 s, range 4.73 mm; b lift 7.12 mm, carried 68.1 mm, leaves at 1.02 s, range
#: 0.637 mm.  3.4b with the start-up pressure of the displaced fluid and the wall settled: the
#: earlier start (the mixture's own balance) pushed the wall sideways with 10.5 N/m, nine times
#: its weight, at the first step, and it lifted off 6.26 mm, left at 0.946 s
MEASURED = {"a": {"tip": 0.007225, "tilt": 29.16, "t_over": 0.2074, "range": 0.005575},
            "b": {"lift": 0.004834, "carried": 0.06779, "t_leave": 1.03, "range": 0.000892}}


def _common(r):
    assert r["completed"] and r["finite"], r
    assert abs(r["drift_max"]) < 0.005, f"liquid volume drift {r['drift_max']:.3e}"
    assert r["substeps_mean"] > 1 and r["substeps_max"] >= r["substeps_mean"]
    assert r["stages"] == "fluid + edem + coupling", r["stages"]


def _print(tag, r, keys):
    print(f"{tag}: " + ", ".join(f"{k} {r[k]:.4g}" if isinstance(r[k], float) else f"{k} {r[k]}" for k in keys))


@pytest.mark.slow
@pytest.mark.mpi
@pytest.mark.parametrize("ranks", RANKS, ids=RANK_IDS)
def test_s3_4a_wall_deflects_tilts_and_the_surface_plunges(ranks, tmp_path_factory):
    r, _ = scene_run(tmp_path_factory, "flow_upright_wall", "a", ranks, "--cells", CELLS["a"], "--end-time", 0.6)
    _print(f"3.4a, {ranks} rank(s)", r, ("tip_displacement_max", "tilt_max_deg", "overturned_columns_max", "overturning_first_t",
                       "overturning_first_x", "surface_range", "peak_strain", "drift_max", "substeps_mean",
                       "lift_off_max", "particles_removed"))
    _common(r)
    m = MEASURED["a"]
    assert r["tip_displacement_max"] > 0.8 * m["tip"], "the wall's top does not move downstream"
    assert r["tilt_max_deg"] > 0.8 * m["tilt"], "the wall does not tilt"
    assert r["overturned_columns_max"] >= 2, "the surface never overturns"
    assert 0.5 * m["t_over"] < r["overturning_first_t"] < 1.5 * m["t_over"]
    assert 0.048 < r["overturning_first_x"] < 0.08, "the overturning is not just behind the wall"
    assert r["surface_range"] > 0.8 * m["range"]
    assert r["peak_strain"] < 1.0, "a pore spring broke (beta = 2)"
    assert r["lift_off_max"] == 0.0 and r["particles_removed"] == 0


@pytest.mark.slow
@pytest.mark.mpi
@pytest.mark.parametrize("ranks", RANKS, ids=RANK_IDS)
def test_s3_4b_wall_lifts_off_is_carried_away_and_the_surface_only_undulates(ranks, tmp_path_factory):
    r, _ = scene_run(tmp_path_factory, "flow_upright_wall", "b", ranks, "--cells", CELLS["b"])
    _print(f"3.4b, {ranks} rank(s)", r, ("lift_off_max", "centroid_carried", "wall_leaves_t", "particles_removed", "particles",
                       "overturned_columns_max", "surface_range", "tilt_max_deg", "peak_strain", "drift_max",
                       "substeps_mean"))
    _common(r)
    m = MEASURED["b"]
    assert r["lift_off_max"] > 0.5 * m["lift"], "the wall does not lift off the bottom"
    assert r["centroid_carried"] > 0.8 * m["carried"], "the wall is not carried downstream"
    assert r["particles_removed"] == r["particles"], "the wall did not leave through the outflow"
    assert math.isfinite(r["wall_leaves_t"]) and abs(r["wall_leaves_t"] / m["t_leave"] - 1) < 0.2
    assert r["overturned_columns_max"] == 0, "the surface overturned"
    assert r["surface_range"] < 1.5 * m["range"], "more than an undulation"
    assert r["surface_range"] < 0.5 * MEASURED["a"]["range"]
