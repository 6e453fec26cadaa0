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
Run:  mpiexec -n 2 python cases/granular_collapse.py    (output in out/granular_collapse.h5/.xmf)
"""
import math
import os
import sys

import numpy as np

sys.path.insert(0, os.path.join(os.path.dirname(__file__), "..", "src"))
from cipedem.io import Writer                                   # noqa: E402
from cipedem.parallel.grid import Grid                          # noqa: E402
from cipedem.parallel.particles import ParticleLayer            # noqa: E402
from cipedem.solid import Body, DEMSolver, Material, damping_ratio_for_restitution  # noqa: E402

# ---- parameters (SI)
d, wide, high = 0.002, 32, 64              # disk diameter, disks across and up the column
k_n, rho, e, mu = 1.0e6, 2500.0, 0.5, 0.5  # stiffness (N/m per m depth), density, restitution, friction
t_end, n_out = 1.0, 20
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
s = DEMSolver(layer, box, [column], walls=("left", "right", "bottom"), dt=dt, skin=0.5 * d)
root = grid.comm.rank == 0

# ---- output and run
os.makedirs("out", exist_ok=True)
with Writer("out/granular_collapse.h5", grid) as out:
    s.write(out)
    chunk = int(t_end / n_out / s.dt)
    for k in range(n_out):
        s.run(chunk)
        s.write(out)
        g = s.gather(("x",))
        line = s.log()
        if root:
            print(f"{line}  front {g['x'][:, 0].max() + 0.5 * d:.4f} m  "
                  f"height {g['x'][:, 1].max() + 0.5 * d:.4f} m", flush=True)
    g = s.gather(("x",))
    if root:
        Lf = np.percentile(g["x"][:, 0], 99.0) + 0.5 * d
        Hf = g["x"][:, 1].max() + 0.5 * d
        print(f"runout (99th percentile of x) (L_f - L_0)/L_0 = {(Lf - W0) / W0:.2f}, "
              f"farthest disk at {g['x'][:, 0].max():.4f} m, final height H_f/H_0 = {Hf / H0:.2f}")
