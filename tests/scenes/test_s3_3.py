"""Paper §3.3, the dam break against an elastic wall: ``cases/dam_break_elastic_wall.py``
run through its command line on 1 and on 2 ranks (one run of each per session), the same
behaviours asserted on each from its results JSON and sensors.

The scene tests run the case on a coarser grid than its default (``--cells 120``, Δx = 0.5 mm,
d = 0.25 mm, 888 disks, instead of 160) to its default end time 0.3 s: measured 115 s (a) and
145 s (b) on 2 ranks with other jobs on the 2 cores (about 30 s each on 1 idle core; 17 s
each on 1 rank and 42-45 s on 2 with another suite running, 2026-12-24; 16-21 s each on a
quiet machine with the free slip).
Measured at 120 cells with the free slip, the default exchange (2026-12-24; 1 and 2 ranks alike
to the printed digits but for 3.3a's overtopping volume, 2.621 / 2.622 mm²; thresholds are set
near these; docs/scenes.md has both resolutions):

    a (clamped)  bow peak 1.52 mm (of an 8 mm wall) at 0.104 s; run-up 14.25 mm (column 9 mm,
                 wall 8 mm); the jet passes the crest at 0.063 s; lee side up to then 2.7e-30 m²;
                 overtopping volume 2.6e-6 m² (2.4 % of the column); drift 6e-6; strain 0.33
    b (free)     the base slides 0.58 mm in the first 20 ms after the water reaches the wall
                 and 27.6 mm by 0.3 s; run-up 12.75 mm; no water behind it; bow 0.60 mm;
                 strain 0.18
    (with the direct forcing, ``--exchange direct``: a 1.56 mm at 0.101 s, run-up 14.25 mm,
    crest 0.063 s, 3.0e-6 m², strain 0.32; b 0.58 mm and 27.7 mm, run-up 12.25 mm, a trace
    behind it late, 4.9e-9 m² at 0.27 s, bow 0.54 mm, strain 0.17)
The 1 and 2 rank comparison (both variants, ``--cells 48 --max-steps 100``: the surge reaches
the wall at step 26, t = 0.038 s, and step 100 is at 0.15 s, past the run-up) is the
registry's entry ``dam_break_elastic_wall-a/b`` (tests/cases/registry.py; tests/cases/test_ranks.py).
"""
import math

import numpy as np
import pytest

from tests.scenes.runs import RANK_IDS, RANKS, scene_run

SCRIPT = "dam_break_elastic_wall"
SCENE = ("--cells", "120")


def scene(variant, ranks, tmp_path_factory):
    """The coarse scene run of a variant on ``ranks`` ranks (once per session): results and sensors."""
    return scene_run(tmp_path_factory, SCRIPT, variant, ranks, *SCENE, read_sensors=True)


def common(res):
    """What every scene must show: finite results, the volume kept, no bond broken."""
    for k, v in res.items():
        if isinstance(v, float):
            assert math.isfinite(v) or k in ("overtopping_time", "jet_over_crest_time"), f"{k} = {v}"
    assert abs(res["drift_max"]) < 0.005, res["drift_max"]
    assert res["peak_strain"] < 1.0, res["peak_strain"]          # beta = 2: no pore spring breaks
    assert res["substeps_mean"] >= 1 and res["stages"] == "fluid + edem + coupling"


