"""What every case script shares: the command line, the driver's settings, the end report.

A case script is a short file with fixed sections (parameters, grid, materials and bodies,
solver, output, run; STYLE.md §7).  :func:`options` parses the common run controls; every
argument it does not know that starts with one dash (``-pressure_ksp_type gmres``,
``-log_view`` ...) is left for PETSc, which read the whole command line when :mod:`cipedem`
was imported.  :func:`simulation` builds the driver from them and :func:`run` runs it
(restart, clean stop with a non-zero exit status).  :func:`report` prints the measured
results and writes them to ``OUTPUT/NAME_results.json`` for scripts and tests.

    mpiexec -n 2 python cases/NAME.py --cells 80 --end-time 0.4 -pressure_ksp_rtol 1e-10
"""
from __future__ import annotations

import argparse
import json
import math
import os
import sys

import numpy as np

SHARED = ("cells", "end_time", "output_interval", "output", "dt", "checkpoint", "checkpoint_interval",
          "restart", "log_every", "max_steps", "quiet", "animate", "frames")

#: exit status of a run stopped by one of its limits (NaN, runaway, volume, solver)
EXIT_STOPPED = 3

#: the most output records (or checkpoints) a run may write; more is refused before any work
#: (unbounded, ``--output-interval 1e-9`` writes 1,920 records, 83 MB, in a minute)
MAX_RECORDS = 10_000
#: an output or checkpoint interval may shorten Δt below the stages' own limit by at most this
DT_SHORTENING = 100.0


