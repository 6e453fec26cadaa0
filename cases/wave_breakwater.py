"""A solitary wave against a vertical breakwater of bonded blocks (issue #27, a scene beyond the paper).

Physics: a blockwork breakwater, five courses of bonded EDEM blocks stacked on the bed of a
flume with water on both sides, its crest above the still water; a solitary wave runs at it,
climbs its seaward face, overtops it and pushes its upper courses towards the lee.  The
foundation course is clamped to the bed; the courses above are held by their weight and
the friction of the block below, and each block is an elastic lattice of disks whose pore
springs break at β (eq. 31).  What the run shows: the wave's force on the breakwater, its
run-up on the face, the reflected wave, the water that overtops into the lee basin, the
courses that slide, tilt and fall, and the springs that break when a block lands.

Geometry (chosen, a laboratory flume at 1:20 or so): water depth h = 0.1 m, air above to
2.2 h; the wave's crest starts 7 h from the left wall (Boussinesq's profile and velocities,
as ``cases/solitary_wave.py``, whose propagation and run-up are validated: docs/waves.md),
amplitude A = 0.4 h by default (``--amplitude``); the breakwater's seaward face 15 h from the
left wall, 0.08 m wide, five courses of 30 mm (the even number of rows of disks d = Δx/2
nearest to it: 14 rows, 30.3 mm, at the default 400 cells), crest at 1.50 h;
the lee basin 0.4 m long behind it, closed by a wall.  Why these: a crest 0.50 h above the
still water is below the run-up of the wave on a wall (Su & Mirie: 0.93 h at A/h = 0.4), so
the wave overtops it, and it is above the run-up of a wave of A/h = 0.2 (0.43 h), which the
breakwater reflects nearly whole (``--amplitude 0.2``).

Blocks: ρ_s = 1500 kg/m³ (a light model block), E = 5·10⁴ Pa, ν = 0.25, β = 1.05, ζ = 0.3,
friction 0.4 between blocks and on the bed.  A course of 80 × 30 mm weighs 35 N/m and
under water 12 N/m; the wave pushes a course with about ρ g R × 30 mm = 27 N/m at A/h = 0.4,
more than friction holds, so the upper courses go (measured: the four above the foundation
tilt as a stack and the upper three fall into the lee basin; at A/h = 0.2 it stands;
docs/waves.md).

Measured and printed at the end (also in out/wave_breakwater/wave_breakwater_results.json):
the peak horizontal fluid force on the breakwater and its time, against the wave's arrival
(the crest's travel at √(g(h + A))) and against the quasi-static push of the run-up on a
rigid wall ρ g ((h + R)² - h²)/2 (Su & Mirie's R: a scale, not a prediction for a wall that
overtops); the run-up on the face; the reflected crest at a gauge 4 h seaward; the lee
basin's rise (overtopped water); each course's slide (its centroid's x at the end less at
the start), the courses that moved more than a tenth of their width and the ones that fell
off (ended lower than they started by more than half a course); the broken pore springs.

Run:   mpiexec -n 2 python cases/wave_breakwater.py            (400 x 44 cells, 2,240 disks: 25 s on 2
       cores, 28 s on 1, without frames)
       add --animate for a GIF of the run (out/wave_breakwater/wave_breakwater.gif)
"""
import math

import numpy as np

import cipedem  # noqa: F401  (initialises PETSc with the command line)
from cipedem import case
from cipedem.coupling import Coupling
from cipedem.edem import Body, DEMSolver, Material
from cipedem.fluid import AIR, WATER, FluidSolver, PressureSettings, TimeStep
from cipedem.parallel import boundary
from cipedem.parallel.grid import Grid
from cipedem.parallel.particles import ParticleLayer
from cipedem.sensors import BodyMotion, BondCount, FluidForce, LiquidTopIn, SceneMonitor, SurfaceHeight, body_box
from cipedem.waves import SolitaryWave, WaveTarget

# ---------------------------------------------------------------- parameters
DEPTH, G = 0.1, 9.81
X_CREST0, X_FACE, WIDTH, LEE = 0.7, 1.5, 0.08, 0.4     # m: the wave's start, the breakwater, the lee basin
COURSES, COURSE = 5, 0.03                               # courses of blocks, a course's height (m)
TOP = 2.2 * DEPTH                                       # the domain's height


def extra(parser):
    parser.add_argument("--amplitude", type=float, default=0.4, help="the solitary wave's A/h")


args = case.options(__doc__, name="wave_breakwater", coupled=True, cells=400, min_cells=200, end_time=2.0,
                    output_interval=0.05, log_every=0, extra=extra)
eps = args.amplitude
if not 0.05 <= eps <= 0.6:
    raise SystemExit(f"wave_breakwater.py: error: --amplitude {eps} makes no sense here (A/h in [0.05, 0.6]: "
                     "Boussinesq's solitary wave)")
A = eps * DEPTH
solitary = SolitaryWave(A, DEPTH, x_crest=X_CREST0, g=G)
length = X_FACE + WIDTH + LEE

