"""EDEM throughput: particle-steps per second on 1 and 2 ranks (DESIGN.md §6; not a test).

Scenes (DESIGN.md §6, the LIGGGHTS comparison):
  * loose: a granular column of N disks of d = 2 mm, about twice as high as wide, settled
    under gravity between walls, then released onto a 1 m floor with end walls; linear
    spring-dashpot (k_n = 1e6 N/m, k_s = 2/7 k_n), restitution 0.5, friction 0.5,
    dt = t_c/10, skin 1 mm;
  * bonded: a hexagonally packed bonded block of about N disks (6 bonds per particle) of
    E = 1e6 Pa, nu = 0.25 dropped 5 mm onto the floor.
Timing covers the release phase only (the settled packing is computed once and cached in
out/). The rank blocks split the particles at their median x at the start.

Usage:  python run/bench_dem.py [--sizes 10000 40000] [--steps 5000] [--ranks 1 2] [--repeat 3]
(--steps is for 10,000 particles, scaled as 1/N) prints one line per run and a table of the
best and median rate of the repeats at the end.  Run it alone: the machine has 2 cores.
"""
import argparse
import json
import math
import os
import subprocess
import sys
import time

import numpy as np

ROOT = os.path.abspath(os.path.join(os.path.dirname(__file__), ".."))
sys.path.insert(0, os.path.join(ROOT, "src"))

D = 0.002


def _materials():
    from cipedem.solid import Material, damping_ratio_for_restitution
    grain = Material(k_n=1.0e6, k_s=2.0 / 7.0 * 1.0e6, density=2500.0, friction=0.5,
                     damping_ratio=damping_ratio_for_restitution(0.5), name="grain")
    solid = Material(E=1.0e6, nu=0.25, density=2500.0, beta=1.05, damping_ratio=0.1,
                     friction=0.5, name="solid")
    return grain, solid


def _dt(mat):
    m = mat.density * math.pi * (0.5 * D) ** 2
    return 0.1 * math.pi * math.sqrt(0.5 * m / mat.k_n)


