"""Pressure stage of C-CUP: equation (6) assembled every step on the DMDA and solved by KSP.

The matrix values come from :mod:`cipedem.kernels.pressure` (numba) and reach PETSc the
same way on every rank count: the pattern, each row's columns sorted, is preallocated once
(``setPreallocationCSR``); each step the values are permuted into that order (the order in
which PETSc stores a row: on several ranks the off-process columns left of the owned range,
the owned columns, those right of it) and copied into the matrix's storage
(:class:`SortedValues`): the matrix ``setValuesCSR`` would store, to the bit, without its
search per entry (3.5 ms a step at 160² on one rank against 0.8 ms for a copy).  The Krylov
solver has the options prefix ``pressure_``: CG preconditioned by geometric multigrid on the
grid (PCMG: the grid halved per level, cell-centred bilinear prolongation,
Galerkin coarse operators, one SSOR sweep per level each way) unless the options database
says otherwise:
``-pressure_pc_type hypre`` is BoomerAMG (which left 80 times the spurious current
of the still tank at the same rtol: tests/fluid/test_hydrostatic.py), and any
``-pressure_ksp_*``, ``-pressure_pc_*``, ``-pressure_mg_*`` option reaches PETSc.
Measured choices: ``docs/performance.md`` (the pressure solver).
"""
from __future__ import annotations

from dataclasses import dataclass

import ctypes
import math

import numpy as np
from petsc4py import PETSc

from ..kernels import pressure as pressure_kernels
from ..options import petsc_library
from ..parallel import boundary

SIDE_ORDER = ("left", "right", "bottom", "top")


#: without ``mg_odd_coarsest``, a grid whose own size is odd is still halved (halved up) until
#: its level has at most this many cells: the coarse LU's size (at most a few ms a set-up)
AUTO_ODD_COARSEST = 4096


@dataclass(frozen=True)
class PressureSettings:
    """Krylov tolerances of the pressure solve (relative ``rtol``, absolute ``atol``,
    ``max_it`` iterations), the preconditioner ``pc_type`` ('hypre': BoomerAMG, 'mg':
    geometric multigrid on the grid with Galerkin coarse operators, at most ``mg_levels``
    levels, 0 = as many as the grid halves into; or any PETSc PC type), and when to rebuild
    it: every ``pc_lag`` assemblies at most, and at once after a solve that took more than
    ``rebuild_its`` iterations (0: by the lag alone; ``pc_lag=1``: every step).  By default
    the multigrid hierarchy is kept while CG needs at most 6 iterations, for 25 steps at most
    (the dam break: a set-up every 5th to 6th step, 5-10 % less CPU per step, the same
    front and drift; the notes).  A checkpoint (:meth:`PressureSolver.refresh`) makes the next
    step rebuild in the continuing and in the restarted run alike (the solver then takes the
    same steps in both).
    ``extrapolate``: start CG from the pressure extrapolated linearly in time from the last
    two solves instead of the last one (7 % fewer iterations on the dam break); a checkpoint
    restarts the extrapolation too, as a restart must.
    ``mg_odd_coarsest``: the multigrid stops at the first odd grid size unless this is > 0
    (or the grid itself is odd and larger than ``AUTO_ODD_COARSEST`` cells, which would leave no
    coarse level at all: then that many);
    then odd sizes are halved up (the last coarse cell covers one fine cell) while a level
    has more than this many cells.  0 by default: stopping at 120 x 50's 60 x 25 level costs
    an 8 ms LU a set-up in scene 3.3 (which sets 64: KSPSolve -45 %), but going on changed
    the 1-vs-2-rank agreement of scene 3.4 (up to 100x) and the sensitive wave ratio of 3.5b
    (1.12 -> 1.03), both validated with the hierarchy that stops at the first odd size.
    The options ``-pressure_pc_type``, ``-pressure_pc_lag``, ``-pressure_pc_rebuild_its``,
    ``-pressure_initial_guess_extrapolate``, ``-pressure_mg_odd_coarsest``,
    ``-pressure_mg_max_levels`` and any other ``-pressure_ksp_*`` / ``-pressure_pc_*`` /
    ``-pressure_mg_*`` PETSc option override them."""
    rtol: float = 1e-8
    atol: float = 1e-12
    max_it: int = 500
    pc_type: str = "mg"
    mg_levels: int = 0
    pc_lag: int = 25
    rebuild_its: int = 6
    extrapolate: bool = True
    mg_odd_coarsest: int = 0

    def __post_init__(self):
        if not (self.rtol > 0 and self.atol >= 0):
            raise ValueError(f"PressureSettings: rtol must be > 0 and atol >= 0, got {self.rtol}, {self.atol}")
        if not (self.max_it >= 1 and self.pc_lag >= 1):
            raise ValueError(f"PressureSettings: max_it and pc_lag must be >= 1, got {self.max_it}, {self.pc_lag}")
        if not (self.mg_levels >= 0 and self.rebuild_its >= 0):
            raise ValueError(f"PressureSettings: mg_levels and rebuild_its must be >= 0, "
                             f"got {self.mg_levels}, {self.rebuild_its}")
        if not (isinstance(self.mg_odd_coarsest, int) and self.mg_odd_coarsest >= 0):
            raise ValueError(f"PressureSettings: mg_odd_coarsest must be an integer >= 0, got {self.mg_odd_coarsest!r}")
        if not (isinstance(self.pc_type, str) and self.pc_type):
            raise ValueError(f"PressureSettings: pc_type must be a PETSc PC type name, got {self.pc_type!r}")


