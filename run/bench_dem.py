"""EDEM throughput on 1 and 2 ranks, and LIGGGHTS on the peer's scene (docs/performance.md; not a test).

Scenes (``--scene``):
  * peer: the issue-11 scene of the LIGGGHTS comparison: 10,032 disks of d = 2 mm with the
    mass of a 2 mm sphere (m = 1.047e-5 kg), linear spring-dashpot k_n = k_t = 945.8 N/m,
    restitution 0.5, friction 0.5 (grains and walls), no rolling resistance, dt = 2.4e-5 s,
    skin 1 mm; a column (66 x 152 disks, random packing 1.1 d apart, settled against the
    walls x = 0 and x = W under gravity, cached in out/) released on a 1 m floor with end
    walls: 20,000 steps (0.48 s).  ``--peer`` runs LIGGGHTS (run/peers/liggghts) on the same
    packing, back to back with cipedem, and prints the ratios measured in this invocation;
  * loose: a granular column of N disks of d = 2 mm, about twice as high as wide, settled
    under gravity between walls, then released onto a 1 m floor with end walls; linear
    spring-dashpot (k_n = 1e6 N/m, k_s = 2/7 k_n), restitution 0.5, friction 0.5,
    dt = t_c/10, skin 1 mm;
  * bonded: a hexagonally packed bonded block of about N disks (6 bonds per particle) of
    E = 1e6 Pa, nu = 0.25 dropped 5 mm onto the floor.
Timing covers the release phase only: the numba kernels are compiled (or loaded from the
cache) on a small scene first, the settled packing is computed once and cached in out/.  Two
rank blocks split the particles at their median x at the start; cipedem's blocks then follow
the particles (``DEMSolver(balance=True)``, at the neighbour rebuilds; ``--no-balance`` keeps
them), LIGGGHTS's stay (its public build has no ``balance`` command).  With ``balance`` a
particle migrates only once it lies more than two diameters outside its block (the solver's
default ``migrate_margin`` for particle-only scenes; the results are bitwise the same).

Usage:
  python run/bench_dem.py --scene peer [--peer] [--ranks 1 2] [--repeat 1] [--breakdown]
  python run/bench_dem.py [--scene loose bonded] [--sizes 10000 40000] [--steps 5000] [--ranks 1 2] [--repeat 3]
(--steps is for 10,000 particles, scaled as 1/N; the peer scene always runs 20,000 steps
unless --peer-steps says otherwise).  ``--breakdown`` splits cipedem's time into the sub-step
kernels, the neighbour rebuilds, the ghost refreshes and the reductions.  Run it alone (the
machine has 2 cores), e.g. under ``flock /tmp/cipedem-cpu.lock``.  No time of either code is
stored anywhere: every ratio is of two runs of this invocation.
"""
import argparse
import json
import math
import os
import subprocess
import sys
import tempfile
import time

import numpy as np

ROOT = os.path.abspath(os.path.join(os.path.dirname(__file__), ".."))
sys.path.insert(0, os.path.join(ROOT, "src"))
sys.path.insert(0, os.path.join(ROOT, "run", "peers", "liggghts"))
BASE_ENV = dict(os.environ)

D = 0.002
# --- the peer's scene (the same settled column LIGGGHTS runs, run/peers/liggghts/in.collapse)
PEER_MASS = 1.047e-5          # kg: a 2 mm sphere of density 2500
PEER_KN = PEER_KT = 945.8     # N/m
PEER_E, PEER_MU = 0.5, 0.5    # restitution, friction
PEER_DT = 2.4e-5              # s
PEER_STEPS = 20000
PEER_SKIN = 0.001             # m
PEER_WIDE, PEER_HIGH = 66, 152   # 10,032 disks
FLOOR = 1.0                   # m, the floor (end walls at 0 and FLOOR)


