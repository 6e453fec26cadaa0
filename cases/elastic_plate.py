"""Dam break onto an elastic plate clamped on the floor: the coupled FSI benchmark.

Physics: the Martin & Moyce column (0.146 m wide, 0.292 m high) collapses in a 0.584 m
square tank (no-slip walls, open top) and hits an elastic plate 0.012 m thick and 0.080 m
high standing on the floor with its upstream face at x = 0.292 m (Walhorn et al. 2005;
Idelsohn et al., CMAME 197 (2008) 1762; Liu et al. 2013; Sun et al., JFS 2019).  Plate:
ρ_s = 2500 kg/m³, E = 1 MPa, ν = 0, bonded disks of d = Δx/2 in rows along the plate, the
lowest row clamped.  The four published curves of the plate top's horizontal displacement
(``validation/elastic_plate_damb_*``, numerical only: no experiment exists) peak at
45-48 mm between 0.22 and 0.26 s, after an onset near 0.145-0.154 s.  The run records the
top row's displacement every step and prints its peak and time and the RMS distance to the
four curves' mean over 0.1-0.4 s.

Run:    mpiexec -n 2 python cases/elastic_plate.py --cells 146 --end-time 0.5
        (146²: Δx = 4 mm, d = 2 mm, 6 rows of disks; about 1 min on 2 cores)
Output: out/elastic_plate/ (HDF5 + XDMF with the particles, tip.csv, frames, results JSON)
"""
import math

import numpy as np

import cipedem  # noqa: F401  (initialises PETSc with the command line)
from cipedem import case, validation
from cipedem.coupling import Coupling
from cipedem.fluid import AIR, WATER, FluidSolver, PressureSettings, TimeStep
from cipedem.geometry import Rectangle
from cipedem.parallel import boundary
from cipedem.parallel.grid import Grid
from cipedem.parallel.particles import ParticleLayer
from cipedem.sensors import ParticleTrack
from cipedem.edem import Body, DEMSolver, Material
from cipedem.validation import elastic_plate

# ---------------------------------------------------------------- parameters
A, TANK = 0.146, 0.584                       # column width (height 2A); square tank
X_PLATE, T_PLATE, H_PLATE = 0.292, 0.012, 0.080
args = case.options(__doc__, name="elastic_plate", coupled=True, cells=146, min_cells=60, end_time=0.5,
                    output_interval=0.05, log_every=50)

# ---------------------------------------------------------------- grid and fluid
wall = boundary.NoSlip()
grid = Grid(n=(args.cells, args.cells), extent=((0.0, TANK), (0.0, TANK)),
            sides={"left": wall, "right": wall, "bottom": wall, "top": boundary.Open()})
fluid = FluidSolver(grid, liquid=WATER, gas=AIR, gravity=(0.0, -9.81), time_step=TimeStep(cfl=0.5),
                    pressure=PressureSettings(rtol=1e-6))
X, Y = grid.cell_centres()
fluid.set_state(Rectangle(-math.inf, -math.inf, A, 2 * A).signed_distance(X, Y))

# ---------------------------------------------------------------- the plate
# rows of disks along the plate (the lattice turned by 90°): its faces are straight lines of
# disks, d chosen so that a whole number of rows (√3/2 d apart) fills the thickness
rows = max(3, round(T_PLATE / (0.5 * grid.dx * math.sqrt(3.0) / 2.0)))
d = T_PLATE / (rows * math.sqrt(3.0) / 2.0)
# the lattice dashpots (zeta = 0.5, stiffness-proportional) damp the particle-scale modes, which
# otherwise feed on the once-per-fluid-step exchange (zeta = 0.1 ran away at t = 0.26 s); the
# bending mode keeps a damping ratio of about zeta omega_1/omega_max = 4e-4
steel = Material(E=1.0e6, nu=0.0, density=2500.0, beta=10.0, damping_ratio=0.5)
plate = Body([(X_PLATE, 0.0), (X_PLATE + T_PLATE, 0.0), (X_PLATE + T_PLATE, H_PLATE), (X_PLATE, H_PLATE)], d,
             steel, angle=0.5 * math.pi, origin=(X_PLATE + T_PLATE, 0.0), name="plate")
plate.clamp(lambda x: x[:, 1] < 0.6 * d)
top = np.nonzero(plate.x[:, 1] > plate.x[:, 1].max() - 0.5 * d)[0]
edem = DEMSolver(ParticleLayer.from_grid(grid), ((0.0, TANK), (0.0, TANK)), [plate], walls=("left", "right", "bottom"),
                 gravity=(0.0, -9.81), mass="cell")
coupling = Coupling(fluid, edem, exchange=args.exchange, bodies=[plate])

# ---------------------------------------------------------------- output and run
sim = case.simulation(grid, args, fluid=fluid, solid=edem, coupling=coupling,
                      sensors=[ParticleTrack(edem, top, name="tip")], vectors={"velocity": ("u", "v")})
no_data = validation.missing(elastic_plate.REFERENCES.values())   # found now, not at the end
if no_data:
    sim.say(f"note: {no_data}: the comparison with the published curves is skipped")
case.run(sim, args)
tip = sim.sensor_table("tip")
ux = tip["x"] - tip["x"][0]
k = int(np.argmax(ux))
rms, spread = elastic_plate.distance(tip["t"], ux) if not no_data else (float("nan"), float("nan"))
case.report(sim, peak_displacement=ux[k], peak_time=tip["t"][k], rms_to_reference_mean=rms,
            reference_spread=spread, rows=rows, particles=edem.n_global, drift=fluid.last["drift"],
            units=dict(peak_displacement="m", peak_time="s", rms_to_reference_mean="m", reference_spread="m",
                       rows="count", particles="count", drift="1"))
case.pictures(sim, args, (0.1, 0.2, 0.3, 0.4), title="dam break onto an elastic plate")
