"""Hydrostatic tank (docs/validation.md): still water (0.6 m deep) under air in a 0.5 x 1 m tank,
20 x 40 cells, 1 s, run through ``cases/hydrostatic_tank.py``'s command line (its results JSON).

Exact solution: u = 0 and p_bottom - p_top = ρ_w g (h - y_b) + ρ_a g (y_t - h) between the
bottom and top probes.  C-CUP balances gravity and the pressure gradient on the same faces,
so every error is the pressure solver's.  With the default solver (CG + geometric multigrid,
rtol 1e-8; closed / open top) measured rel_err -2.35e-11 / -1.47e-11, max spurious speed over
the run 2.816e-7 / 3.893e-7 m/s, surface error 3.8e-12 / 6.8e-12 m, volume drift 4.8e-12 /
-1.1e-11.  (With BoomerAMG, the default before, the same rtol left 2.27e-5 m/s and rel_err
6.1e-9: the multigrid V-cycle removes the smooth residual that accelerates the still water,
where AMG's left it; both stop at the same relative preconditioned residual.)  With
``-pressure_ksp_rtol 1e-12`` the speed falls to 6.1e-12 m/s and rel_err to 1.6e-14, so the
spurious current follows the tolerance (it was 1e-3 in the old test's bound: a 50-fold
regression would have passed).  On 2 ranks (closed top): rel_err +2.23e-11, u_max_run
1.451e-7 m/s.

The exact solution's errors are zero, so each is bounded from above only (a better solver
passes): by its measured value with a margin.  The water is still, so Δt follows the
time-step rule's gravity and Δt_max limits alone (eq. 40, :func:`cipedem.fluid.timestep.fluid_dt`):
it grows by 1.2 a step from 0.05 √(h/g) to min(Δt_max, CFL √(h/g)), and the step count lies
between T over that cap and the ramp's steps more, plus two per output time (the two even
steps that end on it and the growth back from them).
"""
import math

import pytest

from tests.cases.helpers import results, run_case

#: measured (default solver and tolerance): |rel_err|, u_max_run (m/s), surface_error (m), |drift|;
#: the bounds are these with a margin
MEASURED = {"closed": (2.352e-11, 2.8163e-7, 3.80e-12, 4.78e-12),
            "open": (1.475e-11, 3.8929e-7, 6.78e-12, 1.06e-11),
            "closed, 2 ranks": (2.227e-11, 1.4511e-7, 5.62e-13, 1.47e-12)}


def still_water_steps(T=1.0, h=0.025, g=9.81, cfl=0.25, dt_max=1e-2, start=0.05, growth=1.2, records=2):
    """Bounds on the step count of still water to T (cases/hydrostatic_tank.py: 20 x 40 cells
    of 25 mm, TimeStep's defaults, output every 0.5 s) from the time-step rule (eq. 40)."""
    cap = min(dt_max, cfl * math.sqrt(h / g))
    ramp = math.ceil(math.log(cap / (start * math.sqrt(h / g))) / math.log(growth))
    return math.ceil(T / cap - 1e-9), math.ceil(T / cap) + ramp + 2 * records


def _check(r, top):
    rel, umax, surface, drift = MEASURED[top]
    lo, hi = still_water_steps()
    print(f"{top} top: rel_err {r['rel_err']:.4e} (measured |{rel:.3e}|), u_max_run {r['u_max_run']:.4e} m/s "
          f"(measured {umax:.4e}), surface_error {r['surface_error']:.3e} m, drift {r['drift']:.3e}, "
          f"{r['steps']} steps (the rule: {lo} to {hi})")
    assert lo <= r["steps"] <= hi
    assert abs(r["rel_err"]) < 1.05 * rel, f"rel_err {r['rel_err']:.3e}"
    assert r["u_max_run"] < 1.1 * umax, f"u_max_run {r['u_max_run']:.4e} m/s"
    assert r["surface_error"] < 1.2 * surface, f"surface_error {r['surface_error']:.3e} m"
    assert abs(r["drift"]) < 1.5 * drift, f"drift {r['drift']:.3e}"


@pytest.mark.parametrize("top", ["closed", "open"])
def test_hydrostatic_tank(top, tmp_path):
    run_case(1, "hydrostatic_tank", tmp_path, *(["--open-top"] if top == "open" else []))
    _check(results(tmp_path, "hydrostatic_tank"), top)


@pytest.mark.slow
def test_hydrostatic_tank_two_ranks(tmp_path):
    """The physics on 2 ranks (agreement with 1 rank at rtol 1e-12: tests/cases/test_ranks.py)."""
    run_case(2, "hydrostatic_tank", tmp_path)
    _check(results(tmp_path, "hydrostatic_tank"), "closed, 2 ranks")


def test_spurious_current_follows_the_solver_tolerance(tmp_path):
    """rtol 1e-12: measured u_max_run 6.18e-12 m/s, rel_err -1.31e-14 (6.07e-12, -1.59e-14 before the
    initial solve pinned the closed box's pressure level) (46000 and 1500 times
    smaller than at the default 1e-8: rel_err is then at round-off)."""
    run_case(1, "hydrostatic_tank", tmp_path, "-pressure_ksp_rtol", "1e-12", "-pressure_ksp_atol", "1e-20")
    r = results(tmp_path, "hydrostatic_tank")
    print(f"rtol 1e-12: u_max_run {r['u_max_run']:.3e} m/s, rel_err {r['rel_err']:.3e}")
    assert r["u_max_run"] < 7e-12, f"u_max_run {r['u_max_run']:.3e} m/s (measured 6.18e-12)"
    assert abs(r["rel_err"]) < 2.5e-14, f"rel_err {r['rel_err']:.3e} (measured -1.31e-14)"
