"""Paper §3.2: the concave elastic body plus a group of loose particles falling into its hollow.

The body (EDEM, bonded: ρ_s = 1000 kg/m³, E = 10³ Pa) is dropped onto still water while a
group of loose grains (DEM without pore springs, ρ_p = 1500) falls into its hollow.  The
paper: the body deforms as it enters the water, the grains' impact breaks it, the pieces
lose their shape and sink, the grains splash, and of what is scattered some floats and some
sinks (the grains are heavy, the body's pieces are not).

Geometry (chosen): the tank, water and U body of cases/concave_body.py (tank 40 × 30 mm,
water 15 mm deep, U 8 mm wide, 5.5 mm high, 2 mm walls: the size E = 10³ Pa keeps in shape;
see there), its bottom 1 mm above the water; 6 × 5 grains of d = 0.6 mm, square packed, their
lowest row 5 mm above the body's opening, falling from rest.  Pore springs break at β = 1.15
(15 % strain; the paper gives no β).  Grains: contact springs k_n = 10³ N/m (the body's
stiffness), restitution 0.5, friction 0.5.

Measured and printed at the end: the broken bonds, the number of pieces of the body (connected
components of the intact bonds, pieces of at least 3 particles), how many pieces end afloat
(their top particle's edge above the water level), suspended, and on the floor, the grains'
highest point above the initial surface (splash) and how many end on the floor; every scene
also prints the liquid volume drift, the peak strain, the sub-steps per fluid step and the
stages.  With the paper's ρ_s = 1000 = ρ_water the body's pieces are neutrally buoyant: what
sinks is the grains (ρ_p = 1500), the pieces drift with the sloshing water.

Where the pieces end is not reproducible, and the counts afloat / suspended / on the floor
with it: the breakage is over by 0.07 s (the last spring breaks at 0.0689 s on 1 and 2 ranks
alike), but then the drifting pieces amplify round-off about a hundredfold every 50 ms (the
body's centroid on 1 and 2 ranks: 4e-14 m apart at 0.05 s, 3e-11 m at 0.1 s, 1.1e-5 m at
0.2 s, 1.2 mm at 1.5 s).  At 60 cells, with the free slip (2026-12-24): 72 springs broken, 4
pieces, one afloat, two suspended and one on the floor on 1 and 2 ranks, the lowest 0.41 /
0.64 mm above it (docs/scenes.md), 0.70 mm on 1 rank on another machine; an earlier state of
the code ended with none on the floor on 1 rank and two afloat on 2.  Reproducible: the broken springs, the
pieces, the grains on the floor and their splash (before 0.2 s); `pieces_lowest_gap` says
how far the lowest piece ended from the floor.

Run:   mpiexec -n 2 python cases/body_and_particles.py      (6-13 s on 1 rank, 2026-12-24)
"""
import numpy as np

import cipedem  # noqa: F401  (initialises PETSc with the command line)
from cipedem import case
from cipedem.coupling import Coupling
from cipedem.edem import Body, DEMSolver, Material, damping_ratio_for_restitution
from cipedem.fluid import FluidSolver, TimeStep
from cipedem.geometry import Below
from cipedem.parallel import boundary
from cipedem.parallel.grid import Grid
from cipedem.parallel.particles import ParticleLayer
from cipedem.sensors import BodyMotion, BondCount, SceneMonitor, SurfaceHeight, fragments

# ---------------------------------------------------------------- parameters
W, H, DEPTH = 0.04, 0.03, 0.015
WIDTH, HEIGHT, WALL, DROP = 0.008, 0.0055, 0.002, 0.001
D_GRAIN, GAP = 0.0006, 0.005
args = case.options(__doc__, name="body_and_particles", coupled=True, cells=60, min_cells=40, end_time=1.5, output_interval=0.05)

# ---------------------------------------------------------------- grid and fluid
grid = Grid(n=(args.cells, int(args.cells * H / W)), extent=((0.0, W), (0.0, H)), sides={"top": boundary.Open()})
fluid = FluidSolver(grid, gravity=(0.0, -9.81), time_step=TimeStep(cfl=0.5))
X, Y = grid.cell_centres()
fluid.set_state(Below(DEPTH).signed_distance(X, Y))

# ---------------------------------------------------------------- the body and the grains
soft = Material(E=1.0e3, nu=0.25, density=1000.0, beta=1.15, damping_ratio=0.2, friction=0.5)
grain = Material(k_n=1.0e3, k_s=2.0 / 7.0 * 1.0e3, density=1500.0, friction=0.5,
                 damping_ratio=damping_ratio_for_restitution(0.5))
