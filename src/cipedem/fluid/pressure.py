"""Pressure stage of C-CUP: equation (6) assembled every step on the DMDA and solved by KSP.

The matrix values come from :mod:`cipedem.kernels.pressure` (numba) and reach PETSc in one
``setValuesCSR`` call per step; the sparsity pattern is fixed at start-up.  The Krylov
solver has the options prefix ``pressure_``: CG preconditioned by hypre BoomerAMG unless the
options database says otherwise (``-pressure_ksp_type gmres -pressure_pc_type gamg`` ...).
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from petsc4py import PETSc

from ..kernels import pressure as pressure_kernels
from ..parallel import boundary

SIDE_ORDER = ("left", "right", "bottom", "top")


@dataclass(frozen=True)
class PressureSettings:
    """Krylov tolerances of the pressure solve (relative ``rtol``, absolute ``atol``,
    ``max_it`` iterations) and ``pc_lag``: rebuild the AMG hierarchy every that many steps.
    Any ``-pressure_ksp_*`` / ``-pressure_pc_*`` PETSc option overrides them."""
    rtol: float = 1e-8
    atol: float = 1e-12
    max_it: int = 500
    pc_lag: int = 1

    def __post_init__(self):
        if not (self.rtol > 0 and self.atol >= 0):
            raise ValueError(f"PressureSettings: rtol must be > 0 and atol >= 0, got {self.rtol}, {self.atol}")
        if not (self.max_it >= 1 and self.pc_lag >= 1):
            raise ValueError(f"PressureSettings: max_it and pc_lag must be >= 1, got {self.max_it}, {self.pc_lag}")


class PressureSolver:
    """Assembles and solves (6) for the cell-centred pressure of ``grid``.

    ``settings``: :class:`PressureSettings` (``-pressure_pc_lag`` overrides its ``pc_lag``).
    ``rules``: the pressure field's ghost rules per side (default those the grid's sides
    give a 'p' field); an 'odd' side is a Dirichlet side of the matrix with the rule's
    value, so the matrix and the field's ghosts always agree.
    """

    def __init__(self, grid, prefix="pressure_", settings: PressureSettings = PressureSettings(), rules=None):
        rtol, atol, max_it, pc_lag = settings.rtol, settings.atol, settings.max_it, settings.pc_lag
        self.grid = grid
        G = grid.G
        if rules is None:
            rules = {s: boundary.rule_for(s, grid.sides[s], "p", "c") for s in SIDE_ORDER}
        fixed = [s for s in SIDE_ORDER if rules[s].kind == "odd"]
        for s in fixed:
            if callable(rules[s].value):
                raise ValueError(f"pressure on the {s} side must be a constant, got {rules[s].value!r}")
        self.dirichlet = np.array([s in fixed for s in SIDE_ORDER], dtype=np.bool_)
        self.p_bound = np.array([float(rules[s].value) if s in fixed else 0.0 for s in SIDE_ORDER])
        self.indptr, self.cols = pressure_kernels.csr_pattern(grid.global_index, G, grid.nyl, grid.nxl)
        self.vals = np.zeros(self.cols.shape[0])
        n = grid.nxl * grid.nyl
        N = grid.nx * grid.ny
        self.A = PETSc.Mat().createAIJ(size=((n, N), (n, N)), comm=grid.petsc_comm)
        self.A.setPreallocationCSR((self.indptr, self.cols))
        self.A.setOption(PETSc.Mat.Option.NEW_NONZERO_ALLOCATION_ERR, True)
        self.b = grid.create_global_vec()
        self.x = grid.create_global_vec()
        self.ksp = PETSc.KSP().create(comm=grid.petsc_comm)
        self.ksp.setOptionsPrefix(prefix)
        self.ksp.setType("cg")
        self.ksp.getPC().setType("hypre")
        opts = PETSc.Options()
        if not opts.hasName(prefix + "pc_hypre_type"):
            opts.setValue(prefix + "pc_hypre_type", "boomeramg")
        # l1-scaled Jacobi smoothing: a convergent, symmetric smoother whatever the density
        # contrast and the rank layout; 9 % faster than hypre's hybrid SGS on the dam break
        # for the same iteration counts.
        if not opts.hasName(prefix + "pc_hypre_boomeramg_relax_type_all"):
            opts.setValue(prefix + "pc_hypre_boomeramg_relax_type_all", "l1scaled-Jacobi")
        # HMIS coarsening: the parallel one, and 14 % less solve time than Falgout on the dam
        # break (80², A/B twice) for 20 % more V-cycles; the same results.
        if not opts.hasName(prefix + "pc_hypre_boomeramg_coarsen_type"):
            opts.setValue(prefix + "pc_hypre_boomeramg_coarsen_type", "HMIS")
        self.ksp.setTolerances(rtol=rtol, atol=atol, max_it=max_it)
        self.ksp.setInitialGuessNonzero(True)
        self.ksp.setOperators(self.A)
        self.ksp.setFromOptions()
        # Rebuild the AMG hierarchy every ``pc_lag`` assemblies only: ρ* changes little per step
        # and the stale hierarchy stays an SPD preconditioner for CG (a few more iterations).
        self.pc_lag = max(1, int(opts.getInt(prefix + "pc_lag", pc_lag)))
        self.nassembly = 0
        self._rebuild = False
        self._no_source = np.zeros((1, 1))
        self.iterations = 0
        self.total_iterations = 0
        self.residual = 0.0
        self.nsolves = 0

    def assemble(self, rho, kinv, dt, wx=None, wy=None):
        """Matrix of (6) for density ρ* and compressibility 1/K (local arrays with ghosts).

        ``wx``, ``wy``: optional face weights (0 = face closed by a fixed obstacle).
        """
        g = self.grid
        if wx is None:
            if not hasattr(self, "_ones"):
                self._ones = np.ones(g.shape_local)
            wx = wy = self._ones
        pressure_kernels.assemble_values(rho, kinv, wx, wy, g.global_index, g.G, g.nyl, g.nxl, g.dx, g.dy, dt,
                           self.dirichlet, self.vals)
        self.A.setValuesCSR(self.indptr, self.cols, self.vals)
        self.A.assemble()
        self.ksp.getPC().setReusePreconditioner(self.nassembly % self.pc_lag != 0 and not self._rebuild)
        self._rebuild = False
        self.nassembly += 1

    def rebuild_next(self):
        """Build the AMG hierarchy afresh at the next assembly whatever the lag (after a
        restart: the one in hand was built from another matrix)."""
        self._rebuild = True

    def set_rhs(self, p_old, kinv, rho, u, v, dt, source=None):
        """Right-hand side of (6); ``source``: the divergence to leave per cell (or None)."""
        g = self.grid
        b = self.b.getArray()
        has = source is not None
        pressure_kernels.rhs_values(p_old, kinv, rho, u, v, source if has else self._no_source, has,
                                    g.global_index, g.G, g.nyl, g.nxl, g.dx, g.dy, dt,
                                    self.dirichlet, self.p_bound, b)

    def set_rhs_array(self, values):
        """Right-hand side given directly on the owned cells (tests: manufactured solutions)."""
        self.b.getArray()[:] = np.asarray(values).ravel()

    def solve(self, p):
        """Solve with p's owned values as the initial guess; writes the solution into p."""
        g = self.grid
        self.x.getArray()[:] = p.a[g.interior].ravel()
        self.ksp.solve(self.b, self.x)
        reason = self.ksp.getConvergedReason()
        self.iterations = self.ksp.getIterationNumber()
        self.total_iterations += self.iterations
        self.residual = self.ksp.getResidualNorm()
        self.nsolves += 1
        if reason < 0:
            raise RuntimeError(f"pressure KSP diverged (reason {reason}) after {self.iterations} iterations, "
                               f"residual {self.residual:.3e}")
        p.a[g.interior] = self.x.getArray(readonly=True).reshape(g.nyl, g.nxl)
        return self.iterations, self.residual
