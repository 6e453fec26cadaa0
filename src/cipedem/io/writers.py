"""What a run writes, as one list of writers, each with its :class:`Schedule`.

The driver (:mod:`cipedem.simulation`) holds a :class:`Writers`: the sensors' samplers, the
output records (HDF5 + XDMF), the sensors' tables (in the output file and ``NAME.csv``), the
checkpoints, the diagnostics log and the progress line.  After every step it runs the due
ones, in that order; at the end, the ones whose schedule says ``at_end``.  A writer whose times
must be met exactly (records, samples) *lands*: the driver shortens the step that would pass
its next time.

The writers that touch files write in one collective transaction
(:meth:`Writers.write_files`): an ``OSError`` (a full disk) or an HDF5 error on any rank stops
every rank at the same step with :class:`~cipedem.errors.OutputFailed` (a max over the ranks
after the writes, only at steps that write), instead of a raw traceback on one rank, ``.tmp``
files left behind and a segfault at exit.
"""
from __future__ import annotations

import contextlib
import glob
import json
import math
import os
import shutil
import signal
from dataclasses import dataclass
from typing import Optional

from ..clock import close_to
from ..errors import OutputFailed, SimulationInterrupted
from ..parallel.collectives import from_root, gathered
from ..progress import RecentRate
from ..stage import Record
from .hdf5 import Writer as RecordFile
from .hdf5 import abandon
from .log import diagnostics_line


@dataclass(frozen=True)
class Output:
    """What a run writes and when, for :class:`~cipedem.simulation.Simulation`: the records
    (HDF5 + XDMF) and the sensors' tables in ``folder`` (None: no files) as ``NAME.h5``,
    ``NAME.xdmf`` and ``SENSOR.csv``, every ``interval`` s of simulated time (None: the first
    and last state only), the records' ``vectors`` (``{name: (x component, y component)}``);
    checkpoints ``NAME_checkpoint.h5`` every ``checkpoint_interval`` s and, if ``checkpoint``,
    one at the end; a diagnostics line every ``log_every`` steps (0: none); the ``progress``
    line; both on ``stream`` (default stderr).  The default writes no file and shows the
    progress line."""

    folder: Optional[str] = None
    name: str = "run"
    interval: Optional[float] = None
    vectors: Optional[dict] = None
    checkpoint: bool = False
    checkpoint_interval: Optional[float] = None
    log_every: int = 0
    progress: bool = True
    stream: object = None

    def __post_init__(self):
        for label, value in (("interval", self.interval), ("checkpoint_interval", self.checkpoint_interval)):
            if value is not None and not value > 0:
                raise ValueError(f"Output: {label} must be > 0, got {value}")


class Schedule:
    """When a writer writes: every ``interval`` s of simulated time, at ``origin + k·interval``
    (k = 1, 2, ...; computed from k, never accumulated, so a record asked every 0.05 s lands on
    0.05, 0.1, 0.15 s to round-off), every ``steps`` steps, every ``wall`` s of wall-clock
    time, and/or at the end of the run (``at_end``).  None or 0: not by that measure."""

    def __init__(self, interval: Optional[float] = None, *, steps: int = 0, wall: Optional[float] = None,
                 at_end: bool = False):
        self.interval, self.steps, self.wall, self.at_end = interval, int(steps), wall, bool(at_end)
        self.start, self.k, self.last_wall = 0.0, 1, 0.0

    def begin(self, origin: float, t: float) -> None:
        """Times counted from ``origin``; the first one after ``t`` is next."""
        self.start, self.k = float(origin), 1
        self.advance_past(t)

    def next(self) -> float:
        return math.inf if not self.interval else self.start + self.k * self.interval

    def due_at(self, t: float) -> bool:
        n = self.next()
        return n <= t or close_to(n, t)

    def due(self, clock, now: float = 0.0) -> bool:
        return (self.due_at(clock.t) or bool(self.steps and clock.step % self.steps == 0)
                or (self.wall is not None and now - self.last_wall > self.wall))

    def advance_past(self, t: float) -> None:
        while self.interval and self.due_at(t):
            self.k += 1

    def done(self, clock, now: float = 0.0) -> None:
        self.advance_past(clock.t)
        self.last_wall = now


