"""The momentum exchange between the grid's solid share and the particles (eqs. 34-36).

Three laws, each an object that :class:`cipedem.coupling.Coupling` calls at five points of the
step (docs/method.md §3; the reading of the first two is the coupling module's docstring):

- :class:`DirectForcing`: the solid's mass share χ = M_s/(ρ_f ΔV) of each face's
  u** takes the particles' velocity, u** ← u** + χ (ū'_d - u**), the limit C_D → ∞ of (34);
- :class:`Drag`: the paper's finite drag (34) ½ ρ_l C_D L |w| w between each face's fluid part
  and its particles, relaxed exactly over Δt, the slip w it leaves kept in the projection's
  divergence and taken out of the particles' increment (35)-(36);
- :class:`FreeSlip` (the default of :class:`cipedem.coupling.Coupling`): the fluid beside a body slips along its outline, only the normal velocity
  forced, and each part of a face is accelerated by its own density in the projection (6)
  (the pressure equation then takes the law's ``face_coefficients``).

The five points: :meth:`deposit` (what the law needs from the particles on the faces, after
the coupling's own mass and momentum deposit), :meth:`relax` (the solid's share of u**,
(34)-(35)), :meth:`add_source` (its part of the divergence the projection (6) leaves),
:meth:`project` (what it takes from the projection) and :meth:`increment` (the grid's change
handed to the particles, (36)); and :meth:`pressure_acceleration`, the particles' pressure
force for the next step's sub-steps.
"""
from __future__ import annotations

import math

from .kernels import coupling as coupling_kernels


class OneInertia:
    """What the laws in which a face's fluid part and solid share the pressure's acceleration
    have in common: each face has one inertia, the mixture's ρ_f, in the projection (6) and in
    the particles' pressure force (36)."""

    #: the pressure equation's own coefficients (cipedem.stage.SolidPhase.face_coefficients)
    face_coefficients = None

    def project(self, coupling, fluid) -> None:
        """After the projection: nothing (both parts took the same acceleration)."""

    def pressure_acceleration(self, axis, fluid, h, box, out) -> None:
        """-∂p/∂n / ρ_f on the owned faces normal to ``axis``: the pressure part of the
        particles' acceleration (the fluid force of the next step's sub-steps, (36))."""
        coupling_kernels.face_pressure_acceleration(axis, fluid.p.a, fluid.mixture.rho, h, *box, out)


class DirectForcing(OneInertia):
    """Direct forcing: the C_D → ∞ limit of the paper's drag (34)-(35), one inertia per face.

    On every face with solid the solid's share χ of u** takes the particles' mean velocity
    without the previous pressure ū'_d = Q_f/M_s,f (:func:`~cipedem.kernels.coupling.face_mixing`);
    the particles then take the grid's change ũ - ū_d (36).  No coefficient, no state."""

    name = "direct"
    #: adds no divergence of its own to the projection (6)
    has_source = False

    def bind(self, coupling) -> None:
        """Allocate what the law keeps on the coupling's grid (nothing)."""

    def deposit(self, coupling, axis, n, x, size, r, i_off, j_off) -> None:
        """What the law needs deposited on the faces normal to ``axis`` (nothing)."""

    def relax(self, axis, vel, fluid, Mf, Qf, dV, box, visc, gravity, dt, chi) -> None:
        """(34)-(35) on the owned faces normal to ``axis``: u** ← u** + χ (ū'_d - u**)."""
        j0, j1, i0, i1 = box
        coupling_kernels.face_mixing(axis, vel.f.a, fluid.mixture.rho, Mf.a, Qf.a, dV, j0, j1, i0, i1,
                                     visc.a, vel.star, gravity, dt, chi)

    def add_source(self, coupling, fluid) -> None:
        """The law's part of the divergence the projection leaves (none)."""

    def increment(self, axis, vel, M, P, box, out) -> None:
        """(36): ũ_f - ū_d,f on the faces with solid."""
        coupling_kernels.face_increment(vel.f.a, M.a, P.a, *box, out)

    def describe(self) -> str:
        return "direct forcing (C_D -> inf, one inertia)"


