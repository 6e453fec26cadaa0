"""A run never loses or mixes results: the output folder is the run's, a resume
continues its own run or refuses, and the gauges are on disk up to the last record.

Each test is a row of the issue's table, tried as a user would (a dam break on 16² on one
rank), and checks the files' contents, not only the exit status:

* row 1: a new run into a folder holding another run's files refuses, naming them, and the
  files are left as they were; ``--overwrite`` replaces them (none of the earlier run's left,
  its checkpoint included), ``--overwrite move`` moves them into ``previous-STAMP/``;
* row 5: two runs at once into one folder: the second is refused naming the first's host and
  pid (its lock), the first ends with a whole, readable file; a stale lock (its process gone)
  is named and taken over; another host's lock is refused;
* rows 2, 3: a checkpoint resumed into a folder whose ``.h5`` is another run's (a newer run
  with ``--overwrite``, or the file replaced by a copy of another run's) refuses, naming both
  run ids, and leaves the file untouched;
* row 4: ``--restart`` with another ``--walls`` refuses naming the parameter and both values;
  a later ``--end-time`` and a PETSc tolerance are accepted and recorded in ``resumed``;
* row 6: the ``.h5`` gone, ``--restart`` starts a new one at the checkpoint's record, says so
  (in the log and in ``resumed``), and its records from there and all its sensor samples are
  bit-identical to an uninterrupted run's.

The sensors written as the run goes (row 7, kill -9) are tested in tests/cases/test_resume.py.
"""
import json
import os
import shutil
import signal
import socket
import subprocess
import sys
import time

import h5py
import numpy as np
import pytest

from cipedem.testing import ROOT, _child_env
from tests.io.h5compare import contents

ARGS = ["--cells", "16", "--output-interval", "0.05", "--checkpoint-interval", "0.05", "--no-frames", "--quiet"]
H5, CK = "dam_break.h5", "dam_break_checkpoint.h5"


def _case(out, *args, wait=True):
    cmd = [sys.executable, os.path.join(ROOT, "cases", "dam_break.py"), "--output", str(out), *map(str, args)]
    if not wait:
        return subprocess.Popen(cmd, cwd=ROOT, env=_child_env(), stdout=subprocess.PIPE, stderr=subprocess.STDOUT,
                                text=True)
    return subprocess.run(cmd, cwd=ROOT, env=_child_env(), capture_output=True, text=True, timeout=300)


def _ok(proc):
    assert proc.returncode == 0, proc.stdout[-2000:] + proc.stderr[-3000:]
    return proc


def _errors(proc):
    return [line for line in (proc.stdout + proc.stderr).splitlines() if "error:" in line]


def _steps(path):
    with h5py.File(path, "r") as f:
        return sorted(int(g.attrs["step"]) for g in f["steps"].values())


def _bytes(folder):
    return {n: (folder / n).read_bytes() for n in sorted(os.listdir(folder)) if (folder / n).is_file()}


@pytest.fixture(scope="module")
def first(tmp_path_factory):
    """A finished run to t = 0.1 s with its checkpoint at the end (copied by each test)."""
    out = tmp_path_factory.mktemp("first") / "run"
    _ok(_case(out, *ARGS, "--end-time", "0.1"))
    return out


@pytest.fixture(scope="module")
def whole(tmp_path_factory):
    """The same run uninterrupted to t = 0.15 s."""
    out = tmp_path_factory.mktemp("whole") / "run"
    _ok(_case(out, *ARGS, "--end-time", "0.15"))
    return out


def _copy(first, tmp_path):
    dst = tmp_path / "run"
    shutil.copytree(first, dst)
    return dst


def test_new_run_refuses_another_runs_files(first, tmp_path):
    out = _copy(first, tmp_path)
    before = _bytes(out)
    proc = _case(out, "--cells", "24", "--end-time", "0.05", "--no-frames", "--quiet")
    errors = _errors(proc)
    print(f"second run: exit {proc.returncode}: {errors}")
    assert proc.returncode == 2 and len(errors) == 1
    assert "holds another run's files" in errors[0] and H5 in errors[0] and CK in errors[0], errors
    assert "--overwrite" in errors[0]
    assert _bytes(out) == before                                 # nothing touched

    _ok(_case(out, "--cells", "24", "--end-time", "0.05", "--no-frames", "--quiet", "--overwrite"))
    with h5py.File(out / H5, "r") as f:
        assert int(f["grid"].attrs["nx"]) == 24
    assert not (out / CK).exists(), "the earlier run's checkpoint left beside the new file"
    assert sorted(os.listdir(out)) == ["column.csv", "dam_break.h5", "dam_break.xmf", "dam_break_results.json",
                                       "front.csv"]

    proc = _ok(_case(out, "--cells", "16", "--end-time", "0.05", "--no-frames", "--quiet", "--overwrite", "move"))
    moved = [d for d in os.listdir(out) if d.startswith("previous-")]
    assert len(moved) == 1 and "moved the earlier run's 5 file(s)" in proc.stderr
    with h5py.File(out / moved[0] / H5, "r") as f:
        assert int(f["grid"].attrs["nx"]) == 24                  # the 24-cell run, kept whole
    with h5py.File(out / H5, "r") as f:
        assert int(f["grid"].attrs["nx"]) == 16
    assert not (out / ".cipedem.lock").exists()


