"""The paper's nine scenes on 1 and on 2 ranks, back to back in one invocation: does the second
core pay, and where it does not, what stops it.

Each scene (``cases/SCRIPT.py --variant V`` at its default grid, ``--no-frames``) runs as its own
process on 1 rank, then on 2 (``mpiexec -n 2``), ``--repeat`` times alternating, each with
``--output`` in a fresh folder.  Printed per scene: the fluid steps and the EDEM sub-steps a
step, the best wall time of the whole process on each rank count, the speed-up (1 rank over 2)
against the target of issue #25 (1.3, and 1.5 for §3.3-§3.5), and the driver's loop time
(without the start-up: imports, set-up, numba's cached kernels) and its per-stage shares on 1
and on 2 ranks (its summary line), which say where the second rank's
time goes: the fluid stages (advection, pressure) halve their work, the EDEM's sub-steps each
exchange ghost particles on 2 ranks (one message a sub-step) where on 1 rank they run inside
one numba call until a rebuild.

    python run/bench_scenes.py [--scenes 3.1a,3.3a,...] [--end-time T] [--repeat 1]

``--end-time`` shortens every scene to T seconds of simulated time (the default: each scene's
own end, 11-90 s a run on this machine).  Run it alone (2 cores):
``flock /tmp/cipedem-cpu.lock python run/bench_scenes.py``.
"""
from __future__ import annotations

import argparse
import glob
import json
import os
import re
import sys
import tempfile
import time

ROOT = os.path.abspath(os.path.join(os.path.dirname(__file__), ".."))
sys.path.insert(0, os.path.join(ROOT, "src"))

from cipedem.testing import timed_case  # noqa: E402

#: the paper's scenes: label -> (script, variant, the issue's speed-up target on 2 ranks)
SCENES = {
    "3.1a": ("concave_body.py", "a", 1.3), "3.1b": ("concave_body.py", "b", 1.3),
    "3.2": ("body_and_particles.py", None, 1.3),
    "3.3a": ("dam_break_elastic_wall.py", "a", 1.5), "3.3b": ("dam_break_elastic_wall.py", "b", 1.5),
    "3.4a": ("flow_upright_wall.py", "a", 1.5), "3.4b": ("flow_upright_wall.py", "b", 1.5),
    "3.5a": ("flow_inclined_plate.py", "a", 1.5), "3.5b": ("flow_inclined_plate.py", "b", 1.5),
}
SUMMARY = re.compile(r"(\d+) steps in ([\d.]+) s of wall time \(([^)]*)\)")


def run(label: str, ranks: int, end_time, out: str) -> dict:
    script, variant, _ = SCENES[label]
    args = ["--no-frames", "--quiet", "--output", out] + (["--variant", variant] if variant else [])
    if end_time is not None:
        args += ["--end-time", end_time]
    proc, wall, cpu = timed_case(ranks, script, *args)
    text = proc.stdout + proc.stderr
    m = SUMMARY.search(text)
    if m is None:
        raise SystemExit(f"{label} on {ranks} rank(s): no summary line in its output:\n{text[-2000:]}")
    found = glob.glob(os.path.join(out, "*_results.json"))
    with open(found[0]) as fh:
        substeps = json.load(fh).get("substeps_mean", float("nan"))
    return dict(steps=int(m.group(1)), loop=float(m.group(2)), shares=m.group(3), wall=wall, cpu=cpu,
                substeps=float(substeps))


def main() -> None:
    ap = argparse.ArgumentParser(allow_abbrev=False, description=__doc__.splitlines()[0])
    ap.add_argument("--scenes", default=",".join(SCENES), help=f"comma-separated, of {', '.join(SCENES)}")
    ap.add_argument("--end-time", type=float, default=None, help="simulated time of every scene (s)")
    ap.add_argument("--repeat", type=int, default=1)
    a = ap.parse_args()
    labels = a.scenes.split(",")
    unknown = [s for s in labels if s not in SCENES]
    if unknown:
        raise SystemExit(f"--scenes: unknown {', '.join(unknown)} (choose from {', '.join(SCENES)})")
    started = time.strftime("%Y-%m-%d %H:%M")
    rows = {}
    with tempfile.TemporaryDirectory() as tmp:
        for label in labels:
            runs = {1: [], 2: []}
            for k in range(a.repeat):
                for ranks in (1, 2):
                    r = run(label, ranks, a.end_time, os.path.join(tmp, f"{label}-{ranks}-{k}"))
                    runs[ranks].append(r)
                    print(f"# {label}, {ranks} rank(s): {r['steps']} steps, N_d {r['substeps']:.1f}, "
                          f"{r['wall']:.2f} s wall, {r['cpu']:.2f} s CPU ({r['shares']})", flush=True)
            rows[label] = runs
    print(f"\nThe paper's scenes on 1 and 2 ranks ({started} to {time.strftime('%H:%M')}, load "
          f"{os.getloadavg()[0]:.1f} at the end; best of {a.repeat}; "
          f"{'each to its own end time' if a.end_time is None else f'to t = {a.end_time} s'})\n")
    print("| scene | steps (1 / 2 ranks) | N_d a step | wall 1 rank (s) | wall 2 ranks (s) | speed-up | target | met | "
          "loop 1 / 2 ranks (s) | loop speed-up | stages, 1 rank | stages, 2 ranks |")
    print("|---|---|---|---|---|---|---|---|---|---|---|---|")
    for label, runs in rows.items():
        one = min(runs[1], key=lambda r: r["wall"])
        two = min(runs[2], key=lambda r: r["wall"])
        target = SCENES[label][2]
        speedup = one["wall"] / two["wall"]
        print(f"| {label} | {one['steps']} / {two['steps']} | {one['substeps']:.1f} | {one['wall']:.1f} | "
              f"{two['wall']:.1f} | {speedup:.2f} | {target} | {'yes' if speedup >= target else 'no'} | "
              f"{one['loop']:.1f} / {two['loop']:.1f} | {one['loop'] / two['loop']:.2f} | "
              f"{one['shares']} | {two['shares']} |")


if __name__ == "__main__":
    main()
