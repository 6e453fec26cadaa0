"""Stored reference logs (STYLE.md §10-11): the diagnostics lines of a short
run, kept under ``tests/reference/``, against a rerun, key by key within stated tolerances.

Dam break, ``cases/dam_break.py --cells 40 --max-steps 30 --log-every 1`` with the pressure
solver at ``-pressure_ksp_rtol 1e-12`` (so the logged numbers are the discretisation's, not
the solver's stopping point).  Tolerances per key, a pass when |new - ref| <= abs + rel |ref|,
set from the differences measured between 1 and 2 ranks (a round-off perturbation):

    key                           rel    abs    measured 1 vs 2 ranks
    step                          0      0      exact
    t, dt, cfl, V_liquid, KE      2e-9   0      identical to the 9 printed digits
    drift                         0      1e-13  1.0e-14
    max_div                       0      5e-9   6.3e-10 (the solve's residual)
    ksp_its                       0      6      4 iterations
    ksp_res                       a factor of 10 either way (it is just below the stopping
                                  threshold, whatever it is: measured factor 7)

A deliberate change of the numerics regenerates the file (and says so in its commit):
``python -m tests.cases.test_reference_log``.

A DEM-only reference log (``cases/granular_collapse.py``) joins :data:`LOGS` once that case
runs on the driver with the shared options (it does not on this branch: it still calls the
old ``Simulation(grid, [stages])``).
"""
from __future__ import annotations

import math
import os
import sys

import pytest

from tests.cases.helpers import diagnostics_lines, run_case
from tests.cases.registry import TIGHT

HERE = os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "reference")

EXACT, NINE_DIGITS = (0.0, 0.0), (2e-9, 0.0)
#: reference logs: file, case script, options, tolerance (rel, abs) per key ("factor" for ksp_res)
LOGS = {
    "dam_break_40x40_30steps.log": dict(
        script="dam_break", args=("--cells", "40", "--max-steps", "30", "--log-every", "1", *TIGHT),
        tolerances={"step": EXACT, "t": NINE_DIGITS, "dt": NINE_DIGITS, "cfl": NINE_DIGITS,
                    "V_liquid": NINE_DIGITS, "KE": NINE_DIGITS, "drift": (0.0, 1e-13), "max_div": (0.0, 5e-9),
                    "ksp_its": (0.0, 6.0), "ksp_res": "factor 10", "visc_substeps": EXACT}),
    # "granular_collapse_....log": dict(script="granular_collapse", args=(...), tolerances={...}),
}


def _run(name, out):
    spec = LOGS[name]
    return diagnostics_lines(run_case(1, spec["script"], out, *spec["args"]).stderr)


def _read(name):
    with open(os.path.join(HERE, name)) as fh:
        return diagnostics_lines(fh.read())


def _mismatches(ref, new, tolerances):
    bad = []
    for r, n in zip(ref, new):
        for key, want in r.items():
            tol, got = tolerances[key], n.get(key)
            if got is None:
                bad.append(f"step {r['step']}: {key} missing")
                continue
            a, b = float(want), float(got)
            if tol == "factor 10":
                ok = (a == b == 0.0) or (a > 0 and b > 0 and abs(math.log10(b / a)) <= 1.0)
            else:
                rel, ab = tol
                ok = abs(b - a) <= ab + rel * abs(a)
            if not ok:
                bad.append(f"step {r['step']}: {key} {got} (reference {want})")
    return bad


@pytest.mark.parametrize("name", sorted(LOGS))
def test_reference_log(name, tmp_path):
    ref, new = _read(name), _run(name, tmp_path)
    tol = LOGS[name]["tolerances"]
    assert len(new) == len(ref) > 0, f"{len(new)} diagnostics lines, reference {len(ref)}"
    assert [sorted(r) for r in ref] == [sorted(n) for n in new], "the logged keys changed"
    assert set(ref[0]) == set(tol), f"keys without a tolerance: {set(ref[0]) - set(tol)}"
    worst = {k: max(abs(float(n[k]) - float(r[k])) for r, n in zip(ref, new)) for k in ref[0]}
    print(f"{name}: {len(new)} lines; largest differences " + ", ".join(f"{k} {v:.1e}" for k, v in worst.items()))
    bad = _mismatches(ref, new, tol)
    assert not bad, "\n".join(bad[:20])


def _write(name):
    import tempfile
    spec = LOGS[name]
    with tempfile.TemporaryDirectory() as tmp:
        proc = run_case(1, spec["script"], tmp, *spec["args"])
    lines = [ln.strip() for ln in proc.stderr.splitlines() if ln.strip().startswith("step=")]
    with open(os.path.join(HERE, name), "w") as fh:
        fh.write(f"# cases/{spec['script']}.py {' '.join(spec['args'])} (1 rank)\n")
        fh.write("# diagnostics lines of the driver; compared by tests/cases/test_reference_log.py\n")
        fh.write("\n".join(lines) + "\n")
    print(f"wrote {len(lines)} lines to tests/reference/{name}")


if __name__ == "__main__":
    for n in (sys.argv[1:] or sorted(LOGS)):
        _write(n)