def test_two_runs_at_once_second_refused(tmp_path):
    out = tmp_path / "run"
    a = _case(out, "--cells", "24", "--end-time", "5", "--output-interval", "0.05", "--log-every", "1",
              "--quiet", "--no-frames", wait=False)
    lines = []
    for line in a.stdout:                                        # until it is stepping
        lines.append(line)
        if line.startswith("step=2 "):
            break
    with open(out / ".cipedem.lock") as fh:
        lock = json.load(fh)
    b = _case(out, "--cells", "24", "--end-time", "0.2", "--quiet", "--no-frames")
    a.send_signal(signal.SIGTERM)                                # the first run ends cleanly
    rest = a.communicate(timeout=300)[0]
    errors = _errors(b)
    print(f"second run: exit {b.returncode}: {errors}; first: exit {a.returncode}")
    assert b.returncode == 2 and len(errors) == 1
    assert f"pid {lock['pid']} on host {socket.gethostname()}" in errors[0] and "still running" in errors[0]
    assert a.returncode == 128 + signal.SIGTERM, "".join(lines) + rest
    with h5py.File(out / H5, "r") as f:                          # whole and readable, the first run's alone
        times = [float(g.attrs["time"]) for g in f["steps"].values()]
        assert times == sorted(times) and len(times) >= 2 and int(f["grid"].attrs["nx"]) == 24
        assert f["sensors/front/t"][-1] == times[-1] and len(f["sensors/front/t"]) == _steps(out / H5)[-1] + 1
    assert not (out / ".cipedem.lock").exists()


def test_stale_lock_taken_over_and_other_hosts_refused(tmp_path):
    out = tmp_path / "run"
    out.mkdir()
    gone = subprocess.Popen(["true"])
    gone.wait()
    (out / ".cipedem.lock").write_text(json.dumps({"host": socket.gethostname(), "pid": gone.pid,
                                                   "case": "dam_break", "started": "2026-12-23T00:00:00+00:00"}))
    proc = _ok(_case(out, "--cells", "16", "--max-steps", "2", "--quiet", "--no-frames"))
    notes = [line for line in proc.stderr.splitlines() if "stale lock" in line]
    print(notes)
    assert len(notes) == 1 and f"pid {gone.pid}" in notes[0] and "that process is gone" in notes[0]
    assert _steps(out / H5) == [0, 2] and not (out / ".cipedem.lock").exists()

    other = tmp_path / "other"
    other.mkdir()
    (other / ".cipedem.lock").write_text(json.dumps({"host": "elsewhere", "pid": 1, "case": "dam_break"}))
    proc = _case(other, "--cells", "16", "--max-steps", "2", "--quiet", "--no-frames")
    errors = _errors(proc)
    assert proc.returncode == 2 and len(errors) == 1 and "host elsewhere" in errors[0], errors
    assert sorted(os.listdir(other)) == [".cipedem.lock"]


def test_resume_refuses_other_physics_and_records_what_may_change(first, tmp_path):
    out = _copy(first, tmp_path)
    before = _bytes(out)
    proc = _case(out, *ARGS, "--end-time", "0.15", "--walls", "freeslip", "--restart", out / CK)
    errors = _errors(proc)
    print(f"--walls freeslip on a no-slip checkpoint: exit {proc.returncode}: {errors}")
    assert proc.returncode == 1 and len(errors) == 1
    assert "--walls noslip in the checkpoint, freeslip now" in errors[0]
    assert _bytes(out) == before

    with h5py.File(out / CK, "r") as f:
        run_id, ck_step = str(f.attrs["driver/run_id"]), int(f.attrs["step"])
    _ok(_case(out, *ARGS, "--end-time", "0.15", "--restart", out / CK, "-pressure_ksp_rtol", "1e-8"))
    with h5py.File(out / H5, "r") as f:
        resumed = json.loads(f.attrs["resumed"])
        assert str(f.attrs["run_id"]) == run_id
        assert json.loads(f.attrs["parameters"])["walls"] == "noslip"
    print(resumed)
    assert len(resumed) == 1 and resumed[0]["step"] == ck_step
    assert resumed[0]["changed"] == {"end_time": [0.1, 0.15]}
    assert resumed[0]["petsc"] == {"checkpoint": {}, "now": {"-pressure_ksp_rtol": "1e-8"}}


