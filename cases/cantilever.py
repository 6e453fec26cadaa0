"""Bonded EDEM cantilever: static tip deflection and first natural frequency.

Physics: a hexagonally packed beam of bonded disks (pore springs, docs/method.md §2) clamped at
its left end (the first 2.5 d are clamped particles) carries a tip load P.  Two driver runs:
(1) dynamic relaxation under the load with background damping gamma = 2 omega_1 (critical
for mode 1 of Euler-Bernoulli, zero at rest), for the fixed time 4 T_1: every mode above
gamma/2 then decays as e^{-omega_1 t}, and an overdamped first mode whose frequency lies within
10 % of omega_1 at least as e^{-0.56 omega_1 t}, so the residual is below 1e-6 of the deflection
(the case prints the change over the last T_1/4); the static deflection is compared with
Euler-Bernoulli delta = P L^3/(3 E I) for the plane-stress E the springs were mapped from;
(2) the load and the damping are removed and the tip vibrates freely for 3.3 T_1; the first
natural frequency comes from the zero crossings of the tip deflection, against
omega_1 = 1.8751^2 sqrt(E I/(rho A L^4)).  12 rows, L/H = 10: the lattice beam is 3.7 % softer
and its frequency 3.0 % lower than Euler-Bernoulli (the outer rows lack half their diagonal
bonds, an O(d/H) surface effect).

Reference: Euler-Bernoulli beam theory; tests/edem/test_lattice.py asserts the numbers.
Run time: about 20 s on one core (1,272 disks, 117,000 sub-steps).
Run:  mpiexec -n 2 python cases/cantilever.py
Output: out/cantilever/cantilever_relax.h5 and cantilever.h5 (+ .xmf), the tip sensors
tip_relax.csv and tip.csv, cantilever_results.json.  A checkpoint of either run restarts it
(``--restart out/cantilever/cantilever_checkpoint.h5`` skips the relaxation).
"""
import copy
import math
import os

import numpy as np

import cipedem  # noqa: F401  (initialises PETSc with the command line)
from cipedem import case
from cipedem.edem import Body, DEMSolver, Material, ParticleProbe
from cipedem.parallel.grid import Grid
from cipedem.parallel.particles import ParticleLayer

# ---------------------------------------------------------------- parameters (SI)
args = case.options(__doc__, use=("output", "dt", "checkpoint", "checkpoint_interval", "restart", "log_every",
                                  "max_steps", "quiet"), name="cantilever")
d, rows, ratio = 0.01, 12, 10.0           # disk diameter, rows, L/H
E, nu, rho, zeta = 1.0e6, 0.25, 1000.0, 0.05
h = d * math.sqrt(3.0) / 2.0
H = rows * h                              # beam height (lattice area per length)
Lt = ratio * H + 2.5 * d                  # particles span; 2.5 d clamped
P = 1.0e-4 * E * H ** 3 / (ratio * H) ** 2   # small tip load (N per m depth)
box = ((0.0, Lt + 0.1), (0.0, 0.3))

# ---------------------------------------------------------------- grid (rank blocks and output)
grid = Grid(n=(64, 16), extent=box)

# ---------------------------------------------------------------- materials and bodies
mat = Material(E=E, nu=nu, density=rho, beta=10.0, damping_ratio=zeta)
beam = Body.rectangle(0.0, 0.1, Lt, 0.1 + (rows - 1) * h + d, d, mat, name="beam")
beam.clamp(lambda x: x[:, 0] < 2.5 * d)
row = np.round((beam.x[:, 1] - 0.1 - 0.5 * d) / h).astype(int)
tip = np.array([np.nonzero(row == j)[0][np.argmax(beam.x[row == j, 0])] for j in range(rows)])
last = [beam.x[(row == j) & (beam.fixed == 1), 0].max() for j in range(rows)]
L = beam.x[tip, 0].mean() - np.mean(last)      # clamp to load point
beam.f_ext[tip, 1] = -P / rows
I = H ** 3 / 12.0
m = rho * math.pi * (0.5 * d) ** 2
omega1 = 1.875104069 ** 2 * math.sqrt(E * I / (m * rows / d * L ** 4))
T1 = 2.0 * math.pi / omega1
delta_eb = P * L ** 3 / (3.0 * E * I)

# ---------------------------------------------------------------- solver
dem = DEMSolver(ParticleLayer.from_grid(grid), box, [beam], walls=(), gravity=None, damping=2.0 * omega1,
                safety=0.9)

# ---------------------------------------------------------------- output and run: relaxation, then free vibration
T_relax, T_free = 4.0 * T1, 3.3 * T1
args.dt = args.dt or T1 / 200.0                 # the tip is sampled every step
tip_relax = ParticleProbe(dem, tip, "x", 1, name="tip_relax", relative=True)
tip_free = ParticleProbe(dem, tip, "x", 1, name="tip", relative=True)
restart_free = bool(args.restart) and os.path.basename(args.restart).startswith("cantilever_checkpoint")
relax_args = copy.copy(args)
relax_args.end_time, relax_args.output_interval = T_relax, T1 / 4.0
relax_args.restart = None if restart_free else args.restart
relax = case.simulation(grid, relax_args, name="cantilever_relax", solid=dem, sensors=[tip_relax])
if not restart_free:
    case.run(relax, relax_args)
    y = relax.sensor_table("tip_relax")["x_1_rel"]
    static, change = -y[-1], abs(y[-1] - y[-1 - int(round(T1 / 4.0 / args.dt))]) / abs(y[-1])
    dem.ps["f_ext"][:] = 0.0                  # release: free vibration about the unloaded state
    dem.gamma = 0.0
free_args = copy.copy(args)
free_args.end_time, free_args.output_interval = T_relax + T_free, T1 / 4.0
free_args.restart = args.restart if restart_free else None
free = case.simulation(grid, free_args, name="cantilever", solid=dem, sensors=[tip_free], t_start=T_relax)
case.run(free, free_args)
tab = free.sensor_table("tip")
t, y = tab["t"], tab["x_1_rel"]
z = np.nonzero((y[:-1] < 0.0) & (y[1:] >= 0.0))[0]
tz = t[z] - y[z] * (t[z + 1] - t[z]) / (y[z + 1] - y[z])
f_eb = omega1 / (2.0 * math.pi)
f = 1.0 / np.diff(tz).mean() if len(tz) > 1 else math.nan   # a restart late in the run may see one crossing
results = dict(frequency=f, frequency_eb=f_eb, frequency_error=f / f_eb - 1.0, upward_crossings=len(z))
if not restart_free:
    results.update(static_deflection=static, deflection_eb=delta_eb, deflection_error=static / delta_eb - 1.0,
                   relaxation_change=change)
case.report(free, **results, units=dict(frequency="Hz", frequency_eb="Hz", frequency_error="1",
                                       upward_crossings="count", static_deflection="m", deflection_eb="m",
                                       deflection_error="1", relaxation_change="1"))
