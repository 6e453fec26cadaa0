"""The run's clock: the one place that holds time, the step count and the time steps.

The driver (:mod:`cipedem.simulation`) owns one :class:`Clock` and hands it to the stages'
calls that depend on time: ``dt_limit(clock)`` (a proposal of Δt is a function of the stage's
state and the clock alone, e.g. the fluid's growth limit on its own last proposal),
``advance(dt, clock)`` (a prescribed flow evaluated at ``clock.t``; the EDEM's dashpots
divide the particles' last increments by ``clock.last_substep``, the length of the sub-step
that made them) and the fluid's ``pressure(dt, solid, clock)`` (its initial guess
extrapolated over ``clock.last_dt``).  No stage keeps a time or a previous Δt of its own, so a
checkpoint of the stages and the clock is the whole run.
"""
from __future__ import annotations

import math
from dataclasses import dataclass, field
from typing import Dict, Optional


@dataclass
class Clock:
    """Time ``t`` (s) at the start of the coming step, the number of steps taken, the Δt of the
    last step (``last_dt``, s; 0 before the first), the length of the last EDEM sub-step taken
    (``last_substep``, s; 0 before the first), and each stage's proposal of Δt for the last
    step (``proposals``, by stage name): what a growth limit (Δt ≤ 1.2 Δt_last) reads.

    ``propose`` notes a stage's proposal for the coming step; ``tick`` ends the step, making
    those proposals the last step's.  A proposal taken and then discarded (a check of a fixed
    Δt before the run) is replaced by the next ``propose``, as no step was taken in between.
    """

    t: float = 0.0
    step: int = 0
    last_dt: float = 0.0
    last_substep: float = 0.0
    proposals: Dict[str, float] = field(default_factory=dict)
    _coming: Dict[str, float] = field(default_factory=dict, repr=False)

    def proposal(self, name: str) -> Optional[float]:
        """The Δt that stage ``name`` proposed for the last step (None before its first)."""
        return self.proposals.get(name)

    def propose(self, name: str, dt: float) -> None:
        self._coming[name] = dt

    def note_substep(self, dt_d: float) -> None:
        """The sub-steps of the step under way are ``dt_d`` long (s); the one after begins its
        first sub-step with increments taken over that length."""
        self.last_substep = dt_d

    def reached(self, time: float, steps: Optional[int] = None) -> bool:
        """Whether t is at or past ``time`` (s), to the round-off of t + Δt (:func:`close_to`), or
        ``steps`` steps are taken (None: no such limit)."""
        return self.t >= time or close_to(self.t, time) or steps is not None and self.step >= steps

    def tick(self, dt: float) -> None:
        """The step of Δt = ``dt`` is done: t + Δt, one more step, the proposals it was chosen from."""
        self.t += dt
        self.step += 1
        self.last_dt = dt
        self.proposals, self._coming = self._coming, {}

    def scalars(self) -> Dict[str, float]:
        """The clock for a checkpoint (t and the step go into the file's own attributes)."""
        return {"last_dt": self.last_dt, "last_substep": self.last_substep, **{f"proposal/{k}": v for k, v in self.proposals.items()}}

    def restore(self, t: float, step: int, scalars: Dict[str, float]) -> None:
        self.t, self.step = float(t), int(step)
        self.last_dt = float(scalars.get("last_dt", 0.0))
        self.last_substep = float(scalars.get("last_substep", 0.0))
        self.proposals = {k[len("proposal/"):]: float(v) for k, v in scalars.items() if k.startswith("proposal/")}
        self._coming = {}


def check_run_times(t_start: float, end_time: float, dt: Optional[float]) -> None:
    """A run's times before any work: the end after the start, a fixed Δt positive and above
    the clock's resolution (else t + Δt == t and the run would never end)."""
    if not end_time > t_start:
        raise ValueError(f"end_time must be > t_start = {t_start}, got {end_time}")
    if dt is not None and not dt > 0:
        raise ValueError(f"dt must be > 0, got {dt}")
    if dt is not None and (end_time + dt == end_time or t_start + dt == t_start):
        raise ValueError(f"dt = {dt:g} s is below the clock's resolution at t = {max(end_time, t_start):g} s "
                         f"(t + dt == t: the run would never end); give a larger --dt")


def check_fixed_dt(dt: Optional[float], stages, clock: "Clock") -> None:
    """A fixed Δt (None: none) within the ``stages``' smallest limit at the start."""
    if dt is None:
        return
    limit, who = smallest_limit(stages, clock)
    if dt > limit:
        raise ValueError(f"dt = {dt:.4g} s is above the stability limit {limit:.4g} s of the {who} stage")


def close_to(a: float, b: float) -> bool:
    """``a`` and ``b`` equal to round-off (1e-12 relative), both finite: a time that lands on
    a schedule's or the end's time up to the rounding of t + Δt."""
    return math.isfinite(a) and math.isfinite(b) and abs(a - b) <= 1e-12 * max(1.0, abs(a), abs(b))


def chosen_dt(fixed: Optional[float], limit: float, who: Optional[str]) -> float:
    """Δt from the stages' smallest ``limit`` (of the stage ``who``), or the ``fixed`` Δt if it
    is within that limit; a stop when no limit is left to take."""
    from .errors import SimulationStopped
    if fixed is not None:
        if fixed > limit * (1 + 1e-12):
            raise SimulationStopped(f"dt = {fixed:.4g} s exceeds the current stability limit "
                                    f"{limit:.4g} s of the {who} stage")
        dt = fixed
    else:
        dt = limit
    if not math.isfinite(dt):
        raise ValueError("no stage limits the time step: give dt")
    if not dt > 0:
        raise SimulationStopped(f"the {who} stage limits the time step to {dt:.3g} s")
    return dt


def landing(t: float, dt: float, target: float, end_time: float):
    """``(Δt, shortened)``: Δt from ``t`` cut to end on ``target`` (the next record, sample or
    end time) when it would reach or pass it, or halved into two even steps instead of leaving
    a sliver; ``shortened`` says whether a step was cut short of its limit (landing on the end
    is not counted)."""
    from .errors import SimulationStopped
    shortened = False
    if t + dt >= target - 1e-12 * max(1.0, abs(target)):
        shortened = target - t < dt * (1 - 1e-12) and target != end_time
        dt = target - t
    elif t + 2 * dt > target:
        dt = 0.5 * (target - t)   # two even steps instead of a sliver
        shortened = True
    if not t + dt > t:
        raise SimulationStopped(f"the time step {dt:.3g} s no longer advances t = {t:.17g} s")
    return dt, shortened


def smallest_limit(stages, clock: Clock):
    """``(limit, name)``: the stages' smallest proposal of Δt and whose it is, each proposal
    noted in the clock (:meth:`Clock.propose`)."""
    limit, who = math.inf, None
    for s in stages:
        lim = s.dt_limit(clock)
        clock.propose(s.name, lim)
        if lim < limit:
            limit, who = lim, s.name
    return limit, who
