"""SIGTERM and SIGINT: the driver stops every rank at the same step, writes
the last record and a checkpoint, closes the file and exits with 128 + the signal's number.

Sent to ``mpiexec`` itself (2 ranks, a 60² dam break that would run for minutes): Open MPI
forwards the signal to the ranks and ends the job with status 1 once they exit; the
checkpoint and the HDF5 file are readable and the last record is the checkpoint's step.
Sent to one rank only: every rank stops at the same step (the flag is reduced over the ranks
each step) and the job's status is 143 (SIGTERM).  Measured: mpiexec exits 2.05 s after
SIGTERM or SIGINT (its own grace period), the checkpoint and the last record at the step the
ranks had reached (restarts from checkpoints are tested in tests/cases/test_restart.py).
"""
import os
import signal
import subprocess
import sys
import time

import h5py
import pytest

from cipedem.testing import ROOT, _child_env, mpiexec_command


def _start(out):
    cmd = mpiexec_command(2) + [sys.executable, os.path.join(ROOT, "cases", "dam_break.py"), "--cells", "60",
                                "--end-time", "5", "--log-every", "5", "--output", str(out)]
    proc = subprocess.Popen(cmd, cwd=ROOT, env=_child_env(), stdout=subprocess.PIPE, stderr=subprocess.STDOUT,
                            text=True)
    lines = []
    for line in proc.stdout:                     # wait until it is stepping
        lines.append(line)
        if line.startswith("step=10 "):
            break
    return proc, lines


def _check_output(out):
    with h5py.File(out / "dam_break_checkpoint.h5", "r") as ck:
        step = int(ck.attrs["step"])
    with h5py.File(out / "dam_break.h5", "r") as f:
        last = max(int(f["steps"][k].attrs["step"]) for k in f["steps"])
    return step, last


@pytest.mark.mpi
@pytest.mark.parametrize("sig", [signal.SIGTERM, signal.SIGINT])
def test_signal_to_mpiexec_leaves_a_checkpoint(sig, tmp_path):
    proc, _ = _start(tmp_path)
    proc.send_signal(sig)
    t0 = time.perf_counter()
    proc.communicate(timeout=60)   # the rest of its output, until it exits
    wall = time.perf_counter() - t0
    step, last = _check_output(tmp_path)
    print(f"{sig.name} to mpiexec: exit {proc.returncode} after {wall:.2f} s; checkpoint at step {step}, "
          f"last record step {last}")
    assert proc.returncode != 0
    assert step >= 10 and last == step


@pytest.mark.mpi
def test_signal_to_one_rank_stops_every_rank(tmp_path):
    proc, _ = _start(tmp_path)
    ranks = subprocess.run(["pgrep", "-P", str(proc.pid)], capture_output=True, text=True).stdout.split()
    assert len(ranks) == 2, ranks
    os.kill(int(ranks[1]), signal.SIGTERM)
    rest = proc.communicate(timeout=60)[0]
    step, last = _check_output(tmp_path)
    print(f"SIGTERM to one rank: exit {proc.returncode}; checkpoint at step {step}, last record {last}")
    assert "stopped by SIGTERM" in rest and f"step {step}:" in rest
    assert proc.returncode == 128 + signal.SIGTERM
    assert last == step
