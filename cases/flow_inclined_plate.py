"""Paper §3.5: uniform flow past an inclined, submerged elastic plate held at one third of its length.

Variants: ``--variant a`` submergence h = 0.3 L, ``--variant b`` h = 0.2 L (the paper: h = 0.3 m
and 0.2 m give different up- and downstream wave amplitudes; the free ends flutter with the
shed vortices).  Plate ρ_s = 1000 kg/m³ (neutrally buoyant), E = 10² Pa (the paper's), ν = 0.25.

Geometry (chosen; the paper's figures are not in its text): channel 0.12 m long, 0.035 m high,
water 25 mm deep entering on the left at U = 0.03 m/s (uniform inflow, outflow on the right,
free-slip bed, open top); plate L = 16 mm × T = 4 mm, rising at 20° in the flow direction,
its upstream end at x = 30 mm, its highest corner h below the still surface (a: 4.8 mm,
b: 3.2 mm).  Scale: the paper's plate length is not given; taking it as 1 m (the size its
h = 0.3 / 0.2 m suggest), the ratio h/L = 0.3 / 0.2 is kept at a scale factor of 0.016 (at the
full scale, E = 10² Pa leaves the plate a strain of 1-2 under the 1-2 % of its weight the water
does not carry, and it tears apart: measured in docs/scenes.md, "where the scenes differ").  Why
so small and slow: the drag bends the free 2/3 of the plate by δ/l ≈ 0.75 C_N (ρU²/E) (l/T)³,
with E = 10² Pa only a slow current and a stubby plate (l/T = 2.7) keep it a bent plate, not
a streamer (at 3 cm/s the end flutters by ±2 mm on its 10.7 mm arm, peak strain 0.3).  Re = U
D/ν ≈ 280 on the frontal height D = L sin 20° + T cos 20° = 9.2 mm: the wake sheds vortices.
Why the waves are a tenth of a cell, not a few cells: bending at E = 10² Pa fixes the speed
(ρU²/E ≈ 0.009 at l/T = 2.7: U ≈ 0.03 m/s), and with the speed fixed the Reynolds and Froude
numbers are tied by the size alone: Re_D Fr² = (U D/ν)(U²/(g H)) = (D/H) U³/(g ν) ≈ 1.0 for
water (H = 25 mm the depth, D/H = 0.37), whatever the scale.  The waves come out at
0.5-0.8 Fr² L (measured 32-48 µm at Fr² = 0.0037, 0.05-0.08 of a 0.6 mm cell).  Waves of
2 cells at today's 27 cells per plate length need Fr² ≈ 0.13: a scene 35× smaller, Re_D ≈ 8,
no vortex shedding and no flutter; or, at this size, U = 0.18 m/s, 36× the load: a streamer.
Keeping Re_D ≥ 50 (shedding) caps Fr² at 0.02 and waves at ~0.012 L, so 2 cells need
~170 cells per plate length, a 1250 × 360 grid, ~250× today's cost; at today's Fr², ~900.
Support: the particles within T/4 along the plate of the point L/3 from its upstream end
are clamped (across the thickness): the plate keeps its 20° at rest and both ends are free
(a hinge would let the neutrally buoyant plate turn as a whole to where the centre of
pressure meets the pin).  The clamped group leaves its faces open (``close_clamped=False``):
closing the staircase of faces of a clamp inclined at 20° gave a spurious fluid force of 5 %
of the plate's weight in still water (0.03 N/m sideways; 0.0002 N/m open).  Bonded disks of
d ≈ 0.9 Δx in rows along the plate (d ≤ Δx / 1.1, the coupling's limit), β = 2, ζ = 0.3.

Measured and printed at the end (also in out/flow_inclined_plate_a/..._results.json), over the
settled part t > 1.5 s (a shorter run: its second half): the dominant frequency
(sensors.dominant_frequency, resolution 1/(t_end - 1.5 s)) and the mean-crossing frequency
(sensors.crossing_frequency) of the downstream end's deflection normal
to the plate, the Strouhal number St = f D / U on the frontal height D (and f L / U), the
deflection's mean and std; wave amplitudes at free-surface gauges 0.25 L upstream of the
plate, over its downstream end and 0.5 L behind it: the std of the surface height there less
the channel's mean level (16 gauges), which removes what moves the whole channel (the 1 Hz
waves are 0.5 m long; the plate's drag backs the water up against the fixed inflow, and the
level rises by about 0.5 mm over 8 s, printed as level_rise);
every scene also prints the liquid volume drift (net of the in/outflow), the peak strain,
the sub-steps per fluid step and the stages.

Also printed: the mean surface over the channel's mean level at the three gauges
(surface_mean_up, _end, _down: > 0 the plate backs the water up, < 0 draws it down).

Measured (200 cells, 279 disks, 2095 steps, 2 ranks, 2026-12-24; docs/scenes.md): the end
flutters at 1.08 Hz (spectrum; mean crossings 1.00 (a), 0.98 Hz (b); St_D = 0.33), -1.95 ± 1.48
(a) and -2.12 ± 1.49 mm (b); waves up / over the end / behind it 32 / 34 / 32 µm (a) and
39 / 48 / 35 µm (b); the mean surface 25 / -26 / -17 µm (a), 35 / -38 / -19 µm (b); peak strain
0.29 / 0.30.  `python run/plate_waves.py` draws a and b over x.

Run:   mpiexec -n 2 python cases/flow_inclined_plate.py --variant a   (3.3-4.6 min on 2 loaded cores)
       python cases/flow_inclined_plate.py --variant b                (1.7-2 min on 1 core: faster, the
       plate lies in one rank's half and its 21 EDEM sub-steps a step each exchange ghosts)
"""
import math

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
from cipedem.sensors import (ParticleTrack, SceneMonitor, SurfaceHeight, crossing_frequency,
                             dominant_frequency)

