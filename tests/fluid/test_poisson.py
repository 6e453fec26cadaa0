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


def _solve(n, pc_type, extent=((0, 1), (0, 1)), faces=False, **settings):
    nx, ny = (n, n) if np.isscalar(n) else n
    g = Grid(None, n=(nx, ny), extent=extent, sides={s: bc.Open() for s in bc.SIDES})
    X, Y = g.cell_centres()
    beta = 2 + np.sin(2 * pi * X) * np.cos(2 * pi * Y)
    bx = 2 * pi * np.cos(2 * pi * X) * np.cos(2 * pi * Y)
    by = -2 * pi * np.sin(2 * pi * X) * np.sin(2 * pi * Y)
    p_ex = np.sin(pi * X) * np.sin(pi * Y)
    px, py = pi * np.cos(pi * X) * np.sin(pi * Y), pi * np.sin(pi * X) * np.cos(pi * Y)
    f = -(bx * px + by * py - 2 * pi ** 2 * beta * p_ex)
    ps = PressureSolver(g, settings=PressureSettings(rtol=1e-12, atol=1e-14, pc_type=pc_type, **settings))
    if faces:   # each face's coefficient given: β at the face centres (the slip law's path)
        Xf, Yf = X - 0.5 * g.dx, Y - 0.5 * g.dy
        beta_x = 2 + np.sin(2 * pi * Xf) * np.cos(2 * pi * Y)
        beta_y = 2 + np.sin(2 * pi * X) * np.cos(2 * pi * Yf)
        ps.assemble(1.0 / beta, np.zeros(g.shape_local), 1.0, beta=(beta_x, beta_y))
    else:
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


def test_face_coefficient_assembly_is_second_order_and_the_face_mean_path():
    """The assembly with each face's coefficient given (``beta=``, the free-slip exchange's
    volume-flux response, kernels.pressure.assemble_face_coefficients) solves the same
    manufactured problem with β at the face centres at second order; and with the face means
    2/(ρ_P + ρ_N) given it is the default assembly (the same matrix, to round-off: the default
    keeps its own kernel so that it stays as it was to the bit).  Measured max errors 8.87e-3,
    2.34e-3, 5.95e-4 on 16², 32², 64², order 1.95 (the face means: 9.03e-3, 2.34e-3, 5.95e-4);
    the matrices differ by 1.2e-16 of their largest entry, the projections by 0."""
    ns = [16, 32, 64]
    errs = [_solve(n, "mg", faces=True)[0] for n in ns]
    slope = -np.polyfit(np.log(ns), np.log(errs), 1)[0]
    g = Grid(None, n=(24, 20), extent=((0, 1), (0, 1)), sides={"top": bc.Open()})
    rng = np.random.default_rng(3)
    rho = rng.uniform(1.0, 1000.0, g.shape_local)
    kinv = rng.uniform(0.0, 1e-9, g.shape_local)
    w = [(rng.uniform(size=g.shape_local) > 0.1).astype(float) for _ in range(2)]
    means = [w[0] * 2.0 / (rho + np.roll(rho, 1, axis=1)), w[1] * 2.0 / (rho + np.roll(rho, 1, axis=0))]
    ps = PressureSolver(g)
    ps.assemble(rho, kinv, 1e-3, w[0], w[1])
    default = ps.vals.copy()
    ps.assemble(rho, kinv, 1e-3, w[0], w[1], beta=means)
    matrix = np.abs(ps.vals - default).max() / np.abs(default).max()
    from cipedem.kernels import pressure as kernels
    p = rng.normal(size=g.shape_local)
    boxes = (np.array([g.G, g.G + g.nyl, g.G + 1, g.G + g.nxl]), np.array([g.G + 1, g.G + g.nyl, g.G, g.G + g.nxl]))
    u0, v0 = rng.normal(size=g.shape_local), rng.normal(size=g.shape_local)
    one = [u0.copy(), v0.copy()]
    kernels.project(*one, p, rho, *w, 1e-3, g.dx, g.dy, *boxes)
    two = [u0.copy(), v0.copy()]
    kernels.project_face_coefficients(*two, p, *w, 2.0 / (rho + np.roll(rho, 1, axis=1)),
                                      2.0 / (rho + np.roll(rho, 1, axis=0)), 1e-3, g.dx, g.dy, *boxes)
    projection = max(np.abs(one[0] - two[0]).max(), np.abs(one[1] - two[1]).max())
    print(f"face coefficients: max errors {', '.join(f'{e:.3g}' for e in errs)}, order {slope:.3f}; against the "
          f"default assembly {matrix:.2g} of the largest entry, projection {projection:.2g}")
    assert errs[-1] < 6.2e-4, f"64^2 max error {errs[-1]:.3e}"
    assert 1.93 < slope < 2.02
    assert matrix < 1e-15
    assert projection < 1e-15


