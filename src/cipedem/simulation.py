"""The driver: the one time loop of cipedem, its clock, output, sensors, checkpoints and stops.

A :class:`Simulation` holds the stages of a scene (:mod:`cipedem.stage`): the fluid, the
EDEM solid, the grid's solid phase (none, a fixed obstacle, or the coupling of the two), and
passive stages (tracers).  It owns time and step count, picks Δt from the stages' limits,
runs :meth:`Simulation.step` (Fig. 3 of the paper), and after each step checks the stages,
samples the sensors, writes output records and checkpoints, and prints the diagnostics and
progress lines.  An absent stage is a null object whose calls cost nothing (DESIGN.md §4.3).

Records, sensor samples and the end land exactly on their times: the step that would pass
one is shortened to end on it (the summary says how many were).  A run that stops on
:class:`~cipedem.errors.SimulationStopped` writes one last record, closes its files and
re-raises, so the output so far stays readable; the message says why and when.
"""
from __future__ import annotations

import contextlib
import json
import math
import os
import signal
import sys
import time as _time
from typing import Dict, Iterable, Optional, Sequence

from .clock import Clock
from .errors import OutputFailed, SimulationInterrupted, SimulationStopped
from .io import Writer, read_checkpoint, write_checkpoint
from .io.hdf5 import output_problem
from .progress import RecentRate
from .stage import NO_FLUID, NO_SOLID, NO_SOLID_STAGE, Record, State

#: the parameters a resumed run may change: the end, the output and checkpoint schedule, the
#: log, and how the run is laid out and launched.  Any other parameter defines the physics or
#: the grid (a resume with another value would mix two runs in one file): it is refused,
#: naming it.  What changed
#: is recorded in the output file's ``resumed`` attribute (PETSc solver options too).
CHANGEABLE = ("end_time", "output_interval", "checkpoint_interval", "checkpoint", "log_every", "max_steps",
              "quiet", "restart", "output", "overwrite", "animate", "frames", "proc_sizes")
#: of those, the ones worth recording when they change
RECORDED = ("end_time", "output_interval", "checkpoint_interval", "checkpoint", "log_every", "max_steps")
_MISSING = "(not given)"


def _flag(key: str) -> str:
    return "--" + key.replace("_", "-")


def parameter_differences(theirs: dict, mine: dict):
    """``(refused, changed)``: the physics/grid parameters that differ between a checkpoint's
    run (``theirs``) and this one, as ``'--walls noslip in the checkpoint, freeslip now'``, and
    the changeable ones that differ, ``{key: [theirs, mine]}``."""
    refused, changed = [], {}
    for k in sorted(set(theirs) | set(mine)):
        a, b = theirs.get(k, _MISSING), mine.get(k, _MISSING)
        if a == b:
            continue
        if k not in CHANGEABLE:
            refused.append(f"{_flag(k)} {a} in the checkpoint, {b} now")
        elif k in RECORDED:
            changed[k] = [a, b]
    return refused, changed


def _close_to(a: float, b: float) -> bool:
    return math.isfinite(a) and math.isfinite(b) and abs(a - b) <= 1e-12 * max(1.0, abs(a), abs(b))


def _checkpoint_problem(path, name, grid, fields):
    """Why ``path`` cannot restart this run (None if it can): missing, not HDF5 or truncated,
    not a cipedem checkpoint, another scene's, another grid's, a field missing or not finite,
    a particle outside the domain or with a position or velocity not finite.
    Every rank reads the file on its own (restarts are rare; a NaN would otherwise surface as
    "no stage limits the time step")."""
    import h5py
    import numpy as np
    if not os.path.isfile(path):
        return "no such file"
    try:
        f = h5py.File(path, "r", driver=None)
    except OSError as e:
        return f"not a readable HDF5 file (truncated or corrupt: {e})"
    with f:
        if not ("time" in f.attrs and "step" in f.attrs and "fields" in f):
            return "not a cipedem checkpoint (no time, step or fields)"
        written = f.attrs.get("driver/name")
        if written is not None and str(written) != name:
            return f"a checkpoint of the scene {str(written)!r}, this run is {name!r}"
        for key in fields:
            if key not in f["fields"]:
                return f"no field {key!r}: a checkpoint of another scene or set-up"
            ds = f["fields"][key]
            if ds.shape[:2] != (grid.ny, grid.nx):
                return f"field {key!r} is {ds.shape[1]} x {ds.shape[0]} cells, this grid {grid.nx} x {grid.ny}"
            if not np.isfinite(ds[...]).all():
                return f"field {key!r} holds NaN or Inf"
        if not np.isfinite(float(f.attrs["time"])):
            return "its time is not finite"
        if "particles" in f and "x" in f["particles"]:
            x = f["particles"]["x"][...]
            v = f["particles"]["v"][...] if "v" in f["particles"] else np.zeros_like(x)
            bad = ~(np.isfinite(x).all(axis=1) & np.isfinite(v).all(axis=1))
            if bad.any():
                k = int(np.argmax(bad))
                return f"particle {k} has position {x[k].tolist()} and velocity {v[k].tolist()}: not finite"
            out = ((x[:, 0] < grid.x0) | (x[:, 0] > grid.x1) | (x[:, 1] < grid.y0) | (x[:, 1] > grid.y1))
            if out.any():
                k = int(np.argmax(out))
                return (f"{int(out.sum())} particle(s) outside the domain [{grid.x0:g}, {grid.x1:g}] x "
                        f"[{grid.y0:g}, {grid.y1:g}] m, e.g. particle {k} at {x[k].tolist()}")
    return None