# ---------------------------------------------------------------- parameters
W, H, DEPTH, U = 0.12, 0.035, 0.025, 0.03                      # channel, water depth (m), current (m/s)
L, T, ALPHA, X_UP = 0.016, 0.004, math.radians(20.0), 0.03     # plate; its upstream end at x = X_UP
SETTLED = 1.5                                                  # s: the start transient is over
args = case.options(__doc__, name="flow_inclined_plate", coupled=True,
                    variant_name=lambda a: f"flow_inclined_plate_{a.variant}", cells=200, min_cells=120, end_time=8.0,
                    output_interval=0.25, extra=lambda p: p.add_argument("--variant", choices=("a", "b"), default="a"))
h = {"a": 0.3, "b": 0.2}[args.variant] * L

# ---------------------------------------------------------------- grid and fluid
grid = Grid(n=(args.cells, int(round(args.cells * H / W))), extent=((0.0, W), (0.0, H)),
            sides={"left": boundary.Inflow(velocity=U, depth=DEPTH), "right": boundary.Outflow(),
                   "bottom": boundary.FreeSlip(), "top": boundary.Open()})
fluid = FluidSolver(grid, gravity=(0.0, -9.81), time_step=TimeStep(cfl=0.5, viscous_substeps=40))
X, Y = grid.cell_centres()
fluid.set_state(Below(DEPTH).signed_distance(X, Y), u=np.full(grid.shape_local, U))

# ---------------------------------------------------------------- the plate
axis, normal = np.array([math.cos(ALPHA), math.sin(ALPHA)]), np.array([-math.sin(ALPHA), math.cos(ALPHA)])
corner = np.array([X_UP, DEPTH - h - L * axis[1] - T * normal[1]])       # lower upstream corner
rows = max(3, math.ceil(T / (grid.dx / 1.1 * math.sqrt(3.0) / 2.0)))     # whole rows fill T
d = T / (rows * math.sqrt(3.0) / 2.0)
soft = Material(E=1.0e2, nu=0.25, density=1000.0, beta=2.0, damping_ratio=0.3)
plate = Body(np.array([corner, corner + L * axis, corner + L * axis + T * normal, corner + T * normal]), d, soft,
             angle=ALPHA, origin=corner, name="plate")
