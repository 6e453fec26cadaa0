"""The driver: the one time loop of cipedem, over the stages of a scene.

A :class:`Simulation` holds the stages of a scene (:mod:`cipedem.stage`): the fluid, the
EDEM solid, the grid's solid phase (none, a fixed obstacle, or the coupling of the two), and
passive stages (tracers).  It owns the :class:`~cipedem.clock.Clock`, picks Δt from the
stages' proposals, runs :meth:`Simulation.step` (Fig. 3 of the paper, with the hook points of
:mod:`cipedem.hooks`), and after each step checks the stages and runs its writers
(:mod:`cipedem.io.writers`: sensors, records, checkpoints, the log and the progress line,
each on its schedule).  An absent stage is a null object whose calls cost nothing
(DESIGN.md §4.3).

Records, sensor samples and the end land exactly on their times: the step that would pass
one is shortened to end on it (the summary says how many were).  A run that stops on
:class:`~cipedem.errors.SimulationStopped` writes one last record, closes its files and
re-raises, so the output so far stays readable; the message says why and when.
"""
from __future__ import annotations

import time as _time
import uuid
from typing import Optional, Sequence

from .clock import Clock, chosen_dt, close_to, landing, smallest_limit
from .errors import SimulationStopped
from .hooks import Hooks, call_between_hooks
from .io.checkpoint import Checkpointer
from .io.log import Log, describe, diagnostics, diagnostics_line, summary, unused_options_warning
from .io.writers import Writers, sensor_table
from .parallel.collectives import from_root, reductions
from .parallel.watchdog import TIMEOUT, Watchdog
from .signals import Signals
from .stage import NO_FLUID, NO_SOLID, NO_SOLID_STAGE


