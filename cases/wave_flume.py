"""Numerical wave flume: regular waves made at one end, absorbed at the other (issue #27).

Physics: water of depth h = 0.4 m in a flume of six wave lengths L: a generation zone of one
L at the left, three L of free flume, an absorbing zone of two L at the right; air above,
open to the atmosphere (``--end wall``: two L of free flume ending in a vertical wall, no
absorbing zone: the standing wave before the wall).  The wave is linear (Airy) or second-order Stokes, of relative depth
kh and steepness H/L, made by the relaxation zone with the wave inflow side
(``--maker inflow``, waves2Foam's set-up), the zone alone against a wall (``zone``), or
a piston paddle driven by Biésel's transfer function (``piston``; no zone at the paddle, so
what returns to it is reflected again).  The absorbing zone relaxes to still water
(Jacobsen, Fuhrman & Fredsøe 2012).  The cells are L/cells long and H/cells-per-height high
(the issue's flume: 100 and 20).

Measured at the gauges over the last three periods, which begin four periods behind the front
at the last gauge (the front travels at the group speed; the ramp's two periods before it):
- the first-harmonic height 2 a_1 at gauges every L/4 along the free flume, against H;
- the phase speed between gauges 2 L apart, against the dispersion relation with the
  amplitude dispersion of Stokes' third order (Fenton 1985: 1.0 / 0.46 / 0.21 % above the
  linear ω/k at kh = 0.5 / 1 / 2 and H/L = 1 / 2 / 2 %), and against ω/k;
- the reflection coefficient of the absorbing zone from three gauges (Mansard & Funke 1980);
- the cost of the zones and the wave side (their share of the run's wall time);
- ``--end wall``: the first harmonic of the pressure force on the wall (the cell centres beside
  it, ``cipedem.sensors.WallForce``) against linear theory's standing wave, whose surface at
  the wall is 2 a cos ωt (total reflection of the incident amplitude a = H/2) and whose
  force is F = ρ g h²/2 + ρ g H tanh(kh)/k cos ωt + O(H²) (Dean & Dalrymple 1991, §11.2);
  and against the same formula with the measured antinode amplitude at the wall in place of
  H (the pressure's distribution over the depth, whatever height arrived).

Run:   mpiexec -n 2 python cases/wave_flume.py --kh 1 --steepness 0.02 --cells 50 --cells-per-height 10
       (300 x 105 cells, 12 periods: about 3 min on one core)
Output: out/wave_flume/ (HDF5 + XDMF records, gauges.csv, wave_flume_results.json).
"""
import math

import numpy as np

import cipedem  # noqa: F401  (initialises PETSc with the command line)
from cipedem import case
from cipedem.fluid import AIR, WATER, FluidSolver, PressureSettings, TimeStep
from cipedem.geometry import Below
from cipedem.parallel import boundary
from cipedem.parallel.grid import Grid
from cipedem.sensors import ColumnHeight, SurfaceHeight, WallForce
from cipedem.waves import (LinearWave, PistonPaddle, RelaxationZone, StokesSecond, WaveInflow, Waves,
                           WaveTarget, harmonic_fit, phase_speed, reflection, stokes_speed)

# ---------------------------------------------------------------- parameters
DEPTH, G = 0.4, 9.81
GENERATION, FREE, ABSORPTION = 1.0, 3.0, 2.0     # zone and flume lengths, in wave lengths
FREE_TO_WALL = 2.0                                  # free flume before a wall (--end wall), in wave lengths


