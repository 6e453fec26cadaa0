"""Checkpoints of a run: every stage's complete state, the clock, the sensors' samples and the
run's identity in one HDF5 file; their validation and identity check when a run resumes.

A checkpoint is written beside its target and renamed, so a kill mid-write keeps the old one.
Its entries: the stages' fields and particles (:func:`~cipedem.io.hdf5.write_checkpoint`), the
attributes ``checkpoint_format`` (:data:`FORMAT`), ``time`` and ``step``, ``STAGE/KEY`` for
each stage's scalars, ``clock/KEY`` for the clock's (:meth:`~cipedem.clock.Clock.scalars`),
``driver/KEY`` for the driver's (the steps shortened, the schedule's origin, the scene's name,
run id, parameters and PETSc options), and ``/sensors/NAME`` for the samples so far (rows of t,
step and the values).
"""
from __future__ import annotations

import json
import os
import uuid
from typing import Dict, Optional

import h5py
import numpy as np

from ..parallel.collectives import barrier, from_root
from ..stage import State
from .hdf5 import output_problem, read_checkpoint, write_checkpoint

#: the checkpoint's format, in its attribute ``checkpoint_format`` (a file without one is of
#: format 1).  Format 2 holds the clock's last EDEM sub-step, ``clock/last_substep``: the first
#: sub-step after a restart divides the particles' last increments by it in the dashpots
#: (eqs. 14, 17), so a format-1 file would restart them with Δt_d, not bit for bit.  A file of
#: another format is refused, saying what it lacks or that it is newer.
FORMAT = 2

#: the parameters a resumed run may change: the end, the output and checkpoint schedule, the
#: log, and how the run is laid out and launched.  Any other parameter defines the physics or
#: the grid (a resume with another value would mix two runs in one file): it is refused,
#: naming it.  What changed is recorded in the output file's ``resumed`` attribute (PETSc
#: solver options too).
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


def checkpoint_problem(path, name, grid, fields) -> Optional[str]:
    """Why ``path`` cannot restart this run (None if it can): missing, not HDF5 or truncated,
    not a cipedem checkpoint, of another format (:data:`FORMAT`), another scene's, another
    grid's, a field missing or not finite, a particle outside the domain or with a position or
    velocity not finite.
    Every rank reads the file on its own (restarts are rare; a NaN would otherwise surface as
    "no stage limits the time step")."""
    if not os.path.isfile(path):
        return "no such file"
    try:
        f = h5py.File(path, "r", driver=None)
    except OSError as e:
        return f"not a readable HDF5 file (truncated or corrupt: {e})"
    with f:
        if not ("time" in f.attrs and "step" in f.attrs and "fields" in f):
            return "not a cipedem checkpoint (no time, step or fields)"
        version = int(f.attrs.get("checkpoint_format", 1))
        if version < FORMAT:
            return (f"a checkpoint of format {version}, with no clock/last_substep (the last EDEM sub-step's "
                    f"length, which the dashpots of the first sub-step need): it cannot restart bit for bit; "
                    f"start the run again")
        if version > FORMAT:
            return f"a checkpoint of format {version}, newer than this cipedem reads ({FORMAT}): use a newer cipedem"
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


def new_run_id(grid) -> str:
    """A new run's identity, rank 0's on every rank: its output file and checkpoints carry it,
    so that a resume appends only to its own run's file."""
    return from_root(grid.comm, uuid.uuid4().hex if grid.rank0 else None)


def _flatten(states: Dict[str, State]):
    """The stages' states as one checkpoint's entries: ``STAGE/KEY`` fields and scalars."""
    fields, particles, scalars = {}, None, {}
    for name, st in states.items():
        for k, f in st.fields.items():
            fields[f"{name}/{k}"] = f
        if st.particles is not None:
            particles = st.particles
        for k, v in st.scalars.items():
            scalars[f"{name}/{k}"] = v
    return fields, particles, scalars