class ScheduledWriter:
    """A writer: its ``schedule``, whether its times are met exactly (``lands``), its ``kind``
    (``sample``: in memory; ``file``: in the collective transaction; ``print``: a line on rank 0),
    ``write(sim)``, ``close(sim)`` at the end, and ``deferred``: an ``OSError`` of rank 0's own
    writes, raised on every rank by the next transaction."""

    kind, lands = "file", False

    def __init__(self, schedule: Schedule):
        self.schedule, self.deferred = schedule, None

    def due(self, sim, now: float) -> bool:
        return self.schedule.due(sim.clock, now)

    def start(self, sim, now: float) -> None:
        """The time loop starts (wall-clock ``now``)."""

    def write(self, sim, now: float = 0.0) -> None:
        raise NotImplementedError

    def finish(self, sim, now: float) -> None:
        """The end of the run, for a schedule ``at_end``."""
        self.write(sim, now)

    def close(self, sim) -> None:
        return None


class SensorSampler(ScheduledWriter):
    """One sensor's samples, ``(t, step, values...)`` rows in ``sim.series[NAME]``: at the start,
    then at its ``interval`` (landing on its times) or after every step."""

    kind = "sample"

    def __init__(self, sensor):
        interval = getattr(sensor, "interval", None)
        super().__init__(Schedule(interval) if interval is not None else Schedule(steps=1))
        self.sensor, self.lands = sensor, interval is not None

    def due(self, sim, now: float) -> bool:
        return sim.clock.step == 0 or super().due(sim, now)

    def write(self, sim, now: float = 0.0) -> None:
        clock = sim.clock
        sim.series[self.sensor.name].append((clock.t, clock.step, *[float(x) for x in self.sensor.sample()]))


class RecordWriter(ScheduledWriter):
    """The output records ``OUTPUT/NAME.h5`` and its XDMF index (:class:`~cipedem.io.hdf5.Writer`):
    every stage's :class:`~cipedem.stage.Record` at the record times and at the end, once per
    step (a step already written is skipped).  A resumed run appends to its run's file."""

    lands = True

    def __init__(self, interval: Optional[float], vectors=None):
        super().__init__(Schedule(interval, at_end=True))
        self.vectors, self.file = vectors, None

    def open(self, sim) -> None:
        path = os.path.join(sim.output_dir, f"{sim.name}.h5")
        driver = {"t_start": sim.t_origin, "end_time": sim.end_time, "output_interval": self.schedule.interval,
                  "dt": sim.dt_fixed, "checkpoint_interval": sim.writers.checkpoints.schedule.interval,
                  "max_steps": sim.max_steps, "sensors": [s.name for s in sim.sensors]}
        resume = (sim.clock.step, sim.clock.t) if sim.restarted_from else None
        self.file = RecordFile(path, sim.grid, vectors=self.vectors, name=sim.name, parameters=sim.parameters,
                               driver=driver, stages=sim.describe(), resume=resume, run_id=sim.run_id,
                               resumed=sim.resumed)
        if self.file.rebuilt:
            sim.say(f"note: {path} was missing: a new one starts at the checkpoint's record (step "
                    f"{sim.clock.step}, t = {sim.clock.t:.6g} s); the records before it are lost, the "
                    f"sensors are complete")

    def write(self, sim, now: float = 0.0) -> None:
        f, step = self.file, sim.clock.step
        if f is not None and not (f.records and f.records[-1][0] == step):
            rec = Record(fields={})
            for s in sim.stages:
                r = s.output()
                rec.fields.update(r.fields)
                if r.particles is not None:
                    rec.particles, rec.particle_fields = r.particles, r.particle_fields
            f.write(step, sim.clock.t, rec.fields, rec.particles, rec.particle_fields or None)

    def close(self, sim) -> None:
        if self.file is not None:
            self.file.close()
            self.file = None


