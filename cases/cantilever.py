"""Bonded EDEM cantilever: static tip deflection and first natural frequency.

Physics: a hexagonally packed beam of bonded disks (pore springs, DESIGN.md §2.2) clamped
at its left end (the first 2.5 d are clamped particles) carries a tip load P.  Dynamic
relaxation (background damping 2 omega_1) gives the static deflection, compared with
Euler-Bernoulli delta = P L^3/(3 E I) for the plane-stress E the springs were mapped from;
then the load is removed and the tip vibrates at the first natural frequency,
omega_1 = 1.8751^2 sqrt(E I/(rho A L^4)).  12 rows, L/H = 10: the lattice beam is 3.7 %
softer and its frequency 3.0 % lower than Euler-Bernoulli (outer rows lack half their
diagonal bonds, an O(d/H) surface effect).

Reference: Euler-Bernoulli beam theory; tests/solid/test_lattice.py asserts the numbers.
Run time: about 20 s on one core.
Run:  mpiexec -n 1 python cases/cantilever.py     (or -n 2; output in out/cantilever/cantilever.h5/.xmf)
"""
import math

import numpy as np

import cipedem  # noqa: F401  (initialises PETSc with the command line)
from cipedem.case import options
from cipedem.io import Writer
from cipedem.parallel.grid import Grid
from cipedem.parallel.particles import ParticleLayer
from cipedem.solid import Body, DEMSolver, Material

# ---- parameters (SI); the run has two phases of its own, so only --output applies
args = options(__doc__, use=("output", "quiet"), name="cantilever")
d, rows, ratio = 0.01, 12, 10.0           # disk diameter, rows, L/H
E, nu, rho, zeta = 1.0e6, 0.25, 1000.0, 0.05
h = d * math.sqrt(3.0) / 2.0
H = rows * h                              # beam height (lattice area per length)
Lt = ratio * H + 2.5 * d                  # particles span; 2.5 d clamped
P = 1.0e-4 * E * H ** 3 / (ratio * H) ** 2   # small tip load (N per m depth)
box = ((0.0, Lt + 0.1), (0.0, 0.3))

# ---- grid (rank blocks and output)
grid = Grid(n=(64, 16), extent=box)
layer = ParticleLayer.from_grid(grid)

# ---- materials and bodies
mat = Material(E=E, nu=nu, density=rho, beta=10.0, damping_ratio=zeta)
beam = Body.rectangle(0.0, 0.1, Lt, 0.1 + (rows - 1) * h + d, d, mat, name="beam")
beam.clamp(lambda x: x[:, 0] < 2.5 * d)
row = np.round((beam.x[:, 1] - 0.1 - 0.5 * d) / h).astype(int)
tip = np.array([np.nonzero(row == j)[0][np.argmax(beam.x[row == j, 0])] for j in range(rows)])
last = [beam.x[(row == j) & (beam.fixed == 1), 0].max() for j in range(rows)]
L = beam.x[tip, 0].mean() - np.mean(last)
beam.f_ext[tip, 1] = -P / rows
I = H ** 3 / 12.0
m = rho * math.pi * (0.5 * d) ** 2
omega1 = 1.875104069 ** 2 * math.sqrt(E * I / (m * rows / d * L ** 4))
delta_eb = P * L ** 3 / (3.0 * E * I)

# ---- solver
s = DEMSolver(layer, box, [beam], walls=(), gravity=None, damping=2.0 * omega1, safety=0.9)
T1 = 2.0 * math.pi / omega1
root = grid.comm.rank == 0


def tip_deflection():
    g = s.gather(("x",))
    return float(g["x"][tip, 1].mean() - beam.x[tip, 1].mean())


# ---- output and run
with Writer(f"{args.output}/cantilever.h5", grid) as out:
    s.write(out)
    prev = 0.0
    for k in range(40):                                     # static: dynamic relaxation
        s.run(int(T1 / s.dt) // 4)
        delta = tip_deflection()
        s.write(out)
        line = s.log()                                      # collective: every rank
        if root and not args.quiet:
            print(line, f" tip {delta:.6e} m", flush=True)
        if abs(delta - prev) < 1e-5 * abs(delta):
            break
        prev = delta
    if root:
        print(f"static tip deflection {-delta:.6e} m, Euler-Bernoulli {delta_eb:.6e} m "
              f"({100 * (-delta / delta_eb - 1):+.2f} %)")
    s.ps["f_ext"][:] = 0.0                                   # free vibration
    s.gamma = 0.0
    y, t = [], []
    every = max(1, int(T1 / s.dt) // 200)
    for k in range(int(3.3 * T1 / s.dt) // every):
        s.run(every)
        y.append(tip_deflection())
        t.append(s.time)
        if k % 50 == 0:
            s.write(out)
    y, t = np.array(y), np.array(t)
    z = np.nonzero((y[:-1] < 0.0) & (y[1:] >= 0.0))[0]
    tz = t[z] - y[z] * (t[z + 1] - t[z]) / (y[z + 1] - y[z])
    f = 1.0 / np.diff(tz).mean()
    if root:
        print(f"first natural frequency {f:.5f} Hz, Euler-Bernoulli {omega1 / 2 / math.pi:.5f} Hz "
              f"({100 * (f / (omega1 / 2 / math.pi) - 1):+.2f} %)")
