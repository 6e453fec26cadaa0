"""A fixed solid obstacle given as a φ_s field (the grid's solid phase of a scene whose solids
do not move: a block on the floor, a step).

Every face next to a cell with φ_s ≥ ½ is closed: u** = 0 there and the face drops out of
the pressure equation (6), so it is a wall inside the domain and the velocity stays
divergence-free; the solid's density enters the mixture.  Moving and deforming solids are
the EDEM particles of :mod:`cipedem.coupling` instead.
"""
from __future__ import annotations

import numpy as np

from ..kernels import forces as force_kernels
from ..kernels import pressure as pressure_kernels

CLOSED = 0.5   # a face next to a cell at least this solid is a wall


class FixedObstacle:
    """The solid phase φ_s = ``phi_s`` (local array with ghosts, or owned values) of ``fluid``."""

    divergence_source = None

    def __init__(self, fluid, phi_s):
        self.fluid = fluid
        g = fluid.grid
        fluid.phi_s.a[...] = phi_s
        g.halo(fluid.phi_s)
        self.wx, self.wy = np.ones(g.shape_local), np.ones(g.shape_local)
        self.refresh()

    def refresh(self):
        """Closed faces from the current φ_s (at start and after a restart)."""
        pressure_kernels.closed_faces(self.fluid.phi_s.a, CLOSED, self.wx, self.wy)
        self.fluid.update_weight()

    @property
    def face_weights(self):
        return self.wx, self.wy

    def redefine(self, fluid, dt):
        pass   # a fixed obstacle keeps its φ_s

    def correct_momentum(self, fluid, dt):
        force_kernels.hold_solid(fluid.u.f.a, fluid.v.f.a, self.wx, self.wy, fluid.u_box, fluid.v_box)

    def exchange(self, fluid, dt):
        pass

    def describe(self):
        g = self.fluid.grid
        closed = g.sum(float((self.wx[g.interior] == 0).sum() + (self.wy[g.interior] == 0).sum()))
        return f"fixed obstacle: {int(closed)} closed faces (phi_s >= {CLOSED})"
