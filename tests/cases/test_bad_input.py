"""Bad input is refused before any work, once, naming the parameter (issue 12 item 4).

Each row runs a case script on 1 rank through its command line with one bad input and checks
the exit status (2 for the option parser, 1 for an error raised while building the run),
that the message names the parameter, and that it is printed once.  The restart rows use a
checkpoint of a 20-cell dam break written by the test (the other scene's, a truncated copy, a
copy with a NaN in u, the same scene on another grid).  More refusals: tests/fluid/
test_stop_and_options.py (case options), tests/parallel/test_abort.py (--output),
tests/edem/test_errors.py (bodies, materials, supports).
"""
import os
import shutil
import subprocess
import sys

import h5py
import numpy as np
import pytest

from cipedem.testing import ROOT, _child_env
from tests.cases.helpers import run_case

BAD = [
    ("dam_break", ["--dt", "1e-300"], "dt = 1e-300"),
    ("dam_break", ["--end-time", "inf"], "--end-time inf"),
    ("dam_break", ["--end-time", "nan"], "--end-time nan"),
    ("dam_break", ["--max-steps", "-1"], "--max-steps -1"),
    ("dam_break", ["--cells", "50000"], "use fewer cells (--cells)"),
    ("dam_break", ["-pressure_ksp_rtol", "-1"], "-pressure_ksp_rtol -1"),
    ("dam_break", ["-pressure_ksp_rtol", "nan"], "-pressure_ksp_rtol nan"),
    ("dam_break", ["-pressure_ksp_rtol", "2"], "-pressure_ksp_rtol 2"),
    ("dam_break", ["-pressure_ksp_atol", "-1e-9"], "-pressure_ksp_atol -1e-9"),
    ("dam_break", ["-pressure_ksp_max_it", "0"], "-pressure_ksp_max_it 0"),
    ("dam_break", ["--restart", "/nonexistent/ck.h5"], "--restart /nonexistent/ck.h5: no such file"),
    ("dam_break", ["--restart", "README.md"], "not a readable HDF5 file"),
    ("dam_break", ["--output", ""], "--output ''"),
    ("dam_break", ["--interface", "vof"], "--interface"),
    ("concave_body", ["--variant", "c"], "--variant"),
    ("concave_body", ["--cells", "10"], "--cells 10"),
]


def _run(script, args, out):
    cmd = [sys.executable, os.path.join(ROOT, "cases", f"{script}.py"), "--output", str(out), *args]
    if "--output" in args:
        cmd = [sys.executable, os.path.join(ROOT, "cases", f"{script}.py"), *args]
    return subprocess.run(cmd, cwd=ROOT, env=_child_env(), capture_output=True, text=True, timeout=120)


def _check(proc, named):
    text = proc.stdout + proc.stderr
    print(f"exit {proc.returncode}: {[l for l in text.splitlines() if named in l][:1]}")
    assert proc.returncode in (1, 2), text[-2000:]
    assert text.count(named) >= 1, text[-2000:]
    lines = [line for line in text.splitlines() if ("Error: " in line or "error: " in line)]
    assert len(lines) == 1 and named in lines[0], lines


@pytest.mark.parametrize("script, args, named", BAD, ids=[" ".join(a) for _, a, _ in BAD])
def test_bad_input_refused_by_name(script, args, named, tmp_path):
    _check(_run(script, args, tmp_path / "out"), named)


@pytest.fixture(scope="module")
def checkpoint(tmp_path_factory):
    out = tmp_path_factory.mktemp("ck")
    run_case(1, "dam_break", out, "--cells", "20", "--max-steps", "5", "--checkpoint")
    return out / "dam_break_checkpoint.h5"


def _truncated(path, dst):
    data = open(path, "rb").read()
    dst.write_bytes(data[: len(data) // 2])
    return dst


def _with_nan(path, dst):
    shutil.copy(path, dst)
    with h5py.File(dst, "r+") as f:
        u = f["fields"]["fluid/u"][...]
        u[3, 4] = np.nan
        f["fields"]["fluid/u"][...] = u
    return dst


@pytest.mark.parametrize("kind, script, extra, named", [
    ("another scene", "hydrostatic_tank", [], "a checkpoint of the scene 'dam_break'"),
    ("another grid", "dam_break", ["--cells", "24"], "this grid 24 x 24"),
    ("truncated", "dam_break", ["--cells", "20"], "not a readable HDF5 file"),
    ("NaN in a field", "dam_break", ["--cells", "20"], "field 'fluid/u' holds NaN"),
])
def test_bad_restart_file_refused(kind, script, extra, named, checkpoint, tmp_path):
    path = {"truncated": lambda: _truncated(checkpoint, tmp_path / "half.h5"),
            "NaN in a field": lambda: _with_nan(checkpoint, tmp_path / "nan.h5")}.get(kind, lambda: checkpoint)()
    proc = _run(script, [*extra, "--restart", str(path)], tmp_path / "out")
    _check(proc, named)
    assert "--restart" in proc.stderr


def test_good_restart_still_runs(checkpoint, tmp_path):
    run_case(1, "dam_break", tmp_path, "--cells", "20", "--max-steps", "8", "--restart", str(checkpoint))
