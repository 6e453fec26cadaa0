"""Explicit integration of the EDEM (eqs. 22-30): gravity, damping, supports, rigid groups.

The arithmetic is in :mod:`cipedem.kernels.edem_integration`.  This module holds what the
update needs besides the particles and their forces: gravity, the background damping rate,
the open sides of the box (where leaving particles are removed) and the rigid groups: the
hinge groups of :meth:`cipedem.edem.bodies.Body.hinge` and the rigid bodies of
``Body(rigid=True)``.

A rigid group moves as one body: a hinge group turns about its fixed point,
omega' = tau/I with tau the torque about the point of every force on its particles (springs,
walls, user load f_ext, fluid force f_fluid, gravity) and I = sum (m |x - x_p|^2 + I_particle);
a rigid body also translates, V' = sum F / sum m, about its centre of mass.  The group's
particles can lie on several ranks: each owner writes its particles' contributions into their
slots of a buffer (one slot per grouped particle, in gid order) that is summed over ranks (an
exact sum: one nonzero per slot), and every rank adds the slots in order, so the group moves
bitwise the same on any rank count.
"""
from __future__ import annotations

from typing import Sequence

import numpy as np

from ..kernels.edem_integration import FREE, LOCK_THETA, LOCK_X, LOCK_Y, Groups, Particles, apply_impulses, impulse_contributions, no_groups
from ..parallel.particles import ParticleLayer, ParticleSet
from .bodies import rigid_mass


def free_code(moves) -> int:
    """``Groups.free`` of a free rigid body whose degrees of freedom (x, y, θ) move where
    ``moves`` holds: 1, plus :data:`LOCK_X`, :data:`LOCK_Y`, :data:`LOCK_THETA` for the guided
    ones (0 is a hinge group)."""
    return 1 + sum(bit for bit, free in zip((LOCK_X, LOCK_Y, LOCK_THETA), moves) if not free)


def rigid_groups(bodies: Sequence, offsets: Sequence[int], masses: Sequence[np.ndarray]):
    """(bundle, gids of each group's particles) from the bodies' :meth:`~cipedem.edem.bodies.Body.hinge`
    calls, then one free group per rigid body (``Body.rigid``), its point the centre of mass
    of its particles of masses ``masses[k]``, its initial velocity and spin the particles'
    momentum and angular momentum over the body's mass and moment of inertia; ``offsets[k]``
    the first gid of body k."""
    points, gids, free, vel, omega = [], [], [], [], []
    for b, off in zip(bodies, offsets):
        for idx, point in b.hinges:
            points.append(point)
            gids.append(off + np.asarray(idx, dtype=np.int64))
            free.append(0)
            vel.append((0.0, 0.0))
            omega.append(0.0)
    for b, off, m in zip(bodies, offsets, masses):
        if b.rigid:
            M, c, inertia = rigid_mass(b, m)
            rel = b.x - c
            points.append(c)
            gids.append(off + np.arange(b.n, dtype=np.int64))
            moves = getattr(b, "moves", (True, True, True))
            free.append(free_code(moves))
            V = (m[:, None] * b.v).sum(axis=0) / M
            vel.append(np.where(moves[:2], V, 0.0))
            omega.append(float((m * (rel[:, 0] * b.v[:, 1] - rel[:, 1] * b.v[:, 0])).sum()
                               + (0.5 * m * b.r ** 2 * b.omega).sum()) / inertia if moves[2] else 0.0)
    if not points:
        return no_groups(), []
    sizes = [len(g) for g in gids]
    H = len(points)
    bundle = Groups(point=np.array(points, dtype=float), velocity=np.array(vel, dtype=float).reshape(H, 2),
                    shift=np.zeros((H, 2)), free=np.array(free, dtype=np.int8),
                    offsets=np.concatenate(([0], np.cumsum(sizes))).astype(np.int64),
                    omega=np.array(omega, dtype=float), phi=np.zeros(H), dphi=np.zeros(H),
                    contributions=np.zeros((sum(sizes), 5)), drift_first=np.zeros(1, np.int8))
    return bundle, gids


class Integrator:
    """Gravity (gx, gy) [m/s^2], background damping ``gamma`` [1/s], rigid groups, open sides."""

    def __init__(self, layer: ParticleLayer, gravity, gamma: float, groups: Groups, open_sides):
        if not (gamma >= 0):
            raise ValueError(f"damping must be >= 0, got {gamma}")
        self.layer = layer
        self.gravity = np.zeros(2) if gravity is None else np.asarray(gravity, dtype=float).reshape(2)
        self.gamma = float(gamma)
        self.groups = groups
        self.open_sides = np.asarray(open_sides, dtype=np.int8)

    @property
    def n_groups(self) -> int:
        return len(self.groups.omega)

    @property
    def n_rigid(self) -> int:
        """Free rigid bodies among the groups."""
        return int(np.count_nonzero(self.groups.free))

    @property
    def sums_travel(self) -> bool:
        """The rigid groups' sums need a message between a sub-step's forces and its motion
        (groups, and several ranks: on one rank the buffer is its own sum)."""
        return self.n_groups > 0 and not self.layer.local

    def sum_group_contributions(self) -> None:
        """The rigid groups' contribution slots summed over ranks (exact)."""
        if self.n_groups:
            self.layer.sum_slots(self.groups.contributions)

    def add_velocity(self, ps: ParticleSet, p: Particles, dv: np.ndarray) -> None:
        """Free particles take ``dv`` (owned rows, m/s); each rigid body takes the linear and
        angular momentum the increments of its particles carry (:func:`apply_impulses`)."""
        n = ps.n
        free = ps["fixed"][:n] == FREE
        ps["v"][:n][free] += dv[free]
        if self.n_rigid:
            impulse_contributions(n, p, dv, self.groups)
            self.layer.sum_slots(self.groups.contributions)
            apply_impulses(n, p, self.groups)

    @staticmethod
    def particles(ps: ParticleSet) -> Particles:
        """The kernels' per-particle bundle (valid until the next rebuild)."""
        return Particles(ps["x"], ps["v"], ps["theta"], ps["omega"], ps["dx"], ps["dth"], ps["m"],
                         ps["inertia"], ps["fixed"], ps["f_ext"], ps["f_fluid"], ps["x_build"],
                         ps["group"], ps["group_slot"])