def _materials():
    from cipedem.edem import Material, damping_ratio_for_restitution
    grain = Material(k_n=1.0e6, k_s=2.0 / 7.0 * 1.0e6, density=2500.0, friction=0.5,
                     damping_ratio=damping_ratio_for_restitution(0.5), name="grain")
    solid = Material(E=1.0e6, nu=0.25, density=2500.0, beta=1.05, damping_ratio=0.1,
                     friction=0.5, name="solid")
    return grain, solid


def peer_material():
    """The peer's grains as disks: density such that rho pi r^2 = the sphere's mass."""
    from cipedem.edem import Material, damping_ratio_for_restitution
    return Material(k_n=PEER_KN, k_s=PEER_KT, density=PEER_MASS / (math.pi * (0.5 * D) ** 2), friction=PEER_MU,
                    damping_ratio=damping_ratio_for_restitution(PEER_E), name="grain")


def _dt(mat):
    m = mat.density * math.pi * (0.5 * D) ** 2
    return 0.1 * math.pi * math.sqrt(0.5 * m / mat.k_n)


def _settle(comm, body, W, Hc, t_end, grain, label):
    from cipedem.parallel.particles import ParticleLayer
    from cipedem.edem import DEMSolver
    box = ((0.0, W + 1e-9), (0.0, Hc + D))
    layer = ParticleLayer(comm, np.linspace(0.0, W + 1e-9, comm.size + 1), [box[1][0], box[1][1]])
    s = DEMSolver(layer, box, [body], walls=("left", "right", "bottom"), dt_d=_dt(grain),
                  skin=0.5 * D, damping=20.0)
    while s.n_substeps * s.dt_d < t_end:
        s.substeps(1000)
        ke = s.kinetic_energy()
        if comm.rank == 0:
            print(f"settling {label}: t = {s.n_substeps * s.dt_d:.4f} s, KE = {ke:.3e} J", flush=True)
    return s.gather(("x",))["x"]