def test_resume_refuses_another_runs_output(first, tmp_path):
    # row 2: the checkpoint kept aside, the folder then taken by a newer run (--overwrite)
    out = _copy(first, tmp_path)
    old = tmp_path / "old_checkpoint.h5"
    shutil.copy(out / CK, old)
    _ok(_case(out, *ARGS, "--end-time", "0.05", "--walls", "freeslip", "--overwrite"))
    with h5py.File(old, "r") as f:
        old_id = str(f.attrs["driver/run_id"])
    with h5py.File(out / H5, "r") as f:
        new_id = str(f.attrs["run_id"])
    before = _bytes(out)
    proc = _case(out, *ARGS, "--end-time", "0.15", "--restart", old)
    errors = _errors(proc)
    print(f"old checkpoint into a newer run's folder: exit {proc.returncode}: {errors}")
    assert proc.returncode == 1 and len(errors) == 1
    assert f"another run (run id {new_id}" in errors[0] and f"the checkpoint is of run {old_id}" in errors[0]
    assert _bytes(out) == before

    # row 3: the .h5 replaced by another run's of the same case and grid
    out = _copy(first, tmp_path / "row3")
    other = tmp_path / "other"
    _ok(_case(other, *ARGS, "--end-time", "0.05"))
    shutil.copy(other / H5, out / H5)
    before = _bytes(out)
    proc = _case(out, *ARGS, "--end-time", "0.15", "--restart", out / CK)
    errors = _errors(proc)
    assert proc.returncode == 1 and len(errors) == 1 and "is the output of another run" in errors[0], errors
    assert _bytes(out) == before


def test_missing_output_rebuilt_from_the_checkpoint(first, whole, tmp_path):
    out = _copy(first, tmp_path)
    os.remove(out / H5)
    with h5py.File(out / CK, "r") as f:
        ck_step, run_id = int(f.attrs["step"]), str(f.attrs["driver/run_id"])
    proc = _ok(_case(out, *ARGS, "--end-time", "0.15", "--restart", out / CK))
    notes = [line for line in proc.stderr.splitlines() if "was missing" in line]
    assert len(notes) == 1 and f"step {ck_step}" in notes[0], proc.stderr[-2000:]
    got, ref = contents(out / H5), contents(whole / H5)
    ref_steps = _steps(whole / H5)
    assert _steps(out / H5) == [s for s in ref_steps if s >= ck_step]
    keys = [k for k in ref if k.startswith("/sensors") or
            (k.startswith("/steps/") and int(k[7:15]) >= ck_step)]
    differ = [k for k in keys if got.get(k) != ref[k]]
    extra = [k for k in got if k.startswith(("/steps", "/sensors")) and k not in ref]
    print(f"rebuilt from step {ck_step}: {len(keys)} objects compared with the uninterrupted run, "
          f"{len(differ)} differ, {len(extra)} extra")
    assert differ == [] and extra == [], (differ[:5], extra[:5])
    with h5py.File(out / H5, "r") as f:
        resumed = json.loads(f.attrs["resumed"])
        assert str(f.attrs["run_id"]) == run_id
    assert resumed[0]["step"] == ck_step and "missing" in resumed[0]["rebuilt"]
    assert (out / "front.csv").read_text() == (whole / "front.csv").read_text()


