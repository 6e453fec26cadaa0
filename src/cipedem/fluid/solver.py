"""The CIP-CUP fluid stage: solid, liquid and gas on one MAC grid (docs/method.md §1, eqs. 1–7).

The stage offers the split steps of Fig. 3 (:class:`cipedem.stage.FluidStage`), which the
driver calls in this order, with the grid's solid phase acting between them:

1. :meth:`FluidSolver.advect` — advection phase: u, v by CIP with their gradients (eq. 1)
   and the liquid by the interface (eq. 3: THINC fraction or level set, :mod:`.interface`);
2. (the solid phase redefines φ_s, eq. 33)
3. :meth:`FluidSolver.explicit_forces` — the mixture (φ_l = (1 - φ_s) c, ρ*, μ, 1/K,
   :mod:`.phases`), then the viscous stress (7), gravity and any external forcing give u**;
4. (the solid phase corrects the solid's share of u**, eqs. 34–35)
5. :meth:`FluidSolver.pressure` — C-CUP pressure equation (6) on ρ*, solved by KSP (prefix
   ``pressure_``), and the projection u^{n+1} = u** - Δt ∇p^{n+1}/ρ_f;
6. (the solid phase hands the fluid force back to the particles, eq. 36)
7. :meth:`FluidSolver.finish` — gradient correction of u, v by the non-advection change
   (Yabe et al. 2001) and the step's diagnostics.

Note on ordering: the paper solves (6) before the viscous stage (7).  We put gravity and the
viscous and external forces in u** *before* the pressure solve so the pressure balances
them within the step (exact discrete hydrostatics: a still tank stays still); the terms are
the paper's, only their place in the split moves.

Boundaries come from the grid's sides (no-slip, free-slip, open, inflow, outflow) through
ghost cells.  On an open top the normal velocity on the boundary face is an unknown (set by
the atmospheric pressure through (6)); the grid's `keep` rule carries that face row through
halos.
"""
from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from ..kernels import cip as cip_kernels
from ..kernels import forces as force_kernels
from ..kernels import pressure as pressure_kernels
from ..parallel import boundary
from ..stage import NO_SOLID, BaseStage, Record, State
from . import diagnostics
from .advection import CIPField, advect, correct_gradients, remember
from .forces import NO_FORCING
from .obstacle import FixedObstacle
from .phases import AIR, SOLID, WATER, Mixture, Phase
from .pressure import PressureSettings, PressureSolver
from .thinc import Thinc
from .timestep import fluid_dt


@dataclass(frozen=True)
class TimeStep:
    """Δt_c from the CFL number ``cfl`` (of the fastest face velocity), at most ``dt_max`` [s]
    (:func:`cipedem.fluid.timestep.fluid_dt`).  The explicit viscous stress (7) may take up
    to ``viscous_substeps`` sub-steps of its own within a fluid step, so that on millimetre
    cells (Δt_visc = 0.2 h²/ν, 0.24 ms at 1 mm where water meets air) the viscous limit does
    not set Δt_c; 1 makes it bind as a limit of Δt_c."""
    cfl: float = 0.25
    dt_max: float = 1e-2
    viscous_substeps: int = 16

    def __post_init__(self):
        if not 0 < self.cfl <= 1:
            raise ValueError(f"TimeStep: cfl must be in (0, 1], got {self.cfl}")
        if not self.dt_max > 0:
            raise ValueError(f"TimeStep: dt_max must be > 0, got {self.dt_max}")
        if not (isinstance(self.viscous_substeps, int) and self.viscous_substeps >= 1):
            raise ValueError(f"TimeStep: viscous_substeps must be an integer >= 1, got {self.viscous_substeps}")


@dataclass(frozen=True)
class Limits:
    """A run stops cleanly when |u| exceeds ``u_limit`` [m/s] or the liquid volume drifts by
    more than ``drift_limit`` (relative; docs/method.md §1: 0.5 %)."""
    u_limit: float = 100.0
    drift_limit: float = 0.005

    def __post_init__(self):
        if not (self.u_limit > 0 and self.drift_limit > 0):
            raise ValueError(f"Limits: u_limit and drift_limit must be > 0, got {self.u_limit}, {self.drift_limit}")


