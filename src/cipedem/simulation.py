"""The driver: the one time loop of cipedem, over the stages of a scene (:class:`Simulation`)."""
from __future__ import annotations

import os as _os
import time as _time
from functools import partial
from typing import Optional, Sequence

from .clock import Clock, check_fixed_dt, check_run_times, chosen_dt, landing, smallest_limit
from .errors import SimulationStopped
from .hooks import Hooks, call_between_hooks
from .io.checkpoint import Checkpointer, new_run_id
from .io.log import Log, describe, diagnostics, diagnostics_line, summary, unused_options_warning
from .io.writers import Output, Writers, sensor_table
from .parallel.collectives import cost
from .parallel.watchdog import Watchdog
from .signals import Signals
from .stage import NO_FLUID, NO_SOLID_STAGE


#: fault injection for the kill-and-resume test (tests/cases/test_resume.py): with this variable
#: set to a time (s), the run stops after the first record at or past it, every rank asleep
#: between two writes, so that a SIGKILL lands where a crash between writes would.  (Killed on
#: reading the step's diagnostics line instead, a run on 2 ranks had sometimes gone on into the
#: next record's write by the time the line came through mpiexec, and left a truncated file.)
FREEZE_ENV = "CIPEDEM_FREEZE_AFTER_RECORD"


