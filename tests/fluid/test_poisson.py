"""Manufactured variable-coefficient Poisson problem for the pressure operator of eq. (6).

-∇·(β ∇p) = f on the unit square, p = 0 on the boundary faces (open sides: Dirichlet),
β = 1/ρ = 2 + sin(2πx) cos(2πy), p = sin(πx) sin(πy).  Solved by the production assembly
(face density ρ_f = ½(ρ_P + ρ_N)) with CG and each preconditioner the solver offers by name
(geometric multigrid, the default, and BoomerAMG); the max-norm error must fall at second
order (measured max errors 9.03e-3, 2.34e-3, 5.95e-4 on 16², 32², 64²; order 1.96), and both
must give the same solution to the solver tolerance.
"""
import numpy as np
import pytest
from cipedem.parallel.grid import Grid
from cipedem.parallel import boundary as bc
from cipedem.fluid.pressure import PressureSettings, PressureSolver

pi = np.pi


def _solve(n, pc_type):
    g = Grid(None, n=(n, n), extent=((0, 1), (0, 1)), sides={s: bc.Open() for s in bc.SIDES})
    X, Y = g.cell_centres()
    beta = 2 + np.sin(2 * pi * X) * np.cos(2 * pi * Y)
    bx = 2 * pi * np.cos(2 * pi * X) * np.cos(2 * pi * Y)
    by = -2 * pi * np.sin(2 * pi * X) * np.sin(2 * pi * Y)
    p_ex = np.sin(pi * X) * np.sin(pi * Y)
    px, py = pi * np.cos(pi * X) * np.sin(pi * Y), pi * np.sin(pi * X) * np.cos(pi * Y)
    f = -(bx * px + by * py - 2 * pi ** 2 * beta * p_ex)
    ps = PressureSolver(g, settings=PressureSettings(rtol=1e-12, atol=1e-14, pc_type=pc_type))
    ps.assemble(1.0 / beta, np.zeros(g.shape_local), 1.0)
    ps.set_rhs_array(g.dx * g.dy * f[g.interior])
    p = g.field("p", kind="p")
    ps.solve(p)
    err = np.abs(p.a - p_ex)[g.interior].max()
    return g.max(err), p.a[g.interior].copy(), ps


@pytest.mark.parametrize("pc_type", ["mg", "hypre"])
def test_manufactured_poisson_second_order(pc_type):
    ns = [16, 32, 64]
    errs = [_solve(n, pc_type)[0] for n in ns]
    slope = -np.polyfit(np.log(ns), np.log(errs), 1)[0]
    print(pc_type, "max errors", errs, "order", slope)
    assert errs[-1] < 6.2e-4, f"64^2 max error {errs[-1]:.3e} (measured 5.95e-4)"
    assert 1.93 < slope < 2.02, f"fitted order {slope:.3f} (measured 1.96)"


def test_multigrid_levels_and_agreement():
    """64² halves down to 2² (6 levels); its solution is BoomerAMG's to the tolerance."""
    _, p_mg, ps = _solve(64, "mg")
    _, p_amg, _ = _solve(64, "hypre")
    assert ps.levels == [(64, 64), (32, 32), (16, 16), (8, 8), (4, 4), (2, 2)]
    assert ps.ksp.getPC().getType() == "mg"
    assert np.abs(p_mg - p_amg).max() < 1e-9 * np.abs(p_amg).max()
    assert ps.iterations <= 12   # a multigrid rate: about 0.1 per CG iteration
