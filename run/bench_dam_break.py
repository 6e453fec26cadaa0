"""Benchmark: dam break (a = 0.146 m, column a x 2a, tank 4a x 4a, water + air) to t = 0.4 s.

Runs 40², 80², 160² on 1 and 2 ranks (each in its own ``mpiexec``) and prints one table:
steps, wall time split into start-up (imports, numba cache load, grid, solver and initial
pressure), JIT (first step beyond a typical step), stepping; time per step split into
advection / pressure assembly / pressure solve / rest; front error vs Martin & Moyce
Table 2 with the gate shift ΔT = 0.175 and without; RMS difference of the front Z(T) from
the finest run; liquid volume drift.  Reference (DESIGN.md §6): interFoam 16.9 s at 80²
(1 core), 178 s at 160² (1 core), 103 s (2 cores), front RMS 4.1–4.2 % with the shift.

    python run/bench_dam_break.py [--sizes 40,80,160] [--ranks 1,2] [-- PETSc options]
"""
from __future__ import annotations

import json
import os
import subprocess
import sys
import time

T_START = time.perf_counter()
ROOT = os.path.abspath(os.path.join(os.path.dirname(__file__), ".."))
INTERFOAM = {(80, 1): 16.9, (160, 1): 178.0, (160, 2): 103.0}


def worker(n, t_end, extra):
    sys.path.insert(0, os.path.join(ROOT, "src"))
    sys.path.insert(0, os.path.join(ROOT, "cases"))
    import numpy as np
    import dam_break as db
    t_imp = time.perf_counter() - T_START
    t0 = time.perf_counter()
    grid, fs = db.build(n)
    t_build = time.perf_counter() - t0
    hist = {"t": [0.0], "front": [db.A], "drift": [0.0]}
    t1 = time.perf_counter()
    d = fs.step()
    t_first = time.perf_counter() - t1
    timers0 = dict(fs.timers)

    def record(s, d):
        xf, _ = db.front_and_height(s)
        hist["t"].append(s.t)
        hist["front"].append(xf)
        hist["drift"].append(d["drift"])

    record(fs, d)
    t2 = time.perf_counter()
    fs.run(t_end, callback=record)
    t_run = time.perf_counter() - t2
    nrest = fs.nstep - 1
    per = {k: (fs.timers[k] - timers0[k]) / max(nrest, 1) for k in fs.timers}
    t_typ = t_run / max(nrest, 1)
    e_s, _ = db.front_errors(hist["t"], hist["front"], db.SHIFT_T)
    e_n, _ = db.front_errors(hist["t"], hist["front"], 0.0)
    out = dict(n=n, ranks=grid.comm.size, steps=fs.nstep, startup=t_imp + t_build, jit=max(t_first - t_typ, 0.0),
               stepping=t_first + t_run, per_step=per, err_shift=e_s, err_noshift=e_n,
               drift=float(np.abs(hist["drift"]).max()), t=hist["t"], front=hist["front"],
               its=fs.pressure.total_iterations / max(fs.pressure.nsolves, 1))
    if grid.comm.rank == 0:
        print("RESULT " + json.dumps(out), flush=True)


def main():
    import numpy as np
    args = sys.argv[1:]
    petsc = []
    if "--" in args:
        k = args.index("--")
        args, petsc = args[:k], args[k + 1:]
    sizes, ranks = [40, 80, 160], [1, 2]
    for a, b in zip(args[::2], args[1::2]):
        if a == "--sizes":
            sizes = [int(x) for x in b.split(",")]
        elif a == "--ranks":
            ranks = [int(x) for x in b.split(",")]
    results = []
    for n in sizes:
        for r in ranks:
            cmd = ["mpiexec", "--oversubscribe", "-n", str(r), sys.executable, os.path.abspath(__file__),
                   "--worker", str(n)] + petsc
            t0 = time.perf_counter()
            p = subprocess.run(cmd, cwd=ROOT, capture_output=True, text=True)
            wall = time.perf_counter() - t0
            line = [l for l in p.stdout.splitlines() if l.startswith("RESULT ")]
            if p.returncode != 0 or not line:
                print(f"n={n} ranks={r} FAILED:\n{p.stdout[-2000:]}\n{p.stderr[-2000:]}")
                continue
            res = json.loads(line[0][7:])
            res["wall"] = wall
            results.append(res)
            print(f"  done n={n} ranks={r}: {wall:.1f} s", flush=True)
    A = 0.146
    fine = max(results, key=lambda q: (q["n"], -q["ranks"])) if results else None
    scale = np.sqrt(2 * 9.81 / A)
    hdr = (f"{'grid':>5} {'rk':>2} {'steps':>5} {'wall':>7} {'start':>6} {'JIT':>5} {'step':>7} "
           f"{'ms/step':>7} {'adv':>5} {'asm':>5} {'solve':>6} {'rest':>5} {'front%':>6} {'noshf%':>6} "
           f"{'dZfine':>6} {'drift%':>8} {'its':>4} {'vs iF':>6}")
    print(hdr)
    for q in results:
        ps = q["per_step"]
        ms = 1e3 * sum(ps.values())
        Tq = np.array(q["t"]) * scale
        Tf = np.array(fine["t"]) * scale
        Tc = np.linspace(0, min(Tq[-1], Tf[-1], 3.3), 200)
        dz = np.sqrt(np.mean((np.interp(Tc, Tq, np.array(q["front"]) / A)
                              - np.interp(Tc, Tf, np.array(fine["front"]) / A)) ** 2))
        ref = INTERFOAM.get((q["n"], q["ranks"]))
        ratio = f"{q['wall'] / ref:6.2f}" if ref else f"{'-':>6}"
        print(f"{q['n']:>4}² {q['ranks']:>2} {q['steps']:>5} {q['wall']:>7.2f} {q['startup']:>6.2f} "
              f"{q['jit']:>5.2f} {q['stepping']:>7.2f} {ms:>7.2f} {1e3 * ps['advection']:>5.2f} "
              f"{1e3 * ps['assembly']:>5.2f} {1e3 * ps['solve']:>6.2f} {1e3 * ps['rest']:>5.2f} "
              f"{100 * q['err_shift']:>6.2f} {100 * q['err_noshift']:>6.2f} {dz:>6.3f} "
              f"{100 * q['drift']:>8.1e} {q['its']:>4.1f} {ratio}")
    print("wall = whole mpiexec run; start = imports + numba cache load + grid/solver/initial pressure;\n"
          "front% = relative RMS vs Martin & Moyce Table 2 with dT = 0.175, noshf% without; dZfine = RMS of\n"
          f"Z(T) - Z_finest(T) over T <= 3.3 (finest: {fine['n']}² on {fine['ranks']} rank(s)); "
          "its = mean CG iterations per step;\nvs iF = wall / interFoam wall (target <= 0.33).")


if __name__ == "__main__":
    if len(sys.argv) > 2 and sys.argv[1] == "--worker":
        worker(int(sys.argv[2]), 0.4, {})
    else:
        main()
