"""The stress suite: push each stage to its limits and print one table.

Every row runs in a subprocess of its own with a timeout (a hang is reported as such), on 1
or 2 ranks, writes its HDF5 output into a fresh folder, and is then judged: the output file
must open with h5py, and the row ends in one of

    bounded   it ran to its end and the measured figures stayed bounded
    stopped   the driver stopped it with a message (the step, the field or particle, the
              place and the value)
    refused   it was refused before any work, with a message naming the parameter

A NaN that is not caught, a hang, a traceback instead of a message or an unreadable file is
reported as FAILED (a bug).  The rows are small Python scenes built here (the project's
Grid, FluidSolver, DEMSolver, Coupling and Simulation; MPI only through the parallel layer)
or the case scripts' own options.

    python run/stress.py                      # every row on 1 rank, the markdown table
    python run/stress.py --rows drop_1000 nan_fluid --ranks 2
    python run/stress.py --list

Inside a row's subprocess: ``python run/stress.py --worker ROW --out DIR`` (under mpiexec
for 2 ranks) runs the scene and rank 0 writes ``DIR/result.json``.
"""
from __future__ import annotations

import argparse
import json
import math
import os
import signal
import subprocess
import sys
import time
import traceback

ROOT = os.path.abspath(os.path.join(os.path.dirname(__file__), ".."))
G = 9.81


# ============================================================== measurements (every step)
class Monitor:
    """What a row reports, sampled every step (collective: every rank calls ``sample``):
    the fluid's max|u|, kinetic energy, liquid-volume drift and available energy (kinetic +
    potential above the flat rest level, ``rest``), the EDEM's largest particle speed, its
    sub-steps per fluid step N_d, the intact bonds, the deepest wall overlap in radii and the
    particles beyond a wall, and the step's Δt."""

    name, interval = "stress", None
    columns = ("dt", "umax", "KE", "drift", "E_avail", "vmax_p", "N_d", "bonds", "wall_overlap", "beyond")

    def __init__(self, sim_ref, fluid=None, edem=None, rest=None):
        self.sim_ref, self.fluid, self.edem, self.rest = sim_ref, fluid, edem, rest

    def sample(self):
        import numpy as np
        sim = self.sim_ref[0]
        out = dict.fromkeys(self.columns, 0.0)
        out["dt"] = sim.clock.last_dt if sim is not None else 0.0
        fl = self.fluid
        if fl is not None and fl.last:
            out.update(umax=fl.last["umax"], KE=fl.last["KE"], drift=fl.last["drift"])
        if fl is not None and self.rest is not None:   # at step 0 too (the fluid starts at rest)
            g, Gh = fl.grid, fl.grid.G
            rho = fl.mixture.rho[Gh:Gh + g.nyl, Gh:Gh + g.nxl]
            y = g.yc[Gh:Gh + g.nyl][:, None]
            pe = g.sum(float((rho * y).sum()) * g.dx * g.dy * G)
            out["E_avail"] = fl.last.get("KE", 0.0) + pe - self.rest
        ed = self.edem
        if ed is not None:
            ps, n = ed.ps, ed.ps.n
            v = ps["v"][:n]
            x, r = ps["x"][:n], ps["r"][:n]
            x0, x1, y0, y1 = ed.box
            walls = ed.forces.active
            over = np.full(n, -np.inf)   # (r - distance to the nearest wall) / r
            beyond = np.zeros(n, bool)
            for dist, active in zip((x[:, 0] - x0, x1 - x[:, 0], x[:, 1] - y0, y1 - x[:, 1]), walls):
                if active:
                    over = np.maximum(over, (r - dist) / r)
                    beyond |= dist < 0
            vmax = float(np.sqrt((v ** 2).sum(axis=1)).max()) if n else 0.0
            out.update(vmax_p=ed.layer.max(float(np.nan_to_num(vmax, nan=np.inf))), N_d=ed.last_n_d,
                       bonds=ed.count()[0],
                       wall_overlap=ed.layer.max(float(over.max()) if n else -np.inf),
                       beyond=ed.layer.sum(int(beyond.sum())))
        return tuple(float(out[c]) for c in self.columns)