class _Signals:
    """While the loop runs, SIGTERM and SIGINT only set a flag; the loop reads it after each
    step on every rank at once (a max over the ranks: a signal to one rank stops them all at
    the same step), then writes the last record and a checkpoint and stops."""

    def __init__(self):
        self.received = 0
        self._old = {}

    def __enter__(self):
        for sig in (signal.SIGTERM, signal.SIGINT):
            try:
                self._old[sig] = signal.signal(sig, self._handler)
            except ValueError:       # not the main thread: signals stay as they were
                pass
        return self

    def _handler(self, signum, frame):
        self.received = signum

    def __exit__(self, *exc):
        for sig, handler in self._old.items():
            signal.signal(sig, handler)
        return False


class Schedule:
    """Times ``origin + k · interval`` (k = 1, 2, ...), computed from k, never accumulated, so a
    record asked every 0.05 s lands on 0.05, 0.1, 0.15 s to round-off."""

    def __init__(self, origin: float, interval: Optional[float], t: float):
        self.start, self.interval, self.k = float(origin), interval, 1
        self.advance_past(t)

    def next(self) -> float:
        return math.inf if not self.interval else self.start + self.k * self.interval

    def due(self, t: float) -> bool:
        n = self.next()
        return n <= t or _close_to(n, t)

    def advance_past(self, t: float) -> None:
        while self.interval and self.due(t):
            self.k += 1


