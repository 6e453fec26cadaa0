"""The stress suite's rows (run/stress.py): each stage pushed to its limit
ends bounded, stopped with a message naming the step, the field or particle, the place and
the value, or refused before any work naming the parameter; the output file always opens.

Every row runs in its own subprocess with a timeout (run/stress.py ``run_row``).  The bounds
are the measured values (1 rank) with a margin; the 2-rank rows must name the same place as
on 1 rank.  A step count is asserted exactly only where the row sets it (a NaN put in after
step 3, 400 or 10⁴ steps); elsewhere it lies between the bounds of the time-step rule.
"""
import importlib.util
import math
import os
import re

import pytest

from cipedem.testing import ROOT

_spec = importlib.util.spec_from_file_location("stress", os.path.join(ROOT, "run", "stress.py"))
stress = importlib.util.module_from_spec(_spec)
_spec.loader.exec_module(stress)

pytestmark = pytest.mark.stress


def _run(name, tmp_path, ranks=1):
    r = stress.run_row(name, ranks=ranks, out=str(tmp_path / f"{name}_r{ranks}"))
    print(f"{name} ({ranks} rank(s)): {r['outcome']}: {r.get('message', '')}; {stress.how_far(r)}; "
          f"file: {r['file']}; {r['wall']:.1f} s")
    assert r["outcome"] != "FAILED", r.get("message", "") + "\n" + r["stderr"]
    return r


def _readable(r):
    assert re.match(r"\d+ records to t = ", r["file"]), r["file"]


@pytest.mark.parametrize("name, drift_max, umax", [
    ("drop_1", 1e-6, (2.9, 3.5)),        # measured 1.8e-7, 3.21 m/s
    ("drop_1000", 0.0025, (11.0, 13.5)),  # measured 0.00167, 12.4 m/s
])
def test_drop_bounded(name, drift_max, umax, tmp_path):
    r = _run(name, tmp_path)
    assert r["outcome"] == "bounded" and abs(r["t"] - 0.04) < 1e-12
    assert r["drift_max"] < drift_max and umax[0] < r["umax_max"] < umax[1]
    _readable(r)


def test_drop_light_gas_stops_on_drift(tmp_path):
    """1:10⁴: the impact (at 8 ms) loses more than 0.5 % of the liquid: a clean stop."""
    r = _run("drop_10000", tmp_path)
    assert r["outcome"] == "stopped" and "liquid volume drift" in r["message"] and "drift_limit = 0.5 %" in r["message"]
    assert 0.008 < r["t"] < 0.012 and r["message"].startswith(f"at t = {r['t']:.6g} s, step {r['steps']}: ")
    _readable(r)


def test_stiff_body_substeps(tmp_path):
    """The same coupled scene from E = 10⁴ to 1.2·10⁷ Pa: the EDEM sub-step goes as
    √(m/k) ∝ 1/√E, so the sub-steps over the run (N_d per fluid step, into the thousands,
    summed over the steps: the fluid's Δt differs between the two runs, 27 and 29 steps)
    grow as √E, and the body stays intact and bounded.  Measured: N_d 73.0 and 2341 on
    average, 1970 and 67880 sub-steps, a ratio of 34.46 against √1200 = 34.64 (-0.5 %);
    within 2 % of the √E law."""
    rows = {E: _run(name, tmp_path) for name, E in (("E_1e4", 1e4), ("E_1.2e7", 1.2e7))}
    for r in rows.values():
        assert r["outcome"] == "bounded" and abs(r["t"] - 0.04) < 1e-12
        assert r["bonds_end"] == r["bonds_0"] == 383 and r["vmax_p_max"] < 0.4 and r["drift_max"] < 5e-5
        _readable(r)
    total = {E: r["N_d_mean"] * r["steps"] for E, r in rows.items()}   # N_d sampled once a step
    ratio, law = total[1.2e7] / total[1e4], math.sqrt(1.2e7 / 1e4)
    print(f"N_d {rows[1e4]['N_d_mean']:.1f} (E = 1e4, {rows[1e4]['steps']} steps) and {rows[1.2e7]['N_d_mean']:.1f} "
          f"(E = 1.2e7, {rows[1.2e7]['steps']} steps): {total[1e4]:.0f} and {total[1.2e7]:.0f} sub-steps, ratio "
          f"{ratio:.2f} against sqrt(E ratio) {law:.2f} ({100 * (ratio / law - 1):+.1f} %)")
    assert abs(ratio / law - 1) < 0.02 and rows[1.2e7]["N_d_mean"] > 1000