class Inject(object):
    """A passive stage that, after step ``at``, does ``action(sim)`` once (a NaN or a kick)."""

    name = "inject"

    def __init__(self, at, action):
        self.at, self.action, self.count = at, action, 0

    def advance(self, dt, clock):
        self.count += 1
        if self.count == self.at:
            self.action()

    def dt_limit(self, clock):
        return math.inf

    def output(self):
        from cipedem.stage import Record
        return Record(fields={})

    def diagnostics(self):
        return {}

    def check(self):
        pass

    def describe(self):
        return f"injects at step {self.at}"


# ============================================================== scene builders
def _fluid_box(n, extent, sides=None, liquid=None, gas=None, cfl=0.25, gravity=(0.0, -G), **kw):
    from cipedem.fluid import AIR, WATER, FluidSolver, TimeStep
    from cipedem.parallel.grid import Grid
    (x0, x1), (y0, y1) = extent
    ny = int(round(n * (y1 - y0) / (x1 - x0)))
    grid = Grid(n=(n, ny), extent=extent, sides=sides or {})
    fluid = FluidSolver(grid, liquid=liquid or WATER, gas=gas or AIR, gravity=gravity,
                        time_step=TimeStep(cfl=cfl), **kw)
    return grid, fluid


def _sim(grid, out, name, end, fluid=None, edem=None, coupling=None, rest=None, passive=(), **kw):
    from cipedem.simulation import Output, Simulation
    ref = [None]
    mon = Monitor(ref, fluid=fluid, edem=edem, rest=rest)
    sim = Simulation(grid, fluid=fluid, solid=edem, coupling=coupling, passive=passive, end_time=end,
                     sensors=[mon], output=Output(folder=out, name=name, progress=False), **kw)
    ref[0] = sim
    return sim


def drop(out, name, ratio=1000.0, speed=5.0, n=32, end=0.04):
    """A 4 cm square of water thrown down at ``speed`` into a 6 cm pool in a 0.2 m box (open
    top) under a gas ``ratio`` times lighter than the water (ratio 1: the gas is as dense)."""
    import numpy as np
    from cipedem.fluid import Phase
    from cipedem.geometry import Below, Rectangle
    from cipedem.parallel import boundary
    gas = Phase(1000.0 / ratio, 1.8e-5, 340.0, "gas")
    grid, fluid = _fluid_box(n, ((0.0, 0.2), (0.0, 0.2)), sides={"top": boundary.Open()}, gas=gas)
    X, Y = grid.cell_centres()
    square = Rectangle(0.08, 0.10, 0.12, 0.14)
    psi = np.maximum(Below(0.06).signed_distance(X, Y), square.signed_distance(X, Y))
    Xv, Yv = np.meshgrid(grid.xc, grid.yf)
    v = np.where(square.signed_distance(Xv, Yv) > 0, -speed, 0.0)
    fluid.set_state(psi, v=v)
    # the square's velocity made divergence-free (an impulsive start: the fluid around it gives
    # way), so that the liquid volume is not lost to a divergent start-up field in step 1
    from cipedem.stage import NO_SOLID
    fluid._solve_pressure(fluid.mixture.kinv * 1e-8, np.zeros_like(fluid.p.a), 1e-3, NO_SOLID)
    for cf in (fluid.u, fluid.v):
        cf.init_gradients()
    grid.halo(fluid.u.fx, fluid.u.fy, fluid.v.fx, fluid.v.fy)
    fluid._initial_pressure()
    return _sim(grid, out, name, end, fluid=fluid), {}