def test_diverged_pressure_solve_mid_run_stops_cleanly(tmp_path):
    """Row 8: the pressure solve diverges at step 17 (7 iterations allowed, 24²): the stop's
    message once, no traceback, the last record and the sensors written to that step, the
    sensor CSVs likewise, exit status 3 (it was a traceback and status 1)."""
    out = tmp_path / "run"
    proc = _case(out, "--cells", "24", "--end-time", "0.4", "--output-interval", "0.1", "--quiet", "--no-frames",
                 "-pressure_ksp_max_it", "7")
    text = proc.stdout + proc.stderr
    stops = [line for line in text.splitlines() if line.startswith("stopped at")]
    print(f"exit {proc.returncode}: {stops}")
    assert proc.returncode == 3 and "Traceback" not in text, text[-3000:]
    assert len(stops) == 1 and "step 17: pressure KSP diverged (reason -3) after 7 iterations" in stops[0]
    assert _steps(out / H5) == [0, 15, 17]                     # t = 0, 0.1 s and the stop
    with h5py.File(out / H5, "r") as f:
        assert list(f["sensors/front/step"][...]) == list(range(18))
        assert np.isfinite(f["steps/00000017/fields/p"][...]).all()
    assert (out / "front.csv").read_text().splitlines()[-1].split(",")[1] == "17"


def _cipedem(*args, cwd, wait=True):
    cmd = [sys.executable, "-m", "cipedem.cli", *map(str, args)]
    if not wait:
        return subprocess.Popen(cmd, cwd=cwd, env=_child_env(), stdout=subprocess.PIPE, stderr=subprocess.STDOUT,
                                text=True)
    return subprocess.run(cmd, cwd=cwd, env=_child_env(), capture_output=True, text=True, timeout=300)


def test_cipedem_run_takes_case_names_and_paths_from_the_callers_folder(tmp_path):
    """Rows 19, 20: a relative --output lands in the caller's working directory (it landed in
    the checkout); a path instead of a case name is refused (it ran any script)."""
    _ok(_cipedem("run", "dam_break", "--cells", "8", "--end-time", "0.02", "--output", "rel", "--quiet",
                 "--no-frames", cwd=tmp_path))
    with h5py.File(tmp_path / "rel" / H5, "r") as f:
        assert int(f["grid"].attrs["nx"]) == 8
    assert not os.path.exists(os.path.join(ROOT, "rel"))
    # run/case goes through `cipedem run`: the same
    proc = subprocess.run(["bash", os.path.join(ROOT, "run", "case"), "dam_break", "--cells", "8", "--end-time",
                           "0.02", "--output", "rel2", "--quiet", "--no-frames"], cwd=tmp_path, env=_child_env(),
                          capture_output=True, text=True, timeout=300)
    _ok(proc)
    assert (tmp_path / "rel2" / H5).exists() and not os.path.exists(os.path.join(ROOT, "rel2"))
    script = tmp_path / "x.py"
    script.write_text("open('ran', 'w').close()\n")
    proc = _cipedem("run", "../" * 8 + str(script)[1:-3], cwd=tmp_path)
    print(proc.stderr.splitlines()[0])
    assert proc.returncode == 2 and "is a path; give a case name" in proc.stderr
    assert not (tmp_path / "ran").exists() and not os.path.exists(os.path.join(ROOT, "ran"))


@pytest.mark.mpi
def test_sigterm_to_cipedem_run_ends_its_children(tmp_path):
    """Row 13: SIGTERM to `cipedem run` reaches mpiexec and both ranks (they went on running,
    orphaned): they write the last record and a checkpoint, every process ends, the status
    is 143 (rows 12/13: 128 + SIGTERM)."""
    out = tmp_path / "run"
    proc = _cipedem("run", "dam_break", "-n", "2", "--cells", "48", "--end-time", "5", "--log-every", "5",
                    "--quiet", "--no-frames", "--output", out, cwd=tmp_path, wait=False)
    lines = []
    for line in proc.stdout:
        lines.append(line)
        if line.startswith("step=10 "):
            break
    mpiexec = [int(p) for p in subprocess.run(["pgrep", "-P", str(proc.pid)], capture_output=True,
                                              text=True).stdout.split()]
    ranks = [int(p) for m in mpiexec for p in subprocess.run(["pgrep", "-P", str(m)], capture_output=True,
                                                             text=True).stdout.split()]
    assert len(mpiexec) == 1 and len(ranks) == 2, (mpiexec, ranks)
    proc.send_signal(signal.SIGTERM)
    t0 = time.perf_counter()
    rest = proc.communicate(timeout=120)[0]
    wall = time.perf_counter() - t0
    from cipedem.io.folder import _alive
    left = [p for p in mpiexec + ranks if _alive(p)]
    with h5py.File(out / CK, "r") as f:
        ck_step = int(f.attrs["step"])
    print(f"SIGTERM to cipedem run: exit {proc.returncode} after {wall:.2f} s; processes left {left}; "
          f"checkpoint at step {ck_step}, records {_steps(out / H5)[-3:]}")
    assert proc.returncode == 128 + signal.SIGTERM, "".join(lines) + rest
    assert left == []
    assert "stopped by SIGTERM" in rest and _steps(out / H5)[-1] == ck_step >= 10


