"""The progress line's rate and time left: from the recent past of the run, not its average.

A run's first step compiles the numba kernels and sets up the solvers (seconds, against
milliseconds for a step), and a scene's step cost changes as it goes (an impact shortens the
time step, bodies break, the water splashes).  The average since the start is wrong both
ways: right after the first step it divides the end time by a step that cost a compilation
(an ETA of hours), and after a slow-down it still counts the fast early steps (it
underestimates by minutes).  :class:`RecentRate` measures the simulated time per wall second
over a window of the last ``window`` wall seconds (at least ``min_steps`` steps), leaving out
the first ``skip`` steps, and says nothing (``None``, printed ``ETA --``) until it has
``min_steps`` steps to go on.

Within a stretch of constant cost the window's rate is exact; after a change of cost it is a
mix of the old and the new rate, and holds only the new one once the change is one window
(plus one step) old (``tests/io/test_progress.py`` derives the bound in between).  It cannot
foresee a slow-down: no estimate from the past can.
"""
from __future__ import annotations

from collections import deque
from typing import Optional


class RecentRate:
    """Rate of simulated time (and steps) per wall second over the recent past.

    ``add(wall, t, step)`` after every step (wall in seconds of any clock, t the simulated time
    in seconds); ``rate()`` is simulated seconds per wall second over the window,
    ``steps_per_second()`` the steps', ``eta(t_left)`` the wall seconds ``t_left`` of simulated
    time take at that rate; each is None until the window holds ``min_steps`` steps."""

    def __init__(self, window: float = 20.0, min_steps: int = 5, skip: int = 1):
        if not window > 0:
            raise ValueError(f"RecentRate: window must be > 0 s, got {window}")
        if int(min_steps) < 1 or int(skip) < 0:
            raise ValueError(f"RecentRate: min_steps must be >= 1 and skip >= 0, got {min_steps}, {skip}")
        self.window, self.min_steps, self.skip = float(window), int(min_steps), int(skip)
        self._seen = 0
        self._samples = deque()   # (wall, t, step), oldest first; the first is the window's start

    def add(self, wall: float, t: float, step: int) -> None:
        self._seen += 1
        if self._seen <= self.skip:
            if self._seen == self.skip:          # the end of the last skipped step: the start
                self._samples.append((float(wall), float(t), int(step)))
            return
        s = self._samples
        s.append((float(wall), float(t), int(step)))
        # drop the oldest start while the next one still spans the window and min_steps steps
        while len(s) > self.min_steps + 1 and wall - s[1][0] >= self.window:
            s.popleft()

    def _span(self):
        s = self._samples
        if len(s) < self.min_steps + 1:
            return None
        (w0, t0, n0), (w1, t1, n1) = s[0], s[-1]
        return (w1 - w0, t1 - t0, n1 - n0) if w1 > w0 and t1 > t0 else None

    def rate(self) -> Optional[float]:
        span = self._span()
        return span[1] / span[0] if span else None

    def steps_per_second(self) -> Optional[float]:
        span = self._span()
        return span[2] / span[0] if span else None

    def eta(self, t_left: float) -> Optional[float]:
        if t_left <= 0:
            return 0.0
        r = self.rate()
        return t_left / r if r else None