class FluidSolver(BaseStage):
    """CIP-CUP solver for liquid and gas, with the grid's solid phase φ_s.

    Parameters (SI)
    ---------------
    grid : :class:`cipedem.parallel.grid.Grid`
    liquid, gas, solid : :class:`~cipedem.fluid.phases.Phase` (ρ, μ, C); ``solid`` is the
        phase of a fixed obstacle (the coupling sets the solid density per cell)
    gravity : (g_x, g_y) [m/s²]
    interface : settings of the liquid interface, :class:`~cipedem.fluid.thinc.Thinc` (default)
        or :class:`~cipedem.fluid.levelset.LevelSet`
    viscous : False skips the viscous stress (7)
    time_step : :class:`TimeStep`;  pressure : :class:`~cipedem.fluid.pressure.PressureSettings`
        (any ``-pressure_*`` PETSc option overrides);  limits : :class:`Limits`
    forcing : an external force (:mod:`cipedem.fluid.forces`), default none
    waves : wave making and absorption (:class:`cipedem.waves.Waves`), default none
    """

    name = "fluid"

    def __init__(self, grid, liquid: Phase = WATER, gas: Phase = AIR, solid: Phase = SOLID,
                 gravity=(0.0, -9.81), interface=None, viscous: bool = True,
                 time_step: TimeStep = TimeStep(), pressure: PressureSettings = PressureSettings(),
                 limits: Limits = Limits(), forcing=None, waves=None):
        for label, ph in (("liquid", liquid), ("gas", gas), ("solid", solid)):
            if not isinstance(ph, Phase):
                raise ValueError(f"{label}: expected a Phase(rho, mu, c), got {ph!r}")
        from ..memory import FLUID_BYTES_PER_CELL, refuse_if_over
        refuse_if_over((grid.nx, grid.ny), FLUID_BYTES_PER_CELL, "the fluid")   # before allocating it
        self.grid = g = grid
        self.gravity = tuple(float(x) for x in gravity)
        self.time_step, self.limits, self.viscous = time_step, limits, bool(viscous)
        self.forcing = forcing if forcing is not None else NO_FORCING
        self.mixture = Mixture(grid, liquid, gas, solid)

        # No-slip walls: the tangential velocity is mirrored (slip) for the CIP upwind
        # interpolation and odd (u = 0 on the wall) only for the viscous stress.  Used in the
        # advection, the odd ghost acts as an O(Δx) numerical friction far above the physical
        # wall shear when the boundary layer is below Δx (dam break: the front 2-5 % slower,
        # residual column 10 % off at 80²).
        slip_u = {s: boundary.Rule("even") for s in ("bottom", "top") if isinstance(g.sides[s], boundary.NoSlip)}
        slip_v = {s: boundary.Rule("even") for s in ("left", "right") if isinstance(g.sides[s], boundary.NoSlip)}
        self.u = CIPField(g, "u", loc="x", kind="u", rules=slip_u, bounded=True)
        self.v = CIPField(g, "v", loc="y", kind="v", rules=slip_v, bounded=True)
        self.noslip_copies = None
        if (slip_u or slip_v) and viscous:
            self.noslip_copies = (g.field("u_wall", loc="x", kind="u"), g.field("v_wall", loc="y", kind="v"))
        self.interface = (interface if interface is not None else Thinc()).build(g)
        self.p = g.field("p", loc="c", kind="p")
        self.phi_s = g.field("phi_s", loc="c", kind="scalar")
        self.solid_phase = NO_SOLID     # the grid's solid phase: set only by attach
        shp = g.shape_local
        self.uc, self.vc, self.v_at_u, self.u_at_v = (np.zeros(shp) for _ in range(4))
        self._u_new, self._v_new = np.zeros(shp), np.zeros(shp)
        self.weight = np.full(shp, g.dx * g.dy)   # fluid volume (1 - φ_s) ΔV of each cell
        self._ones = np.ones(shp)
        self.pressure_solver = PressureSolver(g, settings=pressure, rules=self.p.rules)
        self.u_box, self.v_box = np.array(self.u.box), np.array(self.v.box)
        self.V0, self.V_in = None, 0.0   # reference liquid volume, net volume in through the sides
        self._kept = None                # the open sides' boundary faces for a checkpoint
        self.last = {}
        self.last_viscous_substeps = 1
        self.waves = waves
        if waves is not None:
            waves.build(self)

    # ------------------------------------------------------------------ set-up
    def set_state(self, psi, u=None, v=None, phi_s=None, fraction=None):
        """Initial liquid from a signed distance ψ (local array with ghosts, > 0 in liquid),
        velocities u, v (face arrays), a fixed obstacle φ_s and, for the fraction interface,
        the liquid ``fraction`` itself (default: the linear-interface estimate from ψ).  The
        solid phase attached (:meth:`attach`) is the :class:`~.obstacle.FixedObstacle` of φ_s,
        or none; a moving solid (the coupling) attaches itself after."""
        g = self.grid
        if phi_s is not None:
            self.phi_s.a[...] = phi_s
        g.halo(self.phi_s)
        self.update_weight()
        solid_phase = FixedObstacle(g, self.phi_s) if phi_s is not None else NO_SOLID
        if u is not None:
            self.u.f.a[...] = u
        if v is not None:
            self.v.f.a[...] = v
        g.halo(self.u.f, self.v.f)
        for cf in (self.u, self.v):
            cf.init_gradients()
        g.halo(self.u.fx, self.u.fy, self.v.fx, self.v.fy)
        self.interface.set(psi, self.weight, fraction)
        self.attach(solid_phase)

    def attach(self, solid_phase, initial_pressure: bool = True):
        """Take ``solid_phase`` (:class:`cipedem.stage.SolidPhase`) as the grid's solid phase:
        the one way a solid enters the fluid.

        A solid that moves has the interface carry the liquid as a volume on the fluid part
        (:meth:`~.thinc.ThincInterface.couple`); a divergence source it has enters the liquid's
        transport.  Then the fluid takes the solid as it is: φ_s and ρ_s (its ``redefine`` at
        Δt = 0), the mixture, the reference liquid volume V0, the start-up pressure p^0
        (:meth:`_initial_pressure`, with the solid's ``closed_faces``), and the solid's own
        ``start``.  Attaching the attached phase again with ``initial_pressure=False`` retakes it
        after it moved without the fluid (the coupling's ``settle``), keeping p^0."""
        if solid_phase is not self.solid_phase:
            self.solid_phase = solid_phase
            if solid_phase.moves:
                self.interface.couple(self.phi_s)
            if solid_phase.divergence_source is not None:
                self.interface.source = solid_phase.divergence_source
        solid_phase.redefine(self, 0.0)
        self.update_mixture()
        self.V0 = self.liquid_volume()
        if initial_pressure:
            self._initial_pressure(solid_phase)
        solid_phase.start(self)

    def update_weight(self):
        """Fluid volume of each cell, (1 - φ_s) ΔV, after φ_s changed (halo'd)."""
        g = self.grid
        self.weight[...] = (1.0 - self.phi_s.a) * g.dx * g.dy

    def update_mixture(self):
        """Phase functions and ρ*, μ, 1/K from the interface and φ_s (eqs. 2, 5)."""
        self.interface.mixture(self.mixture, self.phi_s.a)

    def liquid_volume(self) -> float:
        g, G = self.grid, self.grid.G
        return g.sum(float(self.mixture.phi_l[G:G + g.nyl, G:G + g.nxl].sum() * g.dx * g.dy))

    def _initial_pressure(self, solid=None):
        """p^0 in balance with gravity and the external force: (6) in its incompressible limit,
        with the closed faces of ``solid`` (default the attached solid phase; its
        ``closed_faces`` view).

        Without it the first step starts from p = 0 and the compressible gas answers the
        sudden hydrostatic load with an acoustic transient (~1e-3 m/s in a still tank).
        The compressibility is scaled down by 1e-8 (it only pins the pressure level of a
        closed box, and weakly: the level is pinned instead by Σ D p = 0, D the
        compressibility's diagonal, the level a compressible fluid at rest from p = 0 keeps);
        the velocities are left untouched.  A solid that ``moves`` is left out
        of the mixture for the solve, and redefined after it: p^0 is then the pressure of the
        fluid the solid displaces (why: :attr:`cipedem.coupling.Coupling.closed_faces`).
        """
        g = self.grid
        solid = self.solid_phase if solid is None else solid
        closed = solid.closed_faces
        if solid.moves:
            self.interface.mixture(self.mixture, np.zeros_like(self.phi_s.a))
        dt = fluid_dt(0.0, 0.0, 0.0, g.dx, g.dy, self.gravity, cfl=self.time_step.cfl,
                      dt_max=self.time_step.dt_max)
        saved = self.u.f.a.copy(), self.v.f.a.copy()
        self._predict(self.u.f.a, self.v.f.a, dt, viscous=False)
        closed.correct_momentum(self, dt)
        self._solve_pressure(self.mixture.kinv * 1e-8, np.zeros_like(self.p.a), dt, closed, mean=0.0)
        self.u.f.a[...], self.v.f.a[...] = saved
        if solid.moves:
            self.update_mixture()
            solid.redefine(self, 0.0)

    # ------------------------------------------------------------ time step
    def _velocity_max(self):
        """Global max |u|, |v| on the owned faces; a NaN there stops the run before it spreads."""
        g = self.grid
        # a NaN is sent as +inf: MPI's max may drop a NaN that meets a number
        um, vm = (g.max(float(np.nan_to_num(np.abs(f.a[g.interior]).max(), nan=np.inf)))
                  for f in (self.u.f, self.v.f))
        if not (np.isfinite(um) and np.isfinite(vm)):
            raise diagnostics.FluidStop("NaN/Inf in the velocity: "
                                        + diagnostics.first_nonfinite((self.u.f, self.v.f)))
        return um, vm

    def dt_limit(self, clock=None) -> float:
        """Δt_c for the coming step (eq. 40: CFL, viscous and gravity limits; global), at most
        1.2 times this stage's proposal for the last step (``clock.proposal``; none without a
        clock or before the first step)."""
        g = self.grid
        um, vm = self._velocity_max()
        nu = 0.0
        if self.viscous:   # the stencil's own largest μ/ρ_f (the mixture of the last step)
            G, mix = g.G, self.mixture
            nu = g.max(float(force_kernels.viscous_nu_max(mix.mu, mix.rho, G, G + g.nyl, G, G + g.nxl)))
        dt_last = clock.proposal(self.name) if clock is not None else None
        return fluid_dt(um, vm, nu / self.time_step.viscous_substeps, g.dx, g.dy, self.gravity,
                        cfl=self.time_step.cfl, dt_max=self.time_step.dt_max, dt_last=dt_last)

    # ------------------------------------------------ the split steps (Fig. 3)
    def advect(self, dt, clock=None):
        """Advection phase (Fig. 3 step 2): the liquid and u, v with their gradients, by u^n
        (a wave inflow side first takes its values for the step's end, ``clock.t + dt``; the
        wave zones then relax the advected velocities towards their targets at ``clock.t``:
        the step's forces and projection carry them on to the step's end, divergence-free)."""
        g = self.grid
        if self.waves is not None:
            self.waves.begin(self, self._end_time(clock, dt))
        g.halo(*self.u.fields(), *self.v.fields(), *self.interface.halo_fields())
        cip_kernels.staggered_velocities(self.u.f.a, self.v.f.a, self.uc, self.vc, self.v_at_u, self.u_at_v)
        self.V_in += self.interface.advect(self.u.f.a, self.v.f.a, self.uc, self.vc, dt, self.weight)
        advect(self.u, self.u.f.a, self.v_at_u, dt)
        advect(self.v, self.u_at_v, self.v.f.a, dt)
        g.halo(self.u.f, self.v.f)
        remember(self.u)
        remember(self.v)
        if self.waves is not None:   # the zones' velocities before the forces (docs/waves.md)
            self.waves.relax(self, clock.t, ("u", "v"))
            g.halo(self.u.f, self.v.f)

    def explicit_forces(self, dt):
        """The mixture on the advected interface and φ_s, then u** = u* + Δt (viscous stress (7)
        + gravity + external force) on the owned faces (ghosts are exchanged by :meth:`pressure`),
        in as many equal sub-steps as the explicit viscous limit asks (module TimeStep)."""
        self.update_mixture()
        n = self._viscous_substeps(dt)
        for k in range(n):
            if k:
                self.grid.halo(self.u.f, self.v.f)
            ua, va = self.u.f.a, self.v.f.a
            if self.noslip_copies is not None:   # the same velocities (halo'd) with the no-slip ghosts
                uw, vw = self.noslip_copies
                uw.a[...] = ua
                vw.a[...] = va
                self.grid.fill_boundary(uw, vw)
                ua, va = uw.a, vw.a
            self._predict(ua, va, dt / n, viscous=self.viscous)
        self.last_viscous_substeps = n

    def _viscous_substeps(self, dt):
        if not self.viscous or self.time_step.viscous_substeps == 1:
            return 1
        g, G, mix = self.grid, self.grid.G, self.mixture
        nu = g.max(float(force_kernels.viscous_nu_max(mix.mu, mix.rho, G, G + g.nyl, G, G + g.nxl)))
        if not nu > 0:
            return 1
        h = min(g.dx, g.dy)
        return max(1, math.ceil(dt / (0.2 * h * h / nu) * (1.0 - 1e-12)))

    def _predict(self, ua, va, dt, viscous):
        """u** from the velocities ``ua``, ``va`` (ghosts filled) into u, v's owned faces."""
        g, mix = self.grid, self.mixture
        gx, gy = self.gravity
        force_kernels.explicit_forces(ua, va, mix.mu, mix.rho, dt, g.dx, g.dy, gx, gy, viscous,
                                      self.u_box, self.v_box, self._u_new, self._v_new)
        self.forcing.apply(self, self._u_new, self._v_new, dt)
        for cf, new in ((self.u, self._u_new), (self.v, self._v_new)):
            j0, j1, i0, i1 = cf.box
            cf.f.a[j0:j1, i0:i1] = new[j0:j1, i0:i1]

    def pressure(self, dt, solid, clock):
        """C-CUP pressure equation (6) on ρ* and the projection (Fig. 3 step 4); the solve
        starts from p extrapolated over ``clock.last_dt`` (:meth:`PressureSolver.solve`)."""
        self._solve_pressure(self.mixture.kinv, self.p.a, dt, solid, last_dt=clock.last_dt)

    def _solve_pressure(self, kinv, p_old, dt, solid, last_dt=None, mean=None):
        """Assemble and solve (6) with compressibility ``kinv`` and the previous pressure
        ``p_old`` (the solid phase's closed faces and divergence source), then project u, v;
        ``last_dt``: the previous step's Δt, for the solve's initial guess (None: a solve
        outside the time loop); ``mean``: a closed box's pressure level to pin
        (:meth:`cipedem.fluid.pressure.PressureSolver.solve`)."""
        g, mix = self.grid, self.mixture
        g.halo(self.u.f, self.v.f)
        wx, wy = solid.face_weights or (self._ones, self._ones)
        # faces where the solid and the fluid part move apart: the matrix takes the mixture's
        # volume-flux response, the grid's velocity the fluid part's own (SolidPhase)
        coefficients = solid.face_coefficients
        ps = self.pressure_solver
        ps.assemble(mix.rho, kinv, dt, wx, wy, beta=None if coefficients is None else coefficients[:2])
        # a rigid body's velocity as an unknown: (A + U Uᵀ) p = b (cipedem.rigid)
        ps.set_low_rank(getattr(solid, "low_rank", None))
        ps.set_rhs(p_old, kinv, mix.rho, self.u.f.a, self.v.f.a, dt, source=solid.divergence_source)
        ps.solve(self.p, dt, last_dt, mean=mean)
        g.halo(self.p)
        if coefficients is None:
            pressure_kernels.project(self.u.f.a, self.v.f.a, self.p.a, mix.rho, wx, wy, dt, g.dx, g.dy,
                                     self.u_box, self.v_box)
        else:
            pressure_kernels.project_face_coefficients(self.u.f.a, self.v.f.a, self.p.a, wx, wy, *coefficients[2:],
                                                       dt, g.dx, g.dy, self.u_box, self.v_box)
        g.halo(self.u.f, self.v.f)

    def _end_time(self, clock, dt):
        if clock is None:
            raise ValueError("a fluid with waves needs the clock: the driver passes it (Simulation.step)")
        return clock.t + dt

    def finish(self, dt, clock=None):
        """The wave zones' relaxation of the liquid fraction (:meth:`cipedem.waves.Waves.relax`,
        at ``clock.t + dt``), the gradient correction from the non-advection change (the zones'
        change of u, v included), and the step's diagnostics."""
        if self.waves is not None:
            self.waves.relax(self, self._end_time(clock, dt), ("C",))
        correct_gradients(self.u)
        correct_gradients(self.v)
        self.last = self._diagnose(dt)

    # ------------------------------------------------------------ diagnostics
    def _diagnose(self, dt):
        """CFL, phase volumes and drift, max|∇·u|, KSP figures, kinetic energy (global)."""
        g, G, mix = self.grid, self.grid.G, self.mixture
        j0, j1, i0, i1 = G, G + g.nyl, G, G + g.nxl
        cip_kernels.staggered_velocities(self.u.f.a, self.v.f.a, self.uc, self.vc, self.v_at_u, self.u_at_v)
        um, vm, ke, vl, vs = force_kernels.flow_stats(self.u.f.a, self.v.f.a, self.uc, self.vc, mix.rho,
                                                      mix.phi_l, self.phi_s.a, g.dx, g.dy, j0, j1, i0, i1)
        dmax = pressure_kernels.divergence_max(self.u.f.a, self.v.f.a, g.dx, g.dy, j0, j1, i0, i1)
        um, vm, dmax = g.max(np.array([um, vm, dmax]))
        ke, vl, vs = g.sum(np.array([ke, vl, vs]))
        area = (g.x1 - g.x0) * (g.y1 - g.y0)
        ps = self.pressure_solver
        extra = self.interface.diagnostics()
        # liquid a moving solid holds in its cells beyond their fluid part counts as liquid
        held = extra.get("V_held", 0.0)
        d = dict(cfl=dt * max(um / g.dx, vm / g.dy), V_liquid=vl, V_gas=area - vl - vs, V_solid=vs,
                 drift=(vl + held - self.V0 - self.V_in) / self.V0 if self.V0 else 0.0, max_div=dmax,
                 V_inflow=self.V_in, ksp_its=int(ps.iterations), ksp_res=float(ps.residual), KE=ke,
                 umax=max(um, vm))
        d.update(extra)
        d["visc_substeps"] = self.last_viscous_substeps
        return d

    def diagnostics(self):
        keys = ("cfl", "V_liquid", "drift", "max_div", "ksp_its", "ksp_res", "KE", "ls_shift", "V_held",
                "visc_substeps")
        return {k: self.last[k] for k in keys if k in self.last}

    def check(self):
        if self.last:
            diagnostics.check(self.last, self.limits, velocities=(self.u.f, self.v.f),
                              fields=(self.u.f, self.v.f, self.p, self.interface.field, self.phi_s))

    # ------------------------------------------------------------ output, state
    def output(self):
        """u, v, p, φ_s and the interface's field (liquid fraction or level set)."""
        self.grid.halo(self.p, self.phi_s)
        fields = {"u": self.u.f, "v": self.v.f, "p": self.p, "phi_s": self.phi_s}
        fields[self.interface.field.name] = self.interface.field
        return Record(fields=fields)

    def _boundary_faces(self):
        """The face nodes on an open right or top side that are unknowns of their own (the
        grid's 'keep' rule: u at x1, v at y1, with their CIP gradients).  They lie beyond the
        owned cells, so a checkpoint of the owned values misses them; each is carried in a
        cell-centred companion field whose last owned column (row) holds it.  Returns
        ``[(field, companion, side)]``, the same on every rank."""
        if self._kept is None:
            g = self.grid
            self._kept = []
            for cf in (self.u, self.v):
                side = "right" if cf.f.loc == "x" else "top"
                if cf.f.rules[side].kind != "keep":
                    continue
                for f in cf.fields():
                    self._kept.append((f, g.field(f"{f.name}_{side}_face", loc="c", kind="scalar"), side))
        return self._kept

    def state(self):
        # the pressure preconditioner is rebuilt at the next step, as a restart must (exact restarts)
        self.pressure_solver.refresh()
        g, G = self.grid, self.grid.G
        fields = {}
        for cf in (self.u, self.v):
            for f in cf.fields():
                fields[f.name] = f
        for f, comp, side in self._boundary_faces():
            comp.a[...] = 0.0
            if g.touches(side):
                if side == "right":
                    comp.a[G:G + g.nyl, G + g.nxl - 1] = f.a[G:G + g.nyl, G + g.nxl]
                else:
                    comp.a[G + g.nyl - 1, G:G + g.nxl] = f.a[G + g.nyl, G:G + g.nxl]
            fields[comp.name] = comp
        fields.update({"p": self.p, "phi_s": self.phi_s})
        ifields, iscalars = self.interface.state()
        fields.update(ifields)
        scalars = {"V0": self.V0, "V_in": self.V_in,
                   "pressure_assemblies": self.pressure_solver.nassembly,
                   # the solve count decides whether the initial guess is extrapolated
                   "pressure_solves": self.pressure_solver.nsolves}
        scalars.update({f"interface_{k}": v for k, v in iscalars.items()})
        # the last step's diagnostics: what a case reports and the log prints after a
        # restart with no step left to run
        scalars.update({f"last_{k}": v for k, v in self.last.items()})
        return State(fields=fields, scalars=scalars)

    def restore(self, scalars):
        """After a checkpoint was read: the scalars, the open sides' boundary faces, and what
        derives from φ_s and the fields."""
        g, G = self.grid, self.grid.G
        kept = self._boundary_faces()
        for f, comp, side in kept:
            if g.touches(side):
                if side == "right":
                    f.a[G:G + g.nyl, G + g.nxl] = comp.a[G:G + g.nyl, G + g.nxl - 1]
                else:
                    f.a[G + g.nyl, G:G + g.nxl] = comp.a[G + g.nyl - 1, G:G + g.nxl]
        if kept:
            g.halo(*[f for f, _, _ in kept])
        self.V0, self.V_in = float(scalars["V0"]), float(scalars["V_in"])
        self.interface.restore({k[len("interface_"):]: v for k, v in scalars.items() if k.startswith("interface_")})
        self.last = {k[len("last_"):]: v for k, v in scalars.items() if k.startswith("last_")}
        # the AMG hierarchy's rebuild schedule (pc_lag) goes on; the one in hand is the start-up
        # solve's, so the next assembly builds it afresh
        self.pressure_solver.nassembly = int(scalars.get("pressure_assemblies", 0))
        self.pressure_solver.nsolves = int(scalars.get("pressure_solves", 0))
        self.pressure_solver.rebuild_next()
        self.solid_phase.refresh()
        self.update_weight()
        self.update_mixture()

    def describe(self):
        m = self.mixture
        L, Gs, S = m.liquid, m.gas, m.solid
        ksp = self.pressure_solver.ksp
        return (f"CIP-CUP: liquid rho={L.rho} mu={L.mu} C={L.c}; gas rho={Gs.rho} mu={Gs.mu} C={Gs.c}; "
                f"solid rho={S.rho} C={S.c}; g={self.gravity}; cfl={self.time_step.cfl}; "
                f"{self.interface.describe()}; viscous {'on' if self.viscous else 'off'}; "
                f"forcing {self.forcing.describe()}; "
                + (f"{self.waves.describe()}; " if self.waves is not None else "")
                + f"pressure KSP {ksp.getType()}+{ksp.getPC().getType()}")