def extra(parser):
    parser.add_argument("--kh", type=float, default=1.0, help="relative depth k h")
    parser.add_argument("--steepness", type=float, default=0.02, help="wave steepness H/L")
    parser.add_argument("--theory", choices=("linear", "stokes2"), default="stokes2",
                        help="wave theory (second-order Stokes by default: a linear wave maker in a nonlinear flume "
                             "also makes free second harmonics)")
    parser.add_argument("--maker", choices=("inflow", "zone", "piston"), default="inflow",
                        help="how the wave is made: relaxation zone and wave inflow side, zone alone, piston")
    parser.add_argument("--cells-per-height", type=int, default=10, help="cells per wave height (Δy = H/n)")
    parser.add_argument("--periods", type=float, default=None,
                        help="wave periods to run (default: until the wave has stood three periods at the last gauge)")
    parser.add_argument("--absorption", type=float, default=ABSORPTION, help="absorbing zone length in wave lengths")
    parser.add_argument("--cfl", type=float, default=0.5,
                        help="the fluid's CFL number (the heights along the flume hardly depend on it: 50 cells per L, "
                             "CFL 0.125 / 0.25 / 0.5: -5.0 / -4.7 / -4.3 %% at the last gauge)")
    parser.add_argument("--gauge", choices=("column", "crossing"), default="column",
                        help="the wave gauges: the column's liquid volume (ColumnHeight, exact on a flat surface), "
                             "or the c = 1/2 crossing up the column (SurfaceHeight: off by up to 0.086 of a cell "
                             "with the surface's place in its cell, tests/io/test_gauges.py)")
    parser.add_argument("--end", choices=("absorb", "wall"), default="absorb",
                        help="the flume's far end: an absorbing zone, or a vertical wall (the standing wave's force)")
    parser.add_argument("--ramp", type=float, default=2.0, help="the wave maker's smooth start, in periods (0: at once)")


args = case.options(__doc__, extra=extra, use=tuple(s for s in case.SHARED if s != "end_time"),
                    name="wave_flume", cells=50, min_cells=10, output_interval=1.0, log_every=200)
for flag, value, ok in (("--kh", args.kh, 0.05 <= args.kh <= 6.0), ("--steepness", args.steepness, 0 < args.steepness < 0.1),
                        ("--cells-per-height", args.cells_per_height, args.cells_per_height >= 2),
                        ("--absorption", args.absorption, args.absorption >= 0.5), ("--ramp", args.ramp, args.ramp >= 0),
                        ("--cfl", args.cfl, 0 < args.cfl <= 1)):
    if not ok:
        raise SystemExit(f"wave_flume.py: error: {flag} {value} makes no sense here "
                         "(kh in [0.05, 6], H/L in (0, 0.1), at least 2 cells per height, an absorbing zone of >= 0.5 L, "
                         "a ramp of >= 0 periods, a CFL number in (0, 1])")
k = args.kh / DEPTH
L = 2 * math.pi / k
H = args.steepness * L
theory = (LinearWave if args.theory == "linear" else StokesSecond)(H, DEPTH, wavelength=L, g=G)
T, c, cg = theory.T, theory.c, theory.cg
c_stokes = stokes_speed(H, k, DEPTH, G)    # with the amplitude dispersion of Stokes' third order
wave = WaveTarget(theory, bed=0.0, ramp=args.ramp * T)

# ---------------------------------------------------------------- grid
x_free = GENERATION * L if args.maker != "piston" else 0.0     # where the free flume begins
wall = args.end == "wall"
length = x_free + (FREE_TO_WALL * L if wall else FREE * L + args.absorption * L)
air = 2.5 * H     # above the still water: the crest (H/2, more for Stokes) and two wave heights of air
dy = H / args.cells_per_height
ny = int(math.ceil((DEPTH + air) / dy))
nx = int(round(length / L * args.cells))
maker = {"inflow": lambda: WaveInflow(wave), "zone": boundary.FreeSlip,
         "piston": lambda: PistonPaddle.regular(theory, ramp=args.ramp * T)}[args.maker]()
grid = Grid(n=(nx, ny), extent=((0.0, length), (0.0, ny * dy)),
            sides={"left": maker, "right": boundary.FreeSlip(), "bottom": boundary.FreeSlip(), "top": boundary.Open()})

# ---------------------------------------------------------------- fluid
zones = [] if wall else [RelaxationZone(outer=length, inner=length - args.absorption * L, target="still")]
if args.maker != "piston":
    zones.append(RelaxationZone(outer=0.0, inner=GENERATION * L, target="wave"))
waves = Waves(wave, zones)
# BoomerAMG: the cells are flat (Δx/Δy = (cells per height) / (cells per length · H/L), 10 by
# default), which the geometric multigrid's point smoother handles badly (3.4x slower here)
fluid = FluidSolver(grid, liquid=WATER, gas=AIR, gravity=(0.0, -G), waves=waves,
                    time_step=TimeStep(cfl=args.cfl), pressure=PressureSettings(pc_type="hypre"))
X, Y = grid.cell_centres()
fluid.set_state(Below(DEPTH).signed_distance(X, Y))