class Drag(OneInertia):
    """The paper's finite drag (34)-(36) with coefficient ``drag_coefficient`` C_D (finite, > 0).

    Step (34)-(35): the slip w = u** - ū'_d between each face's fluid part (mass ρ_f ΔV - M_s)
    and its particles (M_s) relaxes under ½ ρ_l C_D L |w| w exactly over Δt, w → r w,
    r = 1/(1 + a |w| Δt), a = ½ ρ_l C_D L (1/(ρ_f ΔV - M_s) + 1/M_s), L = Σ W d_p the
    particles' projected length per unit depth (:func:`~cipedem.kernels.coupling.face_drag`),
    keeping the face's momentum.  The projection (6) leaves ∇·(φ_s s) for the slip s = r w
    left (:func:`~cipedem.kernels.coupling.slip_divergence`: the mixture's volume flux is
    u - φ_s s); the particles take the grid's change less the slip, ũ - s - ū_d (36).
    Unconditionally stable (0 < r ≤ 1 for any C_D Δt); its limit C_D → ∞ is
    :class:`DirectForcing`."""

    name = "drag"
    #: the slip's divergence enters the projection (6)
    has_source = True

    def __init__(self, drag_coefficient: float = 1.0):
        if not (drag_coefficient > 0 and math.isfinite(drag_coefficient)):
            raise ValueError(f"drag_coefficient must be finite and > 0 (its limit is exchange='direct'), "
                             f"got {drag_coefficient}")
        self.drag_coefficient = float(drag_coefficient)
        self.length = self.slip = None

    def bind(self, coupling) -> None:
        """The particles' projected lengths Σ W d_p and the slip the drag leaves, on the faces."""
        g = coupling.grid
        self.length, self.slip = {}, {}
        for axis, loc in ((0, "x"), (1, "y")):
            self.length[axis] = g.field(f"solid_length_{loc}", loc=loc, kind="scalar")
            self.slip[axis] = g.field(f"solid_slip_{loc}", loc=loc, kind="scalar")

    def deposit(self, coupling, axis, n, x, size, r, i_off, j_off) -> None:
        """L_f = Σ W d_p on the owned faces normal to ``axis`` (:meth:`relax` reads them there)."""
        g = coupling.grid
        L = self.length[axis]
        L.a[...] = 0.0
        coupling_kernels.deposit_face_sum(axis, n, x, size, 2.0 * r, g.x0, g.y0, g.dx, g.dy, g.nx, g.ny,
                                          i_off, j_off, coupling.active[axis], L.a)
        g.accumulate(L, fold=False)

    def relax(self, axis, vel, fluid, Mf, Qf, dV, box, visc, gravity, dt, chi) -> None:
        """(34)-(35) on the owned faces normal to ``axis``: the slip relaxed, the rest kept."""
        j0, j1, i0, i1 = box
        coupling_kernels.face_drag(axis, vel.f.a, fluid.mixture.rho, fluid.phi_s.a, Mf.a, Qf.a,
                                   self.length[axis].a, self.drag_coefficient, dV, j0, j1, i0, i1, visc.a,
                                   vel.star, gravity, dt, chi, self.slip[axis].a)

    def add_source(self, coupling, fluid) -> None:
        """The source += ∇·(φ_s s): the solid moves at u - s."""
        g, G = coupling.grid, coupling.grid.G
        g.halo(self.slip[0], self.slip[1])
        coupling_kernels.slip_divergence(coupling.faces[0].mass.a, self.slip[0].a, coupling.faces[1].mass.a,
                                         self.slip[1].a, fluid.phi_s.a, g.dx, g.dy, G, G + g.nyl, G, G + g.nxl,
                                         coupling.source)

    def increment(self, axis, vel, M, P, box, out) -> None:
        """(36): ũ_f - s_f - ū_d,f on the faces with solid."""
        coupling_kernels.face_increment_slip(vel.f.a, M.a, P.a, self.slip[axis].a, *box, out)

    def describe(self) -> str:
        return f"paper's drag C_D = {self.drag_coefficient}"