def options(doc: str, argv=None, extra=None, use=SHARED, **defaults) -> argparse.Namespace:
    """Parse the shared options; ``defaults`` give the scene's own values (cells, end_time, ...).

    ``use`` names the shared options the scene honours (the others are not offered, so no
    option is silently ignored); ``coupled=True`` (a default) offers ``--exchange``, the
    coupling's exchange law (default ``exchange``, else ``"slip"``); ``extra(parser)`` may
    add the scene's own options (its variants: STYLE.md §7).  ``min_cells`` (a default) is the coarsest grid on which the scene
    still has its geometry (e.g. two cells across the dam-break column).  Values that make
    no sense (too few cells, an end time or interval ≤ 0 or not finite) stop here with the
    option's name, before any work is done."""
    for u in use:
        if u not in SHARED:
            raise ValueError(f"use: unknown shared option {u!r}; known: {SHARED}")
    p = _Parser(description=(doc or "").strip().splitlines()[0] if doc else None,
                epilog="Unknown options starting with a single '-' go to PETSc.", allow_abbrev=False)
    name = defaults.get("name", "case")
    if "cells" in use:
        p.add_argument("--cells", type=int, default=defaults.get("cells", 64),
                       help="cells along the reference direction (the scene sets the aspect)")
    if "end_time" in use:
        p.add_argument("--end-time", type=float, default=defaults.get("end_time", 1.0), help="end time (s)")
    if "output_interval" in use:
        p.add_argument("--output-interval", type=float, default=defaults.get("output_interval", 0.1),
                       help="time between output records (s)")
    if "output" in use:
        p.add_argument("--output", default=defaults.get("output", os.path.join("out", name)),
                       help="output directory (HDF5 + XDMF, sensors CSV, frames); a new run refuses a folder "
                            "that holds another run's files")
        p.add_argument("--overwrite", nargs="?", const="delete", default=None, choices=("delete", "move"),
                       help="replace another run's files in --output: delete them (the default), or move them "
                            "into OUTPUT/previous-STAMP/")
    if "dt" in use:
        p.add_argument("--dt", type=float, default=defaults.get("dt"), help="fixed time step (s); default adaptive")
    if "checkpoint" in use:
        p.add_argument("--checkpoint", action="store_true", help="write a checkpoint at the end")
    if "checkpoint_interval" in use:
        p.add_argument("--checkpoint-interval", type=float, default=None,
                       help="write a checkpoint every that many seconds of simulated time")
    if "restart" in use:
        p.add_argument("--restart", default=None, help="restart from this checkpoint file")
    if "log_every" in use:
        p.add_argument("--log-every", type=int, default=defaults.get("log_every", 0),
                       help="print a diagnostics line every N steps (0: progress line only)")
    if "max_steps" in use:
        p.add_argument("--max-steps", type=int, default=None, help="stop after this many steps")
    if "quiet" in use:
        p.add_argument("--quiet", action="store_true", help="no progress line")
    if "animate" in use:
        p.add_argument("--animate", action="store_true", help="also write an animation (GIF) of the records")
    if "frames" in use:
        p.add_argument("--no-frames", dest="frames", action="store_false",
                       help="do not render the PNG frames at the end (the HDF5 records hold every field; "
                            "`cipedem plot` renders them later)")
    if defaults.get("coupled"):
        from .exchange import EXCHANGES
        p.add_argument("--exchange", choices=tuple(EXCHANGES), default=defaults.get("exchange", "slip"),
                       help="the fluid-solid exchange law (cipedem.exchange; docs/method.md): direct forcing, the "
                            "paper's drag (C_D = 1), or free slip along the bodies' outlines")
    p.add_argument("--watchdog", type=float, default=None, metavar="SECONDS",
                   help="on 2+ ranks, end the run when no step ends for this long (another rank stopped or "
                        "gone; default 300 s or 20 x the longest step; 0: never)")
    if extra is not None:
        extra(p)
    args, rest = p.parse_known_args(sys.argv[1:] if argv is None else argv)
    for key in SHARED:  # the ones not offered keep the scene's default (or None)
        if not hasattr(args, key):
            setattr(args, key, defaults.get(key, False if key in ("checkpoint", "quiet", "animate") else
                                            True if key == "frames" else None))
    bad = [a for a in rest if a.startswith("--")]
    if bad:   # no abbreviations (allow_abbrev=False): --cell is refused, not taken as --cells
        from .suggest import closest
        known = [s for a in p._actions for s in a.option_strings if s.startswith("--")]
        named = [b + (f" (did you mean {closest(b, known)}?)" if closest(b, known) else "") for b in bad]
        p.error(f"unknown option{'s' if len(bad) > 1 else ''} {', '.join(named)}; PETSc options take a single dash")
    min_cells = int(defaults.get("min_cells", 1))
    if "cells" in use and args.cells < min_cells:
        p.error(f"--cells {args.cells}: this scene needs at least {min_cells} cells")
    for key, flag in (("end_time", "--end-time"), ("output_interval", "--output-interval"), ("dt", "--dt"),
                      ("checkpoint_interval", "--checkpoint-interval")):
        value = getattr(args, key) if key in use else None
        if value is not None and not (value > 0 and math.isfinite(value)):
            p.error(f"{flag} {value}: must be a finite number > 0")
    if "log_every" in use and args.log_every is not None and args.log_every < 0:
        p.error(f"--log-every {args.log_every}: must be >= 0")
    if "max_steps" in use and args.max_steps is not None and args.max_steps < 1:
        # 0 steps would run nothing, and the case's report would read samples never taken
        p.error(f"--max-steps {args.max_steps}: must be >= 1")
    if args.watchdog is not None and not (args.watchdog >= 0 and math.isfinite(args.watchdog)):
        p.error(f"--watchdog {args.watchdog}: must be a finite number >= 0")
    if "output" in use and args.output == "":
        p.error("--output '': give a directory")
    if getattr(args, "overwrite", None) and getattr(args, "restart", None):
        p.error("--overwrite with --restart: a resume appends to its own run's files; give one or the other")
    if "restart" in use and args.restart is not None and not os.path.isfile(args.restart):
        p.error(f"--restart {args.restart}: no such file")
    if "output" in use and args.output:
        problem = _unwritable(args.output)
        if problem:
            p.error(f"--output {args.output}: {problem}")
    # a scene with variants names its run by them (``variant_name(args)``, e.g. concave_body_a):
    # its default folder is then out/NAME, settled here, before the folder is claimed
    variant_name = defaults.get("variant_name")
    args.name = variant_name(args) if variant_name else name
    if "output" in use and variant_name and args.output == os.path.join("out", name):
        args.output = os.path.join("out", args.name)
    if "output" in use and args.output:
        _claim(p, args)
    return args