class Simulation:
    """Time loop of one scene from ``t_start`` to ``end_time`` (s) over its stages
    (:mod:`cipedem.stage`; an absent one is a null object whose calls cost nothing).  It owns the
    :class:`~cipedem.clock.Clock`, picks Δt from the stages' proposals, runs :meth:`step` (Fig. 3
    of the paper, with the hook points of :mod:`cipedem.hooks`), and after each step checks the
    stages and runs its writers (:mod:`cipedem.io.writers`), each on its schedule.

    ``grid``: the Eulerian grid (its communicator is the run's); ``fluid``: a
    :class:`~cipedem.stage.FluidStage` (CIP-CUP); ``solid``: the EDEM stage (sub-stepping
    inside); ``coupling``: the grid's solid phase built on the two (None: the fluid's attached
    one, a fixed obstacle or none); ``passive``: whole stages advanced after the fluid (tracers);
    ``sensors`` (:mod:`cipedem.sensors`): sampled after every step or at their interval; ``dt``: a
    fixed Δt (checked against the stages' limits; default the smallest limit); ``output``: what
    the run writes and when (:class:`~cipedem.io.writers.Output`; default no files, a progress
    line); ``max_steps``: stop after that many steps; ``parameters``: the scene's, for the output's
    metadata and a resume's identity check; ``watchdog``: on 2+ ranks, end the run when no step
    ends for that many seconds (:mod:`cipedem.parallel.watchdog`; default its ``TIMEOUT``; 0: never).
    """

    def __init__(self, grid, *, end_time: float, fluid=None, solid=None, coupling=None, passive: Sequence = (),
                 sensors: Sequence = (), dt: Optional[float] = None, output: Output = Output(),
                 t_start: float = 0.0, max_steps: Optional[int] = None, parameters: Optional[dict] = None,
                 watchdog: Optional[float] = None):
        check_run_times(t_start, end_time, dt)
        if not isinstance(output, Output):
            raise TypeError(f"output takes an Output(folder=..., ...), got {output!r}")
        self.grid, self.clock, self.end_time = grid, Clock(t=float(t_start)), float(end_time)
        self.fluid = fluid if fluid is not None else NO_FLUID
        self.solid = solid if solid is not None else NO_SOLID_STAGE
        self.coupling = coupling if coupling is not None else self.fluid.solid_phase
        self.passive = list(passive)
        self.stages = [s for s in (fluid, solid, coupling, *self.passive) if s is not None]
        self.dt_fixed, self.max_steps, self.watchdog = dt, max_steps, watchdog
        self.name, self.output_dir, self.parameters = output.name, output.folder, dict(parameters or {})
        self.sensors, self.rank0 = list(sensors), grid.rank0
        self.series = {s.name: [] for s in self.sensors}   # rows (t, step, values...) per sensor
        self.log, self.hooks, self.timers = Log(self.rank0, output.stream), Hooks(), {}
        self.shortened, self.t_origin, self.run_cost = 0, self.clock.t, {}
        self.restarted_from, self.resumed, self._series_restored = None, {}, False
        self.run_id = new_run_id(grid)   # in its output file and checkpoints; a resume keeps it
        self.checkpointer = Checkpointer(grid, self.name, self.output_dir, self.parameters)
        self.writers = Writers.of(self.checkpointer, self.sensors, self.log, output, origin=self.t_origin)
        check_fixed_dt(dt, self.stages, self.clock)

    t = property(lambda self: self.clock.t, doc="time (s) at the end of the last step")
    step_count = property(lambda self: self.clock.step, doc="steps taken")

    def step(self, dt: float) -> None:
        """One time step in the order of Fig. 3 of the paper (docs/method.md §4)."""
        edem, fluid, solid_phase, clock = self.solid, self.fluid, self.coupling, self.clock
        call = partial(call_between_hooks, self)   # each call between its hook points, timed
        self.hooks.run("before_step", self, dt)
        call("edem", "EDEM", dt, edem.advance, dt, clock)   # (1) N_d EDEM sub-steps with the fluid force (36), eq. (40)
        call("advect", "advection", dt, fluid.advect, dt, clock)         # (2) CIP advection of u, v (1), the liquid (3)
        call("redefine", "coupling", dt, solid_phase.redefine, fluid, dt)  # (3) φ_s, ρ_s and ū_d from the particles (33)
        call("explicit_forces", "forces", dt, fluid.explicit_forces, dt)   # viscous stress (7) and gravity: u**
        call("correct_momentum", "coupling", dt, solid_phase.correct_momentum, fluid, dt)  # (34)-(35) solid's u**
        call("pressure", "pressure", dt, fluid.pressure, dt, solid_phase, clock)  # (4) pressure equation (6), projection
        call("exchange", "coupling", dt, solid_phase.exchange, fluid, dt)  # (36) the fluid force on the particles
        call("finish", "fluid", dt, fluid.finish, dt, clock)               # (5) wave zones, gradient correction, diagnostics
        for stage in self.passive:
            call("passive", stage.name, dt, stage.advance, dt, clock)
        self.hooks.run("after_step", self, dt)

    def next_dt(self) -> float:
        """Δt for the coming step: the stages' smallest limit (or the fixed dt), shortened to end
        on the next record, sample or end time (:func:`~cipedem.clock.landing`)."""
        dt = chosen_dt(self.dt_fixed, *smallest_limit(self.stages, self.clock))
        dt, shortened = landing(self.clock.t, dt, min(self.end_time, self.writers.next_time()), self.end_time)
        self.shortened += shortened
        return dt

    def run(self) -> "Simulation":
        """Run to the end time or ``max_steps``; returns self, :attr:`run_cost` (process CPU s, wall s,
        global reductions) noted.  A stage's SimulationStopped (the run went wrong: why and when) is
        re-raised after the last record is written and the files closed: the output stays readable."""
        clock, writers, cost0 = self.clock, self.writers, cost()
        freeze_at = _os.environ.get(FREEZE_ENV)
        freeze_at = None if freeze_at is None else float(freeze_at)
        self.say(self.describe())
        writers.open(self)
        t_loop, step0 = _time.perf_counter(), clock.step
        with Signals() as signals, Watchdog.of(self.grid.comm, self.watchdog) as dog:
            try:
                writers.start(self, t_loop, sample=clock.step == 0 or not self._series_restored)
                while not clock.reached(self.end_time, self.max_steps):
                    dt = self.next_dt()
                    self.step(dt)
                    clock.tick(dt)
                    for s in self.stages:
                        s.check()
                    writers.after_step(self, _time.perf_counter())
                    if freeze_at is not None and clock.t >= freeze_at and self._just_recorded():
                        self._freeze()
                    signum = int(self.grid.max(float(signals.received)))
                    dog.beat(clock.step)   # every rank answered this step's reductions
                    if signum:
                        writers.interrupted(self, signum)
            except SimulationStopped as err:
                writers.stopped(self, err)
                raise
        now = _time.perf_counter()
        writers.finish(self, now)   # the end state is always in the output
        self.say(summary(self, now - t_loop, clock.step - step0))
        self.say(unused_options_warning())
        self.run_cost = {k: v - cost0[k] for k, v in cost().items()}
        return self

    def _just_recorded(self) -> bool:
        """This step's record is in the output file."""
        f = self.writers.records.file
        return f is not None and bool(f.records) and f.records[-1][0] == self.clock.step

    def _freeze(self) -> None:
        """Fault injection (:data:`FREEZE_ENV`): every rank past this step's writes, then asleep
        until killed."""
        self.grid.max(0.0)   # every rank has left the record's collective writes
        self.say(f"frozen after the record of step {self.clock.step} (t = {self.clock.t:.9g} s): {FREEZE_ENV}")
        while True:
            _time.sleep(3600.0)

    def restart(self, path: str) -> "Simulation":
        """Restore every stage's state, the clock and the sensors' samples from a checkpoint
        (:class:`~cipedem.io.checkpoint.Checkpointer`: refused, saying why, if it is not this
        run's); the run goes on from it bit for bit."""
        from .options import given
        driver, run_id, self.resumed = self.checkpointer.read(path, self.stages, self.clock, self.end_time, given())
        self.run_id, self.restarted_from = run_id or self.run_id, path
        self.shortened, self.t_origin = int(driver.get("shortened", 0)), float(driver.get("t_origin", 0.0))
        series = self.checkpointer.read_series(path, self.sensors) if self.sensors else None
        self.series.update(series or {})
        self._series_restored = series is not None or not self.sensors
        self.writers.begin(self.t_origin, self.clock.t)
        return self

    def write_checkpoint(self, path: Optional[str] = None) -> str:
        """Write every stage's state, the clock and the sensors' samples (now, out of schedule)."""
        return self.writers.checkpoints.write(self, path=path)

    def sensor_table(self, name: str):
        """The samples of sensor ``name`` as ``{column: numpy array}`` (t and step first)."""
        return sensor_table(self.sensors, self.series, name)

    say = property(lambda self: self.log.say, doc="print a line on rank 0 (driver output, never physics)")

    describe, diagnostics, diagnostics_line = describe, diagnostics, diagnostics_line