def settled_column(n, comm):
    """Centres of a column of about n grains settled between walls (cached in out/).

    Up to 10,000 grains: a random packing (centres 1.1 d apart) settles under gravity with a
    background damping of 20/s (zero at rest, so the settled state is a true equilibrium) for
    twice the free-fall time of its height.  Larger columns (4 n0 grains) stack 2 x 2 copies of
    the settled n0 = n/4 column and settle again for the free-fall time of their height.
    """
    from cipedem.edem import Body
    path = os.path.join(ROOT, "out", f"bench_dem_settled_{n}.npz")
    if os.path.exists(path):
        return np.load(path)["x"]
    grain, _ = _materials()
    if n > 10000:
        x0 = settled_column(n // 4, comm)
        W0 = x0[:, 0].max() + 0.5 * D
        H0 = x0[:, 1].max() + 0.5 * D
        tiles = [x0 + np.array([i * W0, j * (H0 + 0.1 * D)]) for j in range(2) for i in range(2)]
        body = Body.from_points(np.concatenate(tiles), D, grain)
        W, Hc = 2 * W0, 2 * H0 + 0.1 * D
        t_end = math.sqrt(2 * Hc / 9.81)
    else:
        wide = int(round(math.sqrt(n / 2.0)))
        high = int(round(n / wide))
        W, Hc = wide * 1.1 * D, high * 1.1 * D
        body = Body.granular(0.0, 0.0, W, Hc, D, grain, packing="random", seed=1)
        t_end = 2.0 * math.sqrt(2 * Hc / 9.81)
    x = _settle(comm, body, W, Hc, t_end, grain, f"N={n}")
    if comm.rank == 0:
        os.makedirs(os.path.dirname(path), exist_ok=True)
        np.savez(path, x=x)
    return x


def peer_column(comm):
    """The peer scene's column: 66 x 152 disks of the peer's material in a random packing
    (centres 1.1 d apart) settled between the walls x = 0 and x = W with a background damping
    of 20/s for twice its free-fall time, at t_c/10 (cached in out/)."""
    from cipedem.edem import Body
    path = os.path.join(ROOT, "out", "bench_dem_settled_peer.npz")
    if os.path.exists(path):
        return np.load(path)["x"]
    grain = peer_material()
    W, Hc = PEER_WIDE * 1.1 * D, PEER_HIGH * 1.1 * D
    body = Body.granular(0.0, 0.0, W, Hc, D, grain, packing="random", seed=1)
    x = _settle(comm, body, W, Hc, 2.0 * math.sqrt(2 * Hc / 9.81), grain, "peer")
    if comm.rank == 0:
        os.makedirs(os.path.dirname(path), exist_ok=True)
        np.savez(path, x=x)
    return x


class Breakdown:
    """Wall time of the parts of DEMSolver's sub-step loop (``--breakdown``): the solver
    module's kernels and its neighbour and layer methods wrapped with timers (the wrappers
    cost about a microsecond a call)."""

    PARTS = ("kernel", "rebuild", "refresh", "reduction", "groups")
    #: the parts of a rebuild (inside "rebuild", printed on a line of their own)
    REBUILD_PARTS = ("migrate", "ghosts", "pairs")

    def __init__(self, s):
        import cipedem.edem.solver as mod
        self.t = dict.fromkeys(self.PARTS + self.REBUILD_PARTS, 0.0)
        self.calls = dict.fromkeys(self.PARTS + self.REBUILD_PARTS, 0)
        mod.run_substeps = self._wrap(mod.run_substeps, "kernel")
        s.rebuild = self._wrap(s.rebuild, "rebuild")
        nb, layer = s.neighbours, s.layer
        nb.refresh = self._wrap(nb.refresh, "refresh")
        layer.migrate = self._wrap(layer.migrate, "migrate")
        nb.build_ghosts = self._wrap(nb.build_ghosts, "ghosts")
        nb.build_pairs = self._wrap(nb.build_pairs, "pairs")
        for name in ("max", "min"):
            if hasattr(layer, name):
                setattr(layer, name, self._wrap(getattr(layer, name), "reduction"))
        s.integrator.sum_group_contributions = self._wrap(s.integrator.sum_group_contributions, "groups")

    def _wrap(self, f, part):
        def timed(*a, **kw):
            t0 = time.perf_counter()
            try:
                return f(*a, **kw)
            finally:
                self.t[part] += time.perf_counter() - t0
                self.calls[part] += 1
        return timed

    def result(self):
        return {k: [self.t[k], self.calls[k]] for k in self.PARTS + self.REBUILD_PARTS}


def _warm_up(comm):
    """Compile (or load from numba's cache) every kernel of a release run on a small scene."""
    from cipedem.parallel.particles import ParticleLayer
    from cipedem.edem import Body, DEMSolver
    grain = peer_material()
    body = Body.granular(0.0, 0.0, 20 * 1.1 * D, 20 * 1.1 * D, D, grain, packing="random", seed=2)
    box = ((0.0, 0.2), (0.0, 0.1))
    layer = ParticleLayer(comm, np.linspace(0.0, 0.2, comm.size + 1) if comm.size > 1 else [0.0, 0.2], [0.0, 0.1])
    if comm.size == 2:
        layer = ParticleLayer(comm, [0.0, 0.02, 0.2], [0.0, 0.1])
    s = DEMSolver(layer, box, [body], walls=("left", "right", "bottom"), dt_d=PEER_DT, skin=PEER_SKIN)
    s.substeps(300)
    s.kinetic_energy()


def worker(kind, n, steps, breakdown=False, balance=True):
    from mpi4py import MPI
    from cipedem.parallel.particles import ParticleLayer
    from cipedem.edem import Body, DEMSolver
    comm = MPI.COMM_WORLD
    grain, solid = _materials()
    box = ((0.0, FLOOR), (0.0, 1.0))
    if kind == "settle":
        settled_column(n, comm)
        return
    if kind == "settle-peer":
        peer_column(comm)
        return
    _warm_up(comm)
    skin = 0.5 * D
    if kind == "peer":
        x = peer_column(comm)
        body = Body.from_points(x, D, peer_material())
        dt, skin = PEER_DT, PEER_SKIN
    elif kind == "loose":
        x = settled_column(n, comm)
        body = Body.from_points(x, D, grain)
        dt = _dt(grain)
    else:
        side = math.sqrt(n * math.sqrt(3) / 2) * D
        body = Body.rectangle(0.05, 0.005, 0.05 + side, 0.005 + side, D, solid)
        dt = None
        x = body.x
    xm = float(np.median(x[:, 0]))
    edges = np.array([0.0, FLOOR]) if comm.size == 1 else \
        np.concatenate(([0.0], xm + (np.arange(comm.size - 1) - (comm.size - 2) / 2) * 0.02, [FLOOR]))
    layer = ParticleLayer(comm, edges, [0.0, 1.0])
    s = DEMSolver(layer, box, [body], walls=("left", "right", "bottom"), dt_d=dt, skin=skin, balance=balance)
    if comm.rank == 0:
        print(s.describe(), flush=True)
    bd = Breakdown(s) if breakdown else None
    comm.Barrier()
    t0 = time.perf_counter()
    s.substeps(steps)
    comm.Barrier()
    wall = time.perf_counter() - t0
    nb, nc = s.count()
    g = s.gather(("x", "v"))
    res = dict(kind=kind, n=s.n_global, ranks=comm.size, steps=steps, wall=wall,
               rate=s.n_global * steps / wall, bonds_pp=2 * nb / s.n_global,
               contacts_pp=2 * nc / s.n_global, rebuilds=s.neighbours.n_rebuilds, dt=s.dt_d,
               front=float(g["x"][:, 0].max()), ke=s.kinetic_energy(),
               ke_trans=float(0.5 * np.sum(s.ps["m"][0] * np.sum(g["v"] ** 2, axis=1))),
               balanced=s.n_balanced, n_local=comm.allgather(s.ps.n))
    if bd is not None:
        parts = bd.result()
        allp = comm.gather(parts)
        if comm.rank == 0:
            res["breakdown"] = allp
    if comm.rank == 0:
        print("RESULT " + json.dumps(res), flush=True)


def run_worker(p, kind, n, steps, breakdown=False, balance=True):
    cmd = ["mpiexec", "-n", str(p), sys.executable, __file__, "--worker", kind, str(n), str(steps)]
    if breakdown:
        cmd.append("--breakdown")
    if not balance:
        cmd.append("--no-balance")
    out = subprocess.run(cmd, check=True, capture_output=True, text=True, env=BASE_ENV).stdout
    return json.loads(out.split("RESULT ", 1)[1].splitlines()[0])


def run_liggghts(p, steps, work):
    """LIGGGHTS on the peer's scene on p ranks: (record like cipedem's, LIGGGHTS's stdout)."""
    import liggghts
    from cipedem.edem import damping_ratio_for_restitution
    liggghts.ENV = BASE_ENV
    x = np.load(os.path.join(ROOT, "out", "bench_dem_settled_peer.npz"))["x"]
    case = os.path.join(work, f"liggghts_{p}")
    liggghts.build(case, x, D, PEER_MASS, PEER_KN, PEER_KT, damping_ratio_for_restitution(PEER_E), PEER_MU,
                   PEER_DT, PEER_SKIN, steps, ((0.0, FLOOR), (0.0, 1.0)), p, split=float(np.median(x[:, 0])))
    loop, wall, log = liggghts.run(case, p)
    st = liggghts.final_state(case)
    builds = [ln for ln in log.splitlines() if ln.startswith("Neighbor list builds")]
    return dict(kind="peer", code="LIGGGHTS", n=len(x), ranks=p, steps=steps, wall=loop, process_wall=wall,
                rate=len(x) * steps / loop, front=float(st["x"][:, 0].max()), ke=liggghts.kinetic_energy(st),
                ke_trans=float(np.sum(0.5 * st["m"] * np.sum(st["v"] ** 2, axis=1))),
                rebuilds=int(builds[0].split("=")[1]) if builds else -1,
                z_max=float(np.abs(st["z"]).max()), case=case), log


def print_breakdown(r):
    if "breakdown" not in r:
        return
    for rank, parts in enumerate(r["breakdown"]):
        top = {k: v for k, v in parts.items() if k in Breakdown.PARTS}
        acc = sum(t for t, _ in top.values())
        txt = ", ".join(f"{k} {t:.2f} s ({c} calls)" for k, (t, c) in top.items() if c)
        print(f"    rank {rank}: {txt}; rest {r['wall'] - acc:.2f} s", flush=True)
        sub = ", ".join(f"{k} {1e3 * t / c:.2f}" for k, (t, c) in parts.items() if k in Breakdown.REBUILD_PARTS and c)
        if sub:
            print(f"      a rebuild, ms each: {sub}", flush=True)


def _nearest(rows, i, code, ranks):
    """The row of ``code`` on ``ranks`` ranks run closest in time to row ``i`` (the earlier
    one on a tie): ratios pair runs of the same repeat, not the first with the last."""
    picks = [j for j, r in enumerate(rows) if r.get("code") == code and r["ranks"] == ranks]
    return rows[min(picks, key=lambda j: (abs(j - i), j))] if picks else None


def peer_table(rows):
    lig = {r["ranks"]: r for r in rows if r.get("code") == "LIGGGHTS"}
    cip1 = next((r for r in rows if r.get("code") == "cipedem" and r["ranks"] == 1), None)
    print("\npeer scene: 10,032 disks, dt = 2.4e-5 s; wall = the time-stepping loop (set-up excluded); "
          "ratios of runs of this invocation, each against the run closest to it in time")
    print("| code     | ranks | steps | wall (s) | M particle-steps/s | front (m) | KE end (J) | rebuilds | "
          "wall / LIGGGHTS same ranks | speed-up vs 1 rank |")
    print("|----------|-------|-------|----------|--------------------|-----------|------------|----------|"
          "----------------------------|--------------------|")
    for i, r in enumerate(rows):
        same = _nearest(rows, i, "LIGGGHTS", r["ranks"])
        ratio = f"{r['wall'] / same['wall']:.3f}" if (r.get("code") == "cipedem" and same) else "-"
        one = _nearest(rows, i, r.get("code"), 1)
        sp = f"{one['wall'] / r['wall']:.2f}" if one else "-"
        print(f"| {r['code']:8s} | {r['ranks']:5d} | {r['steps']:5d} | {r['wall']:8.2f} | {r['rate'] / 1e6:18.2f} | "
              f"{r['front']:9.4f} | {r['ke']:10.4e} | {r['rebuilds']:8d} | {ratio:>26s} | {sp:>18s} |")
    if cip1 and lig.get(1):
        print(f"front cipedem/LIGGGHTS (1 rank): {cip1['front'] / lig[1]['front']:.4f}; KE: {cip1['ke'] / lig[1]['ke']:.4f}"
              f" (translational only: {cip1['ke_trans'] / lig[1]['ke_trans']:.4f})")


def main():
    ap = argparse.ArgumentParser(allow_abbrev=False, description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--scene", "--kinds", dest="scene", nargs="+", default=["loose", "bonded"],
                    choices=["peer", "loose", "bonded"])
    ap.add_argument("--sizes", type=int, nargs="+", default=[10000, 40000])
    ap.add_argument("--steps", type=int, default=5000)
    ap.add_argument("--peer-steps", type=int, default=PEER_STEPS)
    ap.add_argument("--ranks", type=int, nargs="+", default=[1, 2])
    ap.add_argument("--repeat", type=int, default=None, help="runs of each (default 3; 1 for the peer scene)")
    ap.add_argument("--peer", action="store_true", help="run LIGGGHTS on the peer scene too (run/setup_peers.sh)")
    ap.add_argument("--breakdown", action="store_true", help="time the parts of cipedem's sub-step loop")
    ap.add_argument("--no-balance", action="store_true",
                    help="keep cipedem's rank blocks where they start (default: they follow the particles)")
    ap.add_argument("--work", default=None, help="folder for LIGGGHTS's cases (default: a temporary one)")
    ap.add_argument("--worker", nargs=3, metavar=("KIND", "N", "STEPS"))
    a = ap.parse_args()
    if a.worker:
        worker(a.worker[0], int(a.worker[1]), int(a.worker[2]), a.breakdown, not a.no_balance)
        return
    if a.peer:
        import liggghts
        if liggghts.executable() is None:
            raise SystemExit("bench_dem.py: --peer needs LIGGGHTS: run `bash run/setup_peers.sh` first")
    print(os.popen("uptime").read().strip(), flush=True)
    rows, peer_rows = [], []
    for kind in a.scene:
        repeat = a.repeat or (1 if kind == "peer" else 3)
        if kind == "peer":
            subprocess.run(["mpiexec", "-n", "2", sys.executable, __file__, "--worker", "settle-peer", "0", "1"],
                           check=True, capture_output=True, env=BASE_ENV)
            work = a.work or tempfile.mkdtemp(prefix="bench_dem_")
            for _ in range(repeat):
                for p in a.ranks:
                    r = run_worker(p, "peer", 0, a.peer_steps, a.breakdown, not a.no_balance)
                    r["code"] = "cipedem"
                    peer_rows.append(r)
                    print(f"cipedem  peer ranks={p}: {r['wall']:.2f} s, {r['rate'] / 1e6:.2f} M particle-steps/s, "
                          f"{r['rebuilds']} rebuilds, front {r['front']:.4f} m, KE {r['ke']:.4e} J, particles per rank "
                          f"at the end {r['n_local']} (blocks moved at {r['balanced']} rebuilds)", flush=True)
                    print_breakdown(r)
                    if a.peer:
                        lr, _ = run_liggghts(p, a.peer_steps, work)
                        peer_rows.append(lr)
                        print(f"LIGGGHTS peer ranks={p}: {lr['wall']:.2f} s loop ({lr['process_wall']:.2f} s process), "
                              f"{lr['rate'] / 1e6:.2f} M particle-steps/s, {lr['rebuilds']} neighbour builds, "
                              f"front {lr['front']:.4f} m, KE {lr['ke']:.4e} J, |z| <= {lr['z_max']:.1e} m; case {lr['case']}",
                              flush=True)
            continue
        for n in a.sizes:
            if kind == "loose":   # settle once (cached), on 2 ranks, before timing
                subprocess.run(["mpiexec", "-n", "2", sys.executable, __file__, "--worker",
                                "settle", str(n), "1"], check=True, capture_output=True, env=BASE_ENV)
            for p in a.ranks:
                steps = max(200, a.steps * 10000 // max(n, 1))
                rates = []
                for _ in range(repeat):
                    r = run_worker(p, kind, n, steps, a.breakdown, not a.no_balance)
                    rates.append(r["rate"])
                    print(f"{kind:7s} N={r['n']:6d} ranks={p}: {r['rate'] / 1e6:6.2f} M particle-steps/s "
                          f"({r['steps']} steps in {r['wall']:.2f} s, {r['contacts_pp']:.2f} contacts and "
                          f"{r['bonds_pp']:.2f} bonds per particle, {r['rebuilds']} rebuilds)", flush=True)
                    print_breakdown(r)
                r["best"], r["median"] = max(rates), float(np.median(rates))
                rows.append(r)
    if peer_rows:
        peer_table(peer_rows)
    if rows:
        print(f"\nbest and median of the runs (the machine is shared: the best is the least disturbed)")
        print("| scene  | N      | ranks | best M p-steps/s | median | best per core | contacts/p | bonds/p | rebuilds |")
        print("|--------|--------|-------|------------------|--------|---------------|------------|---------|----------|")
        for r in rows:
            print(f"| {r['kind']:6s} | {r['n']:6d} | {r['ranks']:5d} | {r['best'] / 1e6:16.2f} | "
                  f"{r['median'] / 1e6:6.2f} | {r['best'] / 1e6 / r['ranks']:13.2f} | "
                  f"{r['contacts_pp']:10.2f} | {r['bonds_pp']:7.2f} | {r['rebuilds']:8d} |")


if __name__ == "__main__":
    main()
