"""Paper §3.3: a dam break against an elastic wall standing on the floor.

Variants: ``--variant a`` the wall is supported (its lowest row of disks clamped: glued to the
floor; the paper: it bows and absorbs the impact, the water runs up the wall, falls and
overtops, no water passes through the wall); ``--variant b`` it is not (it stands on the
floor, friction 0.2; the paper: it bows and slides with the flow from the start, lower
run-up, a different overtopping volume).  Wall ρ_s = 1000 kg/m³, E = 10³ Pa (the paper's),
ν = 0.25, β = 2 (no breakage is described), ζ = 0.3; water and air.

Geometry (chosen): tank 60 × 25 mm, open top; water column 12 mm wide, 9 mm high at the left
wall; the wall 6 mm thick, 8 mm high, upstream face at x = 25 mm.  Why: with E = 10³ Pa the
surge's push (about ½ ρ g h² near the base) bends a wall of thickness T by ρ g h³ / (E T²),
0.2 at h = 9 mm, T = 6 mm, and a wall taller than (7.84 E I / (ρ g T))^(1/3) = 13 mm buckles
under its own weight: a 6 × 12 mm wall hit by a 10 mm column folded over (tip down to 4.5 mm).
The wall is a little lower than the column so that the run-up jet (1.5-2 column heights)
overtops it: an 8 × 10 mm wall held a 9 mm column's jet (0.02 mm² crossed).  Friction 0.2:
at 0.5 the free wall tipped over instead of sliding.  Disks d = Δx/2.

Measured and printed at the end with their units (also in out/dam_break_elastic_wall_a/
..._results.json): the bowing (top row minus bottom row displacement along x: peak and time;
curves in tip.csv, base.csv), the base's slide, the run-up (the highest liquid on the wall's
face or over it) against the column height, and the overtopping, defined so that round-off
is not water (V_zero = 1e-2 of a cell's area, ``cipedem.sensors.zero_volume``):

- ``overtopped``: the liquid behind the wall (lee.csv: from a cell past its hindmost disk to
  the tank's end, the whole height) exceeds V_zero at some sample;
- ``overtopping_time``: the first such sample, water first reaching the lee side (NaN: never);
- ``jet_over_crest_time``: the first sample with more than a quarter cell of liquid above the
  wall's top, over its width (over.csv): the run-up jet passing the crest, which comes before
  the water lands behind the wall (NaN: never);
- ``lee_volume_before_jet_over_crest``: the largest lee volume up to then (≈ 0: no water
  passes through the wall); ``lee_volume_max`` the largest over the run, as measured, and
  ``overtopping_volume`` the same with a value at or below V_zero counted as 0.

Every scene also prints the volume drift, the peak strain, the sub-steps per fluid step and
the stages.

``--variant none``: the same tank and column without the wall, fluid only: the reference of
the coupling's cost (issue 11, ``run/bench_coupling_cost.py``); it prints the drift, the
surge's height where the wall's face would be, and the stages' shares.

Run:   mpiexec -n 2 python cases/dam_break_elastic_wall.py --variant a   (160 × 66 cells, 1568 disks:
       54-86 s on 2 cores, about 1 min on 1; --cells 120: half a minute on 1; docs/scenes.md)
"""
import numpy as np

import cipedem  # noqa: F401  (initialises PETSc with the command line)
from cipedem import case
from cipedem.coupling import Coupling
from cipedem.edem import Body, DEMSolver, Material
from cipedem.fluid import FluidSolver, PressureSettings, TimeStep
from cipedem.geometry import Rectangle
from cipedem.parallel import boundary
from cipedem.parallel.grid import Grid
from cipedem.parallel.particles import ParticleLayer
from cipedem.sensors import LiquidIn, LiquidTopIn, ParticleTrack, SceneMonitor, body_box, zero_volume