class FreeSlip:
    """The fluid beside a body slips along its outline; only the velocity normal to it is
    forced (impermeability), and each part of a face is accelerated by its own density.

    Step (34)-(35) (:func:`~cipedem.kernels.coupling.face_slip`): the slip w = u** - ū'_d
    between each face's fluid part and its particles keeps its share r = n_t² along the body's
    outline (n from ∇φ_s across the face, :func:`~cipedem.kernels.coupling.slip_share`) and
    loses the rest, the face's momentum kept; a face full of solid or inside a body (r = 0)
    is forced as by :class:`DirectForcing`.  The projection (6) then accelerates the fluid part
    by -∇p/ρ_l and the solid part by -∇p/ρ_s on the share r
    (:func:`~cipedem.kernels.coupling.slip_coefficients`): its matrix takes the volume flux's
    response β = (1 - r)/ρ_f + r ((1 - φ)/ρ_l + φ/ρ_s), the slip's divergence ∇·(φ_s s) enters
    its source (as the drag's), and the particles take the grid's change less the slip left
    after the projection (36), and -γ_s ∇p as their pressure force.

    What it is for: the water in a gap under a body lifting off a wall, and beside a floating
    body at its waterline, must run along the body; direct forcing holds it to the body's
    velocity (docs/validation.md: a flat block over a 1.25 mm gap rises 20-47 % too slowly).
    With one density for both parts the fluid beside a light body was driven by a mixture's
    -∇p/ρ_f + g ≠ 0 at rest and ran up the body (0.58 m/s), which its own density removes."""

    name = "slip"
    #: the slip's divergence enters the projection (6)
    has_source = True

    def __init__(self):
        self.coupling = None
        self.slip = self.change = self.share = self.beta = self.gamma_l = self.gamma_s = None
        self.dt = 0.0
        self._ready = False

    def bind(self, coupling) -> None:
        """The slip, its share along the outline and the three face coefficients, on the faces."""
        g = coupling.grid
        self.coupling = coupling
        for name in ("slip", "change", "share", "beta", "gamma_l", "gamma_s"):
            setattr(self, name, {axis: g.field(f"solid_{name}_{loc}", loc=loc, kind="scalar")
                                 for axis, loc in ((0, "x"), (1, "y"))})

    def deposit(self, coupling, axis, n, x, size, r, i_off, j_off) -> None:
        """Nothing beyond the coupling's own deposit."""

    def _coefficients(self, axis, fluid, box) -> None:
        """The share r and γ_l, γ_s, β on the owned faces normal to ``axis`` (the mixture of this
        step's pressure)."""
        c, g = self.coupling, self.coupling.grid
        mix = fluid.mixture
        Mf = c.faces[axis].mass
        coupling_kernels.slip_share(axis, mix.rho, fluid.phi_s.a, mix.phi_l, Mf.a, g.dx * g.dy, *box, self.share[axis].a)
        coupling_kernels.slip_coefficients(axis, mix.rho, fluid.phi_s.a, mix.rho_s, (c.wx, c.wy)[axis],
                                           self.share[axis].a, *box, self.beta[axis].a, self.gamma_l[axis].a,
                                           self.gamma_s[axis].a)

    def relax(self, axis, vel, fluid, Mf, Qf, dV, box, visc, gravity, dt, chi) -> None:
        """(34)-(35) on the owned faces normal to ``axis``: the slip's normal part forced, the
        rest kept; the face coefficients of this step's projection."""
        self._coefficients(axis, fluid, box)
        coupling_kernels.face_slip(axis, vel.f.a, fluid.mixture.rho, Mf.a, Qf.a, self.share[axis].a, dV, *box,
                                   visc.a, vel.star, gravity, dt, chi, self.slip[axis].a)
        self.dt = dt
        self._ready = True

    def add_source(self, coupling, fluid) -> None:
        """The source += ∇·(φ_s s); the matrix's coefficients and the slips halo'd."""
        g, G = coupling.grid, coupling.grid.G
        g.halo(self.slip[0], self.slip[1], self.beta[0], self.beta[1])
        coupling_kernels.slip_divergence(coupling.faces[0].mass.a, self.slip[0].a, coupling.faces[1].mass.a,
                                         self.slip[1].a, fluid.phi_s.a, g.dx, g.dy, G, G + g.nyl, G, G + g.nxl,
                                         coupling.source)

    @property
    def face_coefficients(self):
        """(β_x, β_y, γ_l,x, γ_l,y) of this step's projection (cipedem.stage.SolidPhase)."""
        return (self.beta[0].a, self.beta[1].a, self.gamma_l[0].a, self.gamma_l[1].a)

    def project(self, coupling, fluid) -> None:
        """After the projection: the slip it leaves, s^{n+1} = s** - Δt ∂p/∂n (γ_l - γ_s), and
        the divergence source of the velocity it leaves, S + ∇·(φ_s s^{n+1}) (the next step's
        liquid transport takes it off ∇·u: with s** there the floating body lost 1.8e-3 of the
        liquid in 2 s)."""
        g, G = coupling.grid, coupling.grid.G
        spacing = (g.dx, g.dy)
        for axis, box in ((0, fluid.u_box), (1, fluid.v_box)):
            coupling_kernels.slip_projection(axis, fluid.p.a, coupling.faces[axis].mass.a, self.gamma_l[axis].a,
                                             self.gamma_s[axis].a, self.dt, spacing[axis], *box,
                                             self.change[axis].a)
        if coupling.rigid is not None:   # the rigid bodies take V^{n+1} (cipedem.rigid)
            coupling.rigid.project(fluid, self.change)
        g.halo(self.change[0], self.change[1])
        coupling_kernels.slip_divergence(coupling.faces[0].mass.a, self.change[0].a, coupling.faces[1].mass.a,
                                         self.change[1].a, fluid.phi_s.a, g.dx, g.dy, G, G + g.nyl, G, G + g.nxl,
                                         coupling.source)
        for axis in (0, 1):
            self.slip[axis].a[...] += self.change[axis].a

    def increment(self, axis, vel, M, P, box, out) -> None:
        """(36): ũ_f - s_f^{n+1} - ū_d,f on the faces with solid, the slip after the projection."""
        coupling_kernels.face_increment_slip(vel.f.a, M.a, P.a, self.slip[axis].a, *box, out)

    def pressure_acceleration(self, axis, fluid, h, box, out) -> None:
        """-γ_s ∂p/∂n: the solid's own pressure acceleration (before the first step, from the
        start's geometry)."""
        if not self._ready:
            self._coefficients(axis, fluid, box)
        coupling_kernels.face_pressure_acceleration_own(axis, fluid.p.a, self.gamma_s[axis].a, h, *box, out)

    def describe(self) -> str:
        return "free slip along the body's outline, each part its own density"