#: the output folders this process holds the lock of: (folder, lock, made)
_CLAIMED = []


def _claim(p, args) -> None:
    """Make ``--output`` this run's (:mod:`cipedem.io.folder`): take its lock (a
    live run's lock refuses, a stale one is named and taken over), and for a new run (not a
    ``--restart``) refuse a folder that holds another run's files, naming them, unless
    ``--overwrite`` (delete or move them).  Rank 0 decides, every rank exits alike; the lock
    is removed when the process exits.  A ``--restart`` is checked against the folder's
    ``.h5`` when the checkpoint is read (:meth:`cipedem.simulation.Simulation.restart`)."""
    import atexit
    from .io import folder as fo
    from .parallel.abort import world_bcast, world_rank
    where = os.path.abspath(args.output)
    outcome = None
    if world_rank() == 0:
        notes, problem = [], None
        made = not os.path.exists(where)
        try:
            os.makedirs(where, exist_ok=True)
            problem, note, mine = fo.acquire(where, args.name)
            notes += [note] if note else []
            if problem is None and not getattr(args, "restart", None):
                names = fo.run_files(where)
                if names and not args.overwrite:
                    problem = (f"holds another run's files ({fo.listing(names)}); give another folder, or "
                               f"--overwrite to delete them (--overwrite move: into OUTPUT/previous-STAMP/)")
                elif names:
                    notes.append(fo.clear(where, names, args.overwrite))
            if problem is None:
                atexit.register(fo.release, where, mine, made)
                _CLAIMED.append((where, mine, made))
            else:
                fo.release(where, mine, made)
        except OSError as e:
            problem = f"cannot be prepared ({e})"
        outcome = (problem, notes)
    problem, notes = world_bcast(outcome)
    if problem:
        p.error(f"--output {args.output}: {problem}")
    if world_rank() == 0:
        for n in notes:
            sys.stderr.write(f"{p.prog}: note: --output {args.output}: {n}\n")


class _Parser(argparse.ArgumentParser):
    """An argument parser whose errors (bad input, refused before any work) are one line,
    printed by rank 0 only (the usage text would bury the message: ``--help`` has it); every
    rank exits with status 2."""

    def error(self, message):
        from .parallel.abort import world_rank
        if world_rank() == 0:
            sys.stderr.write(f"{self.prog}: error: {message}\n")
        sys.exit(2)


def _unwritable(path):
    """Why the output folder ``path`` cannot be written (None if it can), found without
    creating it: its nearest existing ancestor must be a folder in which a folder can be made
    (tried with a temporary one, removed at once: /proc and read-only mounts refuse it)."""
    import tempfile
    target = os.path.abspath(path)
    if os.path.exists(target) and not os.path.isdir(target):
        return "exists and is not a folder"
    parent = target
    while not os.path.exists(parent):
        parent = os.path.dirname(parent)
    if not os.path.isdir(parent):
        return f"{parent} is a file, not a folder"
    try:
        os.rmdir(tempfile.mkdtemp(prefix=".cipedem-probe-", dir=parent))
    except OSError as e:
        return f"cannot create a folder in {parent} ({e.strerror})"
    return None


