"""Paper §3.4: a uniform flow against an upright elastic wall standing on the channel bottom.

Variants: ``--variant a`` the wall is supported (its lowest row of disks clamped on the
bottom): the paper reports that it deflects downstream and tilts, the free surface deforms
strongly and a plunging breaker forms downstream; ``--variant b`` the wall is not supported
(free, standing on the bottom): it lifts off and is carried downstream, and the surface only
undulates, no breaking.  Wall ρ_s = 1000 kg/m³, E = 10³ Pa (the paper's), ν = 0.25.

Geometry (chosen): channel 0.12 × 0.04 m, inflow on the left (depth D = 20 mm, U = 0.07 m/s,
the uniform flow fills the channel at t = 0), outflow on the right, open top, no-slip bottom;
wall 8 mm thick, 15 mm high, upstream face at x = 40 mm, its crest 5 mm under the surface.
Why: the flow squeezed over the crest (U D/a = 0.28 m/s over a = 5 mm, Froude 1.3) is the
supercritical jet that plunges behind the wall; and E = 10³ Pa bears only a small load: the
bending strain under a drag q = ½ρC_D U² is 3 q (h/t)²/E, so a 6 × 14 mm wall at U = 0.1 m/s
bent 80° and tore off its clamp (strain 0.5), 8 × 15 mm at 0.1 m/s tore too; at 0.07 m/s it
bends 35° and holds with a peak strain of 0.5 near the clamp: β = 2 (the paper gives none)
keeps it whole.  Disks d = Δx/2 (hexagonal), ζ = 0.3, friction 0.5 on the bottom.

Measured and printed at the end (also OUTPUT/NAME_results.json): the top row's largest
downstream displacement and the wall's largest tilt (the line from the bottom row's centre to
the top row's, from the vertical), the overturned columns downstream (liquid above gas above
liquid, sensors.Overturning above the solid) with the first time and place, the wall's
lowest point above the bottom (lift-off) and its centroid's displacement while it is in the
channel, when it leaves, the water surface's range at five gauges 10-50 mm behind the wall
(without the samples with the wall under a gauge: its solid cells hide the surface there);
every scene also prints the liquid volume drift (in/outflow counted), the peak strain, the
sub-steps per fluid step, the particles removed through the outflow and the stages.

Run:   mpiexec -n 2 python cases/flow_upright_wall.py --variant a      (6.0 min, b 6.9 min, on 2 ranks
       of a loaded 2-core machine; 1.8 and 1.0 min on 1 rank: the EDEM syncs the ranks every
       sub-step; --cells 150 still resolves the breaker; docs/scenes.md has the results)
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
from cipedem.sensors import BodyMotion, Overturning, ParticleTrack, SceneMonitor, SurfaceHeight

# ---------------------------------------------------------------- parameters
L, H, DEPTH, U = 0.12, 0.04, 0.020, 0.07        # channel, inflow depth and speed (m, m/s)
X_WALL, T_WALL, H_WALL = 0.040, 0.008, 0.015     # wall: upstream face, thickness, height (m)
args = case.options(__doc__, name="flow_upright_wall", coupled=True,
                    variant_name=lambda a: f"flow_upright_wall_{a.variant}", cells=180, min_cells=80, end_time=None, output_interval=0.05,
                    extra=lambda p: p.add_argument("--variant", choices=("a", "b"), default="a"))
args.end_time = args.end_time or {"a": 1.0, "b": 1.5}[args.variant]   # b: until the wall has left

# ---------------------------------------------------------------- grid and fluid
sides = {"left": boundary.Inflow(velocity=U, depth=DEPTH), "right": boundary.Outflow(), "bottom": boundary.NoSlip(),
         "top": boundary.Open()}
grid = Grid(n=(args.cells, int(round(args.cells * H / L))), extent=((0.0, L), (0.0, H)), sides=sides)
fluid = FluidSolver(grid, gravity=(0.0, -9.81), time_step=TimeStep(cfl=0.5))
X, Y = grid.cell_centres()
fluid.set_state(Below(DEPTH).signed_distance(X, Y), u=np.full(grid.shape_local, U))

# ---------------------------------------------------------------- the wall
d = 0.5 * grid.dx
mat = Material(E=1.0e3, nu=0.25, density=1000.0, beta=2.0, damping_ratio=0.3, friction=0.5)
wall = Body.rectangle(X_WALL, 0.0, X_WALL + T_WALL, H_WALL, d, mat, name="wall")
base = np.nonzero(wall.x[:, 1] < 0.6 * d)[0]
top = np.nonzero(wall.x[:, 1] > wall.x[:, 1].max() - 0.5 * d)[0]
if args.variant == "a":
    wall.clamp(lambda x: x[:, 1] < 0.6 * d)
edem = DEMSolver(ParticleLayer.from_grid(grid), ((0.0, L), (0.0, H)), [wall], walls=("left", "bottom"),
                 gravity=(0.0, -9.81), mass="cell")            # right and top open: leavers are removed
coupling = Coupling(fluid, edem, exchange=args.exchange, bodies=[wall])
coupling.settle()   # the wall starts at rest on the bottom under its weight and buoyancy

# ---------------------------------------------------------------- output and run
gauges = [X_WALL + T_WALL + k * 0.01 for k in (1, 2, 3, 4, 5)]
sensors = [SceneMonitor(fluid, edem), BodyMotion(edem, name="wall"), ParticleTrack(edem, top, name="tip"),
           ParticleTrack(edem, base, name="base"), SurfaceHeight(fluid, gauges, name="surface"),
           Overturning(fluid, x_range=(X_WALL, L - 2 * grid.dx), above_solid=True, where=True)]
sim = case.simulation(grid, args, fluid=fluid, solid=edem, coupling=coupling, sensors=sensors)
case.run(sim, args)
mon, tip, bas, w, ov, s = (sim.sensor_table(n) for n in ("monitor", "tip", "base", "wall", "overturning", "surface"))
whole = mon["removed"] == 0                           # samples with the whole wall in the channel
tilt = np.degrees(np.arctan2(tip["x"] - bas["x"], tip["y"] - bas["y"]))[whole]
eta = np.array([s[c] for c in s if c.startswith("eta")])          # (gauge, time); the wall's own columns left out
eta = eta[~(np.abs(np.array(gauges)[:, None] - w["x"][None, :]) <= 0.5 * np.hypot(T_WALL, H_WALL) + 2 * grid.dx)]
hit = np.nonzero(ov["overturned"] > 0)[0]
gone = np.nonzero(~whole)[0]
case.scene_report(sim, tip_displacement_max=float((tip["x"] - tip["x"][0])[whole].max()),
                  tilt_max_deg=float(np.abs(tilt).max()), tilt_end_deg=float(tilt[-1]),
                  overturned_columns_max=int(ov["overturned"].max()), overturned_time=float(np.sum(
                      (ov["overturned"][1:] > 0) * np.diff(ov["t"]))),
                  overturning_first_t=float(ov["t"][hit[0]]) if hit.size else float("nan"),
                  overturning_first_x=float(ov["x_min"][hit[0]]) if hit.size else float("nan"),
                  lift_off_max=float((w["y_bottom"][whole] - 0.5 * d).max()),
                  centroid_carried=float(w["x"][whole][-1] - w["x"][0]),
                  wall_leaves_t=float(mon["t"][gone[0]]) if gone.size else float("nan"),
                  surface_range=float(eta.max() - eta.min()), surface_max_dev=float(np.abs(eta - DEPTH).max()),
                  particles=edem.n_global, completed=bool(abs(sim.t - args.end_time) < 1e-9),
                  wall_kinetic_energy_start=float(mon["KE_solid"][0]),
                  units=dict(wall_kinetic_energy_start="J/m", tip_displacement_max="m", tilt_max_deg="deg", tilt_end_deg="deg",
                             overturned_columns_max="count", overturned_time="s", overturning_first_t="s",
                             overturning_first_x="m", lift_off_max="m", centroid_carried="m", wall_leaves_t="s",
                             surface_range="m", surface_max_dev="m", particles="count"),
                  definitions=dict(
                      overturned_columns_max="columns of cells with liquid over at least 2 cells of gas over "
                                             "liquid (each at least 2 cells thick), above the wall's solid cells",
                      overturning_first_t="first sample with an overturned column; NaN: never",
                      lift_off_max="the wall's lowest disk's bottom edge above the floor, largest while the "
                                   "whole wall is in the channel",
                      wall_leaves_t="first sample with a particle of the wall removed through the outflow; "
                                    "NaN: never",
                      completed="the run reached its end time",
                      wall_kinetic_energy_start="the wall's kinetic energy at the first sample, t = 0, when the "
                                                "current starts to act (the wall settled at rest before: "
                                                "Coupling.settle)"),
                  finite=bool(np.isfinite(mon["drift"]).all()))
frames = {"a": (0.0, 0.1, 0.25, 0.3, 0.5, 0.75, 1.0), "b": (0.0, 0.1, 0.3, 0.5, 0.75, 1.0, 1.1, 1.5)}[args.variant]
strip = {"a": (0.0, 0.1, 0.2, 0.25, 0.5, 1.0),      # the plunge at 0.21 s
         "b": (0.0, 0.3, 0.5, 0.75, 1.0, 1.1)}[args.variant]   # lift-off, carried, leaving at 1.02 s
case.pictures(sim, args, frames, title=f"flow against an upright wall, {'clamped' if args.variant == 'a' else 'free'}",
              strip=strip)
