"""Paper §3.1, the concave (U-shaped) elastic body dropped onto still water:
``cases/concave_body.py`` at its default resolution (60 × 44 cells, Δx = 0.67 mm, 312 disks of
d = Δx/2) to its default end time 1.5 s on 1 and on 2 ranks (one run of each per session),
through its command line; the same behaviours asserted on each from its results JSON.  About
70 s per variant and rank count on a quiet 2-core machine.

Measured with the free slip, the default exchange (2026-12-24, 1 and 2 ranks alike to the
printed digits, 10-14 s each):

    a (ρ_s = 750)   top clearance over the water, min over the run +0.084 mm (never
                    submerged), peak bond strain 0.227 (at impact), final speed 2.76 mm/s,
                    the hollow dry (liquid fraction 5.5e-5), drift +0.007 %, N_d 32.4
    b (ρ_s = 1250)  submerged (clearance -11.2 mm), liquid fraction in the hollow 1.00000,
                    bottom particles' edge 5.6e-6 m below the floor line (resting on it),
                    peak strain 0.446 (on landing on the floor), final speed 2.0 mm/s, drift
                    +0.007 %, N_d 20.5

With the direct forcing (``--exchange direct``): a +0.115 mm, strain 0.228, 2.48 mm/s, hollow
2.8e-5; b -11.305 mm, hollow 0.99993, strain 0.348, 1.59 mm/s.

The 1-vs-2-rank comparison and the exact restart of the scene (variant a, 40 cells, 40
steps) are in tests/cases (registry entry ``concave_body-a``).
"""
import math

import pytest

from tests.scenes.runs import RANK_IDS, RANKS, scene_run


def scene(variant, ranks, tmp_path_factory):
    return scene_run(tmp_path_factory, "concave_body", variant, ranks)[0]


def common(r):
    """Every scene: finite results, the liquid volume within 0.5 %, the stages that ran."""
    for k, v in r.items():
        if isinstance(v, float):
            assert math.isfinite(v), f"{k} = {v}"
    assert abs(r["drift_max"]) < 0.005, f"drift {r['drift_max']:.3e}"
    assert r["stages"] == "fluid + edem + coupling" and r["substeps_mean"] > 1


@pytest.mark.slow
@pytest.mark.mpi
@pytest.mark.parametrize("ranks", RANKS, ids=RANK_IDS)
def test_s3_1a_floats_without_submerging(ranks, tmp_path_factory):
    r = scene("a", ranks, tmp_path_factory)
    print(f"s3_1a, {ranks} rank(s): top clearance min {r['top_clearance_min'] * 1e3:+.3f} mm, "
          f"peak strain {r['peak_strain']:.3f}, final speed {r['speed_end'] * 1e3:.2f} mm/s, hollow liquid {r['concavity_liquid_end']:.2e}, "
          f"drift {100 * r['drift_max']:+.3f} %, N_d {r['substeps_mean']:.1f}")
    common(r)
    assert not r["submerged"] and r["top_clearance_min"] > 0.0     # its top never under the water
    assert r["peak_strain"] < 0.25                                 # measured 0.224 at impact
    assert r["speed_end"] < 0.004                                  # at rest: measured 2.2 mm/s
    assert r["concavity_liquid_end"] < 0.01                        # no water got into the hollow
    assert r["bottom_above_floor"] > 0.01                          # afloat: 12.4 mm above the floor


@pytest.mark.slow
@pytest.mark.mpi
@pytest.mark.parametrize("ranks", RANKS, ids=RANK_IDS)
def test_s3_1b_submerges_fills_and_reaches_the_bottom(ranks, tmp_path_factory):
    r = scene("b", ranks, tmp_path_factory)
    print(f"s3_1b, {ranks} rank(s): top clearance min {r['top_clearance_min'] * 1e3:+.3f} mm, hollow liquid "
          f"{r['concavity_liquid_end']:.5f}, bottom above floor {r['bottom_above_floor'] * 1e3:+.4f} mm, "
          f"peak strain {r['peak_strain']:.3f}, final speed {r['speed_end'] * 1e3:.2f} mm/s, "
          f"drift {100 * r['drift_max']:+.3f} %, N_d {r['substeps_mean']:.1f}")
    common(r)
    assert r["submerged"] and r["top_clearance_min"] < -0.005       # well under: measured -11.4 mm
    assert r["concavity_liquid_end"] > 0.99                        # the hollow filled: 0.99992
    assert abs(r["bottom_above_floor"]) < 5e-5                     # on the floor: -1.0e-5 m
    assert r["speed_end"] < 0.004                                  # at rest on the bottom