def collapse(out, name, n=32, end=0.3, cfl=0.25, gravity=-G, mu=None, max_steps=None, inject=None,
             drift_limit=0.005):
    """A 0.1 m x 0.1 m water column collapsing in a 0.2 m box open at the top (a small dam
    break); ``mu`` the water's viscosity, ``gravity`` g_y, ``inject`` a NaN in u after step 3."""
    import numpy as np
    from cipedem.fluid import Limits, Phase
    from cipedem.geometry import Rectangle
    from cipedem.parallel import boundary
    liquid = Phase(1000.0, 1e-3 if mu is None else mu, 1500.0, "water")
    grid, fluid = _fluid_box(n, ((0.0, 0.2), (0.0, 0.2)), sides={"top": boundary.Open()}, liquid=liquid,
                             cfl=cfl, gravity=(0.0, gravity), limits=Limits(drift_limit=drift_limit))
    X, Y = grid.cell_centres()
    fluid.set_state(Rectangle(-np.inf, -np.inf, 0.1, 0.1).signed_distance(X, Y))
    passive = []
    if inject:
        def nan_in_u():
            # the owned face nearest (0.05, 0.03) m, on whichever rank owns it
            i, j = int(round(0.05 / grid.dx)), int(0.03 / grid.dy)
            (i0, i1), (j0, j1) = grid.own
            if i0 <= i < i1 and j0 <= j < j1:
                fluid.u.f.a[grid.G + j - j0, grid.G + i - i0] = np.nan
        passive = [Inject(3, nan_in_u)]
    return _sim(grid, out, name, end, fluid=fluid, passive=passive, max_steps=max_steps), {}


def slosh(out, name, n=16, steps=100_000, amplitude=0.01):
    """Water 0.1 m deep in a closed 0.2 m x 0.2 m tank with its surface tilted by a cosine of
    ``amplitude``: it sloshes for ``steps`` steps; the available energy (kinetic + potential
    above the flat rest level) must not grow and the liquid volume must hold."""
    import numpy as np
    from cipedem.fluid import AIR, WATER
    W, H, h = 0.2, 0.2, 0.1
    grid, fluid = _fluid_box(n, ((0.0, W), (0.0, H)))
    X, Y = grid.cell_centres()
    fluid.set_state(h + amplitude * np.cos(np.pi * X / W) - Y)
    rest = G * W * (WATER.rho * h * h / 2 + AIR.rho * (H * H - h * h) / 2)
    return _sim(grid, out, name, 1e9, fluid=fluid, rest=rest, max_steps=steps), {}


def _edem(grid, bodies, walls=("left", "right", "bottom"), gravity=(0.0, -G), **kw):
    from cipedem.edem import DEMSolver
    from cipedem.parallel.particles import ParticleLayer
    return DEMSolver(ParticleLayer.from_grid(grid), ((grid.x0, grid.x1), (grid.y0, grid.y1)), bodies,
                     walls=walls, gravity=gravity, **kw)


