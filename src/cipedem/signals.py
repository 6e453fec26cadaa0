"""SIGTERM and SIGINT during the time loop: a flag that the driver reads after each step."""
from __future__ import annotations

import signal


class Signals:
    """While the loop runs, SIGTERM and SIGINT only set ``received``; the loop reads it after
    each step on every rank at once (a max over the ranks: a signal to one rank stops them all
    at the same step), then writes the last record and a checkpoint and stops."""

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