def simulation(grid, args, name=None, vectors=None, **kw):
    """The driver for a case: its stages (``fluid=``, ``solid=``, ``coupling=``, ``passive=``,
    ``sensors=`` ...) with the run controls and the output (:class:`~cipedem.io.writers.Output`)
    from the parsed ``args``; ``vectors``: the records' vector fields (default the velocity)."""
    from .io.writers import Output
    from .simulation import Simulation
    params = {k: v for k, v in vars(args).items() if isinstance(v, (int, float, str, bool, type(None)))
              and k not in ("overwrite", "watchdog")}
    try:
        # every scene's records hold the velocity as one vector field (u, v, 0) for ParaView's
        # Glyph and Stream Tracer, coupled scenes too; a scene without u, v skips it
        output = Output(folder=args.output or None, name=name or args.name, interval=args.output_interval,
                        vectors={"velocity": ("u", "v")} if vectors is None else vectors,
                        checkpoint=bool(args.checkpoint), checkpoint_interval=args.checkpoint_interval,
                        log_every=args.log_every or 0, progress=not args.quiet)
        sim = Simulation(grid, end_time=args.end_time, dt=args.dt, output=output, max_steps=args.max_steps,
                         parameters=params, watchdog=args.watchdog, **kw)
        problem = _pointless(sim, args)
        if problem:
            raise ValueError(problem)
        return sim
    except ValueError as err:   # a run control the stages refuse (--dt above their limit): no traceback
        from .parallel.abort import world_rank
        if world_rank() == 0:
            sys.stderr.write(f"{os.path.basename(sys.argv[0])}: error: {err}\n")
        sys.exit(2)


def _pointless(sim, args):
    """Why the output or checkpoint schedule makes the run pointless (None if it does not):
    more than :data:`MAX_RECORDS` records or checkpoints to the end time, or an interval
    that would shorten Δt below the stages' own limit at the start by more than
    :data:`DT_SHORTENING` (every step landing on a record time)."""
    span = sim.end_time - sim.t
    from .clock import smallest_limit
    limit, who = smallest_limit(sim.stages, sim.clock)
    for key, flag, what in (("output_interval", "--output-interval", "records"),
                            ("checkpoint_interval", "--checkpoint-interval", "checkpoints")):
        interval = getattr(args, key, None)
        if not interval:
            continue
        n = span / interval
        if n > MAX_RECORDS:
            return (f"{flag} {interval:g}: {n:.3g} {what} to --end-time {sim.end_time:g} s, more than the "
                    f"{MAX_RECORDS} allowed; give a larger interval")
        if math.isfinite(limit) and interval * DT_SHORTENING < limit:
            effect = "every step would be cut to it" if what == "records" else "a checkpoint at every step"
            return (f"{flag} {interval:g}: below the {who} stage's own time step {limit:.3g} s by more than "
                    f"{DT_SHORTENING:g} x ({effect}); give a larger interval")
    return None


def run(sim, args):
    """Restart if asked, run, and on a stop by a limit exit with status ``EXIT_STOPPED``
    (the driver has written the last record and printed why); on SIGTERM/SIGINT (the driver
    wrote the last record and a checkpoint) with 128 + the signal's number, as a shell does."""
    from .errors import OutputFailed, SimulationInterrupted, SimulationStopped
    if args.restart:
        try:
            sim.restart(args.restart)
        except ValueError as err:   # another run's checkpoint or output, a bad file: refused, once
            sim.say(f"{os.path.basename(sys.argv[0])}: error: {err}")
            sys.exit(1)
    try:
        sim.run()
    except (SimulationStopped, OutputFailed):   # the driver printed why, once
        sys.stdout.flush()
        sys.stderr.flush()
        from .io.hdf5 import abandoned
        if abandoned():
            # a file HDF5 failed to write is open: its exit handlers would crash closing it
            # (a segfault, status 139); the lock goes, the records on disk are as flushed
            from .io import folder as fo
            for claimed in _CLAIMED:
                fo.release(*claimed)
            os._exit(EXIT_STOPPED)
        sys.exit(EXIT_STOPPED)
    except SimulationInterrupted as err:
        sys.stdout.flush()
        sys.exit(128 + err.signum)
    return sim


#: units of the results every coupled scene prints (:func:`scene_report`)
SCENE_UNITS = {"drift_max": "1", "drift_end": "1", "substeps_mean": "count", "substeps_max": "count",
               "peak_strain": "1", "particles_removed": "count", "steps": "count"}


def _unit_text(unit):
    return "(dimensionless)" if unit == "1" else unit


