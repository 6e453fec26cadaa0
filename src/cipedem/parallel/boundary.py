"""Physical boundary conditions and the ghost-cell rules they imply for each field.

A scene declares one physical condition per side of the domain (``NoSlip``, ``FreeSlip``,
``Open``, ``Inflow``, ``Outflow``, ``Periodic``).  Every grid field has a *kind* (``'u'``,
``'v'``, ``'p'``, ``'levelset'``, ``'liquid'``, ``'scalar'``) and a *location* on the MAC grid
(``'c'`` centre, ``'x'`` left face, ``'y'`` bottom face).  From the side's condition and the
field's kind, :func:`rule_for` derives one primitive :class:`Rule`, which
:mod:`cipedem.kernels.ghosts` applies to the ghost layers.  As in Basilisk's
``u.n[left] = dirichlet(0)``, a field may override the derived rule per side.

Primitive rules, for a side with outward normal axis n:

``even``       mirror about the boundary (zero normal gradient): g = a_mirror
``odd``        antisymmetric about the boundary with value ``value`` on it (Dirichlet):
               g = 2 value - a_mirror; for a face field whose node lies on the boundary the
               node itself is set to ``value``
``copy``       constant extrapolation of the last interior value (outflow, open boundaries)
``keep``       a face node on the boundary is an unknown of its own (the normal velocity on
               an open side, set by the pressure equation): the halo leaves it as it is and
               copies it outwards; for other fields the same as ``copy``
``value``      every ghost takes ``value`` (a volume fraction at an inflow: a mirror would
               give 2 C_b - C, twice the inflow next to a dry cell)
``periodic``   filled by the DMDA from the other side of the domain

Values may be a number or a callable of the along-side coordinate, evaluated once at set-up
at the field's own positions (inflow profiles: u = U and level set = h - y below the depth h).
"""
from __future__ import annotations

from dataclasses import dataclass
from typing import Callable, Union

import numpy as np

SIDES = ("left", "right", "bottom", "top")
KINDS = ("u", "v", "p", "levelset", "liquid", "scalar")
LOCATIONS = ("c", "x", "y")

Value = Union[float, Callable[[np.ndarray], np.ndarray]]


@dataclass(frozen=True)
class Rule:
    """A primitive ghost-cell rule: ``kind`` in even/odd/dirichlet/copy/periodic."""

    kind: str
    value: Value = 0.0

    def __post_init__(self):
        if self.kind == "dirichlet":
            object.__setattr__(self, "kind", "odd")
        if self.kind not in ("even", "odd", "copy", "keep", "value", "periodic"):
            raise ValueError(f"Rule kind must be even, odd, dirichlet, copy, keep, value or periodic, got {self.kind!r}")


class Side:
    """Base class of a physical boundary condition on one side of the domain."""

    periodic = False

    def rule(self, kind: str, normal: bool) -> Rule:  # pragma: no cover - abstract
        raise NotImplementedError

    def __repr__(self):
        return type(self).__name__ + "()"


class NoSlip(Side):
    """Solid wall, u = 0 on it (both components); scalars and pressure have zero normal gradient."""

    def rule(self, kind, normal):
        if kind in ("u", "v"):
            return Rule("odd", 0.0)
        return Rule("even")


class FreeSlip(Side):
    """Solid wall without friction: normal velocity zero, tangential velocity zero gradient."""

    def rule(self, kind, normal):
        if kind in ("u", "v"):
            return Rule("odd", 0.0) if normal else Rule("even")
        return Rule("even")


class Open(Side):
    """Open boundary to the atmosphere: pressure ``pressure`` (Pa, gauge), zero-gradient velocity.

    The normal velocity on the boundary face is an unknown (the pressure equation sets it),
    so its rule is ``keep``; the tangential velocity and scalars are extrapolated, so gas (or
    whatever sits at the boundary) keeps flowing in or out; the liquid fraction outside is 0
    (the atmosphere is gas: liquid may leave, only gas comes in).
    """

    def __init__(self, pressure: float = 0.0):
        self.pressure = float(pressure)

    def rule(self, kind, normal):
        if kind == "p":
            return Rule("odd", self.pressure)
        if kind == "liquid":
            # what enters from the atmosphere is gas: a copied fraction would let liquid that
            # once touched the side pour back in with the inflowing air
            return Rule("value", 0.0)
        return Rule("keep") if normal else Rule("copy")

    def __repr__(self):
        return f"Open(pressure={self.pressure})"


class Inflow(Side):
    """Uniform inflow of water of depth ``depth`` (m) with normal velocity ``velocity`` (m/s).

    ``velocity`` is the speed into the domain; the sign is set per side.  Below the depth the
    normal velocity is ``velocity``; above it ``gas_velocity`` (default the same, a uniform
    stream).  The level set is h - y (signed distance to the inflow surface), the liquid phase
    function 1 below and 0 above.  Tangential velocity is zero; pressure has zero gradient.
    ``coordinate_origin`` is the bottom of the domain (the level set is measured from it).
    """

    def __init__(self, velocity: float, depth: float, gas_velocity: float | None = None):
        if depth < 0:
            raise ValueError(f"Inflow depth must be >= 0, got {depth}")
        self.velocity = float(velocity)
        self.depth = float(depth)
        self.gas_velocity = self.velocity if gas_velocity is None else float(gas_velocity)
        self.origin = 0.0  # set by the grid: y0 of the domain
        self.sign = 1.0    # set by the grid: +1 on the left/bottom, -1 on the right/top

    def rule(self, kind, normal):
        h, y0, U, Ug, s = self.depth, self.origin, self.velocity, self.gas_velocity, self.sign
        if kind in ("u", "v"):
            if not normal:
                return Rule("odd", 0.0)
            return Rule("odd", lambda y: s * np.where(y - y0 < h, U, Ug))
        if kind == "levelset":
            return Rule("odd", lambda y: h - (y - y0))
        if kind == "liquid":
            return Rule("value", lambda y: (y - y0 < h).astype(float))
        return Rule("even")

    def __repr__(self):
        return f"Inflow(velocity={self.velocity}, depth={self.depth})"


class Outflow(Side):
    """Outflow: every field is extrapolated from the last interior cell (zero gradient)."""

    def rule(self, kind, normal):
        return Rule("copy")


class Periodic(Side):
    """Periodic along this axis; must be declared on both sides of it."""

    periodic = True

    def rule(self, kind, normal):
        return Rule("periodic")


def rule_for(side_name: str, side: Side, kind: str, loc: str) -> Rule:
    """The ghost rule of a field of ``kind`` at ``loc`` on ``side_name`` under condition ``side``."""
    if kind not in KINDS:
        raise ValueError(f"field kind must be one of {KINDS}, got {kind!r}")
    axis = 0 if side_name in ("left", "right") else 1
    normal = (kind == "u" and axis == 0) or (kind == "v" and axis == 1)
    return side.rule(kind, normal)
