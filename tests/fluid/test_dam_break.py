"""Dam break against Martin & Moyce (1952), n² = 2 (docs/validation.md), run through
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

Asserted: errors against the data and the drift from below by bounds about 10 % above the
measured values (a better front passes); the step count between the bounds of the time-step
rule (eq. 40, :func:`cipedem.fluid.timestep.fluid_dt`) for the run's fastest face velocity,
and the Courant number of every step below CIP's stability limit 1.
"""
import numpy as np
import pytest

from cipedem.validation import martin_moyce
from tests.cases.helpers import diagnostics_lines, results, run_case, sensors

T_END = 0.3
A = 0.146

#: upper bounds on the errors against Martin & Moyce (front RMS with and without the shift,
#: height RMS) and on max |drift|, each about 10 % above its 80² measurement (MEASURED_80)
BOUNDS = {"thinc": (0.035, 0.115, 0.019, 1.5e-4),
          "levelset": (0.040, 0.095, 0.021, 1e-13)}      # level set: volume to round-off
MEASURED_80 = {"thinc": "3.170 %, 10.79 %, 1.692 %, 1.195e-4, 197 steps",
               "levelset": "3.631 %, 8.70 %, 1.858 %, 4.0e-14, 211 steps"}
CFL, DT_MAX, START, G_MM = 0.5, 1e-2, 0.05, martin_moyce.G     # cases/dam_break.py's TimeStep, fluid_dt's start


def step_bounds(cells, u_max, records):
    """Bounds on the number of steps to T_END from the time-step rule (eq. 40): no step is
    longer than min(Δt_max, CFL √(h/g)), none shorter than min(start √(h/g), CFL h/|u|_max)
    (the growth cap only lengthens a step from the first one), and each of the ``records``
    output times adds at most two steps (the two even steps that end on it, less than one,
    and the growth back from them by 1.2 a step, less than another)."""
    h = 4 * A / cells
    longest = min(DT_MAX, CFL * np.sqrt(h / G_MM))
    shortest = min(START * np.sqrt(h / G_MM), CFL * h / u_max)
    return int(np.floor(T_END / longest)), int(np.ceil(T_END / shortest)) + 2 * records


def dam_break(out, cells, interface="thinc"):
    """Run the case to T_END; returns (results JSON, front gauge, the steps' diagnostics: max
    |drift|, the fastest face velocity |u| = Courant · h / Δt and the largest Courant number)."""
    proc = run_case(1, "dam_break", out, "--cells", cells, "--end-time", T_END, "--log-every", 1,
                    "--interface", interface)
    rows = diagnostics_lines(proc.stderr)
    h = 4 * A / cells
    steps = dict(drift=max(abs(float(r["drift"])) for r in rows), courant=max(float(r["cfl"]) for r in rows),
                 u_max=max(float(r["cfl"]) * h / float(r["dt"]) for r in rows))
    return results(out, "dam_break"), sensors(out, "dam_break")["front"], steps


@pytest.fixture(scope="module")
def runs80(tmp_path_factory):
    return {itf: dam_break(tmp_path_factory.mktemp(f"db80_{itf}"), 80, itf) for itf in BOUNDS}


@pytest.mark.parametrize("interface", sorted(BOUNDS))
def test_dam_break_against_martin_moyce(runs80, interface):
    r, front, run = runs80[interface]
    shifted, unshifted, height, max_drift = BOUNDS[interface]
    lo, hi = step_bounds(80, run["u_max"], records=int(round(T_END / 0.05)))
    print(f"{interface} 80^2: front RMS {100 * r['front_rms_shifted']:.3f} % with dT = 0.175 (bound "
          f"{100 * shifted:.1f} %), {100 * r['front_rms_unshifted']:.2f} % without ({100 * unshifted:.1f} %); "
          f"height RMS {100 * r['height_rms']:.3f} % ({100 * height:.1f} %); max |drift| {run['drift']:.3e} "
          f"({max_drift:.1e}); {r['steps']} steps (rule: {lo} to {hi} for |u|_max {run['u_max']:.2f} m/s), "
          f"largest Courant number {run['courant']:.3f}; measured before: {MEASURED_80[interface]}")
    _, n = martin_moyce.front_error(front["t"], front["x_front"], A)
    assert n == 14
    assert lo <= r["steps"] <= hi and run["courant"] < 1.0
    assert r["front_rms_shifted"] < shifted and r["front_rms_unshifted"] < unshifted
    assert r["height_rms"] < height
    assert run["drift"] < max_drift


def test_dam_break_front_against_interfoam(runs80):
    """Benchmark target (docs/performance.md): no larger front error than interFoam at the same grid.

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
    """The THINC front Z(T) converges under refinement at first order (a VOF interface meeting
    a wall): the order of RMS(Z_40 - Z_80) and RMS(Z_80 - Z_160) over T ≤ 3.3 within 0.2 of 1.
    Measured 0.04827 and 0.02562: observed order 0.914.  Front RMS with the shift on 40² /
    160²: 2.595 % / 3.974 %, each at most interFoam's 4.1 % at 80²."""
    fronts = {80: runs80["thinc"][1]}
    for n in (40, 160):
        r, fronts[n], _ = dam_break(tmp_path / str(n), n)
        print(f"{n}^2: front RMS {100 * r['front_rms_shifted']:.3f} % (interFoam at 80^2: 4.1 %)")
        assert r["front_rms_shifted"] <= 0.041
    d = [martin_moyce.front_distance(fronts[a]["t"], fronts[a]["x_front"], fronts[b]["t"], fronts[b]["x_front"], A)
         for a, b in ((40, 80), (80, 160))]
    order = np.log2(d[0] / d[1])
    print(f"front differences 40-80 {d[0]:.5f}, 80-160 {d[1]:.5f}: observed order {order:.3f}")
    assert d[1] < d[0] and abs(order - 1.0) < 0.2