s = (plate.x - corner) @ axis                                            # along the plate from its upstream end
plate.clamp(np.abs(s - L / 3.0) < 0.25 * T)
end = np.nonzero(s > s.max() - 0.5 * d)[0]
edem = DEMSolver(ParticleLayer.from_grid(grid), ((0.0, W), (0.0, H)), [plate], walls=("bottom",),
                 gravity=(0.0, -9.81), mass="cell")
coupling = Coupling(fluid, edem, exchange=args.exchange, bodies=[plate], close_clamped=False)

# ---------------------------------------------------------------- output and run
gauges = [X_UP - 0.25 * L, X_UP + L * axis[0], X_UP + L * axis[0] + 0.5 * L]   # upstream, over the end, behind it
sensors = [SceneMonitor(fluid, edem), ParticleTrack(edem, end, name="end"), SurfaceHeight(fluid, gauges, name="waves"),
           SurfaceHeight(fluid, np.linspace(0.05, 0.95, 16) * W, name="level")]   # the channel's mean level
sim = case.simulation(grid, args, fluid=fluid, solid=edem, coupling=coupling, sensors=sensors)
case.run(sim, args)
tip, wv, lev = sim.sensor_table("end"), sim.sensor_table("waves"), sim.sensor_table("level")
settled = min(SETTLED, 0.5 * sim.t)                                       # a short run: its second half
late, lw = tip["t"] > settled, wv["t"] > settled
defl = (np.column_stack((tip["x"], tip["y"])) - [tip["x"][0], tip["y"][0]]) @ normal   # toward the surface > 0
f = dominant_frequency(tip["t"][late], defl[late])
D = L * axis[1] + T * axis[0]


mean_level = np.mean([lev[k] for k in lev if k.startswith("eta")], axis=0)


def waves(eta):
    """std of the surface height over the channel's mean level, settled part (m)."""
    return float(np.std((eta - mean_level)[lw])) if lw.sum() > 2 else float("nan")


def mean_surface(eta):
    """mean of the surface height over the channel's mean level, settled part (m): > 0 where
    the plate backs the water up, < 0 where it draws it down."""
    return float(np.mean((eta - mean_level)[lw])) if lw.sum() > 2 else float("nan")


case.scene_report(sim, particles=edem.n_global, rows=rows, submergence=h, end_frequency=f,
                  end_frequency_crossings=crossing_frequency(tip["t"][late], defl[late]), strouhal_D=f * D / U,
                  strouhal_L=f * L / U, end_deflection_mean=float(defl[late].mean()),
                  end_deflection_std=float(defl[late].std()),
                  wave_up=waves(wv["eta_0"]), wave_end=waves(wv["eta_1"]), wave_down=waves(wv["eta_2"]),
                  surface_mean_up=mean_surface(wv["eta_0"]), surface_mean_end=mean_surface(wv["eta_1"]),
                  surface_mean_down=mean_surface(wv["eta_2"]),
                  level_rise=float(mean_level[-1] - DEPTH),
                  units=dict(particles="count", rows="count", submergence="m", end_frequency="Hz",
                             end_frequency_crossings="Hz", strouhal_D="1", strouhal_L="1", end_deflection_mean="m",
                             end_deflection_std="m", wave_up="m", wave_end="m", wave_down="m", surface_mean_up="m",
                             surface_mean_end="m", surface_mean_down="m", level_rise="m"),
                  definitions=dict(wave_up="std of the surface height over the channel's mean level, settled "
                                           "part, upstream gauge (wave_end: over the plate's end, wave_down: "
                                           "behind it)",
                               surface_mean_up="mean of the surface height over the channel's mean level, "
                                               "settled part, upstream gauge: > 0 the plate backs the water "
                                               "up (surface_mean_end: over its end, < 0 drawn down; "
                                               "surface_mean_down: behind it)"))
case.pictures(sim, args, (0.0, 1.0, 2.0, 4.0, 6.0, 8.0), title=f"inclined plate, h = {h * 1e3:.1f} mm")
