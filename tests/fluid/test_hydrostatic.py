"""Hydrostatic tank (DESIGN.md §5): still water (0.6 m deep) under air in a 0.5 x 1 m tank,
20 x 40 cells, 1 s, run through ``cases/hydrostatic_tank.py``'s command line (its results JSON).

Exact solution: u = 0 and p_bottom - p_top = ρ_w g (h - y_b) + ρ_a g (y_t - h) between the
bottom and top probes.  C-CUP balances gravity and the pressure gradient on the same faces,
so every error is the pressure solver's: with the default rtol 1e-8 (closed / open top)
measured rel_err -6.09e-9 / -6.11e-9, max spurious speed over the run 2.271e-5 / 2.272e-5 m/s
(it grows linearly in time: each step's unconverged residual accelerates the water a
little), surface error 6.5e-11 / 7.0e-11 m, volume drift -1.7e-11 / -6.0e-12; with
``-pressure_ksp_rtol 1e-12`` the speed falls to 4.14e-9 m/s and rel_err to 3.0e-13, so the
spurious current is proportional to the tolerance (it was 1e-3 in the old test's bound:
a 50-fold regression would have passed).  On 2 ranks (closed top) the parallel AMG leaves a
different residual of the same size: rel_err +6.38e-9, u_max_run 4.268e-5 m/s.
"""
import pytest

from tests.cases.helpers import results, run_case

#: measured (1 rank, default tolerance): |rel_err|, u_max_run (m/s), surface_error (m), |drift|
MEASURED = {"closed": (6.089e-9, 2.2713e-5, 6.46e-11, 1.73e-11),
            "open": (6.114e-9, 2.2720e-5, 7.02e-11, 5.98e-12),
            "closed, 2 ranks": (6.383e-9, 4.2676e-5, 7.21e-11, 9.88e-12)}


def _check(r, top):
    rel, umax, surface, drift = MEASURED[top]
    print(f"{top} top: rel_err {r['rel_err']:.4e} (measured |{rel:.3e}|), u_max_run {r['u_max_run']:.4e} m/s "
          f"(measured {umax:.4e}), surface_error {r['surface_error']:.3e} m, drift {r['drift']:.3e}, "
          f"{r['steps']} steps")
    assert r["steps"] == 104
    assert abs(r["rel_err"]) < 1.05 * rel, f"rel_err {r['rel_err']:.3e}"
    assert abs(r["u_max_run"] / umax - 1.0) < 0.02, f"u_max_run {r['u_max_run']:.4e} m/s"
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
    """rtol 1e-12: measured u_max_run 4.14e-9 m/s, rel_err 3.0e-13 (5500 and 20000 times smaller
    than at the default 1e-8)."""
    run_case(1, "hydrostatic_tank", tmp_path, "-pressure_ksp_rtol", "1e-12", "-pressure_ksp_atol", "1e-20")
    r = results(tmp_path, "hydrostatic_tank")
    print(f"rtol 1e-12: u_max_run {r['u_max_run']:.3e} m/s, rel_err {r['rel_err']:.3e}")
    assert r["u_max_run"] < 4.5e-9, f"u_max_run {r['u_max_run']:.3e} m/s (measured 4.14e-9)"
    assert abs(r["rel_err"]) < 5e-13, f"rel_err {r['rel_err']:.3e} (measured 3.0e-13)"
