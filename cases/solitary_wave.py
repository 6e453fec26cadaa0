"""Solitary wave: propagation over a flat bed and run-up on a vertical wall (issue #27).

Physics: a solitary wave of amplitude A on water of depth h = 0.1 m, its crest placed 8 h
from the left wall at t = 0 (Boussinesq's profile η = A sech²(K(x - ct)), K = √(3A/4h³),
c = √(g(h + A)), with the depth-uniform velocity u = cη/(h + η) and w from continuity;
``--maker piston`` makes it instead with Goring's (1978) piston path from still water),
runs 20 h along the flume and climbs the vertical wall at its right end.  Air above, open
to the atmosphere; free-slip walls (the bed's boundary layer, √(ν t) < 1 mm, is far below a
cell).  Gauges every h from 2 h behind the start to the wall record the surface; the
crest's height at each is its largest η before the reflection returns.

Measured:
- the amplitude lost over ten depths, between the gauges 4 h and 14 h ahead of the start
  (``--maker piston``: 4 h and 14 h from the paddle), against none (inviscid theory);
- the crest's speed between them, against √(g(h + A));
- the run-up R on the wall (the highest surface at the wall), against Su & Mirie (1980)'s
  third-order R/h = 2ε + ε²/2 + 3ε³/4, ε = A/h (Maxworthy 1976's experiments lie on it up to
  ε ≈ 0.3);
- the peak pressure force on the wall less the still water's ρ g h²/2 (``cipedem.sensors.WallForce``),
  printed with the hydrostatic push of the measured run-up, ρ g ((h + R)² - h²)/2, which it
  stays below (the water decelerates downwards at the wall at the run-up's peak).

Run:   mpiexec -n 2 python cases/solitary_wave.py --amplitude 0.2 --cells 20
       (cells per depth along the flume; four times that up it: 600 x 72 cells, about a minute)
Output: out/solitary_wave/ (HDF5 + XDMF records, gauges.csv, wall.csv, solitary_wave_results.json).
"""
import math

import numpy as np

import cipedem  # noqa: F401  (initialises PETSc with the command line)
from cipedem import case
from cipedem.fluid import AIR, WATER, FluidSolver, PressureSettings, TimeStep
from cipedem.parallel import boundary
from cipedem.parallel.grid import Grid
from cipedem.sensors import SurfaceHeight, WallForce
from cipedem.waves import PistonPaddle, SolitaryWave, Waves, WaveTarget

# ---------------------------------------------------------------- parameters
DEPTH, G = 0.1, 9.81
START, RUN = 8.0, 20.0          # the crest's start and its run to the wall, in depths
AIR_ABOVE = 0.8                 # air above the still water, in depths (the run-up reaches 2A + ...)


def extra(parser):
    parser.add_argument("--amplitude", type=float, default=0.2, help="A/h")
    parser.add_argument("--maker", choices=("initial", "piston"), default="initial",
                        help="the wave placed at t = 0, or made by a piston (Goring)")
    parser.add_argument("--vertical", type=int, default=4, help="cells up per cell along (Δx/Δy)")


args = case.options(__doc__, extra=extra, use=tuple(s for s in case.SHARED if s != "end_time"),
                    name="solitary_wave", cells=20, min_cells=4, output_interval=0.1, log_every=100)
eps = args.amplitude
if not 0.02 <= eps <= 0.5:
    raise SystemExit(f"solitary_wave.py: error: --amplitude {eps} makes no sense here (A/h in [0.02, 0.5])")
if not 1 <= args.vertical <= 16:
    raise SystemExit(f"solitary_wave.py: error: --vertical {args.vertical}: give 1 to 16 cells up per cell along")
A = eps * DEPTH
piston = args.maker == "piston"
# a piston makes the wave from still water over Goring's duration; its crest leaves the paddle halfway
crest0 = 0.0 if piston else START * DEPTH
solitary = SolitaryWave(A, DEPTH, x_crest=crest0, g=G)
c = solitary.c
duration = 2.0 * (3.8 + eps) / (solitary.K * c)    # Goring's paddle duration
t_leave = 0.5 * duration if piston else 0.0         # when the crest passes the paddle's mean position
if piston:
    solitary = SolitaryWave(A, DEPTH, x_crest=-c * t_leave, g=G)

# ---------------------------------------------------------------- grid
length = (crest0 / DEPTH + RUN) * DEPTH
dx = DEPTH / args.cells
dy = dx / args.vertical
nx = int(round(length / dx))
ny = int(math.ceil((1.0 + AIR_ABOVE) * DEPTH / dy))
left = PistonPaddle.solitary(A, DEPTH, duration, g=G) if piston else boundary.FreeSlip()
grid = Grid(n=(nx, ny), extent=((0.0, length), (0.0, ny * dy)),
            sides={"left": left, "right": boundary.FreeSlip(), "bottom": boundary.FreeSlip(), "top": boundary.Open()})

