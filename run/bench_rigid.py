"""What a rigid body costs: two scenes with a body that must not deform, each run with the
body rigid (``Body(rigid=True)``), optionally as the stiff bonded lattice users built before
(E = 1 MPa), and without the body (the fluid alone on the same grid), back to back in one
invocation.

- *floating block*: a block 49 × 24 mm, ρ_s = 800.5 kg/m³, lying flat on the floor of a
  150 mm tank with 52 mm of water, released: it rises and floats (its centre's analytic
  equilibrium 43.2 mm); ``--block-cells`` across the tank (default 120), ``--block-end`` s;
- *settling disk*: a disk of D = 2.5 mm, ρ_s = 1250 kg/m³, released at rest 40 mm above the
  bottom of a closed channel 20 × 60 mm of a liquid of ρ = 1000 kg/m³, μ = 0.01 Pa s (the
  set-up of Glowinski et al. 2001, J. Comput. Phys. 169, 363), ``--disk-cells`` per diameter
  (default 20), ``--disk-end`` s.

Per run: fluid steps, sub-steps per step, the driver's loop time, the EDEM's and the
coupling's share of it, the loop's time over its fluid part (the same steps less the EDEM
and the coupling), the time per step against the fluid-alone run's, and what the body did
(the block's mean centre height after 0.5 s and its highest before 0.9 s, the first maximum
if it has overshot by then; the disk's largest speed).

    python run/bench_rigid.py [--scenes block,disk] [--lattice] [--block-cells 120] [--disk-cells 20]
                              [--rigid-projection]

Run it alone (the machine has 2 cores).
"""
from __future__ import annotations

import argparse
import math
import os
import sys
import time

ROOT = os.path.abspath(os.path.join(os.path.dirname(__file__), ".."))
sys.path.insert(0, os.path.join(ROOT, "src"))

import numpy as np  # noqa: E402

import cipedem  # noqa: E402,F401  (first: PETSc's initialisation)
from cipedem.coupling import Coupling  # noqa: E402
from cipedem.edem import Body, DEMSolver, Material  # noqa: E402
from cipedem.fluid import FluidSolver, TimeStep  # noqa: E402
from cipedem.fluid.phases import Phase  # noqa: E402
from cipedem.geometry import Below, Disk  # noqa: E402
from cipedem.parallel import boundary  # noqa: E402
from cipedem.parallel.grid import Grid  # noqa: E402
from cipedem.parallel.particles import ParticleLayer  # noqa: E402
from cipedem.sensors import BodyMotion  # noqa: E402
from cipedem.simulation import Output, Simulation  # noqa: E402

#: Coupling(rigid_projection=...) of the rigid runs (``--rigid-projection``)
RIGID_PROJECTION = [False]


def _run(grid, fluid, body, walls, end):
    """One run (``body`` None: the fluid alone): steps, loop time, shares, N_d, the body's track."""
    stages = dict(fluid=fluid)
    sensors = []
    edem = None
    if body is not None:
        edem = DEMSolver(ParticleLayer.from_grid(grid), ((grid.x0, grid.x1), (grid.y0, grid.y1)), [body],
                         walls=walls, mass="cell")
        stages.update(solid=edem, coupling=Coupling(fluid, edem, rigid_projection=RIGID_PROJECTION[0] and body.rigid))
        sensors.append(BodyMotion(edem))
    sim = Simulation(grid, **stages, end_time=end, sensors=sensors, output=Output(progress=False))
    t0 = time.perf_counter()
    sim.run()
    loop = time.perf_counter() - t0
    total = sum(sim.timers.values()) or 1.0
    shares = {k: 100.0 * v / total for k, v in sim.timers.items()}
    out = dict(steps=sim.step_count, loop=loop, shares=shares,
               substeps=(edem.n_substeps / sim.step_count) if edem else 0.0)
    if edem is not None:
        out["track"] = sim.sensor_table("body")
    return out


