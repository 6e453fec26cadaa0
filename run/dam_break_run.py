"""Run ``cases/dam_break.py`` unchanged (same command line) and report what the benchmarks need.

    mpiexec -n R python run/dam_break_run.py CASE_ARGS... [PETSc options]

The case script runs in this process exactly as ``python cases/dam_break.py CASE_ARGS``
would run it; afterwards rank 0 prints one line ``BENCH {json}`` with:
``to_results`` (s from this interpreter's start to the case's result lines, i.e. everything
but the PNG frames it renders afterwards), ``total`` (to the end of the script), the driver's
``timers`` (s per part of the step), ``steps``, the pressure solver's ``its`` (mean Krylov
iterations per solve) and ``setups`` (AMG hierarchies built), and per-rank ``cpu`` seconds
(process CPU time) and ``loop_cpu`` (CPU seconds of the driver's run: the cost model corrects
for an oversubscribed core with it), ``loop_wall``, ``loop_reductions`` (the global reductions
in it; PETSc counts its own messages under ``-log_view``), all three the driver's own
``Simulation.run_cost``, and peak ``rss_mb``.  Used by ``run/bench_dam_break.py`` and the
``run/dam_break_*.py`` studies.
"""
import json
import os
import resource
import runpy
import sys
import time

T0 = time.perf_counter()
ROOT = os.path.abspath(os.path.join(os.path.dirname(__file__), ".."))
sys.path.insert(0, os.path.join(ROOT, "src"))

import cipedem.case  # noqa: E402

_marks = {}
_report = cipedem.case.report


def _timed_report(sim, **results):
    out = _report(sim, **results)
    _marks["to_results"] = time.perf_counter() - T0
    return out


cipedem.case.report = _timed_report
case_path = os.path.join(ROOT, "cases", "dam_break.py")
sys.argv = [case_path] + sys.argv[1:]
g = runpy.run_path(case_path, run_name="__main__")
total = time.perf_counter() - T0
sim, fluid = g["sim"], g["fluid"]
ps = fluid.pressure_solver
cpu = time.process_time()
rss = resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024.0
comm = sim.grid.comm
cpus, rsss = comm.gather(cpu, root=0), comm.gather(rss, root=0)
loop_cpus = comm.gather(sim.run_cost.get("cpu", 0.0), root=0)
if comm.rank == 0:
    print("BENCH " + json.dumps(dict(
        to_results=_marks.get("to_results", total), total=total, timers=sim.timers, steps=sim.step_count,
        its=ps.total_iterations / max(ps.nsolves, 1), setups=getattr(ps, "nsetups", None),
        cpu=cpus, rss_mb=rsss, ranks=comm.size, loop_cpu=loop_cpus, loop_wall=sim.run_cost.get("wall"),
        loop_reductions=sim.run_cost.get("reductions"))), flush=True)