class Simulation:
    """Time loop of one scene from ``t_start`` to ``end_time`` (s).

    Parameters
    ----------
    grid : the Eulerian grid (its communicator is the run's)
    fluid : a :class:`~cipedem.stage.FluidStage` (CIP-CUP), or None
    solid : the EDEM stage (a :class:`~cipedem.stage.WholeStage` sub-stepping inside), or None
    coupling : the grid's solid phase built on the two (:mod:`cipedem.coupling`), or None
        (then the fluid's own, e.g. a fixed obstacle)
    passive : further whole stages advanced after the fluid (tracers)
    dt : a fixed Δt (checked against the stages' limits); default: the smallest limit
    output : output directory (None: no files); ``name``: the files' stem
    output_interval : time between output records (s); None: first and last state only
    sensors : :mod:`cipedem.sensors` objects sampled after every step (or at their interval)
        and written to ``output/NAME.csv`` per sensor
    checkpoint_interval : time between checkpoints (s); ``checkpoint``: write one at the end
    log_every : a diagnostics line every that many steps (0: none)
    parameters : the scene's parameters (dict), kept for the output's metadata
    watchdog : on more than one rank, end the run when no step ends for that many seconds
        (:mod:`cipedem.parallel.watchdog`; default its ``TIMEOUT``; 0: never)
    """

    def __init__(self, grid, *, end_time: float, fluid=None, solid=None, coupling=None,
                 passive: Sequence = (), dt: Optional[float] = None, output: Optional[str] = None,
                 name: str = "run", output_interval: Optional[float] = None, sensors: Sequence = (),
                 checkpoint: bool = False, checkpoint_interval: Optional[float] = None,
                 log_every: int = 0, progress: bool = True, t_start: float = 0.0,
                 max_steps: Optional[int] = None, stream=None, vectors=None,
                 parameters: Optional[dict] = None, watchdog: Optional[float] = None):
        if not end_time > t_start:
            raise ValueError(f"end_time must be > t_start = {t_start}, got {end_time}")
        for label, value in (("output_interval", output_interval), ("checkpoint_interval", checkpoint_interval),
                             ("dt", dt)):
            if value is not None and not value > 0:
                raise ValueError(f"{label} must be > 0, got {value}")
        if dt is not None and (end_time + dt == end_time or t_start + dt == t_start):
            raise ValueError(f"dt = {dt:g} s is below the clock's resolution at t = {max(end_time, t_start):g} s "
                             f"(t + dt == t: the run would never end); give a larger --dt")
        self.grid = grid
        self.fluid = fluid if fluid is not None else NO_FLUID
        self.solid = solid if solid is not None else NO_SOLID_STAGE
        self.coupling = coupling if coupling is not None else getattr(self.fluid, "solid_phase", NO_SOLID)
        self.passive = list(passive)
        self.stages = [s for s in (fluid, solid, coupling, *self.passive) if s is not None]
        self.clock, self.end_time = Clock(t=float(t_start)), float(end_time)
        self.dt_fixed, self.max_steps = dt, max_steps
        self.name, self.output_dir, self.parameters = name, output, dict(parameters or {})
        self.output_interval, self.sensors = output_interval, list(sensors)
        self.checkpoint, self.checkpoint_interval = bool(checkpoint), checkpoint_interval
        self.log_every, self.progress = int(log_every), bool(progress)
        self.watchdog = watchdog
        self.rank0 = grid.comm.rank == 0
        self.stream = stream or sys.stderr
        # On a terminal the progress line rewrites itself; in a log file it is a line every 10 s.
        self._tty = bool(getattr(self.stream, "isatty", lambda: False)())
        self._progress_every = 2.0 if self._tty else 10.0
        self.timers: Dict[str, float] = {}
        self.shortened = 0
        self._vectors = vectors
        self.writer = None
        self._restarted_from = None   # the checkpoint this run resumed from
        self._resumed = {}            # what a resume changed (recorded in the output's `resumed`)
        # the run's identity, in its output file and its checkpoints (a resume keeps it)
        import uuid
        self.run_id = grid.comm.bcast(uuid.uuid4().hex if grid.comm.rank == 0 else None, root=0)
        self._csv_rows = {}           # sensor name -> rows already in OUTPUT/NAME.csv
        self._last_checkpoint = None  # (path, step) of the last checkpoint written whole
        self._deferred = None         # an OSError of rank 0's own writes, raised collectively
        self._hdf5_failed = False     # an HDF5 write of this rank failed (its file is abandoned)
        self.series = {s.name: [] for s in self.sensors}   # rows (t, step, values...) per sensor
        self._series_restored = False
        self.t_origin = self.t
        self._schedules()
        if dt is not None:
            limit, who = self._dt_limit()
            if dt > limit:
                raise ValueError(f"dt = {dt:.4g} s is above the stability limit {limit:.4g} s of the {who} stage")

    t = property(lambda self: self.clock.t, doc="time (s) at the end of the last step")
    step_count = property(lambda self: self.clock.step, doc="steps taken")
    last_dt = property(lambda self: self.clock.last_dt, doc="Δt of the last step (s)")

    def _schedules(self):
        t0, t = self.t_origin, self.t
        self._out = Schedule(t0, self.output_interval, t)
        self._ck = Schedule(t0, self.checkpoint_interval, t)
        self._sensor_due = [Schedule(t0, getattr(s, "interval", None), t) for s in self.sensors]

    # --------------------------------------------------------------- the step
    @contextlib.contextmanager
    def _timed(self, part: str):
        t0 = _time.perf_counter()
        try:
            yield
        finally:
            self.timers[part] = self.timers.get(part, 0.0) + _time.perf_counter() - t0

    def step(self, dt: float) -> None:
        """One time step in the order of Fig. 3 of the paper (DESIGN.md §2.4)."""
        edem, fluid, solid_phase, timed = self.solid, self.fluid, self.coupling, self._timed
        with timed("EDEM"):
            edem.advance(dt, self.clock)               # (1) N_d EDEM sub-steps with the fluid force (36), eq. (40)
        with timed("advection"):
            fluid.advect(dt)                           # (2) CIP advection of u, v (1) and of the liquid (3)
        with timed("coupling"):
            solid_phase.redefine(fluid, dt)            # (3) φ_s, ρ_s and ū_d from the particles (33)
        with timed("forces"):
            fluid.explicit_forces(dt)                  #     viscous stress (7) and gravity: u**
        with timed("coupling"):
            solid_phase.correct_momentum(fluid, dt)    # (34)-(35) the solid's share of u** from ū_d
        with timed("pressure"):
            fluid.pressure(dt, solid_phase)            # (4) pressure equation (6) on ρ*, projection
        with timed("coupling"):
            solid_phase.exchange(fluid, dt)            # (36) the fluid force on the particles
        with timed("fluid"):
            fluid.finish(dt)                           # (5) gradient correction, diagnostics
        for stage in self.passive:
            with timed(stage.name):
                stage.advance(dt, self.clock)

    # ---------------------------------------------------------------- time step
    def _dt_limit(self):
        limit, who = math.inf, None
        for s in self.stages:
            # the grid's solid phase limits Δt by its particles' speed alone: no clock
            lim = s.dt_limit() if s is self.coupling else s.dt_limit(self.clock)
            self.clock.propose(s.name, lim)
            if lim < limit:
                limit, who = lim, s.name
        return limit, who

    def next_dt(self) -> float:
        """Δt for the coming step: the stages' smallest limit (or the fixed dt), shortened to end
        on the next output, sensor or end time."""
        limit, who = self._dt_limit()
        if self.dt_fixed is not None:
            if self.dt_fixed > limit * (1 + 1e-12):
                raise SimulationStopped(f"dt = {self.dt_fixed:.4g} s exceeds the current stability limit "
                                        f"{limit:.4g} s of the {who} stage")
            dt = self.dt_fixed
        else:
            dt = limit
        if not math.isfinite(dt):
            raise ValueError("no stage limits the time step: give dt")
        if not dt > 0:
            raise SimulationStopped(f"the {who} stage limits the time step to {dt:.3g} s")
        target = min([self.end_time, self._out.next()] + [s.next() for s in self._sensor_due])
        if self.t + dt >= target - 1e-12 * max(1.0, abs(target)):
            if target - self.t < dt * (1 - 1e-12) and target != self.end_time:
                self.shortened += 1
            dt = target - self.t
        elif self.t + 2 * dt > target:
            dt = 0.5 * (target - self.t)   # two even steps instead of a sliver
            self.shortened += 1
        if not self.t + dt > self.t:
            raise SimulationStopped(f"the time step {dt:.3g} s no longer advances t = {self.t:.17g} s")
        return dt

    # --------------------------------------------------------------- the loop
    def run(self) -> "Simulation":
        """Run to the end time; returns self.  Raises SimulationStopped (after writing the
        last record) if a stage reports that the run went wrong."""
        self.say(self.describe())
        self._open_output()
        t_loop, t_sim0, step0 = _time.perf_counter(), self.t, self.step_count
        last_print = 0.0
        self._rate = RecentRate()   # the progress line's rate and ETA: the last 20 s, not the average
        signals = _Signals()
        from .parallel.watchdog import TIMEOUT, Watchdog
        size = self.grid.comm.size
        dog = Watchdog((TIMEOUT if self.watchdog is None else self.watchdog) if size > 1 else 0,
                       rank=self.grid.comm.rank, size=size)
        try:
            signals.__enter__()
            dog.__enter__()
            if self.step_count == 0 or not self._series_restored:
                self._sample()   # a restart's series already holds its checkpoint's sample
            if self.step_count == 0 or self.writer is not None and self.writer.rebuilt:
                self._record()   # (a resume whose output file was lost: its first record)
            while not (self.t >= self.end_time or _close_to(self.t, self.end_time)):
                if self.max_steps is not None and self.step_count >= self.max_steps:
                    break
                dt = self.next_dt()
                self.step(dt)
                self.clock.tick(dt)
                for s in self.stages:
                    s.check()
                self._sample()
                self._write_due(self._out.due(self.t), self._ck.due(self.t))
                if self.log_every and self.step_count % self.log_every == 0:
                    self.say(self.diagnostics_line())
                signum = int(self.grid.max(float(signals.received)))
                dog.beat(self.step_count)   # every rank answered this step's reductions
                if signum:
                    self._interrupted(signum)
                now = _time.perf_counter()
                self._rate.add(now, self.t, self.step_count)
                if self.progress and self.rank0 and now - last_print > self._progress_every:
                    last_print = now
                    self._progress(now - t_loop, self.step_count - step0)
        except SimulationStopped as err:
            self.say(f"\nstopped at t = {self.t:.6g} s, step {self.step_count}: {err}")
            self._write_due(True, False, close=True)
            raise
        finally:
            dog.__exit__()
            signals.__exit__()
        wall = _time.perf_counter() - t_loop
        if self.progress and self.rank0:
            self._progress(wall, self.step_count - step0, end="\n")
        self._write_due(True, self.checkpoint, close=True)   # the end state is always in the output
        self.say(self.summary(wall, self.step_count - step0))
        self._report_unused_options()
        return self

    def _report_unused_options(self) -> None:
        """PETSc options under the project's prefixes that nothing used: a typo or a solver
        this scene does not build (:mod:`cipedem.options`)."""
        from .options import unused
        left = unused()
        if left:
            self.say(f"warning: PETSc option(s) {' '.join(left)} given but not used by this run "
                     f"(misspelt, or for a solver this scene does not build)")

    def _write_due(self, record: bool, checkpoint: bool, close: bool = False) -> None:
        """Write a record and/or a checkpoint (collective).  An ``OSError`` (a full disk) or
        an HDF5 error on any rank stops every rank at this step (a max over the ranks after
        the writes, only at steps that write): :meth:`_output_failed`, instead of a raw
        traceback on one rank, ``.tmp`` files left behind and a segfault at exit."""
        if not (record or checkpoint or close):
            return
        failure = None
        try:
            if record:
                self._record()
            if checkpoint:
                self.write_checkpoint()
            if close:
                self.close()
        except (OSError, RuntimeError) as err:
            failure = f"{type(err).__name__}: {err}"
            self._hdf5_failed = True
        # rank 0's own writes (the XDMF index, the CSVs, the checkpoint's rename) keep their
        # error until here, so that no rank leaves the collective calls early
        deferred = self._deferred or (self.writer._deferred if self.writer is not None else None)
        failure = failure or (f"{type(deferred).__name__}: {deferred}" if deferred else None)
        if checkpoint:
            self._ck.advance_past(self.t)
        if self.grid.max(1.0 if failure else 0.0):
            self._output_failed(failure)

    def _output_failed(self, failure) -> None:
        """Every rank: the error (of the first rank that had one) printed once, the leftover
        ``.tmp`` files removed, the output file closed if it still can be; OutputFailed."""
        from .io.hdf5 import abandon
        failures = [f for f in self.grid.comm.allgather(failure) if f]
        hdf5_failed = bool(self.grid.max(1.0 if self._hdf5_failed else 0.0))
        writer, self.writer = self.writer, None
        kept = writer.records[-1][0] if writer is not None and writer.records else None
        if writer is not None and hdf5_failed:
            abandon(writer.f)   # HDF5 failed: closing would crash it; the records were flushed
        elif writer is not None:
            try:
                writer.close()
            except (OSError, RuntimeError):
                abandon(writer.f)
        if self.rank0 and self.output_dir:
            import glob
            for tmp in glob.glob(os.path.join(self.output_dir, "*.tmp")):
                with contextlib.suppress(OSError):
                    os.remove(tmp)
        ck = self._last_checkpoint
        free = ""
        if self.rank0:
            import shutil
            with contextlib.suppress(OSError):
                free = f", {shutil.disk_usage(self.output_dir or '.').free} bytes free on its disk"
        free = self.grid.comm.bcast(free, root=0)
        msg = (f"stopped at t = {self.t:.6g} s, step {self.step_count}: writing the output in "
               f"{self.output_dir or '.'} failed ({failures[0]}{free}); "
               + (f"the records up to step {kept} are readable" if kept is not None else "no record was written")
               + (f"; the last checkpoint is {ck[0]} (step {ck[1]}): free some space and restart with "
                  f"--restart {ck[0]}" if ck else "; no checkpoint was written"))
        self._deferred = None
        self.say("\n" + msg)
        raise OutputFailed(msg)

    def _interrupted(self, signum: int) -> None:
        """Every rank at the same step: the last record, a checkpoint, the output closed."""
        name = signal.Signals(signum).name
        self._write_due(True, bool(self.output_dir), close=True)
        path = self.checkpoint_path() if self.output_dir else None
        where = f"; restart with --restart {path}" if path else ""
        msg = f"stopped by {name} at t = {self.t:.6g} s, step {self.step_count}: last record written{where}"
        self.say("\n" + msg)
        raise SimulationInterrupted(signum, msg)

    # --------------------------------------------------------------- logging
    def say(self, msg: str) -> None:
        """Print a line on rank 0 (driver output, never physics)."""
        if self.rank0:
            if self._tty:
                msg = "\r\033[K" + msg  # over the progress line
            print(msg, file=self.stream, flush=True)

    def describe(self) -> str:
        from .memory import describe as memory
        lines = [self.grid.describe() + "; " + memory((self.grid.nx, self.grid.ny), self.fluid is not NO_FLUID,
                                                      self.grid.comm.size)]
        for s in self.stages:
            lines.append(f"  stage {s.name}: {s.describe()}")
        skipped = [label for label, s in (("fluid", self.fluid), ("EDEM", self.solid), ("coupling", self.coupling))
                   if s in (NO_FLUID, NO_SOLID_STAGE, NO_SOLID)]
        if skipped:
            lines.append("  not run (absent from the scene): " + ", ".join(skipped))
        return "\n".join(lines)

    def diagnostics(self) -> dict:
        """Driver and stage numbers of the last step (collective: every rank calls it)."""
        d = {"step": self.step_count, "t": self.t, "dt": self.last_dt}
        for s in self.stages:
            for k, v in s.diagnostics().items():
                d[k if k not in d else f"{s.name}_{k}"] = v   # a key two stages use gets the second's name
        return d

    def diagnostics_line(self) -> str:
        """``key=value`` pairs, parseable (tests compare them with a stored reference log)."""
        parts = []
        for k, v in self.diagnostics().items():
            parts.append(f"{k}={v:.9g}" if isinstance(v, float) else f"{k}={v}")
        return "  ".join(parts)

    def _progress(self, wall, steps, end=None):
        """The progress line: steps per second and the time left at the rate of the last
        window (:class:`~cipedem.progress.RecentRate`: "--" until it has a few steps after the
        first, which compiles); the last line, at the end, the whole run's average."""
        end = end or ("\r" if self._tty else "\n")
        done = self.t >= self.end_time or _close_to(self.t, self.end_time)
        rate = self._rate.steps_per_second()
        if done or rate is None:
            rate = steps / wall if wall > 0 else 0.0
        left = 0.0 if done else self.end_time - self.t
        eta = self._rate.eta(left)
        print(f"t = {self.t:.5g}/{self.end_time:.5g} s  dt = {self.last_dt:.3e} s  step {self.step_count}  "
              f"{rate:.1f} steps/s  ETA {'--' if eta is None else f'{eta:.0f} s'}   ", end=end,
              file=self.stream, flush=True)

    def summary(self, wall: float, steps: int) -> str:
        total = sum(self.timers.values()) or 1.0
        parts = ", ".join(f"{k} {100 * v / total:.0f} %" for k, v in self.timers.items() if v > 5e-3 * total)
        line = f"{steps} steps in {wall:.2f} s of wall time ({parts})"
        if self.shortened:
            line += f"; {self.shortened} steps shortened to land on output, sensor or end times"
        return line

    # ---------------------------------------------------------------- output
    def _open_output(self):
        if self.output_dir and self.writer is None:
            path = os.path.join(self.output_dir, f"{self.name}.h5")
            driver = {"t_start": self.t_origin, "end_time": self.end_time, "output_interval": self.output_interval,
                      "dt": self.dt_fixed, "checkpoint_interval": self.checkpoint_interval,
                      "max_steps": self.max_steps, "sensors": [s.name for s in self.sensors]}
            # a resumed run appends to the output of the run it resumes (one file per run)
            resume = (self.step_count, self.t) if self._restarted_from else None
            self.writer = Writer(path, self.grid, vectors=self._vectors, name=self.name,
                                 parameters=self.parameters, driver=driver, stages=self.describe(),
                                 resume=resume, run_id=self.run_id, resumed=self._resumed)
            if self.writer.rebuilt:
                self.say(f"note: {path} was missing: a new one starts at the checkpoint's record (step "
                         f"{self.step_count}, t = {self.t:.6g} s); the records before it are lost, the "
                         f"sensors are complete")
            self.writer.start_sensors(self.sensors, self.series)
            self._start_csv()

    def _collect(self) -> Record:
        rec = Record(fields={})
        for s in self.stages:
            r = s.output()
            rec.fields.update(r.fields)
            if r.particles is not None:
                rec.particles, rec.particle_fields = r.particles, r.particle_fields
        return rec

    def _record(self) -> None:
        """Write an output record of the current state (once per step: a step already
        written is skipped)."""
        if self.writer is not None and not (self.writer.records and self.writer.records[-1][0] == self.step_count):
            rec = self._collect()
            self.writer.write(self.step_count, self.t, rec.fields, rec.particles,
                              rec.particle_fields or None)
            self._write_sensors()   # the gauges up to this record, whatever ends the run next
        self._out.advance_past(self.t)

    def _sample(self) -> None:
        for sensor, sched in zip(self.sensors, self._sensor_due):
            if sched.interval is None or sched.due(self.t) or self.step_count == 0:
                row = (self.t, self.step_count, *[float(x) for x in sensor.sample()])
                self.series[sensor.name].append(row)
                sched.advance_past(self.t)

    def sensor_table(self, name: str):
        """The samples of sensor ``name`` as ``{column: numpy array}`` (t and step first)."""
        import numpy as np
        sensor = next(s for s in self.sensors if s.name == name)
        rows = np.array(self.series[name], dtype=float).reshape(-1, 2 + len(sensor.columns))
        cols = ("t", "step") + tuple(sensor.columns)
        return {c: rows[:, k] for k, c in enumerate(cols)}

    def _csv_path(self, sensor) -> str:
        return os.path.join(self.output_dir, f"{sensor.name}.csv")

    def _start_csv(self) -> None:
        """``OUTPUT/NAME.csv`` per sensor with the samples so far (a resumed run's from its
        checkpoint), written beside and renamed; then :meth:`_write_sensors` appends (rank 0)."""
        for s in self.sensors:
            self._csv_rows[s.name] = len(self.series[s.name])
        if not (self.output_dir and self.rank0):
            return
        for s in self.sensors:
            path = self._csv_path(s)
            with open(path + ".tmp", "w") as fh:
                fh.write(",".join(("t", "step") + tuple(s.columns)) + "\n")
                fh.writelines(",".join(f"{v:.12g}" for v in row) + "\n" for row in self.series[s.name])
            os.replace(path + ".tmp", path)

    def _write_sensors(self) -> None:
        """The samples taken since the last call, appended to ``/sensors`` of the output file
        (collective: every rank holds the same series) and to the CSVs (rank 0, flushed), so
        that a run killed or stopped any way leaves its gauges up to its last record."""
        if self.writer is None:
            return
        self.writer.append_sensors(self.sensors, self.series)
        if self.rank0:
            try:
                for s in self.sensors:
                    rows = self.series[s.name]
                    have = self._csv_rows.get(s.name, 0)
                    if len(rows) > have:
                        with open(self._csv_path(s), "a") as fh:
                            fh.writelines(",".join(f"{v:.12g}" for v in row) + "\n" for row in rows[have:])
                            fh.flush()
            except OSError as err:
                self._deferred = self._deferred or err
        for s in self.sensors:
            self._csv_rows[s.name] = len(self.series[s.name])

    def close(self) -> None:
        self._write_sensors()
        if self.writer is not None:
            self.writer.close()
            self.writer = None

    # ------------------------------------------------------------ checkpoints
    def _states(self) -> Dict[str, State]:
        return {s.name: s.state() for s in self.stages}

    @staticmethod
    def _flatten(states: Dict[str, State]):
        fields, particles, scalars = {}, None, {}
        for name, st in states.items():
            for k, f in st.fields.items():
                fields[f"{name}/{k}"] = f
            if st.particles is not None:
                particles = st.particles
            for k, v in st.scalars.items():
                scalars[f"{name}/{k}"] = v
        return fields, particles, scalars

    def checkpoint_path(self) -> str:
        return os.path.join(self.output_dir or ".", f"{self.name}_checkpoint.h5")

    def write_checkpoint(self, path: Optional[str] = None) -> str:
        """Write every stage's complete state, the clock and the sensors' samples; the file
        is written beside the target and renamed, so a kill mid-write keeps the old one."""
        path = path or self.checkpoint_path()
        fields, particles, scalars = self._flatten(self._states())
        from .options import given
        scalars.update({f"clock/{k}": v for k, v in self.clock.scalars().items()})
        scalars.update({"driver/shortened": self.shortened,
                        "driver/t_origin": self.t_origin, "driver/name": self.name,
                        # the run's identity: a resume compares them
                        "driver/run_id": self.run_id, "driver/parameters": json.dumps(self.parameters, sort_keys=True),
                        "driver/petsc": json.dumps(given(), sort_keys=True)})
        tmp = path + ".tmp"
        write_checkpoint(tmp, self.grid, fields, particles, self.t, self.step_count, extra=scalars)
        ok = True
        if self.rank0:
            try:
                self._write_series(tmp)
                os.replace(tmp, path)
            except OSError as err:
                self._deferred, ok = self._deferred or err, False
        self.grid.comm.Barrier()
        if ok:
            self._last_checkpoint = (path, self.step_count)
        return path

    def _write_series(self, path: str) -> None:
        """The sensors' samples so far into the checkpoint (``/sensors/NAME``: rows of t, step
        and the values), so that a restarted run's gauges, and the results a case derives
        from them, cover the whole run.  Rank 0 appends them (every rank holds the same)."""
        if not self.sensors:
            return
        import h5py
        import numpy as np
        with h5py.File(path, "a", driver=None) as f:
            grp = f.create_group("sensors")
            for s in self.sensors:
                cols = ("t", "step") + tuple(s.columns)
                ds = grp.create_dataset(s.name, data=np.array(self.series[s.name], dtype=float).reshape(-1, len(cols)))
                ds.attrs["columns"] = list(cols)

    def _read_series(self, path: str) -> bool:
        """The sensors' samples from a checkpoint (every rank reads them); False if it has none."""
        import h5py
        with h5py.File(path, "r", driver=None) as f:
            if "sensors" not in f:
                return False
            grp = f["sensors"]
            for s in self.sensors:
                if s.name not in grp:
                    raise ValueError(f"checkpoint {path} has no samples of the sensor {s.name!r}")
                self.series[s.name] = [tuple(row) for row in grp[s.name][...]]
        return True

    def restart(self, path: str) -> "Simulation":
        """Restore every stage's state, the time, the step count and the sensors' samples
        from a checkpoint."""
        states = self._states()
        fields, particles, _ = self._flatten(states)
        problem = _checkpoint_problem(path, self.name, self.grid, fields)
        if problem:
            raise ValueError(f"--restart {path}: {problem}")
        self._check_identity(path)
        t, step, scalars = read_checkpoint(path, self.grid, fields, particles, with_attrs=True)
        self.clock.restore(t, step, {k[len("clock/"):]: v for k, v in scalars.items() if k.startswith("clock/")})
        if self.t >= self.end_time or _close_to(self.t, self.end_time):
            raise ValueError(f"--end-time {self.end_time:g}: the --restart checkpoint {path} is at t = {self.t:.6g} s "
                             f"already; give a later end time")
        self._restarted_from = path
        for name, st in states.items():
            mine = {k.split("/", 1)[1]: v for k, v in scalars.items() if k.startswith(name + "/")}
            next(s for s in self.stages if s.name == name).restore(mine)
        self.shortened = int(scalars.get("driver/shortened", 0))
        self.t_origin = float(scalars.get("driver/t_origin", 0.0))
        self._series_restored = self._read_series(path) if self.sensors else True
        self._schedules()
        return self

    def _check_identity(self, path: str) -> None:
        """A resume continues its own run or refuses: the checkpoint's parameters
        that define the physics and the grid must be this run's (each differing one named);
        the output file it would append to must be of the checkpoint's run (its run id).  The
        run id is taken over from the checkpoint; what may change and did (end time,
        intervals, log, PETSc options) goes into the output's ``resumed`` attribute."""
        import h5py
        from .options import given
        with h5py.File(path, "r", driver=None) as f:
            attrs = dict(f.attrs)
        run_id = str(attrs.get("driver/run_id", "")) or None
        theirs = json.loads(attrs["driver/parameters"]) if "driver/parameters" in attrs else None
        if theirs is not None and self.parameters:
            refused, changed = parameter_differences(theirs, self.parameters)
            if refused:
                raise ValueError(f"--restart {path}: the checkpoint's run has other physics or grid parameters: "
                                 f"{'; '.join(refused)}.  Give the checkpoint's values (a resume may change only "
                                 f"the end time, the output and checkpoint intervals, the log and PETSc solver "
                                 f"options), or start a new run in another --output")
            if changed:
                self._resumed["changed"] = changed
        petsc_then = json.loads(attrs["driver/petsc"]) if "driver/petsc" in attrs else {}
        petsc_now = given()
        if petsc_then != petsc_now:
            self._resumed["petsc"] = {"checkpoint": petsc_then, "now": petsc_now}
        if self.output_dir:
            out = os.path.join(self.output_dir, f"{self.name}.h5")
            problem, _ = output_problem(out, self.name, self.grid, run_id)
            if problem:
                raise ValueError(f"--restart {path}: the resumed run would append to {out}, but {problem}; "
                                 f"give the checkpoint's own output folder, or another --output")
        if run_id:
            self.run_id = run_id