# ---------------------------------------------------------------- grid and fluid
dx = length / args.cells
grid = Grid(n=(args.cells, int(round(TOP / dx))), extent=((0.0, length), (0.0, round(TOP / dx) * dx)),
            sides={"left": boundary.FreeSlip(), "right": boundary.FreeSlip(), "bottom": boundary.FreeSlip(),
                   "top": boundary.Open()})
fluid = FluidSolver(grid, liquid=WATER, gas=AIR, gravity=(0.0, -G), time_step=TimeStep(cfl=0.5),
                    pressure=PressureSettings(pc_type="hypre"))
X, Y = grid.cell_centres()
target = WaveTarget(solitary, bed=0.0, ramp=0.0)
Xu, Yu = np.meshgrid(grid.xf, grid.yc)
Xv, Yv = np.meshgrid(grid.xc, grid.yf)
# the wave over the seaward water, still water behind the breakwater (the profile there is
# e^{-2K (x - x_crest)} small: 1e-6 A at the face)
fluid.set_state(target.surface(X, 0.0) - Y, u=target.face_velocity(Xu, Yu, grid.dy, 0.0, 0),
                v=target.face_velocity(Xv, Yv, grid.dy, 0.0, 1), fraction=target.fraction(X, Y - 0.5 * grid.dy, grid.dy, 0.0))

# ---------------------------------------------------------------- the breakwater
d = 0.5 * grid.dx
row = d * math.sqrt(3.0) / 2.0                      # the hexagonal lattice's row spacing
# a course holds an even number of rows, so that its top row nests in the next one's bottom row
# (the rows alternate by d/2): the courses touch along their joints, none overlaps.  The rows
# up to each course's top are the even number nearest to its height, so that the crest stays
# within a row of 5 x 30 mm on any grid (at 400 cells: 14 rows a course, 30.3 mm)
tops = [2 * max(n + 1, round((n + 1) * COURSE / (2.0 * row))) for n in range(COURSES)]
bottoms = [0] + tops[:-1]
pitch = tops[0] * row
block = Material(E=5.0e4, nu=0.25, density=1500.0, beta=1.05, damping_ratio=0.3, friction=0.4)
courses = []
for n in range(COURSES):
    b = Body.rectangle(X_FACE, bottoms[n] * row, X_FACE + WIDTH, tops[n] * row, d, block, name=f"course{n}")
    if n == 0:
        b.clamp(lambda x: np.ones(len(x), dtype=bool))   # the foundation, set into the bed
    courses.append(b)
crest = max(float(b.x[:, 1].max()) for b in courses) + 0.5 * d     # the top disks' tops
edem = DEMSolver(ParticleLayer.from_grid(grid), ((0.0, length), (0.0, grid.y1)), courses,
                 walls=("left", "right", "bottom"), gravity=(0.0, -G), mass="cell")
coupling = Coupling(fluid, edem, exchange=args.exchange, bodies=courses, close_clamped=False)
coupling.settle()      # the courses at rest on each other, not ringing, before the wave arrives

# ---------------------------------------------------------------- sensors
c = solitary.c
t_arrival = (X_FACE - X_CREST0) / c                   # the crest at the face
x_sea = X_FACE - 4.0 * DEPTH                          # seaward gauge: incident and reflected crests
lee_gauges = [X_FACE + WIDTH + 0.25 * LEE, X_FACE + WIDTH + 0.75 * LEE]


def face():      # from 3 cells seaward of the breakwater's face to its crest, the whole height
    x0, _, _, _ = body_box(edem)
    return x0 - 0.5 * d - 3 * grid.dx, x0 + 2 * grid.dx, 0.0, grid.y1


sensors = [SceneMonitor(fluid, edem), FluidForce(edem, name="force"), BondCount(edem),
           LiquidTopIn(fluid, face, name="runup"), SurfaceHeight(fluid, [X_FACE - 0.5 * grid.dx], name="face"),
           SurfaceHeight(fluid, [x_sea], name="sea"),
           SurfaceHeight(fluid, lee_gauges, name="lee")]
sensors += [BodyMotion(edem, body=n, name=f"course{n}") for n in range(COURSES)]
sensors += [FluidForce(edem, body=n, name=f"force{n}") for n in range(COURSES)]
sim = case.simulation(grid, args, fluid=fluid, solid=edem, coupling=coupling, sensors=sensors)
sim.say(f"solitary wave A/h = {eps}: c = {c:.4g} m/s, crest at the face at {t_arrival:.3g} s; breakwater of "
        f"{COURSES} courses, crest {crest / DEPTH:.3g} h, {edem.n_global} disks; grid {grid.nx} x {grid.ny}")
case.run(sim, args)