class PressureSolver:
    """Assembles and solves (6) for the cell-centred pressure of ``grid``.

    ``settings``: :class:`PressureSettings` (``-pressure_pc_lag`` overrides its ``pc_lag``).
    ``rules``: the pressure field's ghost rules per side (default those the grid's sides
    give a 'p' field); an 'odd' side is a Dirichlet side of the matrix with the rule's
    value, so the matrix and the field's ghosts always agree.
    """

    def __init__(self, grid, prefix="pressure_", settings: PressureSettings = PressureSettings(), rules=None):
        pc_lag = settings.pc_lag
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
        self._matrix_values = SortedValues(self.A, self.indptr, self.cols)
        self.A.setOption(PETSc.Mat.Option.NEW_NONZERO_ALLOCATION_ERR, True)
        self.b = grid.create_global_vec()
        self.x = grid.create_global_vec()
        # a matrix with no Dirichlet side (a closed box, or walls, inflows and periodic sides
        # only) pins its pressure level by the compressibility alone (its Laplacian's rows sum
        # to 0, so A 1 = D, the compressibility's diagonal): a solve can pin it (:meth:`_level`)
        self.closed = not self.dirichlet.any()
        if self.closed:
            self._one = grid.create_global_vec()
            self._one.set(1.0)
            self._row_sum = grid.create_global_vec()
        self.prefix, self.settings = prefix, settings
        self.levels, self._prolongations = [], None
        self._lrc, self._lrc_U, self._inner_pc = None, None, None
        self._build_ksp()
        opts = PETSc.Options()
        # Rebuild the preconditioner every ``pc_lag`` assemblies at most, and at once when the
        # last solve took more than ``rebuild_its`` iterations (0: lag only).  A stale
        # hierarchy stays an SPD preconditioner for CG, it only costs iterations.
        self.pc_lag = max(1, int(opts.getInt(prefix + "pc_lag", pc_lag)))
        self.rebuild_its = max(0, int(opts.getInt(prefix + "pc_rebuild_its", settings.rebuild_its)))
        self.nsetups = 0
        self._since_setup = 0
        self.extrapolate = bool(opts.getBool(prefix + "initial_guess_extrapolate", settings.extrapolate))
        # the extrapolation's memory: the solution before the last solve (its Δt is the
        # clock's last one, handed in by the fluid)
        self._p_last = None
        self.nassembly = 0
        self._no_source = np.zeros((1, 1))
        self.iterations = 0
        self.total_iterations = 0
        self.residual = 0.0
        self.nsolves = 0

    def _build_ksp(self):
        """A new KSP and preconditioner on the matrix (start-up, and at every checkpoint and
        restart: the V-cycle's set-up is not a function of the matrix alone in PETSc 3.18 (a
        Galerkin hierarchy rebuilt in place after other set-ups differs in the last bits from
        a first set-up on the same matrix), so both the checkpointed run and the restarted
        one go on with a hierarchy built once, from the same matrix)."""
        prefix, rtol, atol, max_it = self.prefix, self.settings.rtol, self.settings.atol, self.settings.max_it
        self.ksp = PETSc.KSP().create(comm=self.grid.petsc_comm)
        self.ksp.setOptionsPrefix(prefix)
        self.ksp.setType("cg")
        self.ksp.setTolerances(rtol=rtol, atol=atol, max_it=max_it)
        self.ksp.setInitialGuessNonzero(True)
        self.ksp.setOperators(self.A)
        opts = PETSc.Options()
        if opts.getString(prefix + "ksp_type", "cg") == "cg":
            # rtol on the true residual |b - A x| / |b|, the same whatever the preconditioner
            # (CG's default, the preconditioned norm, left BoomerAMG's solutions with a true
            # residual 100x above the stated tolerance in the still tank: the notes)
            self._default(opts, prefix + "ksp_norm_type", "unpreconditioned")
        self._configure_pc(self.ksp.getPC(), prefix, opts)
        self.ksp.setFromOptions()
        # PETSc takes -1 as "default" and nan as a number: refuse both, naming the option
        for key, ok in (("ksp_rtol", lambda v: 0.0 < v < 1.0), ("ksp_atol", lambda v: 0.0 <= v),
                        ("ksp_max_it", lambda v: v >= 1)):
            if opts.hasName(prefix + key):
                text = opts.getString(prefix + key)
                try:
                    v = float(text)
                except ValueError:
                    v = float("nan")
                if not (math.isfinite(v) and ok(v)):
                    raise ValueError(f"-{prefix}{key} {text}: must be a finite number "
                                     + {"ksp_rtol": "in (0, 1)", "ksp_atol": ">= 0", "ksp_max_it": ">= 1"}[key])

    def assemble(self, rho, kinv, dt, wx=None, wy=None, beta=None):
        """Matrix of (6) for density ρ* and compressibility 1/K (local arrays with ghosts).

        ``wx``, ``wy``: optional face weights (0 = face closed by a fixed obstacle).
        ``beta``: optional (β_x, β_y), each face's coefficient in place of w_f/ρ_f (m³/kg,
        halo'd; :attr:`cipedem.stage.SolidPhase.face_coefficients`).
        """
        g = self.grid
        if wx is None:
            if not hasattr(self, "_ones"):
                self._ones = np.ones(g.shape_local)
            wx = wy = self._ones
        if beta is None:
            pressure_kernels.assemble_values(rho, kinv, wx, wy, g.global_index, g.G, g.nyl, g.nxl, g.dx, g.dy, dt,
                                             self.dirichlet, self.vals)
        else:
            pressure_kernels.assemble_face_coefficients(*beta, rho, kinv, g.global_index, g.G, g.nyl, g.nxl, g.dx,
                                                        g.dy, dt, self.dirichlet, self.vals)
        self._matrix_values.store(self.vals)
        rebuild = (self.nsetups == 0 or self._since_setup >= self.pc_lag
                   or (self.rebuild_its and self.iterations > self.rebuild_its))
        self.ksp.getPC().setReusePreconditioner(not rebuild)
        if self._inner_pc is not None:
            self._inner_pc.setReusePreconditioner(not rebuild)
        if rebuild:
            self.nsetups += 1
            self._since_setup = 0
        self._since_setup += 1
        self.nassembly += 1

    def set_low_rank(self, U):
        """Solve (A + U Uᵀ) p = b, or A p = b (``U`` None).  ``U``: a dense PETSc matrix of a few
        columns, its rows the matrix's (the rigid projection's bodies, cipedem.rigid: rank 3
        per body).  The operator is PETSc's ``MATLRC`` (never formed); the preconditioner the
        one of A alone, built on (A, A) as without the correction, inside a ``PCKSP`` (one
        application of it, ``preonly``, on the preconditioning matrix A: the multigrid's
        Galerkin products cannot take an LRC matrix, and with (LRC, A) its coarse operators
        went unset, PETSc error 73)."""
        if U is self._lrc_U:
            return
        self._lrc_U = U
        self.ksp.destroy()
        self._lrc = self._inner_pc = None
        self._build_ksp()
        if U is None:
            return
        self._lrc = PETSc.Mat().createLRC(self.A, U, None, U)
        self._lrc.setUp()
        pc = self.ksp.getPC()
        pc.setType("ksp")
        pc.setUseAmat(False)
        self.ksp.setOperators(self._lrc, self.A)
        inner = pc.getKSP()
        inner.setType("preonly")
        inner_pc = inner.getPC()
        self._configure_pc(inner_pc, inner.getOptionsPrefix() or "", PETSc.Options())
        inner.setFromOptions()
        self._inner_pc = inner_pc

    def refresh(self):
        """A new KSP whose preconditioner is built at the next assembly (called when a
        checkpoint is taken, so a run restarted from it, which must build one, takes the same
        steps as this one)."""
        self.ksp.destroy()
        # the low-rank operator and its preconditioner are made afresh for the new KSP at the
        # next set_low_rank (from the same matrix in the continuing and the restarted run)
        self._lrc = self._lrc_U = self._inner_pc = None
        self._build_ksp()
        self._since_setup = self.pc_lag
        self._p_last = None          # and the extrapolation starts afresh, as after a restart

    # ------------------------------------------------------------ preconditioners
    def _configure_pc(self, pc, prefix, opts):
        """``pc`` as the settings and ``-pressure_pc_type`` say (its own options under
        ``prefix``): the geometric multigrid, BoomerAMG with this solver's defaults, or any
        other PETSc PC type."""
        pc_type = opts.getString(self.prefix + "pc_type", self.settings.pc_type)
        if pc_type == "mg":
            self._geometric_multigrid(pc, prefix, opts, self.settings.mg_levels)
        else:
            pc.setType(pc_type)
            if pc_type == "hypre":
                self._boomeramg_defaults(prefix, opts)

    @staticmethod
    def _default(opts, name, value):
        if not opts.hasName(name):
            opts.setValue(name, value)

    def _boomeramg_defaults(self, prefix, opts):
        self._default(opts, prefix + "pc_hypre_type", "boomeramg")
        # l1-scaled Jacobi smoothing: a convergent, symmetric smoother whatever the density
        # contrast and the rank layout; 9 % faster than hypre's hybrid SGS on the dam break
        # for the same iteration counts.
        self._default(opts, prefix + "pc_hypre_boomeramg_relax_type_all", "l1scaled-Jacobi")
        # HMIS coarsening: the parallel one, and 14 % less solve time than Falgout on the dam
        # break (80², A/B twice) for 20 % more V-cycles; the same results.
        self._default(opts, prefix + "pc_hypre_boomeramg_coarsen_type", "HMIS")
        # extended+i interpolation, at most 4 entries a row: on the flat cells of the wave flume
        # (kh = 2, L/100 × H/5, 2 ranks, 300 steps) 9 CG iterations a step instead of 13 and the
        # loop 16 % shorter (14.8 against 17.7 s); the solitary wave 3.5 % shorter, its results
        # the same to the printed digits (docs/performance.md).  Keeping the hierarchy for more
        # steps does not pay there: rebuilt only after solves of over 12 / 18 iterations (not 6)
        # the solves took 16.2 / 13.0 s against 11.6 s, and kept for 25 steps CG diverged
        self._default(opts, prefix + "pc_hypre_boomeramg_interp_type", "ext+i")
        self._default(opts, prefix + "pc_hypre_boomeramg_P_max", "4")

    def _geometric_multigrid(self, pc, prefix, opts, mg_levels):
        """PCMG on the grid halved in x and y per level (cell-centred bilinear prolongation,
        Galerkin coarse operators RAP, so density jumps and Dirichlet sides carry down
        consistently).  Levels stop where a global size turns odd (on a level of at most
        ``mg_odd_coarsest`` cells if that is set: larger odd sizes are halved up), a rank would
        own no coarse cell, or at ``mg_levels`` (``-pressure_mg_max_levels``)."""
        if self._prolongations is None:        # the hierarchy's grids once; a new KSP reuses them
            self.levels, self._prolongations = self._hierarchy(opts, prefix, mg_levels)
        sizes, prolongations = self.levels, self._prolongations
        pc.setType("mg")
        pc.setMGLevels(len(sizes))
        for k, P in enumerate(prolongations):          # PCMG numbers levels from the coarsest
            pc.setMGInterpolation(len(sizes) - 1 - k, P)
        self._default(opts, prefix + "pc_mg_galerkin", "both")
        # One symmetric Gauss-Seidel sweep (rank-local SSOR) before and after the correction on
        # every level: symmetric, as CG needs, and no eigenvalue estimate to redo at each
        # set-up (Chebyshev/Jacobi took the same V-cycles for 30 % more time; the notes).
        self._default(opts, prefix + "mg_levels_ksp_type", "richardson")
        self._default(opts, prefix + "mg_levels_pc_type", "sor")
        self._default(opts, prefix + "mg_levels_ksp_max_it", "1")

    def _hierarchy(self, opts, prefix, mg_levels):
        """The coarse grids' sizes (finest first) and the prolongations between them."""
        g = self.grid
        max_levels = int(opts.getInt(prefix + "mg_max_levels", mg_levels)) or 64
        odd_coarsest = int(opts.getInt(prefix + "mg_odd_coarsest", self.settings.mg_odd_coarsest))
        if odd_coarsest <= 0 and (g.nx % 2 or g.ny % 2) and g.nx * g.ny > AUTO_ODD_COARSEST:
            # stopping at the first odd size is the validated default, but a grid that is odd
            # from the start (409 x 245) would then have no coarse level at all, and CG with
            # one SOR sweep ran out of its 500 iterations on a coupled scene: such a grid is
            # halved up until its odd level is small enough for the coarse LU
            odd_coarsest = AUTO_ODD_COARSEST
        px, py = g.proc_sizes
        sizes = [(g.nx, g.ny)]
        while len(sizes) < max_levels:
            nx, ny = sizes[-1]
            # With ``mg_odd_coarsest`` an odd size is halved up (the last coarse cell covers
            # one fine cell) while the level is larger than that: stopping there left 120 x 50
            # with a 60 x 25 coarsest level whose LU took 8 ms a set-up, more than the V-cycles.
            odd = nx % 2 or ny % 2
            if (odd and (odd_coarsest <= 0 or nx * ny <= odd_coarsest)) or (nx + 1) // 2 < max(2, px) \
                    or (ny + 1) // 2 < max(2, py):
                break
            sizes.append(((nx + 1) // 2, (ny + 1) // 2))
        fine_da, fine_own = g.da, g.own
        prolongations = []
        for nxc, nyc in sizes[1:]:
            BT = PETSc.DM.BoundaryType
            btype = tuple(BT.PERIODIC if p else BT.GHOSTED for p in g.periodic)
            cda = PETSc.DMDA().create(dim=2, sizes=(nxc, nyc), dof=1, stencil_width=1,
                                      stencil_type=PETSc.DMDA.StencilType.BOX, boundary_type=btype,
                                      proc_sizes=(px, py), comm=g.petsc_comm)
            prolongations.append(self._prolongation(fine_own, fine_da, cda, (nxc, nyc)))
            (xs, ys), (xm, ym) = cda.getCorners()
            fine_da, fine_own = cda, ((xs, xs + xm), (ys, ys + ym))
        return sizes, prolongations

    def _prolongation(self, fine_own, fine_da, coarse_da, coarse_n):
        """The prolongation from ``coarse_da`` to the fine level (a PETSc AIJ matrix).

        Fine cell (J, I) lies in coarse cell (J//2, I//2) and takes 9/16 of it, 3/16 of its
        coarse neighbours on its own side in x and in y, and 1/16 of the diagonal one; a
        neighbour outside the domain is the cell itself (constant extrapolation), a periodic
        one wraps.  Built once, with numpy (start-up only)."""
        g = self.grid
        (I0, I1), (J0, J1) = fine_own
        ncx, ncy = coarse_n
        J, I = np.meshgrid(np.arange(J0, J1), np.arange(I0, I1), indexing="ij")
        J, I = J.ravel(), I.ravel()
        jc, ic = J // 2, I // 2
        sx = np.where(I % 2 == 0, -1, 1)
        sy = np.where(J % 2 == 0, -1, 1)

        def wrap(k, n, periodic):
            return k % n if periodic else np.clip(k, 0, n - 1)

        ix, jy = wrap(ic + sx, ncx, g.periodic[0]), wrap(jc + sy, ncy, g.periodic[1])
        nat = np.stack([jc * ncx + ic, jc * ncx + ix, jy * ncx + ic, jy * ncx + ix], axis=1)
        w = np.broadcast_to(np.array([9.0, 3.0, 3.0, 1.0]) / 16.0, nat.shape)
        cols = coarse_da.getAO().app2petsc(nat.ravel().astype(PETSc.IntType)).reshape(nat.shape)
        rows = np.repeat(np.arange(len(J)), 4)
        order = np.lexsort((cols.ravel(), rows))
        r, c, v = rows[order], cols.ravel()[order], w.ravel()[order]
        first = np.ones(len(r), dtype=bool)
        first[1:] = (r[1:] != r[:-1]) | (c[1:] != c[:-1])
        start = np.nonzero(first)[0]
        r, c, v = r[start], c[start], np.add.reduceat(v, start)
        indptr = np.concatenate(([0], np.cumsum(np.bincount(r, minlength=len(J))))).astype(PETSc.IntType)
        nf, Nf = len(J), fine_da.getSizes()[0] * fine_da.getSizes()[1]
        (_, _), (xm, ym) = coarse_da.getCorners()
        P = PETSc.Mat().createAIJ(size=((nf, Nf), (xm * ym, ncx * ncy)), comm=g.petsc_comm)
        P.setPreallocationCSR((indptr, c.astype(PETSc.IntType)))
        P.setValuesCSR(indptr, c.astype(PETSc.IntType), v)
        P.assemble()
        return P

    def rebuild_next(self):
        """Build the preconditioner afresh at the next assembly whatever the lag (after a
        restart: the one in hand was built from another matrix)."""
        self.refresh()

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

    def solve(self, p, dt=None, last_dt=None, mean=None):
        """Solve with p's owned values as the initial guess; writes the solution into p.
        ``dt``: the Δt of the step solved for, ``last_dt`` the clock's Δt of the step before
        (the one the previous solve was for): they scale the extrapolated guess (``dt`` None:
        a solve outside the time loop, not extrapolated; ``last_dt`` None or 0: not
        extrapolated, as at the first step).  ``mean``: where the matrix has no Dirichlet side,
        the level of p to pin, as its mean weighted by the compressibility's diagonal D,
        Σ D p / Σ D (:meth:`_level`; None: the level the solve stops at)."""
        g = self.grid
        x = self.x.getArray()
        x[:] = p.a[g.interior].ravel()
        if self.extrapolate and dt is not None:
            # p^n + (Δt/Δt_last)(p^n - p^{n-1}): a guess one step ahead (fewer iterations);
            # from the third solve on (the first two start from the initial pressure).
            if self._p_last is not None and self.nsolves >= 2 and last_dt:
                x += (dt / last_dt) * (x - self._p_last)
            self._p_last = p.a[g.interior].ravel().copy()
        self.ksp.solve(self.b, self.x)
        if self.closed and mean is not None:
            self._level(mean)
        reason = self.ksp.getConvergedReason()
        self.iterations = self.ksp.getIterationNumber()
        self.total_iterations += self.iterations
        self.residual = self.ksp.getResidualNorm()
        self.nsolves += 1
        if reason < 0:
            # a stop by a limit (the reason is the same on every rank): the driver writes the
            # last record and the run exits with status 3, not a traceback
            from ..errors import SimulationStopped
            raise SimulationStopped(f"pressure KSP diverged (reason {reason}) after {self.iterations} iterations, "
                               f"residual {self.residual:.3e}")
        p.a[g.interior] = self.x.getArray(readonly=True).reshape(g.nyl, g.nxl)
        return self.iterations, self.residual

    def _level(self, mean):
        """Pin the solution's uniform level: x += mean - Σ D x / Σ D (D = A 1, the
        compressibility's diagonal; nothing where there is no compressibility, ΣD = 0).

        Where the matrix has no Dirichlet side only D pins the level, so CG's slowest mode is
        the level itself and a solve stopped at |r| <= rtol |b| may leave it off by up to
        rtol √N |b| / ΣD.  In the initial pressure (the compressibility scaled by 1e-8) that is
        0.025 Pa in the 12 × 24 closed tank, 4.4e-6 of its bottom pressure, and the rank
        counts' preconditioners stop at different levels (2.6e-11 of it apart); pinned here
        they agree to round-off (1.9e-15).  The later solves' ΣD is 1e7 times larger: their
        level moves by at most 4.2e-13 of max p a step, and is left as the solve gives it.
        The level pinned, not the residual's: the Galerkin shift Σr / ΣD has the round-off
        eps Σ|b_i| / ΣD, itself 1e-10 of the tank's pressure in the initial solve."""
        A, x, d = self.A, self.x, self._row_sum
        A.mult(self._one, d)
        total = d.sum()
        if total > 0.0:
            x.shift(mean - d.dot(x) / total)


class SortedValues:
    """Each step's values of a fixed-pattern AIJ matrix, copied into PETSc's own storage.

    The pattern (``indptr``, ``cols``: CSR in any column order within a row) is preallocated
    once with each row's columns sorted.  Sorted global columns are the order in which PETSc
    stores a row whatever the number of ranks (parallel AIJ: the off-process columns left of
    the owned range, the owned ones, those right of it; sequential AIJ, a one-rank
    communicator's type: the row itself), so :meth:`store` is one permutation and one copy on
    every rank count.  The copy is PETSc's for the type: ``MatUpdateMPIAIJWithArray`` for
    MPIAIJ, the value array (``MatSeqAIJGetArrayWrite``) for SeqAIJ; both leave the matrix
    assembled, and equal to the bit to the one ``setValuesCSR`` builds from the same values."""

    def __init__(self, A, indptr, cols):
        lib = petsc_library()
        if not lib:
            raise RuntimeError("the PETSc shared library petsc4py loaded was not found: the pressure matrix "
                               "is filled through its C interface")
        rows = np.repeat(np.arange(len(indptr) - 1), np.diff(indptr))
        self._sort = np.lexsort((cols, rows))          # by row, then by column
        self._sorted = np.empty(len(cols))
        A.setPreallocationCSR((indptr, cols[self._sort]))
        self.A, self._lib = A, lib
        self._parallel = A.getType() == PETSc.Mat.Type.MPIAIJ
        if self._parallel:
            lib.MatUpdateMPIAIJWithArray.argtypes = (ctypes.c_void_p, ctypes.c_void_p)
        else:
            for name in ("MatSeqAIJGetArrayWrite", "MatSeqAIJRestoreArrayWrite"):
                getattr(lib, name).argtypes = (ctypes.c_void_p, ctypes.c_void_p)

    def store(self, vals):
        """The matrix with values ``vals`` (in the pattern's given order), assembled."""
        np.take(vals, self._sort, out=self._sorted)
        lib, handle = self._lib, self.A.handle
        if self._parallel:
            _check(lib.MatUpdateMPIAIJWithArray(handle, self._sorted.ctypes.data), "MatUpdateMPIAIJWithArray")
            return
        ptr = ctypes.c_void_p()
        _check(lib.MatSeqAIJGetArrayWrite(handle, ctypes.byref(ptr)), "MatSeqAIJGetArrayWrite")
        ctypes.memmove(ptr, self._sorted.ctypes.data, self._sorted.nbytes)
        _check(lib.MatSeqAIJRestoreArrayWrite(handle, ctypes.byref(ptr)), "MatSeqAIJRestoreArrayWrite")
        # as MatUpdateMPIAIJWithArray ends: the assembly resets what PETSc derives from the
        # values (the inverted diagonal SOR keeps)
        self.A.assemble()


def _check(err, name):
    if err:
        raise RuntimeError(f"{name} failed (PETSc error {err})")
