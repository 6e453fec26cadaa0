"""The stage protocol: what the driver (:mod:`cipedem.simulation`) asks of every part of a scene.

A scene is made of *stages*: the CIP-CUP fluid, the EDEM solid, the coupling between them
(or a fixed obstacle), and passive parts such as tracers.  The driver owns the clock
(:class:`~cipedem.clock.Clock`: time, step count, the last Δt and the stages' last proposals)
and passes Δt to every call and the clock to the calls that depend on time; no stage keeps
a time or a previous Δt of its own.  What each kind of stage offers:

Every stage (:class:`Stage`)
    ``name``            short name: prefix of its checkpoint entries, its timers and log keys
    ``describe()``      one line for the log: what it runs, with its parameters
    ``dt_limit(clock)`` its largest stable Δt now (already reduced over ranks; ``inf`` if none):
                        a function of its state and the clock
    ``output()``        a :class:`Record` (grid fields and particles) for an output record
    ``diagnostics()``   numbers for the diagnostics line (``{key: value}``, same on every rank)
    ``check()``         raise :class:`~cipedem.errors.SimulationStopped` if the run went wrong
    ``state()``         its complete state for a checkpoint (:class:`State`)
    ``restore(scalars)`` after the checkpoint's fields and particles were read back: rebuild
                        what is derived from them (halos, neighbour lists, masks), so that the
                        restarted run continues bit for bit on the same rank count

A stage run whole (:class:`WholeStage`: the EDEM with its N_d sub-steps, tracers)
    ``advance(dt, clock)``  advance by Δt from ``clock.t``

The fluid (:class:`FluidStage`) offers the split steps of Fig. 3 of the paper, so that the
coupling can act between them:
    ``advect(dt)``            advection phase: u, v with their gradients and the liquid (eqs. 1, 3)
    ``explicit_forces(dt)``   viscous stress (7) and gravity: the predicted velocity u**
    ``pressure(dt, solid, clock)``  pressure equation (6) on the mixture density and the
                              projection (its initial guess extrapolated over ``clock.last_dt``)
    ``finish(dt)``            gradient correction of the CIP gradients, diagnostics

The grid's solid phase (:class:`SolidPhase`: none, a fixed obstacle, or the coupling with the
EDEM particles) acts on the fluid at three points of the step:
    ``redefine(fluid, dt)``          (33) φ_s and the solid density on the grid
    ``correct_momentum(fluid, dt)``  (34)-(35) the solid's share of u**
    ``face_weights``, ``divergence_source``   what the pressure equation (6) needs
    ``exchange(fluid, dt)``          (36) the fluid force handed back to the particles

:mod:`cipedem.simulation` composes one step from these calls (``Simulation.step``, which
reads as Fig. 3); a stage that is absent is a null object whose calls do nothing.
"""
from __future__ import annotations

import math
from dataclasses import dataclass, field
from typing import Dict, Optional, Protocol, Sequence, runtime_checkable

Scalar = float


@dataclass
class Record:
    """What a stage contributes to an output record.

    ``fields``: grid fields by name (written at the cell centres; face fields are averaged),
    ``particles``: a particle set (owned particles are written), ``particle_fields``: which
    of its fields.
    """
    fields: Dict[str, object] = field(default_factory=dict)
    particles: Optional[object] = None
    particle_fields: Sequence[str] = ()


@dataclass
class State:
    """A stage's complete state for a checkpoint.

    ``fields``: grid fields (written at their own staggered positions, without ghosts);
    ``particles``: a particle set with its pair lists; ``scalars``: numbers that are state
    too (reference volumes, counters, the previous Δt of a growth limit...).
    """
    fields: Dict[str, object] = field(default_factory=dict)
    particles: Optional[object] = None
    scalars: Dict[str, Scalar] = field(default_factory=dict)


@runtime_checkable
class Stage(Protocol):
    name: str

    def describe(self) -> str: ...

    def dt_limit(self, clock) -> float: ...

    def output(self) -> Record: ...

    def diagnostics(self) -> Dict[str, Scalar]: ...

    def check(self) -> None: ...

    def state(self) -> State: ...

    def restore(self, scalars: Dict[str, Scalar]) -> None: ...


@runtime_checkable
class WholeStage(Stage, Protocol):
    def advance(self, dt: float, clock) -> None: ...


@runtime_checkable
class FluidStage(Stage, Protocol):
    def advect(self, dt: float) -> None: ...

    def explicit_forces(self, dt: float) -> None: ...

    def pressure(self, dt: float, solid: "SolidPhase", clock) -> None: ...

    def finish(self, dt: float) -> None: ...


@runtime_checkable
class SolidPhase(Protocol):
    """The grid's solid phase: none, a fixed obstacle, or the EDEM particles (the coupling)."""

    def redefine(self, fluid, dt: float) -> None: ...

    def correct_momentum(self, fluid, dt: float) -> None: ...

    def exchange(self, fluid, dt: float) -> None: ...

    @property
    def face_weights(self): ...

    @property
    def divergence_source(self): ...


class BaseStage:
    """Defaults for the optional parts of :class:`Stage` (no limit, no output, no state)."""

    name = "stage"

    def describe(self) -> str:
        return type(self).__name__

    def dt_limit(self, clock=None) -> float:
        return math.inf

    def output(self) -> Record:
        return Record()

    def diagnostics(self) -> Dict[str, Scalar]:
        return {}

    def check(self) -> None:
        return None

    def state(self) -> State:
        return State()

    def restore(self, scalars: Dict[str, Scalar]) -> None:
        return None


class NoFluid(BaseStage):
    """The fluid of a scene without one (a DEM-only or tracer scene): every call is free."""

    name = "no fluid"

    def advect(self, dt):
        pass

    def explicit_forces(self, dt):
        pass

    def pressure(self, dt, solid, clock):
        pass

    def finish(self, dt):
        pass


class NoSolidStage(BaseStage):
    """The EDEM of a scene without particles."""

    name = "no solid"

    def advance(self, dt, clock=None):
        pass


class NoSolid:
    """The grid's solid phase of a scene without solids: nothing to redefine or exchange."""

    face_weights = None
    divergence_source = None

    def redefine(self, fluid, dt):
        pass

    def correct_momentum(self, fluid, dt):
        pass

    def exchange(self, fluid, dt):
        pass


NO_FLUID, NO_SOLID_STAGE, NO_SOLID = NoFluid(), NoSolidStage(), NoSolid()
