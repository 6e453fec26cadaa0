"""What the stopping test of each pressure solve allows the closed tank's pressure level to
move by (tests/cases/registry.py, TANK_LEVEL_RTOL), against what it moved.

    source run/env.sh
    python run/tank_level_probe.py --cells 12 --max-steps 40 --output-interval 0.1 \\
        -pressure_ksp_rtol 1e-12 -pressure_ksp_atol 1e-30 --output out/tank_level --overwrite delete --quiet

Runs cases/hydrostatic_tank.py with every solve wrapped (the initial one first): after each,
|b|, the true residual r = b - A x, ΣD = 1ᵀ A 1 (the compressibility's diagonal: the
Laplacian's rows sum to 0), and prints per solve the level's worst move rtol √N |b| / ΣD and
its actual one Σr / ΣD (the D-weighted mean of the error), both relative to max |p|.
"""
import math
import runpy
import sys

import cipedem  # noqa: F401  (initialises PETSc with the command line)
from petsc4py import PETSc

from cipedem.fluid import pressure

RTOL = PETSc.Options().getReal("pressure_ksp_rtol", 1e-8)
rows = []
solve = pressure.PressureSolver.solve


def probed(self, p, dt=None, last_dt=None):
    out = solve(self, p, dt, last_dt)
    A = self.ksp.getOperators()[0]
    one, d1, r = self.b.duplicate(), self.b.duplicate(), self.b.duplicate()
    one.set(1.0)
    A.mult(one, d1)
    A.mult(self.x, r)
    r.aypx(-1.0, self.b)
    rows.append((self.b.getSize(), self.b.norm(), r.sum(), d1.sum(), self.x.norm(PETSc.NormType.INFINITY)))
    return out


pressure.PressureSolver.solve = probed
sys.argv = ["hydrostatic_tank.py"] + sys.argv[1:]
runpy.run_path("cases/hydrostatic_tank.py", run_name="__main__")
if PETSc.COMM_WORLD.getRank() == 0:
    print(f"solve  N  |b|  sum(D)  level's worst move / max|p| (rtol {RTOL:g})  actual")
    for k, (n, bnorm, rsum, dsum, pmax) in enumerate(rows):
        worst = RTOL * math.sqrt(n) * bnorm / dsum / pmax
        print(f"{k:3d} {n} {bnorm:.3g} {dsum:.3g} {worst:.3g} {abs(rsum) / dsum / pmax:.3g}")
