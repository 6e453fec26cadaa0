"""Dam break against Martin & Moyce (1952), n² = 2 (DESIGN.md §5), run through
``cases/dam_break.py``'s command line to t = 0.3 s (T = t √(2g/a) = 3.48, past the last
Table 2 point inside the tank) and read back from its results JSON, its gauges (HDF5
``/sensors``) and its diagnostics lines (``--log-every 1``).

Surge front Z = x/a vs T: relative RMS of (Z_sim - Z)/Z over the 14 Table 2 points inside
the tank, with the gate-opening shift ΔT = 0.175 (Z_exp(T) vs Z_sim(T - ΔT)) and without;
residual column height H = η/(2a) vs Table 6; liquid-volume drift (its largest value over
the run).  Measured on 80² (commit 91f109d, bounded CIP for the velocities):

    interface  front ΔT=0.175  front no shift  height  max |drift|  steps
    THINC      3.170 %         10.79 %         1.692 %  1.195e-4     197
    level set  3.631 %          8.70 %         1.858 %  4.1e-14      211

THINC's drift is the clip of C to [0, 1] (spray); the level set's global shift keeps its
volume to round-off.  Grid convergence of the THINC front Z(T) on 40², 80², 160²: RMS of
successive differences over T ≤ 3.3 0.04827 and 0.02562, observed order 0.914 (first
order: a VOF interface meeting a wall).
"""
import numpy as np
import pytest

from cipedem.validation import martin_moyce
from tests.cases.helpers import diagnostics_lines, results, run_case, sensors

T_END = 0.3
A = 0.146

#: measured on 80²: front RMS with and without the shift, height RMS, max |drift|, steps
MEASURED = {"thinc": (0.031698, 0.107939, 0.016917, 1.195e-4, 197),
            "levelset": (0.036309, 0.087004, 0.018577, 4.1e-14, 211)}


def dam_break(out, cells, interface="thinc"):
    """Run the case to T_END; returns (results JSON, front gauge, max |drift| over the steps)."""
    proc = run_case(1, "dam_break", out, "--cells", cells, "--end-time", T_END, "--log-every", 1,
                    "--interface", interface)
    drift = max(abs(float(r["drift"])) for r in diagnostics_lines(proc.stderr))
    return results(out, "dam_break"), sensors(out, "dam_break")["front"], drift


@pytest.fixture(scope="module")
def runs80(tmp_path_factory):
    return {itf: dam_break(tmp_path_factory.mktemp(f"db80_{itf}"), 80, itf) for itf in MEASURED}


@pytest.mark.parametrize("interface", sorted(MEASURED))
def test_dam_break_against_martin_moyce(runs80, interface):
    r, front, drift = runs80[interface]
    shifted, unshifted, height, max_drift, steps = MEASURED[interface]
    print(f"{interface} 80^2: front RMS {100 * r['front_rms_shifted']:.3f} % with dT = 0.175 (measured "
          f"{100 * shifted:.3f} %), {100 * r['front_rms_unshifted']:.2f} % without ({100 * unshifted:.2f} %); "
          f"height RMS {100 * r['height_rms']:.3f} % ({100 * height:.3f} %); max |drift| {drift:.3e} "
          f"({max_drift:.2e}); {r['steps']} steps")
    _, n = martin_moyce.front_error(front["t"], front["x_front"], A)
    assert n == 14 and r["steps"] == steps
    assert abs(r["front_rms_shifted"] / shifted - 1) < 0.01
    assert abs(r["front_rms_unshifted"] / unshifted - 1) < 0.01
    assert abs(r["height_rms"] / height - 1) < 0.01
    assert drift < 1.1 * max_drift if interface == "thinc" else drift < 1e-13   # level set: round-off


def test_dam_break_front_against_interfoam(runs80):
    """Benchmark target (DESIGN.md §6): no larger front error than interFoam at the same grid.

    interFoam (VOF, maxCo 0.5) on 80² misses Table 2 by 4.1 % RMS with ΔT = 0.175 and 12 %
    without, measured on this geometry and machine; THINC 3.17 % and 10.8 %, level set 3.63 %
    and 8.7 %.
    """
    for r, _, _ in runs80.values():
        assert r["front_rms_shifted"] <= 0.041
        assert r["front_rms_unshifted"] <= 0.12


@pytest.mark.xfail(strict=True, reason="front RMS with dT = 0.175 measured 3.17 % at 80^2, above the 3 % target; "
                   "it grows with refinement (2.59 / 3.17 / 3.97 % on 40^2 / 80^2 / 160^2) while the front "
                   "converges, like interFoam's (4.1 / 4.2 %): the converged front fits Table 2 better with a "
                   "larger gate shift")
def test_dam_break_front_within_three_percent(runs80):
    assert runs80["thinc"][0]["front_rms_shifted"] <= 0.03


@pytest.mark.slow
def test_dam_break_front_grid_convergence(runs80, tmp_path):
    """The THINC front Z(T) converges under refinement at first order.

    RMS(Z_40 - Z_80) and RMS(Z_80 - Z_160) over T ≤ 3.3 measured 0.04827 and 0.02562: observed
    order 0.914.  Front RMS with the shift on 40² / 160²: 2.595 % / 3.974 %."""
    fronts = {80: runs80["thinc"][1]}
    for n, rms in ((40, 0.025946), (160, 0.039742)):
        r, fronts[n], _ = dam_break(tmp_path / str(n), n)
        print(f"{n}^2: front RMS {100 * r['front_rms_shifted']:.3f} % (measured {100 * rms:.3f} %)")
        assert abs(r["front_rms_shifted"] / rms - 1) < 0.01
    d = [martin_moyce.front_distance(fronts[a]["t"], fronts[a]["x_front"], fronts[b]["t"], fronts[b]["x_front"], A)
         for a, b in ((40, 80), (80, 160))]
    order = np.log2(d[0] / d[1])
    print(f"front differences 40-80 {d[0]:.5f}, 80-160 {d[1]:.5f}: observed order {order:.3f}")
    assert abs(d[0] / 0.04827 - 1) < 0.02 and abs(d[1] / 0.02562 - 1) < 0.02
    assert 0.88 < order < 0.95