class Simulation:
    """Time loop of one scene from ``t_start`` to ``end_time`` (s).

    ``grid``: the Eulerian grid (its communicator is the run's); ``fluid``: a
    :class:`~cipedem.stage.FluidStage` (CIP-CUP); ``solid``: the EDEM stage (sub-stepping
    inside); ``coupling``: the grid's solid phase built on the two (None: the fluid's own, e.g. a
    fixed obstacle); ``passive``: whole stages advanced after the fluid (tracers); ``dt``: a
    fixed Δt (checked against the stages' limits; default the smallest limit).  The writers
    (:mod:`cipedem.io.writers`): ``output`` folder (None: no files) and ``name`` of the files,
    ``output_interval`` (s; None: first and last state only), ``sensors`` (:mod:`cipedem.sensors`,
    sampled after every step or at their interval, into ``OUTPUT/NAME.csv``),
    ``checkpoint_interval`` (s) and ``checkpoint`` (one at the end), a diagnostics line every
    ``log_every`` steps, the ``progress`` line on ``stream``.  ``parameters``: the scene's, for
    the output's metadata; ``watchdog``: on 2+ ranks, end the run when no step ends for that many
    seconds (:mod:`cipedem.parallel.watchdog`; default its ``TIMEOUT``; 0: never).
    """

    def __init__(self, grid, *, end_time: float, fluid=None, solid=None, coupling=None,
                 passive: Sequence = (), dt: Optional[float] = None, output: Optional[str] = None,
                 name: str = "run", output_interval: Optional[float] = None, sensors: Sequence = (),
                 checkpoint: bool = False, checkpoint_interval: Optional[float] = None,
                 log_every: int = 0, progress: bool = True, t_start: float = 0.0,
                 max_steps: Optional[int] = None, stream=None, vectors=None,
                 parameters: Optional[dict] = None, watchdog: Optional[float] = None):
        _check_arguments(t_start, end_time, dt, output_interval, checkpoint_interval)
        self.grid, self.clock, self.end_time = grid, Clock(t=float(t_start)), float(end_time)
        self.fluid = fluid if fluid is not None else NO_FLUID
        self.solid = solid if solid is not None else NO_SOLID_STAGE
        self.coupling = coupling if coupling is not None else getattr(self.fluid, "solid_phase", NO_SOLID)
        self.passive = list(passive)
        self.stages = [s for s in (fluid, solid, coupling, *self.passive) if s is not None]
        self.dt_fixed, self.max_steps, self.watchdog = dt, max_steps, watchdog
        self.name, self.output_dir, self.parameters = name, output, dict(parameters or {})
        self.sensors, self.rank0 = list(sensors), grid.comm.rank == 0
        self.series = {s.name: [] for s in self.sensors}   # rows (t, step, values...) per sensor
        self.log, self.hooks, self.timers = Log(self.rank0, stream), Hooks(), {}
        self.shortened, self.t_origin = 0, self.clock.t
        self.restarted_from, self.resumed, self._series_restored = None, {}, False
        self.run_cost = {}
        # the run's identity, in its output file and its checkpoints (a resume keeps it)
        self.run_id = from_root(grid.comm, uuid.uuid4().hex if self.rank0 else None)
        self.checkpointer = Checkpointer(grid, name, output, self.parameters)
        self.writers = Writers.of(self.checkpointer, self.sensors, self.log, output_interval=output_interval,
                                  checkpoint_interval=checkpoint_interval, checkpoint=checkpoint,
                                  log_every=log_every, progress=progress, vectors=vectors)
        self.writers.begin(self.t_origin, self.clock.t)
        if dt is not None:
            _check_fixed_dt(dt, *self._dt_limit())

    t = property(lambda self: self.clock.t, doc="time (s) at the end of the last step")
    step_count = property(lambda self: self.clock.step, doc="steps taken")
    last_dt = property(lambda self: self.clock.last_dt, doc="Δt of the last step (s)")

    # --------------------------------------------------------------- the step
    def step(self, dt: float) -> None:
        """One time step in the order of Fig. 3 of the paper (DESIGN.md §2.4)."""
        edem, fluid, solid_phase, clock, call = self.solid, self.fluid, self.coupling, self.clock, self._call
        self.hooks.run("before_step", self, dt)
        call("edem", "EDEM", dt, edem.advance, dt, clock)   # (1) N_d EDEM sub-steps with the fluid force (36), eq. (40)
        call("advect", "advection", dt, fluid.advect, dt)                # (2) CIP advection of u, v (1), the liquid (3)
        call("redefine", "coupling", dt, solid_phase.redefine, fluid, dt)  # (3) φ_s, ρ_s and ū_d from the particles (33)
        call("explicit_forces", "forces", dt, fluid.explicit_forces, dt)   # viscous stress (7) and gravity: u**
        call("correct_momentum", "coupling", dt, solid_phase.correct_momentum, fluid, dt)  # (34)-(35) solid's u**
        call("pressure", "pressure", dt, fluid.pressure, dt, solid_phase, clock)  # (4) pressure equation (6), projection
        call("exchange", "coupling", dt, solid_phase.exchange, fluid, dt)  # (36) the fluid force on the particles
        call("finish", "fluid", dt, fluid.finish, dt)                      # (5) gradient correction, diagnostics
        for stage in self.passive:
            call("passive", stage.name, dt, stage.advance, dt, clock)
        self.hooks.run("after_step", self, dt)

    def _call(self, point: str, timer: str, dt: float, fn, *args) -> None:
        call_between_hooks(self, point, timer, dt, fn, *args)

    def _dt_limit(self):
        """The stages' smallest proposal of Δt and whose it is (:func:`~cipedem.clock.smallest_limit`)."""
        return smallest_limit(self.stages, self.clock)

    def next_dt(self) -> float:
        """Δt for the coming step: the stages' smallest limit (or the fixed dt), shortened to end
        on the next record, sample or end time (:func:`~cipedem.clock.landing`)."""
        dt = chosen_dt(self.dt_fixed, *self._dt_limit())
        dt, shortened = landing(self.clock.t, dt, min(self.end_time, self.writers.next_time()), self.end_time)
        self.shortened += shortened
        return dt

    # --------------------------------------------------------------- the loop
    def run(self) -> "Simulation":
        """Run to the end time; returns self, its :attr:`run_cost` (process CPU s, wall s,
        global reductions) noted.  Raises SimulationStopped (after writing the last record)
        if a stage reports that the run went wrong."""
        clock, writers, comm, cost0 = self.clock, self.writers, self.grid.comm, _cost()
        self.say(self.describe())
        writers.open(self)
        t_loop, step0 = _time.perf_counter(), clock.step
        dog = Watchdog((TIMEOUT if self.watchdog is None else self.watchdog) if comm.size > 1 else 0,
                       rank=comm.rank, size=comm.size)
        with Signals() as signals, dog:
            try:
                writers.start(self, t_loop, sample=clock.step == 0 or not self._series_restored)
                while not (clock.t >= self.end_time or close_to(clock.t, self.end_time)):
                    if self.max_steps is not None and clock.step >= self.max_steps:
                        break
                    dt = self.next_dt()
                    self.step(dt)
                    clock.tick(dt)
                    for s in self.stages:
                        s.check()
                    writers.after_step(self, _time.perf_counter())
                    signum = int(self.grid.max(float(signals.received)))
                    dog.beat(clock.step)   # every rank answered this step's reductions
                    if signum:
                        writers.interrupted(self, signum)
            except SimulationStopped as err:
                self.say(f"\nstopped at t = {clock.t:.6g} s, step {clock.step}: {err}")
                writers.write_files(self, [writers.records, writers.sensor_files], close=True)
                raise
        now = _time.perf_counter()
        writers.finish(self, now)   # the end state is always in the output
        self.say(summary(self, now - t_loop, clock.step - step0))
        self.say(unused_options_warning())
        self.run_cost = {k: v - cost0[k] for k, v in _cost().items()}
        return self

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


def _cost():
    """This process's CPU and wall time (s) and global reductions so far (what a scaling
    study divides by the steps: the cost model of run/dam_break_scaling.py)."""
    return {"cpu": _time.process_time(), "wall": _time.perf_counter(), "reductions": reductions()}


def _check_arguments(t_start, end_time, dt, output_interval, checkpoint_interval) -> None:
    """The end after the start, intervals and a fixed Δt positive and above the clock's resolution."""
    if not end_time > t_start:
        raise ValueError(f"end_time must be > t_start = {t_start}, got {end_time}")
    for label, value in (("output_interval", output_interval), ("checkpoint_interval", checkpoint_interval),
                         ("dt", dt)):
        if value is not None and not value > 0:
            raise ValueError(f"{label} must be > 0, got {value}")
    if dt is not None and (end_time + dt == end_time or t_start + dt == t_start):
        raise ValueError(f"dt = {dt:g} s is below the clock's resolution at t = {max(end_time, t_start):g} s "
                         f"(t + dt == t: the run would never end); give a larger --dt")


def _check_fixed_dt(dt: float, limit: float, who: str) -> None:
    if dt > limit:
        raise ValueError(f"dt = {dt:.4g} s is above the stability limit {limit:.4g} s of the {who} stage")