def block(kind, cells, end):
    """The floating block of the module docstring; ``kind`` 'rigid', 'lattice' or 'none'."""
    W, H, depth = 0.15, 0.1, 0.052
    ny = int(round(cells * H / W))
    grid = Grid(n=(cells, ny), extent=((0.0, W), (0.0, H)), sides={"top": boundary.Open()})
    fluid = FluidSolver(grid, time_step=TimeStep(cfl=0.5))
    X, Y = grid.cell_centres()
    fluid.set_state(Below(depth).signed_distance(X, Y))
    body = None
    if kind != "none":
        mat = Material(E=1e6, nu=0.25, density=800.5, beta=10.0, damping_ratio=0.1)
        body = Body.rectangle(0.5 * (W - 0.049), 0.0, 0.5 * (W + 0.049), 0.024, 0.5 * grid.dx, mat,
                              rigid=kind == "rigid", name="block")
    return _run(grid, fluid, body, ("left", "right", "bottom"), end)


def disk(kind, cells, end):
    """The settling disk of the module docstring; ``kind`` 'rigid', 'lattice' or 'none'."""
    W, H, D = 0.02, 0.06, 0.0025
    n = int(round(cells * W / D))
    grid = Grid(n=(n, 3 * n), extent=((0.0, W), (0.0, H)), sides={})
    fluid = FluidSolver(grid, liquid=Phase(1000.0, 0.01, 1500.0, "liquid"), time_step=TimeStep(cfl=0.5))
    X, Y = grid.cell_centres()
    fluid.set_state(Below(1.0).signed_distance(X, Y))
    body = None
    if kind != "none":
        mat = Material(E=1e6, nu=0.25, density=1250.0, beta=10.0, damping_ratio=0.1)
        body = Body(Disk((0.5 * W, 0.04), 0.5 * D).polygon(256), 0.5 * grid.dx, mat, rigid=kind == "rigid",
                    name="disk")
    return _run(grid, fluid, body, ("left", "right", "bottom", "top"), end)


def outcome(scene, r):
    tr = r.get("track")
    if tr is None:
        return ""
    if scene == "block":
        y = tr["y"]
        k = int(np.argmax(y[tr["t"] < 0.9])) if np.any(tr["t"] < 0.9) else 0
        late = tr["t"] > 0.5
        # the highest point before 0.9 s: the first maximum if the block has overshot by then
        # (the experiment's comes at 0.38 s), else its height at 0.9 s, still rising
        return (f"highest before 0.9 s {1e3 * y[k]:.2f} mm at {tr['t'][k]:.3f} s, mean after 0.5 s "
                f"{1e3 * y[late].mean():.2f} mm" if late.any() else "")
    return f"largest speed {np.abs(tr['v']).max():.4f} m/s at {tr['t'][int(np.argmax(np.abs(tr['v'])))]:.3f} s"


def main() -> None:
    ap = argparse.ArgumentParser(allow_abbrev=False, description=__doc__.splitlines()[0])
    ap.add_argument("--scenes", default="block,disk")
    ap.add_argument("--lattice", action="store_true", help="also the bonded lattice of E = 1 MPa (slow)")
    ap.add_argument("--block-cells", type=int, default=120)
    ap.add_argument("--block-end", type=float, default=1.5)
    ap.add_argument("--disk-cells", type=int, default=20)
    ap.add_argument("--disk-end", type=float, default=0.4)
    ap.add_argument("--rigid-projection", action="store_true",
                    help="the rigid body's velocity an unknown of the pressure equation (cipedem.rigid)")
    a = ap.parse_args()
    RIGID_PROJECTION[0] = a.rigid_projection
    kinds = ["none", "rigid"] + (["lattice"] if a.lattice else [])
    print("| scene | body | steps | sub-steps per step | loop (s) | EDEM | coupling | loop / its fluid part "
          "| per step / fluid alone's | outcome |")
    print("|---|---|---|---|---|---|---|---|---|---|")
    for scene in a.scenes.split(","):
        alone = None
        for kind in kinds:
            r = block(kind, a.block_cells, a.block_end) if scene == "block" else disk(kind, a.disk_cells, a.disk_end)
            sh = r["shares"]
            solid = sh.get("EDEM", 0.0) + sh.get("coupling", 0.0)
            own = 1.0 / (1.0 - solid / 100.0) if solid < 100 else math.inf
            per_step = r["loop"] / r["steps"]
            if kind == "none":
                alone = per_step
            print(f"| {scene} | {kind} | {r['steps']} | {r['substeps']:.1f} | {r['loop']:.1f} | {sh.get('EDEM', 0):.0f} % | "
                  f"{sh.get('coupling', 0):.0f} % | {own:.2f} | {per_step / alone:.2f} | {outcome(scene, r)} |",
                  flush=True)


if __name__ == "__main__":
    main()