def test_multigrid_levels_and_agreement():
    """64² halves down to 2² (6 levels); its solution is BoomerAMG's to the tolerance."""
    _, p_mg, ps = _solve(64, "mg")
    _, p_amg, _ = _solve(64, "hypre")
    assert ps.levels == [(64, 64), (32, 32), (16, 16), (8, 8), (4, 4), (2, 2)]
    assert ps.ksp.getPC().getType() == "mg"
    assert np.abs(p_mg - p_amg).max() < 1e-9 * np.abs(p_amg).max()
    assert ps.iterations <= 12   # a multigrid rate: about 0.1 per CG iteration


def test_multigrid_halves_odd_sizes_up_when_asked():
    """120 x 50 (the dam break on an elastic wall): 25 is odd, and stopping there leaves a
    60 x 25 coarsest level whose LU costs more than the V-cycles; with ``mg_odd_coarsest=64``
    odd sizes are halved up down to at most 64 cells.  Same solution as BoomerAMG's, a
    multigrid rate (measured: 10 iterations to 1e-12, as 64²; the default two levels: 9)."""
    ext = ((0, 1.2), (0, 0.5))           # square cells
    _, p_two, ps_two = _solve((120, 50), "mg", ext)
    _, p_mg, ps = _solve((120, 50), "mg", ext, mg_odd_coarsest=64)
    _, p_amg, _ = _solve((120, 50), "hypre", ext)
    assert ps_two.levels == [(120, 50), (60, 25)]
    assert ps.levels == [(120, 50), (60, 25), (30, 13), (15, 7), (8, 4), (4, 2)]
    scale = np.abs(p_amg).max()
    err, err_two = np.abs(p_mg - p_amg).max() / scale, np.abs(p_two - p_amg).max() / scale
    print("iterations", ps.iterations, "(two levels:", ps_two.iterations, ") relative difference to BoomerAMG",
          err, err_two)
    assert err < 1e-9 and err_two < 1e-9
    assert ps.iterations <= 10 and ps_two.iterations <= 9


def test_initial_guess_is_extrapolated_over_the_given_last_dt():
    """A pressure linear in time, p(t) = p_a + t p_b, solved at t = 0, 0.3 and 1.0 (Δt 0.3,
    then 0.7): the third solve starts from p(0.3) + (0.7 / 0.3)(p(0.3) - p(0)), which is
    p(1.0) to the previous solves' tolerance, when handed the last Δt 0.3 (the clock's); its
    initial residual is then below 1e-12 |b| (measured 2.4e-14), against 0.7 |b| from the last
    solution alone (no last Δt: not extrapolated)."""
    g = Grid(None, n=(24, 16), extent=((0, 1.5), (0, 1)), sides={s: bc.Open() for s in bc.SIDES})
    X, Y = g.cell_centres()
    p_a, p_b = (np.sin(np.pi * X / 1.5) * np.sin(np.pi * Y))[g.interior], (X * Y)[g.interior]

    def third_initial_residual(last_dt):
        ps = PressureSolver(g, settings=PressureSettings(rtol=1e-13, atol=0.0))
        ps.assemble(1.0 + 999.0 * (Y < 0.5), np.zeros(g.shape_local), 1.0)
        ps.ksp.setConvergenceHistory(reset=True)       # each solve's own residuals
        p, b = g.field("p", kind="p"), ps.b.duplicate()
        for t, dt, last in ((0.0, 0.3, None), (0.3, 0.3, 0.3), (1.0, 0.7, last_dt)):
            ps.x.getArray()[:] = (p_a + t * p_b).ravel()
            ps.A.mult(ps.x, b)
            ps.set_rhs_array(b.getArray(readonly=True))
            ps.solve(p, dt, last)
        return ps.ksp.getConvergenceHistory()[0] / b.norm()

    guessed, last_only = third_initial_residual(0.3), third_initial_residual(None)
    print(f"initial relative residual of the third solve: {guessed:.2e} extrapolated, {last_only:.2e} not")
    assert guessed < 1e-12 and last_only > 1e-2