class Checkpointer:
    """Writes and reads the checkpoints of the run ``name`` on ``grid`` (``NAME_checkpoint.h5``
    in ``output_dir``, or the working folder); ``parameters``: the scene's, which a resume
    compares.  ``last``: (path, step) of the last checkpoint written whole."""

    def __init__(self, grid, name: str, output_dir: Optional[str], parameters: dict):
        self.grid, self.name, self.output_dir, self.parameters = grid, name, output_dir, parameters
        self.last = None

    @property
    def path(self) -> str:
        return os.path.join(self.output_dir or ".", f"{self.name}_checkpoint.h5")

    def write(self, stages, clock, driver: dict, sensors, series, path: Optional[str] = None):
        """Write every stage's state, the clock, the ``driver`` scalars and the sensors'
        samples to ``path`` (default :attr:`path`), collectively.  Returns (path, the OSError of
        rank 0's own writes or None): the caller raises it on every rank at once."""
        path = path or self.path
        fields, particles, scalars = _flatten({s.name: s.state() for s in stages})
        scalars["checkpoint_format"] = FORMAT
        scalars.update({f"clock/{k}": v for k, v in clock.scalars().items()})
        scalars.update({f"driver/{k}": v for k, v in driver.items()})
        tmp = path + ".tmp"
        write_checkpoint(tmp, self.grid, fields, particles, clock.t, clock.step, extra=scalars)
        error = None
        if self.grid.rank0:
            try:
                self._write_series(tmp, sensors, series)
                os.replace(tmp, path)
            except OSError as err:
                error = err
        barrier(self.grid.comm)
        if error is None:
            self.last = (path, clock.step)
        return path, error

    @staticmethod
    def _write_series(path: str, sensors, series) -> None:
        """The sensors' samples so far (``/sensors/NAME``), so that a restarted run's gauges,
        and the results a case derives from them, cover the whole run.  Rank 0 appends them
        (every rank holds the same)."""
        if not sensors:
            return
        with h5py.File(path, "a", driver=None) as f:
            grp = f.create_group("sensors")
            for s in sensors:
                cols = ("t", "step") + tuple(s.columns)
                ds = grp.create_dataset(s.name, data=np.array(series[s.name], dtype=float).reshape(-1, len(cols)))
                ds.attrs["columns"] = list(cols)

    def read(self, path: str, stages, clock, end_time: float, petsc_now: dict):
        """Restore every stage's state and the clock from ``path``, after checking that it can
        restart this run (:func:`checkpoint_problem`, :meth:`identity`) and ends before
        ``end_time``.  Returns (the driver's scalars, ``driver/`` taken off; the checkpoint's
        run id; what the resume changed)."""
        states = {s.name: s.state() for s in stages}
        fields, particles, _ = _flatten(states)
        problem = checkpoint_problem(path, self.name, self.grid, fields)
        if problem:
            raise ValueError(f"--restart {path}: {problem}")
        run_id, resumed = self.identity(path, petsc_now)
        t, step, scalars = read_checkpoint(path, self.grid, fields, particles, with_attrs=True)
        clock.restore(t, step, _under(scalars, "clock"))
        if clock.reached(end_time):
            raise ValueError(f"--end-time {end_time:g}: the --restart checkpoint {path} is at t = {clock.t:.6g} s "
                             f"already; give a later end time")
        for s in stages:
            s.restore(_under(scalars, s.name))
        return _under(scalars, "driver"), run_id, resumed

    @staticmethod
    def read_series(path: str, sensors) -> Optional[dict]:
        """The sensors' samples from a checkpoint (every rank reads them); None if it has none."""
        with h5py.File(path, "r", driver=None) as f:
            if "sensors" not in f:
                return None
            grp, series = f["sensors"], {}
            for s in sensors:
                if s.name not in grp:
                    raise ValueError(f"checkpoint {path} has no samples of the sensor {s.name!r}")
                series[s.name] = [tuple(row) for row in grp[s.name][...]]
        return series

    def identity(self, path: str, petsc_now: dict):
        """A resume continues its own run or refuses: the checkpoint's parameters that define
        the physics and the grid must be this run's (each differing one named); the output file
        it would append to must be of the checkpoint's run (its run id).  Returns (the
        checkpoint's run id or None, what may change and did: the end time, intervals, log,
        PETSc options), which goes into the output's ``resumed`` attribute."""
        with h5py.File(path, "r", driver=None) as f:
            attrs = dict(f.attrs)
        resumed = {}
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
                resumed["changed"] = changed
        petsc_then = json.loads(attrs["driver/petsc"]) if "driver/petsc" in attrs else {}
        if petsc_then != petsc_now:
            resumed["petsc"] = {"checkpoint": petsc_then, "now": petsc_now}
        if self.output_dir:
            out = os.path.join(self.output_dir, f"{self.name}.h5")
            problem, _ = output_problem(out, self.name, self.grid, run_id)
            if problem:
                raise ValueError(f"--restart {path}: the resumed run would append to {out}, but {problem}; "
                                 f"give the checkpoint's own output folder, or another --output")
        return run_id, resumed


def _under(scalars: dict, prefix: str) -> dict:
    """The entries ``PREFIX/KEY`` of a checkpoint's scalars as ``{KEY: value}``."""
    n = len(prefix) + 1
    return {k[n:]: v for k, v in scalars.items() if k.startswith(prefix + "/")}