#: the exchanges by name, each built from the coupling's ``drag_coefficient`` (which only the
#: drag reads)
EXCHANGES = {"direct": lambda drag_coefficient: DirectForcing(), "drag": Drag,
             "slip": lambda drag_coefficient: FreeSlip()}
#: what the coupling calls on an exchange law (besides its boolean ``has_source`` and its
#: ``face_coefficients``)
PROTOCOL = ("bind", "deposit", "relax", "add_source", "project", "increment", "pressure_acceleration", "describe")


def exchange_law(exchange, drag_coefficient: float = 1.0):
    """The exchange object for ``exchange``: one of :data:`EXCHANGES`' names (``"drag"`` with
    ``drag_coefficient``) or an exchange object itself."""
    if not isinstance(exchange, str):
        missing = [m for m in PROTOCOL if not callable(getattr(exchange, m, None))]
        if missing or not isinstance(getattr(exchange, "has_source", None), bool):
            raise ValueError(f"exchange {exchange!r} is not an exchange law: it lacks "
                             f"{', '.join(missing) or 'has_source (bool)'} (see cipedem.exchange)")
        return exchange
    if exchange not in EXCHANGES:
        raise ValueError(f"exchange must be one of {tuple(EXCHANGES)} or an exchange object, got {exchange!r}")
    return EXCHANGES[exchange](drag_coefficient)
