"""Named points of the driver's step where callbacks run: a test or a study records what
happens between the calls of Fig. 3 (the momentum before the solid's correction, the force
after the exchange) or injects a failure, without replacing the driver's or a stage's methods.

``sim.hooks.add("after_exchange", fn)`` runs ``fn(sim, dt)`` after the exchange of every
step, ``dt`` that step's Δt and ``sim.clock.t`` still the time at its start.
"""
from __future__ import annotations

import time
from typing import Callable, Dict, List

#: the calls of the step (:meth:`cipedem.simulation.Simulation.step`), in their order
CALLS = ("edem", "advect", "redefine", "explicit_forces", "correct_momentum", "pressure", "exchange", "finish",
         "passive")
#: the hook points: before and after the step and each of its calls
POINTS = ("before_step", "after_step") + tuple(f"{w}_{c}" for c in CALLS for w in ("before", "after"))


class Hooks:
    """Callbacks ``fn(sim, dt)`` by hook point (:data:`POINTS`), run in the order added."""

    def __init__(self):
        self._at: Dict[str, List[Callable]] = {}

    def add(self, point: str, fn: Callable) -> None:
        if point not in POINTS:
            raise ValueError(f"no hook point {point!r}; the points are {', '.join(POINTS)}")
        self._at.setdefault(point, []).append(fn)

    def run(self, point: str, sim, dt: float) -> None:
        for fn in self._at.get(point, ()):
            fn(sim, dt)


def call_between_hooks(sim, point: str, timer: str, dt: float, fn, *args) -> None:
    """``fn(*args)``, one call of the step, between the hooks ``before_POINT`` and
    ``after_POINT`` of ``sim.hooks``; its wall time added to ``sim.timers[timer]``."""
    sim.hooks.run("before_" + point, sim, dt)
    t0 = time.perf_counter()
    try:
        fn(*args)
    finally:
        sim.timers[timer] = sim.timers.get(timer, 0.0) + time.perf_counter() - t0
    sim.hooks.run("after_" + point, sim, dt)