class SensorWriter(ScheduledWriter):
    """The sensors' samples so far into ``/sensors`` of the output file (collective: every rank
    holds the same series) and ``OUTPUT/NAME.csv`` per sensor (rank 0, flushed), with each
    record and at the end, so that a run killed or stopped any way leaves its gauges up to its
    last record."""

    lands = True

    def __init__(self, interval: Optional[float]):
        super().__init__(Schedule(interval, at_end=True))
        self.rows = {}   # sensor name -> rows already in its CSV

    def _path(self, sim, sensor) -> str:
        return os.path.join(sim.output_dir, f"{sensor.name}.csv")

    def open(self, sim) -> None:
        """The CSVs with the samples so far (a resumed run's from its checkpoint), written
        beside and renamed; then :meth:`write` appends."""
        sim.writers.records.file.start_sensors(sim.sensors, sim.series)
        for s in sim.sensors:
            self.rows[s.name] = len(sim.series[s.name])
        if not sim.rank0:
            return
        for s in sim.sensors:
            path = self._path(sim, s)
            with open(path + ".tmp", "w") as fh:
                fh.write(",".join(("t", "step") + tuple(s.columns)) + "\n")
                fh.writelines(",".join(f"{v:.12g}" for v in row) + "\n" for row in sim.series[s.name])
            os.replace(path + ".tmp", path)

    def write(self, sim, now: float = 0.0) -> None:
        f = sim.writers.records.file
        if f is None:
            return
        f.append_sensors(sim.sensors, sim.series)
        if sim.rank0:
            try:
                for s in sim.sensors:
                    rows, have = sim.series[s.name], self.rows.get(s.name, 0)
                    if len(rows) > have:
                        with open(self._path(sim, s), "a") as fh:
                            fh.writelines(",".join(f"{v:.12g}" for v in row) + "\n" for row in rows[have:])
                            fh.flush()
            except OSError as err:
                self.deferred = self.deferred or err
        for s in sim.sensors:
            self.rows[s.name] = len(sim.series[s.name])

    close = write


class CheckpointWriter(ScheduledWriter):
    """Checkpoints (:class:`~cipedem.io.checkpoint.Checkpointer`) at their interval and, with
    ``at_end``, at the end; also on SIGTERM/SIGINT and when asked (:meth:`write`)."""

    def __init__(self, checkpointer, interval: Optional[float], at_end: bool):
        super().__init__(Schedule(interval, at_end=at_end))
        self.checkpointer = checkpointer

    def write(self, sim, now: float = 0.0, path: Optional[str] = None) -> str:
        from ..options import given
        driver = {"shortened": sim.shortened, "t_origin": sim.t_origin, "name": sim.name,
                  # the run's identity: a resume compares them
                  "run_id": sim.run_id, "parameters": json.dumps(sim.parameters, sort_keys=True),
                  "petsc": json.dumps(given(), sort_keys=True)}
        path, err = self.checkpointer.write(sim.stages, sim.clock, driver, sim.sensors, sim.series, path)
        self.deferred = self.deferred or err
        return path


class LogWriter(ScheduledWriter):
    """The diagnostics line every ``steps`` steps (collective: every rank computes it)."""

    kind = "print"

    def __init__(self, steps: int):
        super().__init__(Schedule(steps=steps))

    def write(self, sim, now: float = 0.0) -> None:
        sim.say(diagnostics_line(sim))


class ProgressWriter(ScheduledWriter):
    """The progress line on rank 0: steps per second and the time left at the rate of the last
    window (:class:`~cipedem.progress.RecentRate`: "--" until it has a few steps after the
    first, which compiles); on a terminal it rewrites itself every 2 s, in a log file it is a
    line every 10 s; the last line, at the end, has the whole run's average."""

    kind = "print"

    def __init__(self, stream, tty: bool):
        super().__init__(Schedule(wall=2.0 if tty else 10.0, at_end=True))
        self.stream, self.tty = stream, tty
        self.rate, self.wall0, self.step0 = RecentRate(), 0.0, 0

    def start(self, sim, now: float) -> None:
        self.rate, self.wall0, self.step0 = RecentRate(), now, sim.clock.step
        self.schedule.last_wall = 0.0   # the first step of a run prints

    def due(self, sim, now: float) -> bool:
        self.rate.add(now, sim.clock.t, sim.clock.step)   # every step: the rate's window
        return sim.rank0 and super().due(sim, now)

    def write(self, sim, now: float = 0.0, end: Optional[str] = None) -> None:
        clock, end_time = sim.clock, sim.end_time
        wall, steps = now - self.wall0, clock.step - self.step0
        end = end or ("\r" if self.tty else "\n")
        done = clock.reached(end_time)
        rate = self.rate.steps_per_second()
        if done or rate is None:
            rate = steps / wall if wall > 0 else 0.0
        eta = self.rate.eta(0.0 if done else end_time - clock.t)
        print(f"t = {clock.t:.5g}/{end_time:.5g} s  dt = {clock.last_dt:.3e} s  step {clock.step}  "
              f"{rate:.1f} steps/s  ETA {'--' if eta is None else f'{eta:.0f} s'}   ", end=end,
              file=self.stream, flush=True)

    def finish(self, sim, now: float) -> None:
        if sim.rank0:
            self.write(sim, now, end="\n")