@pytest.mark.slow
@pytest.mark.mpi
@pytest.mark.parametrize("ranks", RANKS, ids=RANK_IDS)
def test_s3_3a_wall_bows_runs_up_overtops_and_holds_water(ranks, tmp_path_factory):
    res, sens = scene("a", ranks, tmp_path_factory)
    print(f"s3_3a, {ranks} rank(s):", {k: res[k] for k in ("bow_peak", "bow_peak_time", "runup_max",
                                                            "jet_over_crest_time", "overtopping_time",
                                                            "lee_volume_before_jet_over_crest",
                                                            "overtopping_volume", "drift_max",
                                                            "peak_strain", "substeps_mean")})
    common(res)
    assert res["base_slide_max"] == 0.0                             # clamped
    assert res["bow_peak"] > 0.1 * res["wall_height"]                # bows downstream (1.6 mm of 8)
    assert res["runup_max"] > 1.3 * res["column_height"]            # 13.25 mm on a 9 mm column
    assert res["runup_max"] > res["wall_height"]
    assert res["overtopped"] and res["overtopping_volume"] > 0.01 * res["column_volume"]   # 2.6 %
    # overtopping is water landing behind the wall, after the jet has passed the crest
    assert res["jet_over_crest_time"] < res["overtopping_time"]
    assert res["units"]["overtopping_volume"] == "m²" and res["units"]["overtopping_time"] == "s"
    # nothing passes through the wall: the lee side is dry until the jet passes the crest
    assert res["lee_volume_before_jet_over_crest"] <= res["zero_volume"]
    tip = sens["tip"]
    assert np.all(np.isfinite(tip["x"])) and len(tip["x"]) > 100   # the tip's curve is recorded


@pytest.mark.slow
@pytest.mark.mpi
@pytest.mark.parametrize("ranks", RANKS, ids=RANK_IDS)
def test_s3_3b_wall_slides_with_lower_runup_and_different_overtopping(ranks, tmp_path_factory):
    res, sens = scene("b", ranks, tmp_path_factory)
    res_a, _ = scene("a", ranks, tmp_path_factory)
    run_up, base = sens["runup"], sens["base"]
    t_hit = float(run_up["t"][np.argmax(np.isfinite(run_up["y_top"]))])     # the surge reaches the wall
    slide = base["x"] - base["x"][0]
    early = float(np.interp(t_hit + 0.02, base["t"], slide))
    print(f"s3_3b, {ranks} rank(s): impact {t_hit:.4f} s, slide 20 ms later {early:.3e} m,"
          f" at the end {res['base_slide_end']:.3e} m;"
          f" run-up {res['runup_max']:.4e} (a: {res_a['runup_max']:.4e}) m; overtopping {res['overtopping_volume']:.3e}"
          f" (a: {res_a['overtopping_volume']:.3e}) m^2; bow {res['bow_peak']:.3e} m; strain {res['peak_strain']:.3f}")
    common(res)
    assert np.all(np.abs(slide[base["t"] < t_hit - 0.005]) < 1e-5)      # at rest until the water arrives
    assert early > 3e-4                                                  # slides from the start
    assert res["base_slide_end"] > 0.5 * res["wall_height"]
    assert res["runup_max"] < res_a["runup_max"] - 2 * 0.5e-3           # lower run-up (by > 2 cells)
    assert abs(res["overtopping_volume"] - res_a["overtopping_volume"]) > 0.5 * res_a["overtopping_volume"]
    # the free wall is overtopped far less than the supported one: late, if at all, by a slosh
    # that reaches its crest (run-up 7.25 mm on a 7.61 mm crest at 0.235 s).  Whether a trace of
    # it passes is a threshold event, at 120 cells: 1.3e-10 m² (0.05 of zero_volume) with the
    # former sub-step (half Gershgorin's estimate, 2.95e-5 s), 2.7e-9 m² with 2.97e-5 s, 4.9e-9 m²
    # (0.02 of a cell) with the default 6.5e-5 s; 1.7e-7 m² at 160 cells (docs/scenes.md)
    assert res["overtopping_volume"] < 0.1 * res_a["overtopping_volume"]
    # and later than the supported wall (b 0.269 s, a 0.13 s at 120 cells), if at all
    assert math.isnan(res["overtopping_time"]) or res["overtopping_time"] > res_a["overtopping_time"]
    assert abs(res["bow_peak"]) > 0.05 * res["wall_height"]              # it bows too