# ---------------------------------------------------------------- parameters
W, H = 0.06, 0.025                                     # tank (m)
A, H_COL = 0.012, 0.009                                 # water column
X_WALL, T_WALL, H_WALL = 0.025, 0.006, 0.008           # wall: upstream face, thickness, height
args = case.options(__doc__, name="dam_break_elastic_wall", coupled=True,
                    variant_name=lambda a: f"dam_break_elastic_wall_{a.variant}", cells=160, min_cells=48, end_time=0.3,
                    output_interval=0.01, log_every=0,
                    extra=lambda p: p.add_argument("--variant", choices=("a", "b", "none"), default="a"))

# ---------------------------------------------------------------- grid and fluid
grid = Grid(n=(args.cells, int(args.cells * H / W)), extent=((0.0, W), (0.0, H)), sides={"top": boundary.Open()})
# 25 cells up is odd at the first halving: without mg_odd_coarsest the multigrid stops at a
# 60 x 25 level whose LU costs 8 ms a set-up (this scene's pressure solve -45 % with it; the
# default stays 0, under which scenes 3.4 and 3.5 were validated: PressureSettings)
fluid = FluidSolver(grid, gravity=(0.0, -9.81), time_step=TimeStep(cfl=0.5),
                    pressure=PressureSettings(mg_odd_coarsest=64))
X, Y = grid.cell_centres()
fluid.set_state(Rectangle(-np.inf, -np.inf, A, H_COL).signed_distance(X, Y))

if args.variant == "none":   # the fluid-only reference: no wall, the same run otherwise
    face_box = (X_WALL - 3 * grid.dx, X_WALL + T_WALL, 0.0, H)
    sim = case.simulation(grid, args, fluid=fluid, sensors=[LiquidTopIn(fluid, face_box, name="runup")])
    case.run(sim, args)
    y_top = sim.sensor_table("runup")["y_top"]          # NaN before the water arrives
    case.report(sim, runup_max=float(y_top[np.isfinite(y_top)].max()) if np.isfinite(y_top).any() else np.nan,
                drift_end=fluid.last["drift"], stages=" + ".join(s.name for s in sim.stages), steps=sim.step_count,
                units={"runup_max": "m", "drift_end": "1", "steps": "count"},
                definitions={"runup_max": "NaN: the water never reached the wall's place"})
    raise SystemExit(0)

# ---------------------------------------------------------------- the wall
d = 0.5 * grid.dx
mat = Material(E=1.0e3, nu=0.25, density=1000.0, beta=2.0, damping_ratio=0.3, friction=0.2)
wall = Body.rectangle(X_WALL, 0.0, X_WALL + T_WALL, H_WALL, d, mat, name="wall")
if args.variant == "a":
    wall.clamp(lambda x: x[:, 1] < 0.6 * d)
top = np.nonzero(wall.x[:, 1] > wall.x[:, 1].max() - 0.5 * d)[0]
base = np.nonzero(wall.x[:, 1] < wall.x[:, 1].min() + 0.5 * d)[0]
edem = DEMSolver(ParticleLayer.from_grid(grid), ((0.0, W), (0.0, H)), [wall], walls=("left", "right", "bottom"),
                 gravity=(0.0, -9.81), mass="cell")
coupling = Coupling(fluid, edem, exchange=args.exchange, bodies=[wall])
coupling.settle()   # the wall starts at rest under its own weight, not sagging and ringing


def face():      # from 3 cells upstream of the wall's foremost disk to its hindmost, up to the top
    x0, x1, _, _ = body_box(edem)
    return x0 - 0.5 * d - 3 * grid.dx, x1, 0.0, H


def over():      # above the wall's top, over its width
    x0, x1, _, y1 = body_box(edem)
    return x0, x1, y1 + 0.5 * d, H


def lee():       # behind the wall, the whole height
    _, x1, _, _ = body_box(edem)
    return x1 + 0.5 * d + grid.dx, W, 0.0, H


# ---------------------------------------------------------------- output and run
sensors = [SceneMonitor(fluid, edem), ParticleTrack(edem, top, name="tip"), ParticleTrack(edem, base, name="base"),
           LiquidTopIn(fluid, face, name="runup"), LiquidIn(fluid, over, name="over"), LiquidIn(fluid, lee, name="lee")]
