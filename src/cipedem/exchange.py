"""The momentum exchange between the grid's solid share and the particles (eqs. 34-36).

Two laws, each an object that :class:`cipedem.coupling.Coupling` calls at four points of the
step (docs/method.md §3; the reading of both is the coupling module's docstring):

- :class:`DirectForcing` (default): the solid's mass share χ = M_s/(ρ_f ΔV) of each face's
  u** takes the particles' velocity, u** ← u** + χ (ū'_d - u**), the limit C_D → ∞ of (34);
- :class:`Drag`: the paper's finite drag (34) ½ ρ_l C_D L |w| w between each face's fluid part
  and its particles, relaxed exactly over Δt, the slip w it leaves kept in the projection's
  divergence and taken out of the particles' increment (35)-(36).

The four points: :meth:`deposit` (what the law needs from the particles on the faces, after
the coupling's own mass and momentum deposit), :meth:`relax` (the solid's share of u**,
(34)-(35)), :meth:`add_source` (its part of the divergence the projection (6) leaves) and
:meth:`increment` (the grid's change handed to the particles, (36)).
"""
from __future__ import annotations

import math

from .kernels import coupling as coupling_kernels


class DirectForcing:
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


class Drag:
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


#: the exchanges by name, each built from the coupling's ``drag_coefficient`` (which only the
#: drag reads)
EXCHANGES = {"direct": lambda drag_coefficient: DirectForcing(), "drag": Drag}
#: what the coupling calls on an exchange law (besides its boolean ``has_source``)
PROTOCOL = ("bind", "deposit", "relax", "add_source", "increment", "describe")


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
