"""``kill -9`` in the middle of a run, then resume.

A run writes a checkpoint every ``--checkpoint-interval`` of simulated time; it is killed
(SIGKILL to every rank: nothing of the driver runs) after it has written records past its
last checkpoint.  The output file must then still be readable, and the run resumed with
``--restart OUT/NAME_checkpoint.h5 --output OUT`` must append to that file (the records past
the checkpoint removed and computed again, those before kept, never the file overwritten)
and end with the same file as a run that was never interrupted: every record and every
sensor sample bit-identical (the tree of ``/steps`` and ``/sensors``, dataset by dataset,
attribute by attribute).  The root attribute ``resumed`` lists the restart.
"""
import json
import os
import signal
import subprocess
import sys
import time

import h5py
import pytest

from cipedem.simulation import FREEZE_ENV
from cipedem.testing import ROOT, _child_env, mpiexec_command
from tests.cases.helpers import run_case
from tests.io.h5compare import contents

SCENES = {
    # name: (arguments, the step after which to kill)
    "dam_break": (["--cells", "32", "--end-time", "0.6", "--output-interval", "0.02",
                   "--checkpoint-interval", "0.1"], 0.35),
    "block_impact": (["--end-time", "0.12", "--output-interval", "0.01", "--checkpoint-interval", "0.03"], 0.07),
    # coupled, with sensors (the scene monitor, the body's motion, two gauges, the concavity)
    "concave_body": (["--variant", "a", "--cells", "40", "--end-time", "0.1", "--output-interval", "0.02",
                      "--checkpoint-interval", "0.05"], 0.065),
}
STEM = {"concave_body": "concave_body_a"}   # the output files' stem where it is not the script's


def _kill_after(nprocs, name, out, args, t_kill):
    """Start the case with the driver's fault injection (:data:`cipedem.simulation.FREEZE_ENV`:
    after the first record at t >= t_kill every rank sleeps, past its writes), wait for its
    line, then stop the whole job at once (SIGSTOP to its process group) and SIGKILL it: the
    kill lands between writes, as a crash does with any probability.  A kill in the middle of
    an HDF5 write left the file unreadable: one rank's record half-written while the test
    looked up the ranks under load (the group heap), and, when the test killed on reading the
    record step's diagnostics line, a run on 2 ranks that had gone on into the next record's
    write by the time the line came through mpiexec (a truncated file, CI of 2026-12-25)."""
    cmd = [sys.executable, os.path.join(ROOT, "cases", f"{name}.py"), "--output", str(out), "--log-every", "1",
           "--quiet", *args]
    if nprocs > 1:
        cmd = mpiexec_command(nprocs) + cmd
    interval = float(args[args.index("--output-interval") + 1])
    env = dict(_child_env(), **{FREEZE_ENV: repr(t_kill)})
    proc = subprocess.Popen(cmd, cwd=ROOT, env=env, stdout=subprocess.PIPE, stderr=subprocess.STDOUT,
                            text=True, start_new_session=True)
    t, frozen = 0.0, False
    for line in proc.stdout:
        if line.startswith("frozen after the record"):
            frozen = True
            break
        fields = dict(kv.split("=", 1) for kv in line.split() if "=" in kv)
        if "t" in fields:
            t = float(fields["t"])
    os.killpg(proc.pid, signal.SIGSTOP)   # mpiexec and its ranks share the session's group
    ranks = ([proc.pid] if nprocs == 1 else
             [int(p) for p in subprocess.run(["pgrep", "-P", str(proc.pid)], capture_output=True,
                                             text=True).stdout.split()])
    for pid in ranks:
        os.kill(pid, signal.SIGKILL)
    os.killpg(proc.pid, signal.SIGKILL)
    proc.wait(timeout=60)
    assert frozen and t >= t_kill, f"the run ended before t = {t_kill}"
    k = round(t / interval)
    assert abs(t - k * interval) <= 1e-9 * max(1.0, t), f"frozen at t = {t}, not at a record"
    return t