# ---------------------------------------------------------------- fluid
target = WaveTarget(solitary, bed=0.0, ramp=0.0)
fluid = FluidSolver(grid, liquid=WATER, gas=AIR, gravity=(0.0, -G), time_step=TimeStep(cfl=0.25),
                    pressure=PressureSettings(pc_type="hypre"), waves=Waves(target) if piston else None)
X, Y = grid.cell_centres()
if piston:     # still water: the paddle makes the wave
    fluid.set_state(DEPTH - Y, fraction=np.clip((DEPTH - (Y - 0.5 * dy)) / dy, 0.0, 1.0))
else:
    Xu, Yu = np.meshgrid(grid.xf, grid.yc)
    Xv, Yv = np.meshgrid(grid.xc, grid.yf)
    fluid.set_state(target.surface(X, 0.0) - Y, u=target.face_velocity(Xu, Yu, dy, 0.0, 0),
                    v=target.face_velocity(Xv, Yv, dy, 0.0, 1), fraction=target.fraction(X, Y - 0.5 * dy, dy, 0.0))

# ---------------------------------------------------------------- gauges and run
gauges = crest0 + DEPTH * np.arange(-2.0 if not piston else 1.0, RUN - 0.5, 1.0)
x_a, x_b = crest0 + 4.0 * DEPTH, crest0 + 14.0 * DEPTH
t_wall = t_leave + (length - crest0) / c
args.end_time = t_wall + 3.0 / (solitary.K * c)    # past the run-up's peak (a crest a wave length 6/K long)
sensors = [SurfaceHeight(fluid, list(gauges), name="gauges"), SurfaceHeight(fluid, [length - 0.5 * dx], name="wall"),
           WallForce(fluid, "right")]
sim = case.simulation(grid, args, fluid=fluid, sensors=sensors)
sim.say(f"solitary wave A/h = {eps}: c = {c:.4g} m/s, K h = {solitary.K * DEPTH:.4g}; grid {nx} x {ny}, "
        f"dx = h/{args.cells}, dy = dx/{args.vertical}; to {args.end_time:.3g} s ({args.maker})")
case.run(sim, args)

# ---------------------------------------------------------------- results
tab, wall = sim.sensor_table("gauges"), sim.sensor_table("wall")
t = np.asarray(tab["t"])
# a gauge's crest: its highest surface before the reflection from the wall returns to it
crests, times = [], []
for i, x in enumerate(gauges):
    back = t_wall + (length - x) / c - 3.0 / (solitary.K * c)
    eta = np.asarray(tab[f"eta_{i}"]) - DEPTH
    seen = np.where((t < back) & np.isfinite(eta), eta, -np.inf)
    j = int(np.argmax(seen))
    crests.append(eta[j] if np.isfinite(seen[j]) else np.nan)
    times.append(t[j])
crests, times = np.array(crests), np.array(times)
ia, ib = int(np.argmin(np.abs(gauges - x_a))), int(np.argmin(np.abs(gauges - x_b)))
runup = float(np.nanmax(np.asarray(wall["eta"]))) - DEPTH
runup_theory = DEPTH * (2 * eps + 0.5 * eps ** 2 + 0.75 * eps ** 3)
force = sim.sensor_table("wall_force")
k_force = int(np.argmax(force["F"]))
static = 0.5 * WATER.rho * G * DEPTH ** 2
case.report(sim, amplitude_start=crests[ia] / A - 1.0, amplitude_lost_10h=1.0 - crests[ib] / crests[ia],
            crest_speed_error=(gauges[ib] - gauges[ia]) / (times[ib] - times[ia]) / c - 1.0,
            runup=runup, runup_theory=runup_theory, runup_error=runup / runup_theory - 1.0,
            wall_force_peak=float(force["F"][k_force] - static), wall_force_peak_time=float(force["t"][k_force]),
            wall_force_quasi_static=0.5 * WATER.rho * G * ((DEPTH + runup) ** 2 - DEPTH ** 2),
            drift=fluid.last["drift"], steps=sim.step_count, cells=nx * ny,
            units=dict(amplitude_start="1", amplitude_lost_10h="1", crest_speed_error="1", runup="m",
                       runup_theory="m", runup_error="1", wall_force_peak="N/m",
                       wall_force_peak_time="s", wall_force_quasi_static="N/m", drift="1", steps="count", cells="count"),
            definitions=dict(amplitude_start="the crest at 4 h from the start over A, - 1",
                             amplitude_lost_10h="1 - crest at 14 h / crest at 4 h from the start",
                             runup_theory="Su & Mirie (1980): h (2ε + ε²/2 + 3ε³/4)",
                             wall_force_peak="the largest pressure force on the wall less the still water's ρ g h²/2",
                             wall_force_quasi_static="ρ g ((h + R)² - h²)/2 with the measured run-up R: the hydrostatic "
                                                     "push of the run-up, which the wall's peak force stays below "
                                                     "(the water decelerates downwards at the wall)"))