def matrix_paths():
    """run_mpi target: the matrix of eq. (6) for a variable density, assembled twice (a new dt:
    the second assembly goes into the assembled pattern) by the solver, and the same values
    inserted by setValuesCSR into a fresh matrix; each rank's rows as stored."""
    from petsc4py import PETSc
    g = Grid(None, n=(24, 16), extent=((0, 1.5), (0, 1)), sides={s: bc.Open() if s == "top" else bc.NoSlip()
                                                                   for s in bc.SIDES})
    X, Y = g.cell_centres()
    rho = 1.0 + 999.0 * (Y < 0.4 + 0.2 * np.sin(3 * X))
    kinv = 1e-9 * (1 + X)
    ps = PressureSolver(g)
    for dt in (1e-3, 7e-4):
        ps.assemble(rho, kinv, dt)
    ref = PETSc.Mat().createAIJ(size=ps.A.getSizes(), comm=g.petsc_comm)
    ref.setPreallocationCSR((ps.indptr, ps.cols))
    ref.setValuesCSR(ps.indptr, ps.cols, ps.vals)
    ref.assemble()
    (_, cols, vals), (_, ref_cols, ref_vals) = ps.A.getValuesCSR(), ref.getValuesCSR()
    same = np.array_equal(cols, ref_cols) and np.array_equal(vals, ref_vals)
    return {"same": np.array([g.min(int(same))]), "entries": np.array([g.sum(len(vals))])}


@pytest.mark.mpi
@pytest.mark.parametrize("nprocs", [1, 2])
def test_matrix_copy_is_bitwise_the_csr_insertion(nprocs):
    """The assembly (values permuted into PETSc's row storage and copied in, the one path on
    every rank count) stores exactly the matrix that setValuesCSR stores, also when values go
    into an assembled one."""
    from cipedem.testing import run_mpi
    r = run_mpi(nprocs, "tests.fluid.test_poisson:matrix_paths")
    print(nprocs, "ranks:", r["entries"], "entries, identical to setValuesCSR:", r["same"])
    assert r["entries"][0] == 24 * 16 * 5 - 2 * (24 + 16)
    assert r["same"][0] == 1


@pytest.mark.mpi
def test_a_grid_odd_from_the_start_still_gets_a_multigrid():
    """A coupled disk in water on 409 × 245 cells (odd both ways: the multigrid's default, which
    stops at the first odd size, had no coarse level, and CG with one SOR sweep took 475 of its
    500 iterations by step 3; the issue's cylinder scene diverged in the start-up solve).  Now
    it is halved up to 52 × 31: measured 4 levels and 8 iterations at step 3."""
    from cipedem.fluid.pressure import AUTO_ODD_COARSEST
    from cipedem.testing import run_mpi
    r = run_mpi(1, "tests.coupling.scenes:odd_grid_disk")
    levels = [tuple(l) for l in r["levels"]]
    print(f"409 x 245: levels {levels}, {int(r['its'])} Krylov iterations at step 3")
    assert len(levels) >= 3 and levels[-1][0] * levels[-1][1] <= AUTO_ODD_COARSEST
    assert int(r["its"]) <= 15