def soft_body(out, name, E=1e6, n=40, end=0.04, particle_cfl=0.5, dt_d=None, kick=None):
    """A bonded 8 mm x 4 mm body (ρ_s = 750, β = 10, ζ = 0.2) thrown down at 0.3 m/s from 1 mm
    above the still water (15 mm deep) of a 40 mm x 30 mm tank open at the top (the paper's
    §3.1 scale, disks d = Δx/2): the same scene for every E; ``kick`` gives one particle that
    velocity (m/s) after step 3, ``inject`` (kick = 'nan') a NaN velocity."""
    import numpy as np
    from cipedem.coupling import Coupling
    from cipedem.edem import Body, Material
    from cipedem.geometry import Below
    from cipedem.parallel import boundary
    grid, fluid = _fluid_box(n, ((0.0, 0.04), (0.0, 0.03)), sides={"top": boundary.Open()}, cfl=0.5)
    X, Y = grid.cell_centres()
    fluid.set_state(Below(0.015).signed_distance(X, Y))
    mat = Material(E=E, nu=0.25, density=750.0, beta=10.0, damping_ratio=0.2)
    body = Body.rectangle(0.016, 0.016, 0.024, 0.020, 0.5 * grid.dx, mat, velocity=(0.0, -0.3), name="body")
    edem = _edem(grid, [body], mass="cell", dt_d=dt_d)
    coupling = Coupling(fluid, edem, bodies=[body], particle_cfl=particle_cfl)
    passive = []
    if kick is not None:
        def give():
            ps = edem.ps
            k = np.nonzero(ps["gid"][:ps.n] == body.n // 2)[0]
            if len(k):
                ps["v"][k[0]] = (np.nan, np.nan) if kick == "nan" else (float(kick), 0.0)
        passive = [Inject(3, give)]
    return _sim(grid, out, name, end, fluid=fluid, edem=edem, coupling=coupling, passive=passive), \
        {"dt_d": edem.dt_d, "n_particles": edem.n_global}


def thrown_dry(out, name, speed=10.0, E=1e7, end=0.02):
    """A bonded 4 cm square block (d = 2 mm, ρ = 2000, β = 1.05) thrown at ``speed`` along x
    into the right wall of a 0.3 m x 0.1 m box, no gravity, EDEM alone (driver step 0.1 ms)."""
    from cipedem.edem import Body, Material
    from cipedem.parallel.grid import Grid
    grid = Grid(n=(30, 10), extent=((0.0, 0.3), (0.0, 0.1)))
    mat = Material(E=E, nu=0.25, density=2000.0, beta=1.05, damping_ratio=0.1, friction=0.5)
    block = Body.rectangle(0.2, 0.03, 0.24, 0.07, 0.002, mat, velocity=(speed, 0.0), name="block")
    edem = _edem(grid, [block], walls=("left", "right", "bottom", "top"), gravity=None)
    return _sim(grid, out, name, end, edem=edem, dt=1e-4), {"n_particles": edem.n_global}


def thrown_wet(out, name, speed=10.0, E=1e6, n=60, end=0.03):
    """A bonded disk (radius 1 cm, ρ_s = 1250, β = 1.05) thrown at ``speed`` along x through
    the water (8 cm deep) of a 0.2 m x 0.1 m tank open at the top, 7 cm from its right wall."""
    from cipedem.coupling import Coupling
    from cipedem.edem import Body, Material
    from cipedem.geometry import Below, Disk
    from cipedem.parallel import boundary
    grid, fluid = _fluid_box(n, ((0.0, 0.2), (0.0, 0.1)), sides={"top": boundary.Open()}, cfl=0.5)
    X, Y = grid.cell_centres()
    fluid.set_state(Below(0.08).signed_distance(X, Y))
    mat = Material(E=E, nu=0.25, density=1250.0, beta=1.05, damping_ratio=0.1)
    body = Body(Disk((0.12, 0.04), 0.01).polygon(256), 0.5 * grid.dx, mat, velocity=(speed, 0.0), name="disk")
    edem = _edem(grid, [body], mass="cell")
    coupling = Coupling(fluid, edem, bodies=[body])
    return _sim(grid, out, name, end, fluid=fluid, edem=edem, coupling=coupling), {"n_particles": edem.n_global}


def grains(out, name, kick=1e4, end=0.02):
    """200 loose disks (d = 5 mm) settling in a 0.1 m box; after step 3 one of them is given
    ``kick`` m/s along x (EDEM alone, driver step 1 ms)."""
    import numpy as np
    from cipedem.edem import Body, Material, damping_ratio_for_restitution
    from cipedem.parallel.grid import Grid
    grid = Grid(n=(10, 10), extent=((0.0, 0.1), (0.0, 0.1)))
    grain = Material(k_n=1e5, k_s=2e4, density=2500.0, friction=0.5, damping_ratio=damping_ratio_for_restitution(0.5))
    column = Body.granular(0.0, 0.0, 0.1, 0.05, 0.005, grain, name="grains")
    edem = _edem(grid, [column], walls=("left", "right", "bottom", "top"))

    def give():
        ps = edem.ps
        k = np.nonzero(ps["gid"][:ps.n] == 50)[0]
        if len(k):
            ps["v"][k[0]] = (float(kick), 0.0)
    return _sim(grid, out, name, end, edem=edem, dt=1e-3, passive=[Inject(3, give)]), {"n_particles": edem.n_global}


# ============================================================== the rows
class Row:
    """One row: ``pushed`` (what, and to what value), either a scene (``scene`` with its
    keyword arguments) or a case script (``case`` and its ``argv``), the expected outcome
    (for the tests) and a timeout (s)."""

    def __init__(self, name, pushed, scene=None, kw=None, case=None, argv=(), expect="bounded", timeout=300):
        self.name, self.pushed, self.scene, self.kw = name, pushed, scene, dict(kw or {})
        self.case, self.argv, self.expect, self.timeout = case, list(argv), expect, timeout


ROWS = [Row(f"drop_{r}", f"gas:liquid density 1:{r}, 4 cm of water thrown at 5 m/s into a pool (32²)",
            drop, {"ratio": float(r)}) for r in (1, 10, 100, 1000, 10000, 100000)]
ROWS += [Row(f"E_{tag}", f"bonded body E = {E:g} Pa, thrown at 0.3 m/s onto water (40 x 30, 144 disks)",
             soft_body, {"E": E}) for tag, E in (("1e2", 1e2), ("1e4", 1e4), ("1e6", 1e6), ("1.2e7", 1.2e7))]
ROWS += [
    Row("dt_start", "--dt 1 s (limit 2.8 ms), hydrostatic_tank --cells 16", case="hydrostatic_tank",
        argv=["--cells", "16", "--dt", "1"], expect="refused"),
    Row("dt_later", "--dt 1.3 ms, below the limit at start, above it once the surge runs (dam_break, 80²)",
        case="dam_break", argv=["--cells", "80", "--dt", "1.3e-3", "--end-time", "0.4"], expect="stopped"),
    Row("dt_d", "EDEM sub-step dt_d = 1 s in the E = 1e6 scene", soft_body, {"dt_d": 1.0}, expect="refused"),
    Row("cfl_1.5", "fluid CFL = 1.5 (TimeStep(cfl=1.5)), collapse 32²", collapse, {"cfl": 1.5}, expect="refused"),
    Row("cfl_1", "fluid CFL = 1 (the largest accepted), collapse 32² to 0.3 s", collapse, {"cfl": 1.0}),
    Row("pcfl_2", "particle CFL = 2 (Coupling(particle_cfl=2))", soft_body, {"particle_cfl": 2.0}, expect="refused"),
    Row("thrown_dry", "bonded block (E = 1e7, β = 1.05, 400 disks) thrown at 10 m/s into a wall, EDEM alone",
        thrown_dry, {}),
    Row("thrown_wet", "bonded disk (E = 1e6, β = 1.05) thrown at 10 m/s through water at a wall (60 x 30)",
        thrown_wet, {}),
    Row("mu_1e3", "water viscosity μ = 1e3 Pa s (10⁶ x), collapse 32², 400 steps", collapse,
        {"mu": 1e3, "max_steps": 400}),
    Row("mu_1e6", "water viscosity μ = 1e6 Pa s (10⁹ x), collapse 32², 400 steps", collapse,
        {"mu": 1e6, "max_steps": 400}),
    Row("nan_fluid", "NaN put into u at (0.05, 0.03) m after step 3, collapse 32²", collapse, {"inject": True},
        expect="stopped"),
    Row("nan_particle", "NaN put into a particle's velocity after step 3, E = 1e6 scene", soft_body,
        {"kick": "nan"}, expect="stopped"),
    Row("runaway_fluid", "gravity 1e5 m/s² (10⁴ g), collapse 32²", collapse, {"gravity": -1e5}, expect="stopped"),
    Row("runaway_fluid_drift5", "gravity 1e5 m/s², collapse 32², drift limit 5 % (10 x)", collapse,
        {"gravity": -1e5, "drift_limit": 0.05}, expect="stopped"),
    Row("kick_grain", "one loose grain given 1e4 m/s after step 3 (200 disks, EDEM alone)", grains, {},
        expect="stopped"),
    Row("kick_body", "one particle of the E = 1e6 body given 100 m/s after step 3 (coupled)", soft_body,
        {"kick": 100.0}),
    Row("slosh_1e4", "10⁴ steps of a sloshing tank (16², 1 cm tilt), energy and volume", slosh, {"steps": 10_000}),
    Row("slosh_1e5", "10⁵ steps of a sloshing tank (16², 1 cm tilt), energy and volume", slosh, {},
        timeout=900),
]
BY_NAME = {r.name: r for r in ROWS}


# ============================================================== inside the subprocess
def worker(name, out):
    """Build and run row ``name`` into ``out``; rank 0 writes ``out/result.json``."""
    import numpy as np
    import cipedem  # noqa: F401  (PETSc, the abort handler)
    from mpi4py import MPI
    from cipedem.errors import SimulationStopped
    row = BY_NAME[name]
    res = {"row": name, "ranks": MPI.COMM_WORLD.size}
    t0 = time.perf_counter()
    sim = None
    try:
        sim, info = row.scene(out, name, **row.kw)
        res.update(info)
    except ValueError as err:
        res.update(outcome="refused", message=str(err))
    if sim is not None:
        try:
            sim.run()
            res["outcome"] = "bounded"
        except SimulationStopped as err:
            res.update(outcome="stopped", message=f"at t = {sim.t:.6g} s, step {sim.step_count}: {err}")
        res.update(steps=sim.step_count, t=sim.t)
        tab = sim.sensor_table("stress")
        with np.errstate(all="ignore"):
            for key in Monitor.columns:
                col = tab[key][1:] if len(tab[key]) > 1 else tab[key]
                signed = key == "wall_overlap"   # negative: a gap (in radii)
                res[f"{key}_max"] = float(np.max(col if signed else np.abs(col))) if len(col) else 0.0
            res["KE_0"] = float(tab["KE"][0])
            res["E_avail_0"] = float(tab["E_avail"][0])
            res["E_avail_end"] = float(tab["E_avail"][-1])
            res["E_avail_max_late"] = float(np.max(tab["E_avail"][len(tab["E_avail"]) // 2:]))
            res["bonds_0"] = float(tab["bonds"][0])
            res["bonds_end"] = float(tab["bonds"][-1])
            res["N_d_mean"] = float(np.mean(tab["N_d"][1:])) if len(tab["N_d"]) > 1 else 0.0
            res["dt_min"] = float(np.min(tab["dt"][1:])) if len(tab["dt"]) > 1 else 0.0
            res["vmax_p_end"] = float(tab["vmax_p"][-1])
    res["wall"] = time.perf_counter() - t0
    if MPI.COMM_WORLD.rank == 0:
        with open(os.path.join(out, "result.json"), "w") as fh:
            json.dump(res, fh, indent=1)


# ============================================================== the parent
def _env():
    env = dict(os.environ)
    env["PYTHONPATH"] = os.path.join(ROOT, "src") + os.pathsep + env.get("PYTHONPATH", "")
    return env


def _command(row, ranks, out):
    pre = ["mpiexec", "--oversubscribe", "-n", str(ranks)] if ranks > 1 else []
    if row.case:
        return pre + [sys.executable, os.path.join(ROOT, "cases", f"{row.case}.py"), "--output", out, "--quiet",
                      "--overwrite", *row.argv]
    return pre + [sys.executable, os.path.abspath(__file__), "--worker", row.name, "--out", out]


def check_file(path):
    """(readable, what): the HDF5 output opens with h5py; its records, the last time, and
    whether the last record's fields and particles are finite."""
    import h5py
    import numpy as np
    if not os.path.exists(path):
        return None, "no file"
    try:
        with h5py.File(path, "r") as f:
            steps = sorted(f["steps"])
            rec = f["steps"][steps[-1]]
            bad = []
            for grp in ("fields", "particles"):
                if grp in rec:
                    for k in rec[grp]:
                        a = rec[grp][k][...]
                        if a.dtype.kind == "f" and not np.isfinite(a).all():
                            bad.append(k)
            what = f"{len(steps)} records to t = {float(rec.attrs['time']):.4g} s"
            if bad:
                what += f" (last: the stopped state, non-finite {', '.join(bad)})"
            return True, what
    except Exception as err:   # an unreadable file is what this suite looks for
        return False, f"UNREADABLE: {type(err).__name__}: {err}"


def run_row(name, ranks=1, out=None):
    """Run row ``name`` on ``ranks`` ranks into ``out`` (default out/stress/NAME_rR); returns
    the result dictionary (outcome, message, measured figures, file, wall)."""
    row = BY_NAME[name]
    out = os.path.abspath(out or os.path.join(ROOT, "out", "stress", f"{name}_r{ranks}"))
    os.makedirs(out, exist_ok=True)
    for f in os.listdir(out):
        if f.endswith((".h5", ".json", ".xmf", ".csv")):
            os.remove(os.path.join(out, f))
    cmd = _command(row, ranks, out)
    t0 = time.perf_counter()
    proc = subprocess.Popen(cmd, cwd=ROOT, env=_env(), stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True,
                            start_new_session=True)
    try:
        stdout, stderr = proc.communicate(timeout=row.timeout)
        hang = False
    except subprocess.TimeoutExpired:
        os.killpg(proc.pid, signal.SIGKILL)   # the row's own process group
        stdout, stderr = proc.communicate()
        hang = True
    wall = time.perf_counter() - t0
    res = {"row": name, "ranks": ranks, "pushed": row.pushed, "expect": row.expect, "returncode": proc.returncode,
           "wall": wall, "stderr": stderr[-3000:]}
    lines = [ln.strip() for ln in stderr.splitlines() if ln.strip()]
    if hang:
        res.update(outcome="FAILED", message=f"hang: no end after {row.timeout} s (killed)")
    elif row.case:
        res.update(_case_outcome(row, out, proc.returncode, lines, stdout))
    else:
        path = os.path.join(out, "result.json")
        if proc.returncode == 0 and os.path.exists(path):
            with open(path) as fh:
                res.update({k: v for k, v in json.load(fh).items() if k not in ("row", "ranks", "wall")})
        else:
            res.update(outcome="FAILED", message=f"exit status {proc.returncode}: " + " | ".join(lines[-3:]))
    stem = row.case or name
    readable, what = check_file(os.path.join(out, f"{stem}.h5"))
    res["file"] = what
    if readable is False or (readable is None and res.get("outcome") in ("bounded", "stopped")):
        res["outcome"] = "FAILED"
        res["message"] = (res.get("message") or "") + f"; output file: {what}"
    return res


def _case_outcome(row, out, code, lines, stdout):
    res = {}
    stop = next((ln for ln in lines if ln.startswith("stopped at")), None)
    if code == 0:
        res["outcome"] = "bounded"
        path = os.path.join(out, f"{row.case}_results.json")
        if os.path.exists(path):
            with open(path) as fh:
                res["results"] = json.load(fh)
    elif code == 3 and stop:
        res.update(outcome="stopped", message=stop[len("stopped "):])
    elif code == 2 and lines:
        res.update(outcome="refused", message=lines[-1].split("error: ", 1)[-1])
    else:
        res.update(outcome="FAILED", message=f"exit status {code}: " + " | ".join(lines[-2:]))
    import h5py
    try:
        with h5py.File(os.path.join(out, f"{row.case}.h5"), "r") as f:
            last = f["steps"][sorted(f["steps"])[-1]]
            res["steps"], res["t"] = int(last.attrs["step"]), float(last.attrs["time"])
    except (OSError, KeyError):
        pass
    return res


def _g(x, digits=3):
    return f"{x:.{digits}g}" if isinstance(x, (int, float)) and math.isfinite(x) else str(x)


def how_far(r):
    """The 'how far it went' cell: steps, t and the figures that matter for the row."""
    if "steps" not in r:
        return "—"
    parts = [f"{r['steps']} steps, t = {_g(r['t'])} s"]
    if r.get("umax_max"):
        parts.append(f"max\\|u\\| {_g(r['umax_max'])} m/s")
    if r.get("KE_max"):
        parts.append(f"KE max {_g(r['KE_max'])} J/m")
    if r.get("E_avail_0"):
        parts.append(f"available energy {_g(r['E_avail_0'])} → {_g(r['E_avail_end'])} J/m "
                     f"(2nd half max {_g(r['E_avail_max_late'] / r['E_avail_0'])} of start)")
    if r.get("umax_max") is not None and r.get("KE_max"):
        parts.append(f"drift {_g(r['drift_max'])}")
    if r.get("vmax_p_max"):
        parts.append(f"max particle speed {_g(r['vmax_p_max'])} m/s")
    if r.get("N_d_max"):
        parts.append(f"N_d {_g(r['N_d_mean'])} mean, {int(r['N_d_max'])} max")
    if r.get("bonds_0"):
        parts.append(f"bonds {int(r['bonds_0'])} → {int(r['bonds_end'])}")
    if r.get("vmax_p_max"):
        w = r["wall_overlap_max"]
        near = f"deepest wall overlap {_g(w)} r" if w > 0 else f"closest to a wall: a gap of {_g(-w)} r"
        parts.append(f"{near}, {int(r['beyond_max'])} centres beyond a wall")
    if r.get("dt_min") and not r.get("N_d_max"):
        parts.append(f"Δt ≥ {_g(r['dt_min'])} s")
    res = r.get("results") or {}
    for k in ("drift", "front_rms_shifted"):
        if k in res:
            parts.append(f"{k} {_g(res[k])}")
    return "; ".join(parts)


def table(results):
    head = ("| # | row | what was pushed | how far it went | outcome | output file | wall (s) |\n"
            "|---|---|---|---|---|---|---|")
    lines = [head]
    for k, r in enumerate(results, 1):
        outcome = r["outcome"] + (f": {r['message']}" if r.get("message") else "")
        outcome = outcome.replace("|", "\\|")
        ranks = f" ({r['ranks']} ranks)" if r["ranks"] > 1 else ""
        lines.append(f"| {k} | `{r['row']}`{ranks} | {r['pushed']} | {how_far(r)} | {outcome} | {r['file']} | "
                     f"{r['wall']:.1f} |")
    return "\n".join(lines)


def main(argv=None):
    ap = argparse.ArgumentParser(allow_abbrev=False, description=__doc__.strip().splitlines()[0])
    ap.add_argument("--rows", nargs="*", help="rows to run (default all; --list names them)")
    ap.add_argument("--ranks", type=int, choices=(1, 2), default=1)
    ap.add_argument("--list", action="store_true")
    ap.add_argument("--json", help="also write the results to this JSON file")
    ap.add_argument("--worker", help=argparse.SUPPRESS)
    ap.add_argument("--out", help=argparse.SUPPRESS)
    args = ap.parse_args(argv)
    if args.worker:
        worker(args.worker, args.out)
        return 0
    if args.list:
        for r in ROWS:
            print(f"{r.name:16s} {r.pushed}")
        return 0
    names = args.rows or [r.name for r in ROWS]
    unknown = [n for n in names if n not in BY_NAME]
    if unknown:
        ap.error(f"unknown rows {unknown}; --list names them")
    results = []
    t0 = time.perf_counter()
    for n in names:
        r = run_row(n, args.ranks)
        print(f"{n}: {r['outcome']} ({r['wall']:.1f} s) {r.get('message', '')}", file=sys.stderr, flush=True)
        results.append(r)
    print(table(results))
    print(f"\n{len(results)} rows on {args.ranks} rank(s) in {time.perf_counter() - t0:.0f} s; "
          f"{sum(r['outcome'] == 'FAILED' for r in results)} failed")
    if args.json:
        with open(args.json, "w") as fh:
            json.dump(results, fh, indent=1)
    return 1 if any(r["outcome"] == "FAILED" for r in results) else 0


if __name__ == "__main__":
    sys.exit(main())
