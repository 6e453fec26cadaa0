"""Paper §3.1: a concave (U-shaped) elastic body dropped onto still water.

Variants: ``--variant a`` ρ_s = 750 kg/m³ (the paper: small deformation at impact, floats
without submerging and interacts with the free surface); ``--variant b`` ρ_s = 1250 (it
submerges, water flows into the concavity, it sinks to the bottom).  E = 10³ Pa (the paper's).

Geometry (chosen; the paper's figures are not in its text): tank 40 mm × 30 mm, open top,
water 15 mm deep; U body 8 mm wide, 5.5 mm high, walls and base 2 mm thick, opening up, its
bottom 1 mm above the water (impact at 0.14 m/s).  Why so small: with E = 10³ Pa a body's own
weight strains it by about ρ g L / E, 7.4 L[m] at ρ_s = 750: 0.04 at L = 5.5 mm, 0.5 at 7 cm.
Larger bodies tried first (a 4 cm U with 6 mm walls dropped from 1 cm; a 24 mm U) bent to peak
strains of 0.46 at impact, broke and sank below their walls' tops: not the paper's "small
deformation".  Bonded disks d = Δx/2 (312 disks at 60 cells), ν = 0.25, β = 2, ζ = 0.2.

Measured and printed at the end (also in out/concave_body_a/concave_body_a_results.json):
the body's top clearance over the water level (min over the run; > 0: never submerged), the
peak bond strain, the final speed and height of the body, the liquid fraction inside the
concavity at the end, the body's bottom above the floor; every scene also prints the liquid
volume drift, the sub-steps per fluid step and the stages that ran.

Run:   mpiexec -n 2 python cases/concave_body.py --variant a      (about 10 s on 1 rank, 2026-12-24)
"""
import numpy as np

import cipedem  # noqa: F401  (initialises PETSc with the command line)
from cipedem import case
from cipedem.coupling import Coupling
from cipedem.edem import Body, DEMSolver, Material
from cipedem.fluid import FluidSolver, TimeStep
from cipedem.geometry import Below
from cipedem.parallel import boundary
from cipedem.parallel.grid import Grid
from cipedem.parallel.particles import ParticleLayer
from cipedem.sensors import BodyMotion, LiquidIn, SceneMonitor, SurfaceHeight, body_box

# ---------------------------------------------------------------- parameters
W, H, DEPTH = 0.04, 0.03, 0.015                  # tank and water depth (m)
WIDTH, HEIGHT, WALL, DROP = 0.008, 0.0055, 0.002, 0.001
args = case.options(__doc__, name="concave_body", coupled=True,
                    variant_name=lambda a: f"concave_body_{a.variant}", cells=60, min_cells=40, end_time=1.5, output_interval=0.05,
                    log_every=0, extra=lambda p: p.add_argument("--variant", choices=("a", "b"), default="a"))
rho_s = {"a": 750.0, "b": 1250.0}[args.variant]

# ---------------------------------------------------------------- grid and fluid
grid = Grid(n=(args.cells, int(args.cells * H / W)), extent=((0.0, W), (0.0, H)), sides={"top": boundary.Open()})
fluid = FluidSolver(grid, gravity=(0.0, -9.81), time_step=TimeStep(cfl=0.5))
X, Y = grid.cell_centres()
fluid.set_state(Below(DEPTH).signed_distance(X, Y))

# ---------------------------------------------------------------- the body
mat = Material(E=1.0e3, nu=0.25, density=rho_s, beta=2.0, damping_ratio=0.2)
body = Body.u_shape(0.5 * (W - WIDTH), DEPTH + DROP, WIDTH, HEIGHT, WALL, WALL, 0.5 * grid.dx, mat, name="U")
edem = DEMSolver(ParticleLayer.from_grid(grid), ((0.0, W), (0.0, H)), [body], walls=("left", "right", "bottom"),
                 gravity=(0.0, -9.81), mass="cell")
coupling = Coupling(fluid, edem, exchange=args.exchange, bodies=[body])


def concavity():
    x0, x1, y0, y1 = body_box(edem)
    return x0 + WALL, x1 - WALL, y0 + WALL, y1


# ---------------------------------------------------------------- output and run
sensors = [SceneMonitor(fluid, edem), BodyMotion(edem), SurfaceHeight(fluid, [0.1 * W, 0.9 * W], name="level"),
           LiquidIn(fluid, concavity, name="concavity")]
sim = case.simulation(grid, args, fluid=fluid, solid=edem, coupling=coupling, sensors=sensors)
case.run(sim, args)
b, lev, cav = sim.sensor_table("body"), sim.sensor_table("level"), sim.sensor_table("concavity")
clearance = b["y_top"] + 0.25 * grid.dx - 0.5 * (lev["eta_0"] + lev["eta_1"])   # particle top edge over the level
late = b["t"] > b["t"][-1] - 0.2
SUBMERGED = 1e-3 * grid.dx       # a top below the level by less than this is the gauges' round-off
case.scene_report(sim, top_clearance_min=float(clearance.min()), submerged=bool(clearance.min() < -SUBMERGED),
                  speed_end=float(np.hypot(b["u"][late], b["v"][late]).mean()), y_end=float(b["y"][-1]),
                  bottom_above_floor=float(b["y_bottom"][-1] - 0.25 * grid.dx),
                  concavity_liquid_end=float(cav["c_mean"][-1]),
                  units=dict(top_clearance_min="m", speed_end="m/s", y_end="m", bottom_above_floor="m",
                             concavity_liquid_end="1"),
                  definitions=dict(
                      top_clearance_min="the body's highest disk top edge minus the mean water level (gauges at "
                                        "0.1 and 0.9 of the tank), smallest over the run",
                      submerged=f"top_clearance_min below -{SUBMERGED:.3g} m (1e-3 of a cell): the whole body "
                                f"under the water level at some time",
                      speed_end="the centroid's mean speed over the last 0.2 s",
                      concavity_liquid_end="mean liquid fraction of the hollow's fluid part at the end (0 dry, "
                                           "1 full)"))
case.pictures(sim, args, (0.0, 0.05, 0.1, 0.2, 0.5, 1.0, 1.5), title=f"concave body, rho_s = {rho_s:g}",
              strip=(0.0, 0.05, 0.1, 0.2, 0.5, 1.5))