class Writers:
    """The run's writers in the order they run after a step; ``records``, ``sensor_files`` and
    ``checkpoints`` by name, for the driver's own calls."""

    def __init__(self, records: RecordWriter, sensor_files: SensorWriter, checkpoints: CheckpointWriter,
                 others=()):
        self.records, self.sensor_files, self.checkpoints = records, sensor_files, checkpoints
        others = list(others)
        self.all = ([w for w in others if w.kind == "sample"] + [records, sensor_files, checkpoints]
                    + [w for w in others if w.kind != "sample"])
        self.hdf5_failed = False   # an HDF5 write of this rank failed (its file is abandoned)

    @classmethod
    def of(cls, checkpointer, sensors, log, output: Output, origin: float) -> "Writers":
        """A run's writers: a sampler per sensor, and what ``output`` asks (:class:`Output`): the
        records and the sensors' tables, the checkpoints, the diagnostics and the progress line
        on ``log``'s stream; their schedules counted from ``origin`` (s, the run's start)."""
        writers = cls(RecordWriter(output.interval, output.vectors), SensorWriter(output.interval),
                      CheckpointWriter(checkpointer, output.checkpoint_interval, bool(output.checkpoint)),
                      [SensorSampler(s) for s in sensors] + [LogWriter(int(output.log_every))]
                      + ([ProgressWriter(log.stream, log.tty)] if output.progress else []))
        writers.begin(origin, origin)
        return writers

    def begin(self, origin: float, t: float) -> None:
        """Every schedule counted from ``origin`` (the run's start), next after ``t``."""
        for w in self.all:
            w.schedule.begin(origin, t)

    def start(self, sim, now: float, sample: bool) -> None:
        """The loop starts at wall-clock ``now``: the samplers at the start state if ``sample``
        (a restart's series already holds its checkpoint's sample), the first record (of a new
        run, or of a resume whose output file was lost)."""
        for w in self.all:
            w.start(sim, now)
        if sample:
            self._sample(sim, now)
        f = self.records.file
        if sim.clock.step == 0 or f is not None and f.rebuilt:
            for w in (self.records, self.sensor_files):
                w.write(sim)
                w.schedule.done(sim.clock)

    def _sample(self, sim, now: float) -> None:
        for w in self.all:
            if w.kind == "sample" and w.due(sim, now):
                w.write(sim, now)
                w.schedule.done(sim.clock, now)

    def next_time(self) -> float:
        """The next time a landing writer must be met exactly (inf if none)."""
        return min([w.schedule.next() for w in self.all if w.lands] + [math.inf])

    def open(self, sim) -> None:
        if sim.output_dir and self.records.file is None:
            self.records.open(sim)
            self.sensor_files.open(sim)

    def after_step(self, sim, now: float) -> None:
        """The due samplers, then the due files (one transaction), then the due lines."""
        self._sample(sim, now)
        self.write_files(sim, [w for w in self.all if w.kind == "file" and w.due(sim, now)])
        for w in self.all:
            if w.kind == "print" and w.due(sim, now):
                w.write(sim, now)
                w.schedule.done(sim.clock, now)

    def finish(self, sim, now: float) -> None:
        """The lines, then the files whose schedule says ``at_end``; the output closed."""
        for w in self.all:
            if w.kind == "print" and w.schedule.at_end:
                w.finish(sim, now)
        self.write_files(sim, [w for w in self.all if w.kind == "file" and w.schedule.at_end], close=True)

    def close(self, sim) -> None:
        for w in reversed(self.all):
            w.close(sim)

    def write_files(self, sim, due, close: bool = False) -> None:
        """Write ``due`` (collective), then close the output if ``close``; a failure on any rank
        ends every rank here (:meth:`failed`)."""
        if not (due or close):
            return
        failure = None
        try:
            for w in due:
                w.write(sim)
            if close:
                self.close(sim)
        except (OSError, RuntimeError) as err:
            failure = f"{type(err).__name__}: {err}"
            self.hdf5_failed = True
        # rank 0's own writes (the XDMF index, the CSVs, the checkpoint's rename) keep their
        # error until here, so that no rank leaves the collective calls early
        f = self.records.file
        deferred = next((w.deferred for w in self.all if w.deferred), None) or (f._deferred if f is not None else None)
        failure = failure or (f"{type(deferred).__name__}: {deferred}" if deferred else None)
        for w in due:
            w.schedule.done(sim.clock)
        if sim.grid.max(1.0 if failure else 0.0):
            self.failed(sim, failure)

    def failed(self, sim, failure) -> None:
        """Every rank: the error (of the first rank that had one) printed once, the leftover
        ``.tmp`` files removed, the output file closed if it still can be; OutputFailed."""
        comm, clock = sim.grid.comm, sim.clock
        failures = [f for f in gathered(comm, failure) if f]
        hdf5_failed = bool(sim.grid.max(1.0 if self.hdf5_failed else 0.0))
        f, self.records.file = self.records.file, None
        kept = f.records[-1][0] if f is not None and f.records else None
        if f is not None and hdf5_failed:
            abandon(f.f)   # HDF5 failed: closing would crash it; the records were flushed
        elif f is not None:
            try:
                f.close()
            except (OSError, RuntimeError):
                abandon(f.f)
        if sim.rank0 and sim.output_dir:
            for tmp in glob.glob(os.path.join(sim.output_dir, "*.tmp")):
                with contextlib.suppress(OSError):
                    os.remove(tmp)
        ck = self.checkpoints.checkpointer.last
        free = ""
        if sim.rank0:
            with contextlib.suppress(OSError):
                free = f", {shutil.disk_usage(sim.output_dir or '.').free} bytes free on its disk"
        free = from_root(comm, free)
        msg = (f"stopped at t = {clock.t:.6g} s, step {clock.step}: writing the output in "
               f"{sim.output_dir or '.'} failed ({failures[0]}{free}); "
               + (f"the records up to step {kept} are readable" if kept is not None else "no record was written")
               + (f"; the last checkpoint is {ck[0]} (step {ck[1]}): free some space and restart with "
                  f"--restart {ck[0]}" if ck else "; no checkpoint was written"))
        for w in self.all:
            w.deferred = None
        sim.say("\n" + msg)
        raise OutputFailed(msg)

    def stopped(self, sim, err) -> None:
        """A stage stopped the run (``err``, a SimulationStopped): why and when, the last record,
        the output closed."""
        sim.say(f"\nstopped at t = {sim.clock.t:.6g} s, step {sim.clock.step}: {err}")
        self.write_files(sim, [self.records, self.sensor_files], close=True)

    def interrupted(self, sim, signum: int) -> None:
        """Every rank at the same step: the last record, a checkpoint, the output closed."""
        name = signal.Signals(signum).name
        self.write_files(sim, [self.records, self.sensor_files] + ([self.checkpoints] if sim.output_dir else []),
                         close=True)
        path = self.checkpoints.checkpointer.path if sim.output_dir else None
        where = f"; restart with --restart {path}" if path else ""
        msg = f"stopped by {name} at t = {sim.clock.t:.6g} s, step {sim.clock.step}: last record written{where}"
        sim.say("\n" + msg)
        raise SimulationInterrupted(signum, msg)


def sensor_table(sensors, series, name: str):
    """The samples of sensor ``name`` as ``{column: numpy array}`` (t and step first)."""
    import numpy as np
    sensor = next(s for s in sensors if s.name == name)
    rows = np.array(series[name], dtype=float).reshape(-1, 2 + len(sensor.columns))
    return {c: rows[:, k] for k, c in enumerate(("t", "step") + tuple(sensor.columns))}