def test_dt_above_limit_refused(tmp_path):
    r = _run("dt_start", tmp_path)
    assert r["outcome"] == "refused" and r["returncode"] == 2 and "Traceback" not in r["stderr"]
    assert r["message"] == "dt = 1 s is above the stability limit 0.002822 s of the fluid stage"
    assert r["file"] == "no file"


def test_dt_above_limit_later_stopped(tmp_path):
    """The fixed Δt = 1.3 ms holds while the limit CFL h/|u| (CFL 0.5, h = 7.3 mm) is above
    it, until |u| passes 2.8 m/s: after the first step and before the end (0.4 s = 307 steps),
    in t/Δt steps and at most two more for each record (every 0.05 s) a step ends on.
    Measured: step 196, t = 0.2513 s, the limit 1.289 ms."""
    r = _run("dt_later", tmp_path)
    assert r["outcome"] == "stopped" and r["returncode"] == 3
    n = r["t"] / 1.3e-3
    print(f"step {r['steps']} at t = {r['t']:.4g} s: {n:.1f} steps of 1.3 ms")
    assert 1 < r["steps"] < 0.4 / 1.3e-3 and n - 1e-6 <= r["steps"] <= n + 2 * (r["t"] // 0.05 + 1)
    m = re.search(r"dt = 0\.0013 s exceeds the current stability limit ([\d.e-]+) s of the fluid stage", r["message"])
    assert m and float(m.group(1)) < 1.3e-3, r["message"]
    _readable(r)


@pytest.mark.parametrize("name, named", [
    ("cfl_1.5", "cfl must be in (0, 1], got 1.5"),
    ("pcfl_2", "particle_cfl must be in (0, 1], got 2.0"),
    ("dt_d", "dt_d = 1 s must be > 0 and not above the limit"),
])
def test_refused(name, named, tmp_path):
    r = _run(name, tmp_path)
    assert r["outcome"] == "refused" and named in r["message"] and r["file"] == "no file"


def test_cfl_one_bounded(tmp_path):
    r = _run("cfl_1", tmp_path)
    assert r["outcome"] == "bounded" and r["umax_max"] < 4.5 and r["drift_max"] < 2e-4   # measured 4.0 m/s, 6e-5
    _readable(r)


def test_thrown_into_wall_dry(tmp_path):
    """10 m/s into a wall: some bonds break, no particle centre passes the wall, the deepest
    overlap stays below a radius (measured 0.63 r, 27 of 1295 bonds broken)."""
    r = _run("thrown_dry", tmp_path)
    assert r["outcome"] == "bounded" and r["beyond_max"] == 0 and 0.3 < r["wall_overlap_max"] < 1.0
    assert 1200 < r["bonds_end"] < r["bonds_0"] == 1295 and r["vmax_p_max"] < 15.0
    _readable(r)


def test_thrown_through_water(tmp_path):
    """10 m/s through water: the added mass takes its share in the first step (6.2 m/s), the
    disk slows to 1.8 m/s by 30 ms, 35 of 351 bonds break, the volume holds."""
    r = _run("thrown_wet", tmp_path)
    assert r["outcome"] == "bounded" and 5.5 < r["vmax_p_max"] < 7.0 and r["vmax_p_end"] < 2.5
    assert r["beyond_max"] == 0 and r["drift_max"] < 2e-4 and r["bonds_end"] < r["bonds_0"]
    _readable(r)


def test_huge_viscosity(tmp_path):
    """μ = 10⁶ Pa s: the viscous limit takes Δt to 3e-10 s and the flow stays still."""
    r = _run("mu_1e6", tmp_path)
    assert r["outcome"] == "bounded" and r["steps"] == 400 and r["umax_max"] < 1e-4
    assert 1e-10 < r["dt_min"] < 1e-9
    _readable(r)


def _nan_fluid_place(message):
    m = re.search(r"first in u = nan on the x face \(i, j\) = \((\d+), (\d+)\) at \(x, y\) = \(([\d.]+), ([\d.]+)\) m",
                  message)
    assert m, message
    return m.groups()


@pytest.mark.parametrize("ranks", [1, pytest.param(2, marks=pytest.mark.mpi)])
def test_nan_in_fluid_named(ranks, tmp_path):
    r = _run("nan_fluid", tmp_path, ranks)
    assert r["outcome"] == "stopped" and r["steps"] == 3
    assert _nan_fluid_place(r["message"]) == ("8", "4", "0.05", "0.028125")
    assert "non-finite u" in r["file"]


def test_nan_in_particle_named(tmp_path):
    r = _run("nan_particle", tmp_path)
    assert r["outcome"] == "stopped" and r["steps"] == 3
    # the particle named, and where it is: inside the thrown body's box (x 16-24 mm, y 16-20 mm)
    m = re.search(r"particle gid 72 at \((0\.0[12]\d*), (0\.0[12]\d*)\) m has a non-finite position or velocity",
                  r["message"])
    assert m and 0.016 <= float(m.group(1)) <= 0.024 and 0.016 <= float(m.group(2)) <= 0.020, r["message"]
    _readable(r)


@pytest.mark.parametrize("ranks", [1, pytest.param(2, marks=pytest.mark.mpi)])
def test_runaway_velocity_named(ranks, tmp_path):
    """g = 10⁵ m/s² on the 0.1 m column: velocities of √(g h₀) = 100 m/s, the limit, within
    √(h₀/g) = 1 ms.  The steps to the stop at t lie between the time-step rule's bounds
    (collapse 32², CFL 0.25): no step longer than CFL √(h/g), none shorter than the first,
    0.05 √(h/g), or than CFL h / u_limit.  Measured: step 27 at t = 0.628 ms (10 to 51)."""
    r = _run("runaway_fluid_drift5", tmp_path, ranks)
    h, g = 0.2 / 32, 1e5
    lo = math.floor(r["t"] / (0.25 * math.sqrt(h / g)))
    hi = math.ceil(r["t"] / min(0.05 * math.sqrt(h / g), 0.25 * h / 101.0))
    print(f"step {r['steps']} at t = {r['t']:.4g} s; the rule allows {lo} to {hi}")
    assert r["outcome"] == "stopped" and lo <= r["steps"] <= hi and r["t"] < math.sqrt(0.1 / g)
    assert re.search(r"runaway velocity \|u\| = 101 m/s > u_limit = 100.0 m/s: u = 10[01](\.\d+)? m/s on the x face "
                     r"\(i, j\) = \(19, 0\) at \(x, y\) = \(0.11875, 0.003125\) m", r["message"]), r["message"]
    _readable(r)


def test_grain_kicked_named(tmp_path):
    r = _run("kick_grain", tmp_path)
    assert r["outcome"] == "stopped" and "particle gid 50 at" in r["message"]
    assert "radii in one sub-step (|v| = 1e+04 m/s): runaway velocity" in r["message"]
    _readable(r)


def test_body_particle_kicked_bounded(tmp_path):
    """100 m/s given to one bonded particle: the lattice holds it (no bond breaks) and the
    body is back to under 0.3 m/s by the end."""
    r = _run("kick_body", tmp_path)
    assert r["outcome"] == "bounded" and r["bonds_end"] == 383 and r["vmax_p_end"] < 0.3
    _readable(r)


def _slosh(r, steps):
    assert r["outcome"] == "bounded" and r["steps"] == steps
    assert r["drift_max"] < 5e-5                               # measured 1.5e-5
    assert r["E_avail_max_late"] < 0.5 * r["E_avail_0"]         # measured 0.39 of the start
    assert r["E_avail_end"] > 0.2 * r["E_avail_0"] and r["umax_max"] < 0.6
    _readable(r)


def test_slosh_1e4_steps(tmp_path):
    _slosh(_run("slosh_1e4", tmp_path), 10_000)


@pytest.mark.slow
def test_slosh_1e5_steps(tmp_path):
    _slosh(_run("slosh_1e5", tmp_path), 100_000)