def report(sim, units=None, definitions=None, **results):
    """Print ``key = value unit`` lines of a run's measured results (rank 0) and write them to
    ``OUTPUT/NAME_results.json`` (with ``units`` and ``definitions`` as two more entries).

    ``units``: ``{key: unit}`` ("1" for a ratio, "count", "m", "m²" ...); ``definitions``:
    ``{key: text}``, what a yes/no word or a derived time means, with its threshold (so
    "overtopped" is defined by a volume above round-off, not by any liquid at all); printed
    after the value."""
    units, definitions = dict(units or {}), dict(definitions or {})
    clean = {k: (float(v) if hasattr(v, "__float__") and not isinstance(v, (bool, int, str)) else v)
             for k, v in results.items()}
    for k, v in clean.items():
        text = f"{v:.6g}" if isinstance(v, float) else f"{v}"
        if units.get(k):
            text += f" {_unit_text(units[k])}"
        if definitions.get(k):
            text += f"   ({definitions[k]})"
        sim.say(f"result {k} = {text}")
    if sim.output_dir and sim.rank0:
        os.makedirs(sim.output_dir, exist_ok=True)
        with open(os.path.join(sim.output_dir, f"{sim.name}_results.json"), "w") as fh:
            json.dump({**clean, "units": {k: u for k, u in units.items() if k in clean},
                       "definitions": {k: d for k, d in definitions.items() if k in clean}}, fh, indent=1)
    return clean


def scene_report(sim, monitor="monitor", units=None, definitions=None, **results):
    """:func:`report` with what every coupled scene prints: the largest liquid
    volume drift over the run, the EDEM sub-steps per fluid step (mean and largest), the peak
    pore-spring strain and the particles removed through open sides, and the stages that
    ran.  These come from a :class:`~cipedem.sensors.SceneMonitor` named ``monitor`` among
    the simulation's sensors: without one this stops with a message saying so."""
    if not any(getattr(s, "name", None) == monitor for s in sim.sensors):
        raise ValueError(f"scene_report: no sensor named {monitor!r} among the simulation's sensors; add "
                         f"SceneMonitor(fluid, edem) (cipedem.sensors) to sensors=[...], or call case.report")
    tab = sim.sensor_table(monitor)
    drift = tab["drift"]
    summary = dict(drift_max=float(drift[np.argmax(np.abs(drift))]) if len(drift) else 0.0,
                   drift_end=float(drift[-1]) if len(drift) else 0.0,
                   substeps_mean=float(tab["N_d"][1:].mean()) if len(drift) > 1 else 0.0,
                   substeps_max=int(tab["N_d"].max()) if len(drift) else 0,
                   peak_strain=float(tab["strain"].max()) if len(drift) else 0.0,
                   particles_removed=int(tab["removed"][-1]) if len(drift) else 0,
                   stages=" + ".join(s.name for s in sim.stages), steps=sim.step_count)
    summary.update(results)
    return report(sim, units={**SCENE_UNITS, **(units or {})}, definitions=definitions, **summary)


def pictures(sim, args, times, title=None, strip=None, window=None):
    """PNG frames of the run at ``times`` (the nearest records), a strip ``NAME_strip.png``
    of the moments ``strip`` (4 to 6 of the scene's described moments; default six of
    ``times``, evenly picked) and, with ``--animate``, a GIF of all records; rank 0, after the
    run (the same code as ``cipedem plot``); none with ``--no-frames``.  Moments after the
    run's end (a run stopped early) are left out.  ``window``: (x0, x1, y0, y1) [m], the part
    of the scene the pictures show (default: all of it)."""
    if not (sim.rank0 and args.output and getattr(args, "frames", True)):
        return
    from . import plot
    done = [t for t in times if t <= sim.t + 1e-9]
    plot.frames(args.output, sim.name, done, title=title, window=window)
    if strip is None:
        strip = [done[int(round(k))] for k in np.linspace(0, len(done) - 1, min(6, len(done)))] if done else []
    strip = [t for t in strip if t <= sim.t + 1e-9]
    if strip:
        plot.strip(os.path.join(args.output, f"{sim.name}.h5"), strip,
                   os.path.join(args.output, f"{sim.name}_strip.png"), title=title, window=window)
    if getattr(args, "animate", False):
        plot.animate(args.output, sim.name, title=title, window=window)
