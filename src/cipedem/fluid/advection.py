"""Advection phase of CIP-CUP (docs/method.md §1): every advected quantity with its gradient.

A :class:`CIPField` bundles a grid field f with its gradient fields (fx, fy), whose ghost
rules follow from f's: the derivative normal to a side flips parity (even <-> odd about the
boundary), the tangential one keeps it.  :func:`advect` runs the unsplit CIP kernel
(:func:`cipedem.kernels.cip.advect_cip`) on the owned nodes; :func:`correct_gradients`
applies ∇f += ∇(f^{n+1} - f*) after the non-advection phase.
"""
from __future__ import annotations

import numpy as np

from ..kernels import cip
from ..parallel import boundary as bc


def _derivative_rule(rule: bc.Rule, normal: bool) -> bc.Rule:
    if rule.kind in ("periodic", "keep"):
        return rule  # a kept boundary node (open side) carries its gradients as unknowns too
    if rule.kind == "copy":
        return bc.Rule("copy")
    if rule.kind == "value":
        return bc.Rule("value", 0.0)
    if normal:
        return bc.Rule("odd", 0.0) if rule.kind == "even" else bc.Rule("even")
    return bc.Rule("even") if rule.kind == "even" else bc.Rule("odd", 0.0)


class CIPField:
    """A field f with its CIP gradients fx = ∂f/∂x, fy = ∂f/∂y, all on f's nodes.

    ``bounded``: advect with :func:`cipedem.kernels.cip.advect_cip_bounded`, the new value
    kept within the upwind cell's corner values where the array ``bound`` is nonzero (all
    nodes: the fluid's velocities).  Unbounded, an overshoot of the cubic between fast gas
    and slow liquid, repeated step after step, made the spray of a dam break on 146² run away
    at 0.57 s, after the wave hit the far wall; bounded only near density jumps (ratio > 2),
    at 0.81 s; bounded everywhere it runs to 1 s, and its front against Martin & Moyce is
    3.17 % at 80² instead of 3.35 %, at the price of second-order accuracy on smooth fields
    (order 1.69, tests/fluid/test_advection.py).  Smooth fields (the level set) keep the
    plain third-order scheme."""

    def __init__(self, grid, name, loc="c", kind="scalar", rules=None, bounded=False):
        self.grid = grid
        self.bounded = bool(bounded)
        self.bound = np.ones(grid.shape_local) if bounded else None
        self.f = grid.field(name, loc=loc, kind=kind, rules=rules)
        rx, ry = {}, {}
        for s, r in self.f.rules.items():
            along_x = s in ("left", "right")
            rx[s] = _derivative_rule(r, normal=along_x)
            ry[s] = _derivative_rule(r, normal=not along_x)
        self.fx = grid.field(name + "_x", loc=loc, kind="scalar", rules=rx)
        self.fy = grid.field(name + "_y", loc=loc, kind="scalar", rules=ry)
        self.star = np.zeros_like(self.f.a)     # f* after advection (for the gradient correction)
        self._tmp = [np.zeros_like(self.f.a) for _ in range(3)]
        self.box = owned_box(grid, self.f)

    def fields(self):
        return (self.f, self.fx, self.fy)

    def init_gradients(self):
        """Gradients from central differences of f (start-up); f's ghosts must be filled."""
        cip.central_gradient(self.f.a, self.grid.dx, self.grid.dy, self.fx.a, self.fy.a)


def owned_box(grid, f):
    """Index box [j0, j1) x [i0, i1) of the nodes this rank advances for field ``f``.

    The owned nodes, plus a high-side boundary face whose rule is 'keep' (the normal velocity
    on an open side: an unknown of the flow there, set by the pressure, not by a ghost rule),
    the same nodes the grid's halo keeps (Grid._kept_nodes).
    """
    G = grid.G
    j0, j1, i0, i1 = G, G + grid.nyl, G, G + grid.nxl
    if f.loc == "x" and grid.touches("right") and f.rules["right"].kind == "keep":
        i1 += 1
    if f.loc == "y" and grid.touches("top") and f.rules["top"].kind == "keep":
        j1 += 1
    return j0, j1, i0, i1


def advect(cf: CIPField, u_at, v_at, dt):
    """CIP advection of (f, fx, fy) by the velocity sampled at f's nodes; stores f* in cf.star.

    Ghosts of f, fx, fy and of the velocities must be filled.  Leaves the ghosts stale.
    """
    g = cf.grid
    j0, j1, i0, i1 = cf.box
    fo, fxo, fyo = cf._tmp
    if cf.bounded:
        cip.advect_cip_bounded(cf.f.a, cf.fx.a, cf.fy.a, u_at, v_at, dt, g.dx, g.dy, j0, j1, i0, i1, fo, fxo, fyo,
                               cf.bound)
    else:
        cip.advect_cip(cf.f.a, cf.fx.a, cf.fy.a, u_at, v_at, dt, g.dx, g.dy, j0, j1, i0, i1, fo, fxo, fyo)
    sl = (slice(j0, j1), slice(i0, i1))
    cf.f.a[sl] = fo[sl]
    cf.fx.a[sl] = fxo[sl]
    cf.fy.a[sl] = fyo[sl]


def remember(cf: CIPField):
    """Keep f* (ghosts filled) for the gradient correction after the non-advection phase."""
    cf.star[...] = cf.f.a


def correct_gradients(cf: CIPField):
    """∇f += ∇(f^{n+1} - f*) on the owned nodes (f^{n+1} and f* with filled ghosts)."""
    g = cf.grid
    j0, j1, i0, i1 = cf.box
    cip.gradient_correction(cf.fx.a, cf.fy.a, cf.f.a, cf.star, g.dx, g.dy, j0, j1, i0, i1)
