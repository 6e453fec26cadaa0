"""The run's log: lines on rank 0 (driver output, never physics), the description of a scene,
the diagnostics line and the summary at the end."""
from __future__ import annotations

import sys
from typing import Optional

from ..stage import NO_FLUID, NO_SOLID, NO_SOLID_STAGE


class Log:
    """Lines to ``stream`` (default stderr) on rank 0; on a terminal each line is written over
    the progress line, which rewrites itself (``tty``)."""

    def __init__(self, rank0: bool, stream=None):
        self.rank0, self.stream = rank0, stream or sys.stderr
        self.tty = bool(getattr(self.stream, "isatty", lambda: False)())

    def say(self, msg: Optional[str]) -> None:
        """``msg`` on a line of its own (None: nothing)."""
        if self.rank0 and msg is not None:
            if self.tty:
                msg = "\r\033[K" + msg  # over the progress line
            print(msg, file=self.stream, flush=True)


def describe(sim) -> str:
    """The grid, the memory estimate, one line a stage and the parts a scene leaves out."""
    from ..memory import describe as memory
    g = sim.grid
    lines = [g.describe() + "; " + memory((g.nx, g.ny), sim.fluid is not NO_FLUID, g.ranks)]
    for s in sim.stages:
        lines.append(f"  stage {s.name}: {s.describe()}")
    skipped = [label for label, s in (("fluid", sim.fluid), ("EDEM", sim.solid), ("coupling", sim.coupling))
               if s in (NO_FLUID, NO_SOLID_STAGE, NO_SOLID)]
    if skipped:
        lines.append("  not run (absent from the scene): " + ", ".join(skipped))
    return "\n".join(lines)


def diagnostics(sim) -> dict:
    """Driver and stage numbers of the last step (collective: every rank calls it)."""
    clock = sim.clock
    d = {"step": clock.step, "t": clock.t, "dt": clock.last_dt}
    for s in sim.stages:
        for k, v in s.diagnostics().items():
            d[k if k not in d else f"{s.name}_{k}"] = v   # a key two stages use gets the second's name
    return d


def diagnostics_line(sim) -> str:
    """``key=value`` pairs, parseable (tests compare them with a stored reference log)."""
    return "  ".join(f"{k}={v:.9g}" if isinstance(v, float) else f"{k}={v}" for k, v in diagnostics(sim).items())


def summary(sim, wall: float, steps: int) -> str:
    """Steps, wall time and its share by part of the step; the steps shortened."""
    total = sum(sim.timers.values()) or 1.0
    parts = ", ".join(f"{k} {100 * v / total:.0f} %" for k, v in sim.timers.items() if v > 5e-3 * total)
    line = f"{steps} steps in {wall:.2f} s of wall time ({parts})"
    if sim.shortened:
        line += f"; {sim.shortened} steps shortened to land on output, sensor or end times"
    return line


def unused_options_warning() -> Optional[str]:
    """A warning naming the PETSc options under the project's prefixes that nothing used (a
    typo, or a solver this scene does not build: :mod:`cipedem.options`), or None."""
    from ..options import unused
    left = unused()
    if not left:
        return None
    return (f"warning: PETSc option(s) {' '.join(left)} given but not used by this run "
            f"(misspelt, or for a solver this scene does not build)")
