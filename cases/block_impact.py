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
Run:  mpiexec -n 2 python cases/block_impact.py    (output in out/block_impact.h5/.xmf)
"""
import os
import sys

sys.path.insert(0, os.path.join(os.path.dirname(__file__), "..", "src"))
from cipedem.io import Writer                                   # noqa: E402
from cipedem.parallel.grid import Grid                          # noqa: E402
from cipedem.parallel.particles import ParticleLayer            # noqa: E402
from cipedem.solid import Body, DEMSolver, Material             # noqa: E402

# ---- parameters (SI)
d = 0.004                                   # disk diameter
t_end, n_out = 0.1, 20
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
s = DEMSolver(layer, box, [block, step], walls=("left", "right", "bottom"))
root = grid.comm.rank == 0

# ---- output and run
os.makedirs("out", exist_ok=True)
with Writer("out/block_impact.h5", grid) as out:
    s.write(out)
    chunk = max(1, int(t_end / n_out / s.dt))
    for k in range(n_out):
        s.run(chunk)
        s.write(out)
        line = s.log()
        if root:
            print(line, flush=True)
    nb, _ = s.count()
    if root:
        print(f"intact bonds {nb} of {s.n_bonds0} ({100 * (1 - nb / s.n_bonds0):.1f} % broken)")
