"""What the coupling costs: the §3.3 dam break on an elastic wall against the same dam break
without the wall, on the same grid, back to back in one invocation, against the target that the coupled dam break on an elastic
wall cost at most 1.25 times the fluid-only dam break at the same grid (docs/performance.md).

Runs ``cases/dam_break_elastic_wall.py --variant none`` (fluid only), ``--variant a`` (the
wall clamped at its base) and ``--variant b`` (free) as processes under ``mpiexec -n RANKS``
and prints, per run: fluid steps, wall time of the whole process and of the driver's loop,
CPU time of the processes (all ranks: a rank that waits for its partner spins, so on a
shared machine compare CPU and wall), wall ms per fluid step, the driver's per-stage shares
(its summary line) and the ratios to the fluid-only run.  The coupled runs take more fluid
steps when the wall's particles limit Δt (eq. 40); the ratio per step is printed too.

    python run/bench_coupling_cost.py [--cells 120] [--end-time 0.15] [--ranks 1] [--variants none,a,b]

Run it alone (the machine has 2 cores): ``flock /tmp/cipedem-cpu.lock python run/bench_coupling_cost.py``.
"""
from __future__ import annotations

import argparse
import json
import os
import re
import sys
import tempfile
import time

ROOT = os.path.abspath(os.path.join(os.path.dirname(__file__), ".."))
sys.path.insert(0, os.path.join(ROOT, "src"))

from cipedem.testing import timed_case  # noqa: E402

SUMMARY = re.compile(r"(\d+) steps in ([\d.]+) s of wall time \(([^)]*)\)")


def run(variant: str, cells: int, end_time: float, ranks: int, out: str) -> dict:
    proc, wall, cpu = timed_case(ranks, "dam_break_elastic_wall.py", "--variant", variant, "--cells", cells,
                                 "--end-time", end_time, "--output", out, "--quiet")
    m = SUMMARY.search(proc.stdout + proc.stderr)
    steps, loop, shares = int(m.group(1)), float(m.group(2)), m.group(3)
    with open(os.path.join(out, f"dam_break_elastic_wall_{variant}_results.json")) as fh:
        res = json.load(fh)
    return dict(variant=variant, steps=steps, wall=wall, loop=loop, cpu=cpu, shares=shares,
                substeps=res.get("substeps_mean", 0.0), drift=res.get("drift_end", 0.0))


def main() -> None:
    ap = argparse.ArgumentParser(allow_abbrev=False, description=__doc__.splitlines()[0])
    ap.add_argument("--cells", type=int, default=120)
    ap.add_argument("--end-time", type=float, default=0.15)
    ap.add_argument("--ranks", type=int, default=1)
    ap.add_argument("--variants", default="none,a,b")
    a = ap.parse_args()
    rows = []
    with tempfile.TemporaryDirectory() as tmp:
        for v in a.variants.split(","):
            rows.append(run(v, a.cells, a.end_time, a.ranks, os.path.join(tmp, v)))
            r = rows[-1]
            print(f"# {v}: {r['steps']} steps, {r['wall']:.2f} s wall, {r['cpu']:.2f} s CPU ({r['shares']})",
                  flush=True)
    ref = next((r for r in rows if r["variant"] == "none"), rows[0])
    print(f"\n§3.3 dam break, {a.cells} cells across, to t = {a.end_time} s, {a.ranks} rank(s); "
          f"ratios to the run without the wall ({time.strftime('%Y-%m-%d %H:%M')}, load {os.getloadavg()[0]:.1f})\n")
    print("| variant | steps | N_d mean | wall (s) | loop (s) | CPU (s) | ms/step | loop ratio | CPU ratio | "
          "per-step ratio | stage shares |")
    print("|---|---|---|---|---|---|---|---|---|---|---|")
    for r in rows:
        per = 1e3 * r["loop"] / r["steps"]
        per_ref = 1e3 * ref["loop"] / ref["steps"]
        print(f"| {r['variant']} | {r['steps']} | {r['substeps']:.1f} | {r['wall']:.2f} | {r['loop']:.2f} | "
              f"{r['cpu']:.2f} | {per:.2f} | {r['loop'] / ref['loop']:.2f} | {r['cpu'] / ref['cpu']:.2f} | "
              f"{per / per_ref:.2f} | {r['shares']} |")


if __name__ == "__main__":
    main()
