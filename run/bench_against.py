"""A case on this checkout against the same case on another revision, back to back.

A speed claim on these machines holds only when both runs shared one invocation (the same
machine type runs 2x slower on some days).  This script checks out ``--base`` (a commit,
branch or tag) into a worktree of its own under /tmp, then runs ``cases/CASE.py ARGS`` on
each rank count of ``--ranks``, alternating base and this checkout ``--repeat`` times, each
run as its own process with ``--output`` in a fresh folder.  It prints one table: the tree,
the ranks, the wall time of each repeat, the fluid steps (from the run's log) and every
number of the results JSON (the scenes' include the EDEM sub-steps per step), with this
checkout's relative difference from the base.

    python run/bench_against.py --base 275f5e2 --ranks 1,2 dam_break_elastic_wall --variant a --no-frames

Run it alone on the machine (2 cores): ``flock /tmp/cipedem-cpu.lock python run/bench_against.py ...``.
"""
from __future__ import annotations

import argparse
import json
import os
import re
import subprocess
import sys
import tempfile
import time

ROOT = os.path.abspath(os.path.join(os.path.dirname(__file__), ".."))
sys.path.insert(0, os.path.join(ROOT, "src"))

from cipedem.testing import mpiexec_command  # noqa: E402

STEPS = re.compile(r"(\d+) steps in ([0-9.]+) s of wall time")


def worktree(rev: str) -> str:
    """A detached worktree of ``rev`` under /tmp (made once, reused while it matches)."""
    sha = subprocess.run(["git", "rev-parse", "--verify", f"{rev}^{{commit}}"], cwd=ROOT, check=True,
                         capture_output=True, text=True).stdout.strip()
    path = os.path.join(tempfile.gettempdir(), f"cipedem-base-{sha[:12]}")
    if not os.path.isdir(path):
        subprocess.run(["git", "worktree", "add", "--detach", path, sha], cwd=ROOT, check=True,
                       capture_output=True, text=True)
    return path


def run(tree: str, ranks: int, case: str, args, out: str) -> dict:
    """One run of the case from ``tree``: wall time, steps and its results JSON."""
    env = dict(os.environ)
    env["PYTHONPATH"] = os.pathsep.join((os.path.join(tree, "src"), tree))
    env["NUMBA_CACHE_DIR"] = os.path.join(tree, ".numba_cache")
    cmd = [sys.executable, os.path.join(tree, "cases", f"{case}.py"), *args, "--output", out, "--quiet"]
    if ranks > 1:
        cmd = mpiexec_command(ranks) + cmd
    t0 = time.perf_counter()
    proc = subprocess.run(cmd, cwd=tree, env=env, capture_output=True, text=True)
    wall = time.perf_counter() - t0
    if proc.returncode != 0:
        raise SystemExit(f"{' '.join(cmd)} failed ({proc.returncode}):\n{proc.stderr[-3000:]}")
    log = proc.stdout + proc.stderr
    found = STEPS.search(log)
    res = {}
    for name in os.listdir(out):
        if name.endswith("_results.json"):
            with open(os.path.join(out, name)) as fh:
                res = {k: v for k, v in json.load(fh).items() if isinstance(v, (int, float)) and not isinstance(v, bool)}
    return dict(wall=wall, steps=int(found.group(1)) if found else None, results=res)


def main(argv=None) -> None:
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0], allow_abbrev=False)
    p.add_argument("--base", required=True, help="the revision to compare with (commit, branch, tag)")
    p.add_argument("--ranks", default="1", help="rank counts, comma-separated (default 1)")
    p.add_argument("--repeat", type=int, default=1, help="runs of each tree per rank count, alternating")
    p.add_argument("case", help="case script name (cases/CASE.py)")
    a, case_args = p.parse_known_args(argv)
    if not os.path.isfile(os.path.join(ROOT, "cases", f"{a.case}.py")):
        p.error(f"case: no cases/{a.case}.py")
    if a.repeat < 1:
        p.error(f"--repeat must be >= 1, got {a.repeat}")
    trees = {"base": worktree(a.base), "this": ROOT}
    rows = []
    with tempfile.TemporaryDirectory() as tmp:
        for ranks in [int(r) for r in a.ranks.split(",")]:
            got = {"base": [], "this": []}
            for k in range(a.repeat):
                for name, tree in trees.items():
                    out = os.path.join(tmp, f"{name}_{ranks}_{k}")
                    got[name].append(run(tree, ranks, a.case, case_args, out))
                    print(f"{name} ({a.base if name == 'base' else 'this checkout'}), {ranks} rank(s), "
                          f"repeat {k + 1}: {got[name][-1]['wall']:.1f} s", flush=True)
            rows.append((ranks, got))
    print(f"\n{a.case} {' '.join(case_args)}: base {a.base} against this checkout\n")
    print("| ranks | tree | wall (s) | steps | " + " | ".join(sorted(rows[0][1]["base"][0]["results"])) + " |")
    print("|---" * (4 + len(rows[0][1]["base"][0]["results"])) + "|")
    for ranks, got in rows:
        base = got["base"][0]["results"]
        for name in ("base", "this"):
            r = got[name]
            walls = " / ".join(f"{x['wall']:.1f}" for x in r)
            cells = []
            for key in sorted(base):
                v = r[0]["results"].get(key)
                if v is None:
                    cells.append("-")
                elif name == "this" and base[key] not in (0, None) and isinstance(v, float):
                    cells.append(f"{v:.6g} ({v / base[key] - 1:+.2%})")
                else:
                    cells.append(f"{v:.6g}")
            print(f"| {ranks} | {name} | {walls} | {r[0]['steps']} | " + " | ".join(cells) + " |")


if __name__ == "__main__":
    main()
