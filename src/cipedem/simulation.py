"""The driver: time loop, output, checkpoints, the progress line and clean stops.

A :class:`Simulation` runs a list of *stages* on one grid.  A stage is any object with

``advance(dt)``               advance its state by dt (a stage that needs the time keeps it)
``dt_limit() -> float``       (optional) its largest stable Δt, already reduced over ranks
``restarted(t)``              (optional) told the time after a restart from a checkpoint
``output() -> (fields, particles, names)``  (optional) what the output file gets
``state() -> (fields, particles)``          (optional) complete state for checkpoints
``diagnostics() -> dict``     (optional) numbers for the log
``check()``                   (optional) raise :class:`SimulationStopped` when the run went wrong
``describe() -> str``         (optional) one line for the log: what the stage runs

The stages run in the order given; a coupled scene puts its own :meth:`step` (Fig. 3 of the
paper) in a subclass.  A run that stops on :class:`SimulationStopped` writes one last
output record and closes the file before the error propagates, so the output so far stays
readable; the message says why it stopped.
"""
from __future__ import annotations

import math
import os
import sys
import time as _time
from typing import Optional, Sequence

from .errors import SimulationStopped
from .io import Writer, write_checkpoint


class Simulation:
    """Time loop over ``stages`` from ``t_start`` to ``end_time`` (s).

    ``dt`` fixes the time step (checked against the stages' limits); by default Δt is the
    smallest stage limit times ``dt_safety``, capped so output times are hit exactly.
    ``output`` is the HDF5 path (``None``: no output); ``output_interval`` in s.
    ``checkpoint`` is a path written at the end (and every ``checkpoint_interval`` s).
    """

    def __init__(self, grid, stages: Sequence, end_time: float, output: Optional[str] = None,
                 output_interval: Optional[float] = None, dt: Optional[float] = None,
                 checkpoint: Optional[str] = None, checkpoint_interval: Optional[float] = None,
                 log_every: int = 0, progress: bool = True, t_start: float = 0.0, step: int = 0,
                 vectors=None, max_steps: int = 10 ** 9, stream=None):
        if not end_time > t_start:
            raise ValueError(f"end_time must be > t_start = {t_start}, got {end_time}")
        if output_interval is not None and not output_interval > 0:
            raise ValueError(f"output_interval must be > 0, got {output_interval}")
        if dt is not None and not dt > 0:
            raise ValueError(f"dt must be > 0, got {dt}")
        self.grid, self.stages = grid, list(stages)
        self.t, self.step_count, self.end_time = float(t_start), int(step), float(end_time)
        self.dt_fixed = dt
        self.output_interval = output_interval
        self.checkpoint, self.checkpoint_interval = checkpoint, checkpoint_interval
        self.log_every, self.progress, self.max_steps = int(log_every), bool(progress), int(max_steps)
        self.rank0 = grid.comm.rank == 0
        self.stream = stream or sys.stderr
        # On a terminal the progress line rewrites itself; in a log file it is a line
        # every 10 s instead.
        self._tty = bool(getattr(self.stream, "isatty", lambda: False)())
        self._progress_every = 2.0 if self._tty else 10.0
        self.writer = Writer(output, grid, vectors=vectors) if output else None
        self._next_out = self.t
        self._next_ck = self.t + checkpoint_interval if checkpoint_interval else math.inf
        self._t_loop = self._t_sim_loop = self._step_loop = None  # wall clock, time, step at the loop start
        if dt is not None:
            limit = self._dt_limit()
            if dt > limit:
                raise ValueError(f"dt = {dt:.4g} s is above the stability limit {limit:.4g} s of the stages")

    # --------------------------------------------------------------- logging
    def say(self, msg: str) -> None:
        """Print a line on rank 0 (driver output, never physics)."""
        if self.rank0:
            if self._tty:
                msg = "\r\033[K" + msg  # over the progress line
            print(msg, file=self.stream, flush=True)

    def describe(self) -> str:
        lines = [self.grid.describe()]
        for s in self.stages:
            lines.append("  stage " + (s.describe() if hasattr(s, "describe") else type(s).__name__))
        return "\n".join(lines)

    # ------------------------------------------------------------ time loop
    def _dt_limit(self) -> float:
        lims = [s.dt_limit() for s in self.stages if hasattr(s, "dt_limit")]
        return min(lims) if lims else math.inf

    def next_dt(self) -> float:
        limit = self._dt_limit()
        dt = self.dt_fixed if self.dt_fixed is not None else limit
        if self.dt_fixed is not None and dt > limit * (1 + 1e-12):
            raise SimulationStopped(f"dt = {dt:.4g} s exceeds the current stability limit {limit:.4g} s at t = {self.t:.6g} s")
        if not math.isfinite(dt):
            raise ValueError("no stage limits the time step: give dt")
        # land exactly on output times and the end time
        target = min(self.end_time, self._next_out if self._next_out > self.t else math.inf)
        if self.t + dt >= target - 1e-12 * max(1.0, abs(target)):
            dt = target - self.t
        elif self.t + 2 * dt > target:
            dt = 0.5 * (target - self.t)  # two even steps instead of a sliver
        return dt

    def step(self, dt: float) -> None:
        """One step: every stage in order."""
        for s in self.stages:
            s.advance(dt)

    def run(self) -> "Simulation":
        self.say(self.describe())
        self._t_loop, self._t_sim_loop, self._step_loop = _time.perf_counter(), self.t, self.step_count
        last_print = 0.0
        try:
            self._maybe_output(force=self.t == self._next_out)
            while self.t < self.end_time - 1e-12 * max(1.0, self.end_time) and self.step_count < self.max_steps:
                dt = self.next_dt()
                self.step(dt)
                self.t += dt
                self.step_count += 1
                for s in self.stages:
                    if hasattr(s, "check"):
                        s.check()
                self._maybe_output()
                if self.t >= self._next_ck:
                    self.write_checkpoint()
                    self._next_ck += self.checkpoint_interval
                if self.log_every and self.step_count % self.log_every == 0:
                    self.say(self._diag_line(dt))
                now = _time.perf_counter()
                if self.progress and self.rank0 and now - last_print > self._progress_every:
                    last_print = now
                    self._progress(dt, now)
        except SimulationStopped as err:
            self.say(f"\nstopped at t = {self.t:.6g} s, step {self.step_count}: {err}")
            try:
                self._maybe_output(force=True)
            finally:
                self.close()
            raise
        if self.progress and self.rank0:
            self._progress(dt if self.step_count else 0.0, _time.perf_counter(), end="\n")
        self.say(f"{self.step_count - self._step_loop} steps in {_time.perf_counter() - self._t_loop:.2f} s of wall time")
        if self.writer is not None and self.output_interval is not None and \
                (not self.writer.records or self.writer.records[-1][0] != self.step_count):
            self._maybe_output(force=True)  # the end state is always in the output
        if self.checkpoint:
            self.write_checkpoint()
        self.close()
        return self

    def _progress(self, dt, now, end=None):
        end = end or ("\r" if self._tty else "\n")
        el = now - self._t_loop
        rate = (self.step_count - self._step_loop) / el if el > 0 else 0.0
        # ETA from the part run in this loop (a restart starts at its checkpoint's time)
        done, left = self.t - self._t_sim_loop, self.end_time - self.t
        eta = el * left / done if done > 0 else math.inf
        print(f"t = {self.t:.5g}/{self.end_time:.5g} s  dt = {dt:.3e} s  step {self.step_count}  "
              f"{rate:.1f} steps/s  ETA {eta:.0f} s   ", end=end, file=self.stream, flush=True)

    def _diag_line(self, dt) -> str:
        parts = [f"step {self.step_count}", f"t={self.t:.6g}", f"dt={dt:.3e}"]
        for s in self.stages:
            if hasattr(s, "diagnostics"):
                for k, v in s.diagnostics().items():
                    parts.append(f"{k}={v:.6g}" if isinstance(v, float) else f"{k}={v}")
        return "  ".join(parts)

    # --------------------------------------------------------------- output
    def _collect(self, method):
        fields, particles, names = {}, None, None
        for s in self.stages:
            if hasattr(s, method):
                got = getattr(s, method)()
                f, p = got[0], got[1]
                fields.update(f or {})
                if p is not None:
                    particles = p
                    names = got[2] if len(got) > 2 else None
        return fields, particles, names

    def _maybe_output(self, force=False):
        if self.writer is None or self.output_interval is None:
            return
        if force or self.t >= self._next_out - 1e-12 * max(1.0, abs(self._next_out)):
            fields, particles, names = self._collect("output")
            self.writer.write(self.step_count, self.t, fields, particles, names)
            while self._next_out <= self.t + 1e-12 * max(1.0, abs(self.t)):
                self._next_out += self.output_interval

    def write_checkpoint(self, path: Optional[str] = None) -> str:
        path = path or self.checkpoint
        fields, particles, _ = self._collect("state" if any(hasattr(s, "state") for s in self.stages) else "output")
        write_checkpoint(path, self.grid, fields, particles, self.t, self.step_count)
        return path

    def restart(self, path: str) -> "Simulation":
        """Restore the stages' state, the time and the step counter from a checkpoint."""
        from .io import read_checkpoint
        fields, particles, _ = self._collect("state" if any(hasattr(s, "state") for s in self.stages) else "output")
        self.t, self.step_count = read_checkpoint(path, self.grid, fields, particles)
        self._next_out = self.t
        if self.output_interval:
            # the record at the restart time was written by the first run
            self._next_out = self.t + self.output_interval
        if self.checkpoint_interval:
            self._next_ck = self.t + self.checkpoint_interval
        for s in self.stages:
            if hasattr(s, "restarted"):
                s.restarted(self.t)
        return self

    def close(self):
        if self.writer is not None:
            self.writer.close()
            self.writer = None