def test_missing_validation_data_found_at_start_up(tmp_path):
    """Row 21: without the validation data the dam break says so before its first step and
    skips the comparison (it failed at its end, in the report); the run's files are whole."""
    out = tmp_path / "run"
    env = dict(_child_env(), CIPEDEM_VALIDATION=str(tmp_path / "nowhere"))
    proc = subprocess.run([sys.executable, os.path.join(ROOT, "cases", "dam_break.py"), "--output", str(out),
                           "--cells", "8", "--end-time", "0.05", "--log-every", "1", "--quiet", "--no-frames"],
                          cwd=ROOT, env=env, capture_output=True, text=True, timeout=300)
    _ok(proc)
    lines = (proc.stderr).splitlines()
    notes = [k for k, line in enumerate(lines) if "the comparison with Martin & Moyce is skipped" in line]
    first_step = next(k for k, line in enumerate(lines) if line.startswith("step="))
    print(lines[notes[0]] if notes else proc.stderr[-2000:])
    assert len(notes) == 1 and notes[0] < first_step and "mm1952_n2_2_front_table2.csv" in lines[notes[0]]
    # the start-up line gives the memory estimate (row 16): 8² cells and one rank's base
    start = next(line for line in lines if line.startswith("grid 8x8 cells"))
    assert "; memory estimate 210 MB (1064 B a cell, with the fluid, 210 MB a rank) of " in start, start
    with open(out / "dam_break_results.json") as fh:
        res = json.load(fh)
    assert "front_rms_shifted" not in res and res["steps"] == _steps(out / H5)[-1] > 0


@pytest.fixture
def small_disk(tmp_path):
    """A tmpfs of a given size under tmp_path (needs the right to mount: root here; skipped
    otherwise), unmounted afterwards."""
    mounted = []

    def make(size):
        where = tmp_path / f"disk_{size}"
        where.mkdir()
        proc = subprocess.run(["mount", "-t", "tmpfs", "-o", f"size={size}", "tmpfs", str(where)],
                              capture_output=True, text=True)
        if proc.returncode != 0:
            pytest.skip(f"cannot mount a small tmpfs here: {proc.stderr.strip()}")
        mounted.append(where)
        return where

    yield make
    for where in mounted:
        subprocess.run(["umount", "-l", str(where)], capture_output=True)


def _stopped_cleanly(proc, out):
    text = proc.stdout + proc.stderr
    stops = [line for line in text.splitlines() if line.startswith("stopped at")]
    print(f"exit {proc.returncode}: {stops}")
    assert proc.returncode == 3 and "Traceback" not in text and "Segmentation" not in text, text[-3000:]
    assert len(stops) == 1 and "writing the output in" in stops[0]
    left = sorted(os.listdir(out))
    assert not [n for n in left if n.endswith(".tmp")] and ".cipedem.lock" not in left, left
    return stops[0]


def test_full_disk_while_writing_records(small_disk):
    """Row 9: a 2 MB disk fills while the records are written (in the XDMF index): the
    message once with the OS's reason, exit 3, no traceback, no .tmp left, and the HDF5 file
    readable with every record it says, its sensors to the last of them."""
    out = small_disk("2m") / "run"
    proc = subprocess.run([sys.executable, os.path.join(ROOT, "cases", "dam_break.py"), "--output", str(out),
                           "--cells", "32", "--end-time", "0.4", "--output-interval", "0.01", "--quiet",
                           "--no-frames"], cwd=ROOT, env=_child_env(), capture_output=True, text=True, timeout=300)
    stop = _stopped_cleanly(proc, out)
    assert "No space left on device" in stop
    kept = int(stop.split("the records up to step ")[1].split()[0])
    assert _steps(out / H5)[-1] == kept
    with h5py.File(out / H5, "r") as f:
        assert int(f["sensors/front/step"][-1]) >= kept and np.isfinite(f["steps"][f"{kept:08d}"]["fields/p"][...]).all()


