"""Explicit forces of the non-advection phase: viscous stress (7), gravity, external forcing.

The paper's (1)/(7) write the viscous term for constant μ; with the phase-dependent
μ = Σ φ_I μ_I we use the stress-divergence form it comes from (:mod:`cipedem.kernels.forces`).
Gravity is added on the faces.  An external force density is a :class:`Forcing`; a scene
without one has :data:`NO_FORCING`, whose call costs nothing (STYLE.md §6).
"""
from __future__ import annotations

from ..kernels import forces as force_kernels


class NoForcing:
    """No external force."""

    def apply(self, fluid, u_new, v_new, dt):
        pass

    def describe(self):
        return "none"


NO_FORCING = NoForcing()


class BodyForce:
    """A force density ``f = (f_x, f_y)`` [N/m³] given at the cell centres (two grid fields,
    owned values filled by the caller; their ghosts are exchanged here), added on the faces
    as u** += Δt f_f / ρ_f."""

    def __init__(self, grid):
        self.grid = grid
        self.fx = grid.field("force_x", loc="c", kind="scalar")
        self.fy = grid.field("force_y", loc="c", kind="scalar")

    def apply(self, fluid, u_new, v_new, dt):
        self.grid.halo(self.fx, self.fy)
        force_kernels.add_body_force(u_new, v_new, fluid.mixture.rho, self.fx.a, self.fy.a, dt,
                                     fluid.u_box, fluid.v_box)

    def describe(self):
        return "body force density field"