sim = case.simulation(grid, args, fluid=fluid, solid=edem, coupling=coupling, sensors=sensors)
case.run(sim, args)
tip, bas, run_up = sim.sensor_table("tip"), sim.sensor_table("base"), sim.sensor_table("runup")
V_over, V_lee = sim.sensor_table("over")["V_liquid"], sim.sensor_table("lee")["V_liquid"]
t = tip["t"]
bow = (tip["x"] - bas["x"]) - (tip["x"][0] - bas["x"][0])
slide = bas["x"] - bas["x"][0]
k = int(np.argmax(np.abs(bow)))
V_zero = zero_volume(grid)                           # at or below: no water (round-off)
lee_wet = np.nonzero(V_lee > V_zero)[0]              # water behind the wall
jet = np.nonzero(V_over > 0.25 * grid.dx * grid.dy)[0]   # the jet above the crest
k_jet = int(jet[0]) if jet.size else len(t) - 1
nan = float("nan")
wet_up = np.isfinite(run_up["y_top"])
mon = sim.sensor_table("monitor")
k_hit = int(np.argmax(wet_up)) if wet_up.any() else len(t) - 1   # the water reaches the wall's face
case.scene_report(
    sim, bow_peak=float(bow[k]), bow_peak_time=float(t[k]), base_slide_end=float(slide[-1]),
    base_slide_max=float(slide.max()), runup_max=float(run_up["y_top"][wet_up].max()) if wet_up.any() else nan,
    column_height=H_COL, wall_height=H_WALL, overtopped=bool(lee_wet.size),
    overtopping_time=float(t[lee_wet[0]]) if lee_wet.size else nan,
    jet_over_crest_time=float(t[jet[0]]) if jet.size else nan,
    lee_volume_before_jet_over_crest=float(V_lee[:k_jet + 1].max()), lee_volume_max=float(V_lee.max()),
    overtopping_volume=float(V_lee.max()) if lee_wet.size else 0.0, zero_volume=V_zero,
    column_volume=A * H_COL, particles=edem.n_global,
    impact_time=float(t[k_hit]) if wet_up.any() else nan, wall_kinetic_energy_at_impact=float(mon["KE_solid"][k_hit]),
    tip_motion_before_impact=float(np.hypot(tip["x"][:k_hit + 1] - tip["x"][0], tip["y"][:k_hit + 1] - tip["y"][0]).max()),
    units=dict(impact_time="s", wall_kinetic_energy_at_impact="J/m", tip_motion_before_impact="m",bow_peak="m", bow_peak_time="s", base_slide_end="m", base_slide_max="m", runup_max="m",
               column_height="m", wall_height="m", overtopping_time="s", jet_over_crest_time="s",
               lee_volume_before_jet_over_crest="m²", lee_volume_max="m²", overtopping_volume="m²",
               zero_volume="m²", column_volume="m²", particles="count"),
    definitions=dict(
        runup_max="the highest liquid cell centre on the wall's face or over it; NaN: the water never got there",
        overtopped=f"liquid behind the wall above zero_volume = {V_zero:.3g} m², 1e-2 of a cell's area",
        overtopping_time="water first reaching the lee side (the first sample above zero_volume); NaN: never",
        jet_over_crest_time="the run-up jet first holding a quarter cell of liquid above the wall's top; NaN: never",
        lee_volume_before_jet_over_crest="the largest lee volume until the jet passes the crest: water through "
                                         "the wall",
        overtopping_volume="the largest liquid volume behind the wall, 0 at or below zero_volume",
        impact_time="the water first in the window from 3 cells upstream of the wall's face",
        wall_kinetic_energy_at_impact="the particles' kinetic energy then (the wall settled at rest before the "
                                      "start: Coupling.settle)",
        tip_motion_before_impact="the largest distance of the wall's top from its start until then"))
case.pictures(sim, args, (0.0, 0.04, 0.06, 0.08, 0.1, 0.15, 0.2, 0.3),
              title=f"dam break against an elastic wall ({args.variant})",
              strip=(0.0, 0.04, 0.06, 0.08, 0.15, 0.3))   # surge, impact, run-up, over the crest, after