# ---------------------------------------------------------------- results
force, sea, lee, run_up, at_face = (sim.sensor_table(s) for s in ("force", "sea", "lee", "runup", "face"))
t = np.asarray(force["t"])
k = int(np.argmax(force["F_x"]))
R_theory = DEPTH * (2 * eps + 0.5 * eps ** 2 + 0.75 * eps ** 3)   # Su & Mirie (1980), a rigid wall
F_scale = 0.5 * WATER.rho * G * ((DEPTH + R_theory) ** 2 - DEPTH ** 2)
wet = np.isfinite(run_up["y_top"])
eta_sea = np.asarray(sea["eta"]) - DEPTH
back = t > t_arrival + 4.0 * DEPTH / c               # the reflected crest is back at the seaward gauge
lee_level = 0.5 * (np.asarray(lee["eta_0"]) + np.asarray(lee["eta_1"]))
slide, drop, early = [], [], 0.0
quiet = t < t_arrival - 4.0 * DEPTH / c               # until the crest is 4 h from the face
for n in range(COURSES):
    m = sim.sensor_table(f"course{n}")
    slide.append(float(m["x"][-1] - m["x"][0]))
    drop.append(float(m["y"][0] - m["y"][-1]))
    early = max(early, float(np.hypot(m["x"][quiet] - m["x"][0], m["y"][quiet] - m["y"][0]).max(initial=0.0)))
slide, drop = np.array(slide), np.array(drop)
course_force = np.array([np.max(sim.sensor_table(f"force{n}")["F_x"]) for n in range(COURSES)])
moved = np.abs(slide) > 0.1 * WIDTH
fell = drop > 0.5 * pitch
bonds = sim.sensor_table("bonds")
broken = np.asarray(bonds["broken"])
first_break = float(t[np.argmax(broken > 0)]) if broken[-1] > 0 else float("nan")
case.scene_report(
    sim, amplitude=eps, wave_speed=c, arrival_time=t_arrival,
    force_peak=float(force["F_x"][k]), force_peak_time=float(t[k]), force_scale_rigid_wall=F_scale,
    course_force_peaks=" ".join(f"{f:.2f}" for f in course_force), motion_before_wave=early,
    runup_max=float(run_up["y_top"][wet].max() - DEPTH) if wet.any() else float("nan"),
    runup_face=float(np.nanmax(at_face["eta"]) - DEPTH), runup_rigid_wall=R_theory, crest_height=crest - DEPTH,
    incident_crest=float(np.nanmax(eta_sea[~back])),
    reflected_crest=float(np.nanmax(eta_sea[back])) if back.any() else float("nan"),
    lee_rise=float(np.nanmax(lee_level) - DEPTH), lee_rise_end=float(lee_level[-1] - DEPTH),
    course_slide=" ".join(f"{s * 1e3:.1f}" for s in slide), course_drop=" ".join(f"{s * 1e3:.1f}" for s in drop),
    courses_moved=int(moved.sum()), courses_fallen=int(fell.sum()),
    lowest_course_moved=int(np.argmax(moved)) if moved.any() else -1,
    bonds_broken=int(broken[-1]), first_break_time=first_break, particles=edem.n_global,
    units=dict(amplitude="1", wave_speed="m/s", arrival_time="s", force_peak="N/m", force_peak_time="s",
               force_scale_rigid_wall="N/m", course_force_peaks="N/m", motion_before_wave="m", runup_max="m", runup_face="m", runup_rigid_wall="m",
               crest_height="m", incident_crest="m", reflected_crest="m", lee_rise="m", lee_rise_end="m",
               course_slide="mm", course_drop="mm", courses_moved="count", courses_fallen="count",
               lowest_course_moved="index", bonds_broken="count", first_break_time="s", particles="count"),
    definitions=dict(
        arrival_time="the crest's travel from its start to the face at √(g(h + A))",
        force_peak="the largest horizontal fluid force on all the courses (eq. 36)",
        force_scale_rigid_wall="ρ g ((h + R)² - h²)/2 with Su & Mirie's run-up R on a rigid wall: a scale",
        course_force_peaks="each course's largest horizontal fluid force, foundation first",
        motion_before_wave="the courses' largest displacement until the crest is 4 h from the face (settled at rest)",
        runup_max="the highest liquid cell centre on the seaward face or over it, above the still water",
        runup_face="the highest surface (c = ½, interpolated) in the cell column before the face's start place",
        crest_height="the breakwater's crest (its top disks' tops) above the still water",
        incident_crest="the highest surface at the gauge 4 h seaward before the reflection returns",
        reflected_crest="the highest surface there after (the reflected wave)",
        lee_rise="the lee basin's highest mean level above h (two gauges): the water that overtopped",
        course_slide="each course's centroid, end less start, foundation first (positive: towards the lee)",
        course_drop="each course's centroid, start less end height (a course that fell off the one below)",
        courses_moved="courses that slid more than a tenth of their width (either way: the backwash may pull one "
                      "seawards)",
        courses_fallen="courses that ended lower than they started by more than half a course",
        lowest_course_moved="the lowest course that slid more than a tenth of its width (-1: none)",
        first_break_time="the first broken pore spring (NaN: none broke)"))
case.pictures(sim, args, (0.0, 0.4, 0.6, 0.7, 0.8, 0.9, 1.0, 1.2, 1.5, 2.0),
              title=f"blockwork breakwater, solitary wave A/h = {eps}",
              strip=(0.0, 0.6, 0.7, 0.8, 1.0, 2.0), window=(X_FACE - 0.5, length, 0.0, grid.y1))
