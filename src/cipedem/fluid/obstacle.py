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
from ..stage import NoSolid

CLOSED = 0.5   # a face next to a cell at least this solid is a wall


class ClosedFaces(NoSolid):
    """A solid phase made of closed faces only (``wx``, ``wy``: 1 open, 0 closed; the protocol
    is :class:`cipedem.stage.SolidPhase`): u** = 0 on them (:func:`~cipedem.kernels.forces.hold_solid`)
    and they drop out of the pressure equation (6); no divergence source, nothing to
    redefine or exchange.  The start-up pressure's view of a solid (``closed_faces``)."""

    def __init__(self, wx, wy):
        self.wx, self.wy = wx, wy

    @property
    def face_weights(self):
        return self.wx, self.wy

    def correct_momentum(self, fluid, dt):
        force_kernels.hold_solid(fluid.u.f.a, fluid.v.f.a, self.wx, self.wy, fluid.u_box, fluid.v_box)


class FixedObstacle(ClosedFaces):
    """The solid phase of the fluid's φ_s field ``phi_s`` (a grid field, halo'd), which it
    reads and never changes: every face next to a cell with φ_s ≥ :data:`CLOSED` is closed."""

    def __init__(self, grid, phi_s):
        self.grid, self.phi_s = grid, phi_s
        super().__init__(np.ones(grid.shape_local), np.ones(grid.shape_local))
        self.refresh()

    def refresh(self):
        """Closed faces from the current φ_s (at start and after a restart)."""
        pressure_kernels.closed_faces(self.phi_s.a, CLOSED, self.wx, self.wy)

    def describe(self):
        g = self.grid
        closed = g.sum(float((self.wx[g.interior] == 0).sum() + (self.wy[g.interior] == 0).sum()))
        return f"fixed obstacle: {int(closed)} closed faces (phi_s >= {CLOSED})"