# ---------------------------------------------------------------- gauges
if wall:
    # the antinode at the wall (the cell column beside it), and three gauges half a wave into the
    # free flume that part the incident wave from the wall's reflection (Mansard & Funke)
    gauges = np.concatenate([[length - 0.5 * grid.dx], x_free + 0.5 * L + L * np.array([0.0, 0.1, 0.25])])
    # steady once the reflection has crossed back to the generation zone (at the group speed)
    # and four periods have built up behind its front there
    t_front = wave.ramp + 4.0 * T + (2.0 * length - x_free) / cg
else:
    along = x_free + L * np.arange(0.25, FREE, 0.25)                 # every L/4 along the free flume
    x_refl = x_free + 1.5 * L + L * np.array([0.0, 0.1, 0.25])       # Mansard & Funke: L/10, and between L/6 and L/3
    x_speed = x_free + L * np.array([0.5, 2.5])
    gauges = np.concatenate([along, x_refl, x_speed])
    # the front of the train travels at the group speed and takes a few periods to build up behind it:
    # every gauge is measured over the last three periods, which begin four periods behind the front
    # at the last gauge (the ramp's two periods before that)
    t_front = wave.ramp + 4.0 * T + gauges.max() / cg
periods = args.periods if args.periods is not None else math.ceil(t_front / T + 3.0)
start = np.full(len(gauges), periods * T - 3.0 * T)
args.end_time = periods * T
sensors = [(ColumnHeight if args.gauge == "column" else SurfaceHeight)(fluid, list(gauges), name="gauges")] + ([WallForce(fluid, "right")] if wall else [])
sim = case.simulation(grid, args, fluid=fluid, sensors=sensors)
sim.say(f"wave: {theory!r}: L = {L:.4g} m, T = {T:.4g} s, H = {H:.4g} m, c = {c:.4g} m/s; grid {nx} x {ny}, "
        f"dx = L/{args.cells}, dy = H/{args.cells_per_height}; {periods:g} periods")
case.run(sim, args)

# ---------------------------------------------------------------- results
tab = sim.sensor_table("gauges")
t = np.asarray(tab["t"])
eta = [np.asarray(tab[f"eta_{i}"]) - DEPTH for i in range(len(gauges))]
omega = theory.omega
loop = sum(sim.timers.values())
sim.say(f"cost: {nx * ny} cells, {sim.step_count} steps, {loop:.1f} s in the time loop, of which the wave zones and "
        f"the wave side {waves.seconds:.2f} s ({100 * waves.seconds / loop if loop else 0.0:.1f} %)")


def measured(x):
    """A result, or None where the run ended before it could be measured (a brief run)."""
    return None if x is None or not np.isfinite(x) else float(x)


