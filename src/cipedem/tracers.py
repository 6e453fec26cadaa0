"""Passive Lagrangian tracers carried by the grid velocity.

dx/dt = u(x, t), integrated with the explicit midpoint rule (RK2),

    x* = x^n + (Δt/2) u(x^n, t^n),   x^{n+1} = x^n + Δt u(x*, t^n + Δt/2),

with u bilinearly interpolated from the MAC faces (:mod:`cipedem.kernels.interp`).  The
velocity at the half step is the caller's business: ``velocity(t)`` fills the u and v fields
(a prescribed flow, or the fluid solver's fields).  After every step the tracers migrate to
the rank that owns them, so they cross rank boundaries freely; the step is limited to
``cfl`` cells so the midpoint stays inside the owned block plus its ghost layers.
"""
from __future__ import annotations

from typing import Callable

import numpy as np

from .errors import SimulationStopped
from .kernels.interp import bilinear
from .parallel.particles import ParticleLayer, ParticleSet
from .stage import BaseStage, Record, State


class Tracers(BaseStage):
    """A set of tracers advanced in the velocity fields ``u`` (x faces) and ``v`` (y faces).

    A passive stage of the driver (:mod:`cipedem.stage`): the prescribed flow ``velocity(t)``
    is evaluated at the driver's clock (:class:`~cipedem.clock.Clock`), so a restart, which
    restores the clock, continues the same flow.
    """

    name = "tracers"

    def __init__(self, grid, u, v, particles: ParticleSet, velocity: Callable[[float], None],
                 cfl: float = 0.5):
        if u.loc != "x" or v.loc != "y":
            raise ValueError("Tracers need u on x faces and v on y faces")
        if not 0 < cfl <= 1:
            raise ValueError(f"cfl must be in (0, 1], got {cfl}")
        self.grid, self.u, self.v, self.ps = grid, u, v, particles
        self.velocity, self.cfl = velocity, float(cfl)
        self.layer = ParticleLayer.from_grid(grid)
        self.layer.migrate(self.ps)
        g = grid
        # Global node 0 of each location, and the global index of local node 0.
        self._origin = {"x": (g.x0, g.y0 + 0.5 * g.dy), "y": (g.x0 + 0.5 * g.dx, g.y0)}
        self._offset = (g.own[0][0] - g.G, g.own[1][0] - g.G)

    def _interp(self, x: np.ndarray) -> np.ndarray:
        g = self.grid
        out = np.empty_like(x)
        for comp, f in ((0, self.u), (1, self.v)):
            x0, y0 = self._origin[f.loc]
            col = np.empty(x.shape[0])
            bilinear(f.a, x0, y0, g.dx, g.dy, self._offset[0], self._offset[1], x, col)
            out[:, comp] = col
        return out

    def dt_limit(self, clock) -> float:
        """Largest Δt that moves no tracer more than ``cfl`` cells in the flow at ``clock.t`` (global)."""
        self.velocity(clock.t)
        self.grid.halo(self.u, self.v)
        vmax = 0.0
        if self.ps.n:
            vmax = float(np.max(np.abs(self._interp(self.ps.owned("x")))))
        vmax = self.grid.max(vmax)
        return np.inf if vmax == 0 else self.cfl * min(self.grid.dx, self.grid.dy) / vmax

    def advance(self, dt: float, clock) -> None:
        """One midpoint step from t = ``clock.t`` to t + dt, then migration."""
        t = clock.t
        x = self.ps.owned("x")
        self.velocity(t)
        self.grid.halo(self.u, self.v)
        xs = x + 0.5 * dt * self._interp(x)
        self.velocity(t + 0.5 * dt)
        self.grid.halo(self.u, self.v)
        x += dt * self._interp(xs)
        self.layer.migrate(self.ps)

    def diagnostics(self) -> dict:
        return {"tracers": self.ps.global_count()}

    def check(self) -> None:
        bad = self.grid.max(0 if (not self.ps.n or np.isfinite(self.ps.owned("x")).all()) else 1)
        if bad:
            raise SimulationStopped("tracers: non-finite tracer position")

    def output(self):
        return Record(fields={"u": self.u, "v": self.v}, particles=self.ps, particle_fields=("gid", "x"))

    def state(self):
        return State(particles=self.ps)

    def describe(self) -> str:
        return f"tracers: {self.ps.global_count()} passive tracers, midpoint rule, CFL {self.cfl}"