def _steps(path):
    with h5py.File(path, "r") as f:
        return sorted(int(g.attrs["step"]) for g in f["steps"].values())


@pytest.mark.mpi
@pytest.mark.parametrize("script, nprocs", [("dam_break", 1), ("dam_break", 2), ("block_impact", 2),
                                            pytest.param("concave_body", 2, marks=pytest.mark.slow)])  # 21-32 s
def test_kill_then_resume_is_bit_identical(script, nprocs, tmp_path):
    args, t_kill = SCENES[script]
    name = STEM.get(script, script)
    whole, cut = tmp_path / "whole", tmp_path / "cut"
    run_case(nprocs, script, whole, *args)
    t = _kill_after(nprocs, script, cut, args, t_kill)
    h5, ck = cut / f"{name}.h5", cut / f"{name}_checkpoint.h5"
    before = _steps(h5)                              # readable after the kill
    gauges = _sensor_prefix(h5, whole / f"{name}.h5", before[-1])
    csvs = _csv_prefix(cut, whole)
    with h5py.File(ck, "r") as f:
        ck_step, ck_t = int(f.attrs["step"]), float(f.attrs["time"])
    run_case(nprocs, script, cut, *args, "--restart", str(ck))
    after, reference = contents(h5), contents(whole / f"{name}.h5")
    kept = [k for k in reference if k.startswith(("/steps", "/sensors"))]
    differ = sorted(k for k in set(kept) | {k for k in after if k.startswith(("/steps", "/sensors"))}
                    if after.get(k) != reference.get(k))
    with h5py.File(h5, "r") as f:
        resumed = json.loads(f.attrs["resumed"])
    print(f"{name} on {nprocs} rank(s): killed at t = {t:.4g} s with records to step {before[-1]}, "
          f"checkpoint at step {ck_step} (t = {ck_t:.4g} s); resumed: {len(kept)} objects compared, "
          f"{len(differ)} differ; records {len(_steps(h5))} (uninterrupted {len(_steps(whole / f'{name}.h5'))})")
    print(f"  after the kill: sensors {gauges} and CSVs {csvs} on disk up to the last record "
          f"(step {before[-1]}), bit-identical to the uninterrupted run's")
    assert before[-1] > ck_step, "the kill came before a record past the checkpoint: no test of the removal"
    assert differ == [], differ[:10]
    assert [r["step"] for r in resumed] == [ck_step]
    for csv in csvs:                                 # the resumed CSVs: the uninterrupted run's text
        assert (cut / csv).read_text() == (whole / csv).read_text(), csv


def _sensor_prefix(cut, whole, last_step):
    """After the kill, each sensor of the cut file holds the samples of the uninterrupted
    run up to at least the last record's step, bit for bit (not only at the
    end: a killed run keeps its gauges); returns ``{sensor: samples}``."""
    out = {}
    with h5py.File(cut, "r") as a, h5py.File(whole, "r") as b:
        assert "sensors" in a, "no sensors in the file after the kill"
        for s in b["sensors"]:
            n = len(a["sensors"][s]["t"])
            assert n > 0 and int(a["sensors"][s]["step"][-1]) >= last_step, (s, n)
            for c in b["sensors"][s]:
                x, y = a["sensors"][s][c][...], b["sensors"][s][c][:n]
                assert x.dtype == y.dtype and x.tobytes() == y.tobytes(), (s, c)
            out[s] = n
    return out


def _csv_prefix(cut, whole):
    """Each sensor CSV of the killed run is a prefix of the uninterrupted run's, to at least
    the last record; returns the CSVs' names."""
    names = sorted(n for n in os.listdir(whole) if n.endswith(".csv"))
    for n in names:
        got, ref = (cut / n).read_text(), (whole / n).read_text()
        assert got.count("\n") > 1 and ref.startswith(got), n
    return names
