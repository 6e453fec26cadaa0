"""Explicit integration of the EDEM (eqs. 22-30): gravity, damping, supports, hinge groups.

The arithmetic is in :mod:`cipedem.kernels.edem_integration`.  This module holds what the
update needs besides the particles and their forces: gravity, the background damping rate,
the open sides of the box (where leaving particles are removed) and the rigid hinge groups
of :meth:`cipedem.edem.bodies.Body.hinge`.

A hinge group turns as one rigid body about its fixed point: omega' = tau/I with tau the
torque about the point of every force on its particles (springs, walls, user load f_ext,
fluid force f_fluid, gravity) and I = sum (m |x - x_p|^2 + I_particle).  The group's
particles can lie on several ranks: each owner writes its particles' contributions into
their slots of a buffer (one slot per hinged particle, in gid order) that is summed over
ranks (an exact sum: one nonzero per slot), and every rank adds the slots in order, so the
group turns bitwise the same on any rank count.
"""
from __future__ import annotations

from typing import Sequence

import numpy as np

from ..kernels.edem_integration import Hinges, Particles, no_hinges
from ..parallel.particles import ParticleLayer, ParticleSet


def hinge_groups(bodies: Sequence, offsets: Sequence[int]):
    """(bundle, gids of each group's particles, per-particle group and slot) from the bodies'
    :meth:`~cipedem.edem.bodies.Body.hinge` calls; ``offsets[k]`` the first gid of body k."""
    points, gids = [], []
    for b, off in zip(bodies, offsets):
        for idx, point in b.hinges:
            points.append(point)
            gids.append(off + np.asarray(idx, dtype=np.int64))
    if not points:
        return no_hinges(), []
    sizes = [len(g) for g in gids]
    bundle = Hinges(point=np.array(points, dtype=float), offsets=np.concatenate(([0], np.cumsum(sizes))).astype(np.int64),
                    omega=np.zeros(len(points)), phi=np.zeros(len(points)), dphi=np.zeros(len(points)),
                    contributions=np.zeros((sum(sizes), 2)))
    return bundle, gids


class Integrator:
    """Gravity (gx, gy) [m/s^2], background damping ``gamma`` [1/s], hinge groups, open sides."""

    def __init__(self, layer: ParticleLayer, gravity, gamma: float, hinges: Hinges, open_sides):
        if not (gamma >= 0):
            raise ValueError(f"damping must be >= 0, got {gamma}")
        self.layer = layer
        self.gravity = np.zeros(2) if gravity is None else np.asarray(gravity, dtype=float).reshape(2)
        self.gamma = float(gamma)
        self.hinges = hinges
        self.open_sides = np.asarray(open_sides, dtype=np.int8)

    @property
    def n_hinges(self) -> int:
        return len(self.hinges.omega)

    def sum_hinge_contributions(self) -> None:
        """The hinge groups' torque and inertia slots summed over ranks (exact)."""
        if self.n_hinges:
            self.layer.sum_slots(self.hinges.contributions)

    @staticmethod
    def particles(ps: ParticleSet) -> Particles:
        """The kernels' per-particle bundle (valid until the next rebuild)."""
        return Particles(ps["x"], ps["v"], ps["theta"], ps["omega"], ps["dx"], ps["dth"], ps["m"],
                         ps["inertia"], ps["fixed"], ps["f_ext"], ps["f_fluid"], ps["x_build"],
                         ps["hinge"], ps["hinge_slot"])
