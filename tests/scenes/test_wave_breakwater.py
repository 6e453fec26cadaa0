"""A solitary wave against a blockwork breakwater (issue #27, the scene beyond the paper):
``cases/wave_breakwater.py`` through its command line, at its default grid (400 × 44 cells,
2,240 disks), the same behaviours asserted on 1 and on 2 ranks (one run of each per session).

Measured (2026-12-25, the default free slip; 1 and 2 ranks alike to the printed digits but for
the second course's end, -33.4 / -32.4 mm, and the lee basin's end level):

    A/h = 0.4  the courses settled at rest until the crest is 4 h from the face (0.29 mm, the
               wave's long front); the first pore spring breaks at 0.695 s (the crest reaches
               the face at 0.683 s); the peak horizontal force 67.6 N/m at 0.764 s; the run-up
               on the face 70.8 mm over a crest 50.2 mm above the still water; the lee basin
               rises 32.6 mm; the upper three courses tip over towards the lee and fall
               (slides 66.6 / 119.4 / 273.8 mm, drops 41.7 / 70.0 / 117.1 mm), the second
               course is pulled 33 mm seawards by the backwash; 140 springs broken; the
               reflected crest 22.3 mm against the incident 39.7 mm
    A/h = 0.2  the breakwater stands (the courses move 0.4 mm at most, no spring breaks), the
               wave climbs the face 41.5 mm (Su & Mirie's 42.6 mm on a rigid wall) without
               overtopping it (lee basin +1.4 mm), the reflected crest 18.6 mm against 19.7 mm;
               its peak force 39.3 N/m against 42.4 N/m on the flume's rigid end wall at the
               same grid (``cases/solitary_wave.py --amplitude 0.2 --cells 20 --vertical 1``,
               the pressure on the wall less the still water's)

The 1 and 2 rank comparison of a brief run is the registry's entry ``wave_breakwater``
(tests/cases/registry.py; tests/cases/test_ranks.py).
"""
import math

import pytest

from tests.cases.helpers import results, run_case
from tests.scenes.runs import RANK_IDS, RANKS, scene_run

SCRIPT = "wave_breakwater"
H, WIDTH = 0.1, 0.08          # the case's depth and the breakwater's width (m)


def scene(ranks, factory, *args):
    return scene_run(factory, SCRIPT, None, ranks, *args)[0]


def common(res):
    """What every run must show: finite results where defined, the volume kept, at rest before the wave."""
    for k, v in res.items():
        if isinstance(v, float):
            assert math.isfinite(v) or k == "first_break_time", f"{k} = {v}"
    assert abs(res["drift_max"]) < 2e-4, res["drift_max"]
    # settled on each other, the courses wait for the wave: under a fifth of a disk (d = 2.5 mm)
    assert res["motion_before_wave"] < 5e-4, res["motion_before_wave"]


@pytest.mark.slow
@pytest.mark.mpi
@pytest.mark.parametrize("ranks", RANKS, ids=RANK_IDS)
def test_solitary_wave_overtops_and_breaks_the_breakwater(ranks, tmp_path_factory):
    """A/h = 0.4: the wave climbs the face past the crest, overtops into the lee basin, and
    tips the upper courses over towards the lee, where they fall; springs break only once the
    wave is at the face; the force peaks after the crest arrives; the breakwater, broken and
    overtopped, reflects under 0.7 of the incident crest's height (measured 0.56)."""
    res = scene(ranks, tmp_path_factory)
    print(f"wave_breakwater A/h = 0.4, {ranks} rank(s):", {k: res[k] for k in (
        "force_peak", "force_peak_time", "arrival_time", "runup_max", "crest_height", "lee_rise", "course_slide",
        "course_drop", "courses_fallen", "bonds_broken", "first_break_time", "incident_crest", "reflected_crest",
        "motion_before_wave", "drift_max", "substeps_mean")})
    common(res)
    A, t_arrival, c = res["amplitude"] * H, res["arrival_time"], res["wave_speed"]
    assert res["runup_max"] > res["crest_height"]                       # 70.8 mm over a 50.2 mm crest
    assert res["lee_rise"] > 0.5 * A                                    # 32.6 mm: it overtops
    slide = [float(s) * 1e-3 for s in res["course_slide"].split()]
    drop = [float(s) * 1e-3 for s in res["course_drop"].split()]
    assert slide[0] == 0.0 and drop[0] == 0.0                           # the foundation, clamped
    # it fails from the top: the upper three courses go over towards the lee and fall off, the
    # higher the further (66.6 / 119.4 / 273.8 mm)
    assert 0.5 * WIDTH < slide[2] < slide[3] < slide[4]
    assert res["courses_fallen"] == 3 and all(dr > 0.5 * 0.03 for dr in drop[2:])
    # the springs break under the wave's impact: none before the crest is 2 h from the face
    assert res["bonds_broken"] > 0 and res["first_break_time"] > t_arrival - 2.0 * H / c
    # the force peaks as the wave stands on the face: after the crest arrives, within 0.2 s
    assert t_arrival < res["force_peak_time"] < t_arrival + 0.2
    # broken and overtopped, it reflects less than a rigid wall would (0.56 of the incident)
    assert res["reflected_crest"] < 0.7 * res["incident_crest"]


@pytest.mark.slow
@pytest.mark.mpi
def test_breakwater_stands_in_a_smaller_wave_as_a_wall(tmp_path_factory):
    """A/h = 0.2 (1 rank): the breakwater stands (no course moves a tenth of its width, no
    spring breaks), the wave climbs its face within 5 % of Su & Mirie's run-up on a rigid
    wall and does not overtop it, it reflects the wave nearly whole (0.94), and its peak
    horizontal force is within 10 % of the flume's rigid end wall's at the same grid
    (measured -7.2 %: the breakwater is 8 cm of elastic blocks with water behind it)."""
    res = scene(1, tmp_path_factory, "--amplitude", "0.2")
    wall_out = tmp_path_factory.mktemp("solitary_rigid_wall")
    run_case(1, "solitary_wave", wall_out, "--amplitude", "0.2", "--cells", "20", "--vertical", "1",
             "--output-interval", "100")
    wall = results(wall_out, "solitary_wave")
    print(f"wave_breakwater A/h = 0.2: force peak {res['force_peak']:.2f} N/m, rigid wall {wall['wall_force_peak']:.2f} "
          f"N/m ({100 * (res['force_peak'] / wall['wall_force_peak'] - 1):+.1f} %); run-up on the face "
          f"{1e3 * res['runup_face']:.2f} mm, Su & Mirie {1e3 * res['runup_rigid_wall']:.2f} mm "
          f"({100 * (res['runup_face'] / res['runup_rigid_wall'] - 1):+.1f} %), on the rigid wall "
          f"{1e3 * wall['runup']:.2f} mm; slides {res['course_slide']} mm; lee basin {1e3 * res['lee_rise']:.2f} mm; "
          f"reflected / incident crest {res['reflected_crest'] / res['incident_crest']:.3f}")
    common(res)
    assert res["courses_moved"] == 0 and res["bonds_broken"] == 0
    assert abs(res["runup_face"] / res["runup_rigid_wall"] - 1.0) < 0.05
    assert res["runup_max"] < res["crest_height"] and res["lee_rise"] < 0.1 * res["amplitude"] * H
    assert res["reflected_crest"] > 0.9 * res["incident_crest"]
    assert abs(res["force_peak"] / wall["wall_force_peak"] - 1.0) < 0.10
