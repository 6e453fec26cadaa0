"""Run a function or a case under ``mpiexec -n N`` and bring its results back for comparison.

A test writes a function ``f(**kwargs) -> dict`` that every rank calls; it returns the same
dictionary of arrays on every rank (fields gathered with :meth:`Grid.gather`, particles sorted
by global id with :meth:`ParticleLayer.gather`).  :func:`run_mpi` launches it on ``nprocs``
ranks in a fresh interpreter and returns rank 0's dictionary, so a test can compare 1, 2 and 3
ranks::

    r1 = run_mpi(1, "tests.parallel.test_halo:scene", n=16)
    r2 = run_mpi(2, "tests.parallel.test_halo:scene", n=16)
    assert np.array_equal(r1["p"], r2["p"])

Command line (used by :func:`run_mpi`): ``python -m cipedem.testing MODULE:FUNC OUT.npz KWARGS_JSON``.
"""
from __future__ import annotations

import importlib
import json
import os
import subprocess
import sys
import tempfile
from typing import Dict

import numpy as np

ROOT = os.path.abspath(os.path.join(os.path.dirname(__file__), "..", ".."))


def mpiexec_command(nprocs: int):
    """The mpiexec prefix for ``nprocs`` ranks (oversubscribing the 2-core machines)."""
    return ["mpiexec", "--oversubscribe", "-n", str(nprocs)]


def _child_env():
    """Python's copy of the environment as it was at start-up.

    Once this process has initialised MPI (any test that built a Grid), Open MPI has added
    its singleton's variables to the C environment; a child ``mpiexec`` that inherits them
    fails silently.  ``os.environ`` does not see those additions, so pass it explicitly.
    """
    env = dict(os.environ)
    env["PYTHONPATH"] = ROOT + os.pathsep + env.get("PYTHONPATH", "")
    return env


def run_mpi(nprocs: int, target: str, timeout: float = 900, **kwargs) -> Dict[str, np.ndarray]:
    """Run ``target`` ("module:function") on ``nprocs`` ranks; return its result dictionary."""
    with tempfile.TemporaryDirectory() as tmp:
        out = os.path.join(tmp, "result.npz")
        cmd = mpiexec_command(nprocs) + [sys.executable, "-m", "cipedem.testing", target, out, json.dumps(kwargs)]
        proc = subprocess.run(cmd, cwd=ROOT, env=_child_env(), capture_output=True, text=True, timeout=timeout)
        if proc.returncode != 0:
            raise RuntimeError(f"{' '.join(cmd)} failed ({proc.returncode}):\n{proc.stdout[-4000:]}\n{proc.stderr[-4000:]}")
        with np.load(out, allow_pickle=False) as z:
            return {k: z[k] for k in z.files}


def run_script(nprocs: int, script: str, *args: str, timeout: float = 900) -> subprocess.CompletedProcess:
    """Run a case script (path relative to the repository) on ``nprocs`` ranks."""
    cmd = mpiexec_command(nprocs) + [sys.executable, os.path.join(ROOT, script), *args]
    proc = subprocess.run(cmd, cwd=ROOT, env=_child_env(), capture_output=True, text=True, timeout=timeout)
    if proc.returncode != 0:
        raise RuntimeError(f"{' '.join(cmd)} failed ({proc.returncode}):\n{proc.stdout[-4000:]}\n{proc.stderr[-4000:]}")
    return proc


def timed_case(nprocs: int, script: str, *args: str):
    """Run ``cases/SCRIPT`` with ``args`` on ``nprocs`` ranks for a benchmark; returns the
    finished process, its wall time and the CPU time of all its processes (s).  Exits with the
    command and its error output if it failed."""
    import resource
    import time

    def cpu():
        r = resource.getrusage(resource.RUSAGE_CHILDREN)
        return r.ru_utime + r.ru_stime

    cmd = [sys.executable, os.path.join(ROOT, "cases", script), *map(str, args)]
    if nprocs > 1:
        cmd = mpiexec_command(nprocs) + cmd
    cpu0, t0 = cpu(), time.perf_counter()
    proc = subprocess.run(cmd, cwd=ROOT, env=_child_env(), capture_output=True, text=True)
    wall, used = time.perf_counter() - t0, cpu() - cpu0
    if proc.returncode != 0:
        raise SystemExit(f"{' '.join(cmd)} failed ({proc.returncode}):\n{proc.stderr[-3000:]}")
    return proc, wall, used


def _main(argv):
    target, out, kwargs = argv[1], argv[2], json.loads(argv[3]) if len(argv) > 3 else {}
    mod, func = target.split(":")
    if ROOT not in sys.path:
        sys.path.insert(0, ROOT)
    result = getattr(importlib.import_module(mod), func)(**kwargs)
    from .parallel.collectives import world_rank
    if world_rank() == 0:
        np.savez(out, **{k: np.asarray(v) for k, v in (result or {}).items()})


if __name__ == "__main__":
    _main(sys.argv)
