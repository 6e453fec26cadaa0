"""Hydrostatic tank: still water under air in a closed tank must stay still (docs/method.md §1).

Physics: a tank W × H (0.5 m × 1.0 m) holds water to depth h = 0.6 m under air, no-slip walls
all round (``--open-top`` opens the top to the atmosphere).  Exact solution: u = 0 and
p(y) = p_top + ρ_a g (H_top - h) + ρ_w g (h - y) below the surface.  The C-CUP step balances
gravity and the pressure gradient on the same faces, so the spurious velocity is set by the
solver tolerance only.  A probe at the bottom centre and a wave gauge at x = W/2 record p
and the surface every step.

Run:   mpiexec -n 2 python cases/hydrostatic_tank.py --cells 20 --end-time 1.0   (seconds)
Output: out/hydrostatic_tank/ (HDF5 + XDMF, probes.csv, surface.csv, results JSON).
"""
import numpy as np

import cipedem  # noqa: F401  (initialises PETSc with the command line)
from cipedem import case
from cipedem.fluid import AIR, WATER, FluidSolver
from cipedem.geometry import Below
from cipedem.parallel import boundary
from cipedem.parallel.grid import Grid
from cipedem.sensors import MaxSpeed, PointProbe, SurfaceHeight

# ---------------------------------------------------------------- parameters
WIDTH, HEIGHT, DEPTH, G = 0.5, 1.0, 0.6, 9.81
args = case.options(__doc__, extra=lambda ap: ap.add_argument("--open-top", action="store_true"),
                    name="hydrostatic_tank", cells=20, min_cells=4, end_time=1.0, output_interval=0.5, log_every=20)
# 4 cells: a 4 x 8 grid, the surface (0.6 m of 1 m) with three cells of gas above it

# ---------------------------------------------------------------- grid and fluid
n = args.cells
grid = Grid(n=(n, 2 * n), extent=((0.0, WIDTH), (0.0, HEIGHT)),
            sides={"top": boundary.Open() if args.open_top else boundary.NoSlip()})
fluid = FluidSolver(grid, liquid=WATER, gas=AIR, gravity=(0.0, -G))
X, Y = grid.cell_centres()
fluid.set_state(Below(DEPTH).signed_distance(X, Y))

# ---------------------------------------------------------------- output and run
yb, yt = grid.y0 + 0.5 * grid.dy, grid.y1 - 0.5 * grid.dy
sensors = [PointProbe(fluid, [(0.5 * WIDTH, yb), (0.5 * WIDTH, yt)], name="probes"),
           SurfaceHeight(fluid, [0.5 * WIDTH], name="surface"), MaxSpeed(fluid)]
sim = case.simulation(grid, args, fluid=fluid, sensors=sensors)
case.run(sim, args)
probes, surface = sim.sensor_table("probes"), sim.sensor_table("surface")
dp = probes["p_0"][-1] - probes["p_1"][-1]
exact = WATER.rho * G * (DEPTH - yb) + AIR.rho * G * (yt - DEPTH)
case.report(sim, dp_bottom_top=dp, dp_exact=exact, rel_err=dp / exact - 1.0,
            u_max_run=float(sim.sensor_table("speed")["u_max"].max()), surface_error=float(np.max(np.abs(surface["eta"] - DEPTH))),
            drift=fluid.last["drift"], steps=sim.step_count,
            units=dict(dp_bottom_top="Pa", dp_exact="Pa", rel_err="1", u_max_run="m/s", surface_error="m",
                       drift="1", steps="count"))
