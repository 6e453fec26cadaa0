"""A bonded EDEM block falls onto a rigid step and breaks.

Physics: a hexagonally packed block of bonded disks (E = 1 MPa, nu = 0.25, rho = 2000,
collapse coefficient beta = 1.01: a pore spring breaks at 1 % strain, eq. 31) is thrown at
4 m/s downwards onto a step of clamped particles (a supported base) that it overhangs on
the left, so part of it hits the floor 4 cm lower.
The impact stress, of order rho c v (c the lattice P-wave speed), strains the bonds beyond
1 % near the contact: pore springs break irreversibly (eq. 32), the block cracks, and the
fragments then act as loose particles through element springs only.  The log prints the
intact bond count: about 77 % of the pore springs are broken at t = 0.1 s.

Run time: about 5 s on one core (3,450 disks, 7,200 sub-steps).
Run:  mpiexec -n 2 python cases/block_impact.py    (output in out/block_impact/block_impact.h5/.xmf)
"""
import cipedem  # noqa: F401  (initialises PETSc with the command line)
from cipedem.case import options
from cipedem.parallel.grid import Grid
from cipedem.parallel.particles import ParticleLayer
from cipedem.simulation import Simulation
from cipedem.solid import Body, DEMSolver, Material

# ---- parameters (SI)
args = options(__doc__, use=("end_time", "output_interval", "output", "dt", "log_every", "quiet"), name="block_impact", end_time=0.1, output_interval=0.005, log_every=1)
d = 0.004                                   # disk diameter
box = ((0.0, 0.6), (0.0, 0.4))

# ---- grid (rank blocks and output)
grid = Grid(n=(60, 40), extent=box)
layer = ParticleLayer.from_grid(grid)

# ---- materials and bodies
solid = Material(E=1.0e6, nu=0.25, density=2000.0, beta=1.01, damping_ratio=0.1, friction=0.5)
base = Material(E=1.0e7, nu=0.25, density=2000.0, beta=10.0, damping_ratio=0.1, friction=0.5)
block = Body.rectangle(0.20, 0.06, 0.40, 0.26, d, solid, velocity=(0.0, -4.0), name="block")
step = Body.rectangle(0.25, 0.0, 0.45, 0.04, d, base, name="step").clamp(lambda x: x[:, 1] > -1)

# ---- solver
dem = DEMSolver(layer, box, [block, step], walls=("left", "right", "bottom"))

# ---- output and run: the driver steps by output intervals, the EDEM sub-cycles inside
sim = Simulation(grid, [dem], end_time=args.end_time, output=f"{args.output}/block_impact.h5",
                 output_interval=args.output_interval, dt=args.dt or args.output_interval,
                 log_every=args.log_every, progress=not args.quiet)
sim.run()
nb, _ = dem.count()
sim.say(f"intact bonds {nb} of {dem.n_bonds0} ({100 * (1 - nb / dem.n_bonds0):.1f} % broken)")