def settled_column(n, comm):
    """Centres of a column of about n grains settled between walls (cached in out/).

    Up to 10,000 grains: a random packing (centres 1.1 d apart) settles under gravity with a
    background damping of 20/s (zero at rest, so the settled state is a true equilibrium) for
    twice the free-fall time of its height.  Larger columns (4 n0 grains) stack 2 x 2 copies of
    the settled n0 = n/4 column and settle again for the free-fall time of their height.
    """
    from cipedem.parallel.particles import ParticleLayer
    from cipedem.solid import Body, DEMSolver
    path = os.path.join(ROOT, "out", f"bench_dem_settled_{n}.npz")
    if os.path.exists(path):
        return np.load(path)["x"]
    grain, _ = _materials()
    if n > 10000:
        x0 = settled_column(n // 4, comm)
        W0 = x0[:, 0].max() + 0.5 * D
        H0 = x0[:, 1].max() + 0.5 * D
        tiles = [x0 + np.array([i * W0, j * (H0 + 0.1 * D)]) for j in range(2) for i in range(2)]
        x = np.concatenate(tiles)
        body = Body.from_points(x, D, grain)
        W, Hc = 2 * W0, 2 * H0 + 0.1 * D
        t_end = math.sqrt(2 * Hc / 9.81)
    else:
        wide = int(round(math.sqrt(n / 2.0)))
        high = int(round(n / wide))
        W = wide * 1.1 * D
        Hc = high * 1.1 * D
        body = Body.granular(0.0, 0.0, W, Hc, D, grain, packing="random", seed=1)
        t_end = 2.0 * math.sqrt(2 * Hc / 9.81)
    box = ((0.0, W + 1e-9), (0.0, Hc + D))
    layer = ParticleLayer(comm, np.linspace(0.0, W + 1e-9, comm.size + 1), [box[1][0], box[1][1]])
    s = DEMSolver(layer, box, [body], walls=("left", "right", "bottom"), dt=_dt(grain),
                  skin=0.5 * D, damping=20.0)
    while s.time < t_end:
        s.run(1000)
        line = s.log()
        if comm.rank == 0:
            print(f"settling: {line}", flush=True)
    x = s.gather(("x",))["x"]
    if comm.rank == 0:
        os.makedirs(os.path.dirname(path), exist_ok=True)
        np.savez(path, x=x)
    return x


def worker(kind, n, steps):
    from mpi4py import MPI
    from cipedem.parallel.particles import ParticleLayer
    from cipedem.solid import Body, DEMSolver
    comm = MPI.COMM_WORLD
    grain, solid = _materials()
    box = ((0.0, 1.0), (0.0, 1.0))
    if kind == "settle":
        settled_column(n, comm)
        return
    if kind == "loose":
        x = settled_column(n, comm)
        body = Body.from_points(x, D, grain)
        dt = _dt(grain)
    else:
        side = math.sqrt(n * math.sqrt(3) / 2) * D
        body = Body.rectangle(0.05, 0.005, 0.05 + side, 0.005 + side, D, solid)
        dt = None
        x = body.x
    xm = float(np.median(x[:, 0]))
    edges = np.array([0.0, 1.0]) if comm.size == 1 else \
        np.concatenate(([0.0], xm + (np.arange(comm.size - 1) - (comm.size - 2) / 2) * 0.02, [1.0]))
    layer = ParticleLayer(comm, edges, [0.0, 1.0])
    s = DEMSolver(layer, box, [body], walls=("left", "right", "bottom"), dt=dt, skin=0.5 * D)
    s.run(10)                                   # compile and warm up
    comm.Barrier()
    t0 = time.perf_counter()
    s.run(steps)
    comm.Barrier()
    wall = time.perf_counter() - t0
    nb, nc = s.count()
    res = dict(kind=kind, n=s.n_global, ranks=comm.size, steps=steps, wall=wall,
               rate=s.n_global * steps / wall, bonds_pp=2 * nb / s.n_global,
               contacts_pp=2 * nc / s.n_global, rebuilds=s.n_rebuilds, dt=s.dt)
    if comm.rank == 0:
        print("RESULT " + json.dumps(res), flush=True)


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--sizes", type=int, nargs="+", default=[10000, 40000])
    ap.add_argument("--steps", type=int, default=5000)
    ap.add_argument("--ranks", type=int, nargs="+", default=[1, 2])
    ap.add_argument("--repeat", type=int, default=3)
    ap.add_argument("--kinds", nargs="+", default=["loose", "bonded"])
    ap.add_argument("--worker", nargs=3, metavar=("KIND", "N", "STEPS"))
    a = ap.parse_args()
    if a.worker:
        worker(a.worker[0], int(a.worker[1]), int(a.worker[2]))
        return
    rows = []
    for kind in a.kinds:
        for n in a.sizes:
            if kind == "loose":   # settle once (cached), on 2 ranks, before timing
                subprocess.run(["mpiexec", "-n", "2", sys.executable, __file__, "--worker",
                                "settle", str(n), "1"], check=True, capture_output=True)
            for p in a.ranks:
                steps = max(200, a.steps * 10000 // max(n, 1))
                rates = []
                for _ in range(a.repeat):
                    out = subprocess.run(["mpiexec", "-n", str(p), sys.executable, __file__,
                                          "--worker", kind, str(n), str(steps)],
                                         check=True, capture_output=True, text=True).stdout
                    r = json.loads(out.split("RESULT ", 1)[1].splitlines()[0])
                    rates.append(r["rate"])
                    print(f"{kind:7s} N={r['n']:6d} ranks={p}: {r['rate'] / 1e6:6.2f} M particle-steps/s "
                          f"({r['steps']} steps in {r['wall']:.2f} s, {r['contacts_pp']:.2f} contacts and "
                          f"{r['bonds_pp']:.2f} bonds per particle, {r['rebuilds']} rebuilds)", flush=True)
                r["best"], r["median"] = max(rates), float(np.median(rates))
                rows.append(r)
    print(f"\nbest and median of {a.repeat} runs (the machine is shared: the best is the least disturbed)")
    print("| scene  | N      | ranks | best M p-steps/s | median | best per core | contacts/p | bonds/p | target/core |")
    print("|--------|--------|-------|------------------|--------|---------------|------------|---------|-------------|")
    for r in rows:
        target = 3.57 if r["kind"] == "loose" else 1.785
        print(f"| {r['kind']:6s} | {r['n']:6d} | {r['ranks']:5d} | {r['best'] / 1e6:16.2f} | "
              f"{r['median'] / 1e6:6.2f} | {r['best'] / 1e6 / r['ranks']:13.2f} | "
              f"{r['contacts_pp']:10.2f} | {r['bonds_pp']:7.2f} | {target:11.2f} |")


if __name__ == "__main__":
    main()
