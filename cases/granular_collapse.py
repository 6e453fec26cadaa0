"""Collapse of a granular column (loose EDEM particles, plain DEM) onto a floor.

Physics: a column of equal disks (d = 2 mm, aspect ratio height/width = 2) at the left
end wall of a 0.5 m floor with an end wall on the right, released under gravity; linear
spring-dashpot contacts with Coulomb friction (restitution 0.5, friction 0.5), dt = 1/10 of
the contact duration.  The column spreads into a pile and comes to rest (kinetic energy
down by many orders of magnitude); the log prints the front position (runout) and the
final height.  For aspect ratio 2 experiments with sand (Lajeunesse et al., J. Fluid
Mech. 2004; Lube et al. 2005) give a runout (L_f - L_0)/L_0 of about 3 and a final height of
about 0.8 of the initial one.  Equal disks without rolling resistance, released from a
loose random packing, run out much further (measured here: the 99th percentile of x gives
(L_f - L_0)/L_0 = 5.7, the pile's top about 0.3 H_0, and single disks roll up to the
far wall); a rolling-resistance model would be needed for a quantitative comparison.

Run time: about 20 s on one core (2,048 disks, 1 s of physical time, 50,800 sub-steps).
Run:  mpiexec -n 2 python cases/granular_collapse.py    (output in out/granular_collapse/granular_collapse.h5/.xmf)
"""
import math

import numpy as np

import cipedem  # noqa: F401  (initialises PETSc with the command line)
from cipedem.case import options
from cipedem.parallel.grid import Grid
from cipedem.parallel.particles import ParticleLayer
from cipedem.simulation import Simulation
from cipedem.solid import Body, DEMSolver, Material, damping_ratio_for_restitution

# ---- parameters (SI)
args = options(__doc__, use=("end_time", "output_interval", "output", "dt", "log_every", "quiet"), name="granular_collapse", end_time=1.0, output_interval=0.05, log_every=1)
d, wide, high = 0.002, 32, 64              # disk diameter, disks across and up the column
k_n, rho, e, mu = 1.0e6, 2500.0, 0.5, 0.5  # stiffness (N/m per m depth), density, restitution, friction
W0, H0 = wide * 1.1 * d, high * 1.1 * d    # the random packing spaces centres by 1.1 d
box = ((0.0, 0.5), (0.0, 1.2 * H0))

# ---- grid (rank blocks and output)
grid = Grid(n=(100, 30), extent=box)
layer = ParticleLayer.from_grid(grid)

# ---- materials and bodies
grain = Material(k_n=k_n, k_s=2.0 / 7.0 * k_n, density=rho, friction=mu,
                 damping_ratio=damping_ratio_for_restitution(e))
column = Body.granular(0.0, 0.0, W0, H0, d, grain, packing="random", seed=1, name="column")

# ---- solver: dt = t_c/10, t_c = pi sqrt(m_eff/k_n)
m = rho * math.pi * (0.5 * d) ** 2
dt = 0.1 * math.pi * math.sqrt(0.5 * m / k_n)
dem = DEMSolver(layer, box, [column], walls=("left", "right", "bottom"), dt=dt, skin=0.5 * d)

# ---- output and run: the driver steps by output intervals, the EDEM sub-cycles inside
sim = Simulation(grid, [dem], end_time=args.end_time, output=f"{args.output}/granular_collapse.h5",
                 output_interval=args.output_interval, dt=args.dt or args.output_interval,
                 log_every=args.log_every, progress=not args.quiet)
sim.run()
g = dem.gather(("x",))
Lf = np.percentile(g["x"][:, 0], 99.0) + 0.5 * d
Hf = g["x"][:, 1].max() + 0.5 * d
sim.say(f"runout (99th percentile of x) (L_f - L_0)/L_0 = {(Lf - W0) / W0:.2f}, "
        f"farthest disk at {g['x'][:, 0].max():.4f} m, final height H_f/H_0 = {Hf / H0:.2f}")