x0 = 0.5 * (W - WIDTH)
body = Body.u_shape(x0, DEPTH + DROP, WIDTH, HEIGHT, WALL, WALL, 0.5 * grid.dx, soft, name="U")
y_grains = DEPTH + DROP + HEIGHT + GAP
grains = Body.granular(x0 + WALL + 0.3 * D_GRAIN, y_grains, x0 + WIDTH - WALL - 0.3 * D_GRAIN, y_grains + 5 * D_GRAIN,
                       D_GRAIN, grain, packing="square", name="grains")
edem = DEMSolver(ParticleLayer.from_grid(grid), ((0.0, W), (0.0, H)), [body, grains], walls=("left", "right", "bottom"),
                 gravity=(0.0, -9.81), mass="cell")
coupling = Coupling(fluid, edem, exchange=args.exchange, bodies=[body, grains])

# ---------------------------------------------------------------- output and run
sensors = [SceneMonitor(fluid, edem), BodyMotion(edem, body=0, name="body"), BodyMotion(edem, body=1, name="grains"),
           BondCount(edem), SurfaceHeight(fluid, [0.1 * W, 0.9 * W], name="level")]
sim = case.simulation(grid, args, fluid=fluid, solid=edem, coupling=coupling, sensors=sensors)
case.run(sim, args)
pieces = fragments(edem, min_size=1)
body_pieces = (pieces["body"] == 0) & (pieces["size"] >= 3)   # a piece: 3 disks or more
lev = sim.sensor_table("level")
level = 0.5 * (lev["eta_0"][-1] + lev["eta_1"][-1])
r = 0.25 * grid.dx                                   # the body's disk radius (d = dx/2)
afloat = int(np.sum(body_pieces & (pieces["top"] + r > level)))          # breaks the surface
on_bottom = int(np.sum(body_pieces & (pieces["bottom"] - r < 0.5 * WALL)))  # rests on the floor
lowest_gap = float((pieces["bottom"][body_pieces] - r).min()) if body_pieces.any() else float("nan")
loose = pieces["body"] == 1                          # each grain is a piece of one
grains_on_floor = int(np.sum(loose & (pieces["bottom"] < D_GRAIN)))   # centre within a radius of resting
g = sim.sensor_table("grains")
wet = np.nonzero(g["y_bottom"] < DEPTH)[0]          # the grains reach the water
splash = float(g["y_top"][wet[0]:].max() - DEPTH) if wet.size else float("nan")
case.scene_report(sim, bonds_broken=int(sim.sensor_table("bonds")["broken"][-1]),
                  body_pieces=int(body_pieces.sum()), pieces_afloat=afloat, pieces_on_bottom=on_bottom,
                  pieces_suspended=int(body_pieces.sum()) - afloat - on_bottom, pieces_lowest_gap=lowest_gap,
                  grains=int(loose.sum()),
                  grains_on_floor=grains_on_floor,
                  grains_splash_above_surface=splash, grains_lowest_end=float(g["y_bottom"][-1]),
                  units=dict(bonds_broken="count", body_pieces="count", pieces_afloat="count",
                             pieces_on_bottom="count", pieces_suspended="count", pieces_lowest_gap="m", grains="count",
                             grains_on_floor="count", grains_splash_above_surface="m", grains_lowest_end="m"),
                  definitions=dict(
                      body_pieces="connected pieces of intact pore springs of the body, 3 disks or more",
                      pieces_afloat="pieces whose highest disk's top edge is above the final mean water level",
                      pieces_on_bottom="pieces whose lowest disk's bottom edge is within half the body's wall "
                                       "thickness of the floor",
                      pieces_suspended="the other pieces: neither breaking the surface nor on the floor (where "
                                       "the pieces end depends on round-off: the rank count, the solver tolerance)",
                      pieces_lowest_gap="the lowest piece's lowest disk's bottom edge above the floor at the end",
                      grains_on_floor="grains whose centre is within one grain diameter of the floor at the end",
                      grains_splash_above_surface="the highest grain centre above the still water depth after "
                                                  "the grains reach the water; NaN: they never do"))
case.pictures(sim, args, (0.0, 0.05, 0.1, 0.15, 0.2, 0.3, 0.5, 1.0, 1.5), title="body and particles",
              strip=(0.0, 0.05, 0.1, 0.2, 0.5, 1.5))