@pytest.mark.mpi
def test_full_disk_during_a_checkpoint_then_resume(small_disk, tmp_path):
    """Row 10: on 2 ranks the disk (300 kB) fills while a checkpoint is written: no segfault,
    no MPI_ABORT, exit 3, the message names the last checkpoint, which is whole; with the
    folder moved to a disk with room, the run resumes from it."""
    from cipedem.testing import mpiexec_command
    out = small_disk("300k") / "run"
    args = ["--cells", "32", "--end-time", "0.1", "--output-interval", "0.2", "--checkpoint-interval", "0.02",
            "--quiet", "--no-frames"]
    proc = subprocess.run(mpiexec_command(2) + [sys.executable, os.path.join(ROOT, "cases", "dam_break.py"),
                                                "--output", str(out), *args],
                          cwd=ROOT, env=_child_env(), capture_output=True, text=True, timeout=300)
    stop = _stopped_cleanly(proc, out)
    assert "MPI_ABORT" not in proc.stdout + proc.stderr
    ck_step = int(stop.split(f"{CK} (step ")[1].split(")")[0])
    with h5py.File(out / CK, "r") as f:
        assert int(f.attrs["step"]) == ck_step > 0
    roomy = tmp_path / "roomy"
    shutil.copytree(out, roomy)
    _ok(_case(roomy, *args, "--restart", roomy / CK))
    with h5py.File(roomy / H5, "r") as f:
        assert json.loads(f.attrs["resumed"])[0]["step"] == ck_step
        assert float(f["steps"][f"{_steps(roomy / H5)[-1]:08d}"].attrs["time"]) == pytest.approx(0.1)


@pytest.mark.mpi
def test_one_rank_stopped_the_other_ends_the_run(tmp_path):
    """Row 11: SIGSTOP to one rank of 2 (the other waited forever at 100 % CPU): with
    --watchdog 3 the waiting rank's watchdog says why, once, and ends it; Open MPI ends the
    stopped one and the job, within seconds; the records written so far are readable."""
    from cipedem.io.folder import _alive
    from cipedem.testing import mpiexec_command
    out = tmp_path / "run"
    cmd = mpiexec_command(2) + [sys.executable, os.path.join(ROOT, "cases", "dam_break.py"), "--cells", "24",
                                "--end-time", "5", "--log-every", "5", "--output-interval", "0.05", "--output",
                                str(out), "--quiet", "--no-frames", "--watchdog", "3"]
    proc = subprocess.Popen(cmd, cwd=ROOT, env=_child_env(), stdout=subprocess.PIPE, stderr=subprocess.STDOUT,
                            text=True)
    for line in proc.stdout:
        if line.startswith("step=10 "):
            break
    ranks = [int(p) for p in subprocess.run(["pgrep", "-P", str(proc.pid)], capture_output=True,
                                            text=True).stdout.split()]
    assert len(ranks) == 2
    os.kill(ranks[1], signal.SIGSTOP)
    t0 = time.perf_counter()
    try:
        rest = proc.communicate(timeout=60)[0]
        wall = time.perf_counter() - t0
        while [p for p in ranks if _alive(p)] and time.perf_counter() - t0 < wall + 10:
            time.sleep(0.2)                          # the stopped rank: ended by its watchdog
        gone = time.perf_counter() - t0
        left = [p for p in ranks if _alive(p)]
    finally:
        if _alive(ranks[1]):
            os.kill(ranks[1], signal.SIGKILL)
    said = [line for line in rest.splitlines() if "watchdog: no step ended" in line]
    print(f"SIGSTOP to rank 1: exit {proc.returncode} after {wall:.1f} s, every rank gone after {gone:.1f} s; "
          f"{said}")
    assert proc.returncode != 0 and wall < 30
    assert len(said) == 1 and said[0].startswith("[rank 0 of 2] watchdog") and "another rank is stopped" in said[0]
    assert left == []
    steps = _steps(out / H5)
    assert len(steps) >= 2


def test_a_scene_with_variants_claims_its_variants_folder(tmp_path, monkeypatch):
    """A scene with variants (concave_body a/b, 3.3-3.5) names its run and its default folder
    by the variant before the folder is claimed: the lock and the refusal of another run's
    files are on out/NAME_VARIANT, where the run writes (they were on out/NAME, which the run
    never used)."""
    from cipedem import case
    monkeypatch.chdir(tmp_path)
    args = case.options("a scene", argv=["--variant", "b"], name="scene",
                        variant_name=lambda a: f"scene_{a.variant}",
                        extra=lambda p: p.add_argument("--variant", choices=("a", "b"), default="a"))
    assert args.name == "scene_b" and args.output == os.path.join("out", "scene_b")
    assert os.path.isfile(tmp_path / "out" / "scene_b" / ".cipedem.lock")
    assert not os.path.exists(tmp_path / "out" / "scene")