if wall:
    # linear theory's standing wave before a wall: surface 2 a cos ωt there, force amplitude
    # ρ g (2a) tanh(kh) / k (the pressure ρ g η cosh k(y - bed) / cosh kh integrated over the depth)
    rho = WATER.rho
    per_height = rho * G * math.tanh(k * DEPTH) / k          # N/m of force per m of antinode height
    F = np.asarray(sim.sensor_table("wall_force")["F"])
    ready = start[0] + T <= t[-1]
    a_wall = K_r = a_incident = F1 = F2 = F0 = np.nan
    if ready:
        a_wall = harmonic_fit(t, eta[0], omega, start[0], t[-1], harmonics=3).amplitude[0]
        refl = reflection(t, eta[1:4], gauges[1:4], omega, k, t0=start[0], t1=t[-1])
        K_r, a_incident = refl.K_r, refl.a_incident
        fit_F = harmonic_fit(t, F, omega, start[0], t[-1], harmonics=3)
        F0, F1, F2 = fit_F.mean, fit_F.amplitude[0], fit_F.amplitude[1]
    else:
        sim.say(f"note: the run ends at {t[-1]:.3g} s, before the standing wave is steady at the wall "
                f"(from {start[0]:.3g} s): give more --periods")
    static = 0.5 * rho * G * DEPTH ** 2
    sim.say(f"wall: force's first harmonic {F1:.5g} N/m, linear theory {per_height * H:.5g} N/m "
            f"(with the measured antinode {per_height * a_wall:.5g} N/m); antinode {a_wall:.4g} m for H = {H:.4g} m")
    case.report(sim, wall_force_error=measured(F1 / (per_height * H) - 1.0),
                wall_force_error_local=measured(F1 / (per_height * a_wall) - 1.0),
                antinode_error=measured(a_wall / H - 1.0), wall_reflection=measured(K_r),
                incident_height_error=measured(2.0 * a_incident / H - 1.0),
                wall_force_first=measured(F1), wall_force_theory=per_height * H,
                wall_force_second_ratio=measured(F2 / F1), wall_force_mean_excess=measured(F0 - static),
                drift=fluid.last["drift"], steps=sim.step_count, cells=nx * ny,
                units=dict(wall_force_error="1", wall_force_error_local="1", antinode_error="1", wall_reflection="1",
                           incident_height_error="1",
                           wall_force_first="N/m", wall_force_theory="N/m", wall_force_second_ratio="1",
                           wall_force_mean_excess="N/m", drift="1", steps="count", cells="count"),
                definitions=dict(
                    wall_force_error="the wall force's first harmonic over linear theory's ρ g H tanh(kh)/k, - 1",
                    wall_force_error_local="the same with the measured first-harmonic amplitude at the wall for H",
                    antinode_error="the first-harmonic amplitude of the surface at the wall over H (= 2a), - 1",
                    wall_reflection="K_r = a_R / a_I half a wave into the free flume (Mansard & Funke; 1 for "
                                    "a vertical wall in linear theory)",
                    incident_height_error="2 a_I / H - 1 there: the height the maker sends",
                    wall_force_second_ratio="the force's second harmonic over its first (second order)",
                    wall_force_mean_excess="the force's mean less the still water's ρ g h²/2 (second order set-up)"))
    raise SystemExit(0)

n_along = len(along)
# a gauge is measured once the wave has stood a period at it (a brief run, --max-steps, may end before)
ready = start + T <= t[-1]
heights = np.array([2.0 * harmonic_fit(t, eta[i], omega, start[i], t[-1], harmonics=3).amplitude[0]
                    if ready[i] else np.nan for i in range(n_along)])
if not ready[:n_along].all():
    sim.say(f"note: the run ends at {t[-1]:.3g} s, before the wave has stood a period at the gauges beyond "
            f"x = {gauges[np.argmin(ready)]:.3g} m: give more --periods for the whole flume")
ir = slice(n_along, n_along + 3)
ia, ib = n_along + 3, n_along + 4
K_r = a_incident = c_measured = np.nan
if ready[ir].all():
    refl = reflection(t, eta[ir], gauges[ir], omega, k, t0=start[ir].max(), t1=t[-1])
    K_r, a_incident = refl.K_r, refl.a_incident
if ready[ia] and ready[ib]:
    c_measured = phase_speed(t, eta[ia], eta[ib], gauges[ia], gauges[ib], omega, c, t0=max(start[ia], start[ib]),
                             t1=t[-1])
case.report(sim, height_error_max=measured(np.nanmax(np.abs(heights / H - 1.0)) if ready[0] else None),
            height_error_mean=measured(np.nanmean(heights / H - 1.0) if ready[0] else None),
            height_first=measured(heights[0] / H - 1.0), height_last=measured(heights[-1] / H - 1.0),
            phase_speed_error=measured(c_measured / c_stokes - 1.0), phase_speed_error_linear=measured(c_measured / c - 1.0),
            reflection=measured(K_r), incident_height_error=measured(2.0 * a_incident / H - 1.0),
            drift=fluid.last["drift"], steps=sim.step_count, cells=nx * ny,
            units=dict(height_error_max="1", height_error_mean="1", height_first="1", height_last="1",
                       phase_speed_error="1", phase_speed_error_linear="1", reflection="1", incident_height_error="1",
                       drift="1", steps="count", cells="count"),
            definitions=dict(height_error_max="largest |2 a_1 / H - 1| over the gauges every L/4 along the free flume",
                             phase_speed_error="c from the first harmonics' phase 2 L apart, over the speed of Stokes' third order "
                                               "(its amplitude dispersion: Fenton 1985) - 1",
                             phase_speed_error_linear="the same over the linear dispersion relation's ω/k - 1",
                             reflection="K_r = a_R / a_I of the three gauges 1.5 L into the free flume (Mansard & Funke)"))
