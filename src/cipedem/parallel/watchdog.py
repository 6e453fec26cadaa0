"""A rank that hears nothing from the others ends the run instead of waiting forever
(without it, SIGSTOP to one rank of 2 left the other spinning at 100 % CPU in a collective call).

MPI has no time-out on its collective calls, and a rank stopped (SIGSTOP, a hung file system)
is not a rank that failed: :mod:`cipedem.parallel.abort` never hears of it.  So on more than
one rank every rank runs a :class:`Watchdog`: a small process of its own (this file run as a
script: the standard library only, no MPI), fed through a socket by the driver's loop after
each step (:meth:`Watchdog.beat`; every step ends in a reduction over the ranks, so a rank
that beats has heard from all the others).  A thread would not do: a rank blocked in a PETSc
collective (a Krylov solve) holds Python's lock, and no thread of it runs.

When no beat comes for ``timeout`` seconds, or for ``patience`` times the longest interval
between beats seen so far if that is longer (a big grid's step, a checkpoint), the watchdog
prints why and ends its rank (SIGKILL: the rank may be blocked in C, where no signal handler
runs); Open MPI then ends every rank of the job.  The records and checkpoints written so far
stay readable (flushed after each).  The watchdog of a rank that is itself stopped (state T)
waits: its rank is not the one waiting, and the others' watchdogs act (so the message comes
once).  It ends with its rank: end of the loop (the pipe closed) or its rank gone.
"""
from __future__ import annotations

import os
import select
import signal
import socket
import subprocess
import sys
import time

#: default time without a step after which the run is ended (s); ``--watchdog`` sets it
TIMEOUT = 300.0


class Watchdog:
    """End this rank when :meth:`beat` is not called for ``timeout`` s (or ``patience`` times
    the longest interval seen).  ``timeout`` None or <= 0: a null watchdog (one rank)."""

    def __init__(self, timeout, rank: int = 0, size: int = 1, patience: float = 20.0):
        self.timeout = float(timeout) if timeout else 0.0
        self.rank, self.size, self.patience = rank, size, float(patience)
        self._proc, self._w = None, None

    @classmethod
    def of(cls, comm, timeout=None) -> "Watchdog":
        """The run's watchdog over ``comm``: ``timeout`` s (None: :data:`TIMEOUT`; 0: never) on
        two ranks or more, a null one on one rank (no other rank to wait for)."""
        return cls((TIMEOUT if timeout is None else timeout) if comm.size > 1 else 0, rank=comm.rank, size=comm.size)

    def __enter__(self):
        if self.timeout > 0:
            # a socket, not a pipe: sent with MSG_NOSIGNAL, a write to a watchdog that is gone
            # (killed with the job's process group) fails quietly instead of raising SIGPIPE,
            # which PETSc's signal handler turns into an MPI_Abort
            mine, theirs = socket.socketpair()
            self._proc = subprocess.Popen([sys.executable, os.path.abspath(__file__), str(os.getpid()),
                                           repr(self.timeout), repr(self.patience), str(self.rank), str(self.size)],
                                          stdin=theirs.fileno(), stdout=subprocess.DEVNULL,
                                          stderr=subprocess.DEVNULL, close_fds=True)
            theirs.close()
            mine.setblocking(False)
            self._w = mine
        return self

    def beat(self, step=None) -> None:
        """A step ended (every rank took part in its reductions)."""
        if self._w is not None:
            try:
                self._w.send(f"{step}\n".encode(), socket.MSG_NOSIGNAL)
            except OSError:          # the watchdog is gone (or its buffer full): nothing to do
                pass

    def __exit__(self, *exc):
        if self._w is not None:
            self._w.close()          # EOF: the watchdog ends
            self._w = None
            try:
                self._proc.wait(timeout=5)
            except subprocess.TimeoutExpired:
                self._proc.kill()
        return False


def _stat(pid: int):
    """(state, parent pid) of ``pid`` from /proc, or (None, None)."""
    try:
        with open(f"/proc/{pid}/stat") as fh:
            fields = fh.read().rsplit(")", 1)[1].split()
        return fields[0], int(fields[1])
    except (OSError, IndexError, ValueError):
        return None, None


def _say(parent: int, text: str) -> None:
    """Write ``text`` to the rank's own standard error (opened anew when needed: holding the
    rank's stderr pipe open would keep mpiexec waiting on it after the rank ended)."""
    try:
        with open(f"/proc/{parent}/fd/2", "w") as fh:
            fh.write(text)
    except OSError:
        pass


def _watch(parent: int, timeout: float, patience: float, rank: int, size: int) -> None:
    last, longest, step, buf = time.monotonic(), 0.0, None, b""
    launcher = _stat(parent)[1]
    while True:
        ready, _, _ = select.select([0], [], [], 0.5)
        now = time.monotonic()
        if ready:
            data = os.read(0, 4096)
            if not data:
                return                                   # the loop ended
            buf += data
            lines = buf.split(b"\n")
            buf = lines[-1]
            if len(lines) > 1:
                step = lines[-2].decode(errors="replace")
                longest, last = max(longest, now - last), now
        if os.getppid() != parent:
            return                                       # the rank is gone
        state, ppid = _stat(parent)
        if ppid != launcher:
            # the launcher (mpiexec) is gone and left this rank behind (a stopped rank is not
            # ended by Open MPI): end it
            os.kill(parent, signal.SIGKILL)
            return
        if state in ("T", "t"):
            last = now                                   # this rank is the stopped one: the others act
            continue
        limit = max(timeout, patience * longest)
        if now - last > limit:
            _say(parent, f"[rank {rank} of {size}] watchdog: no step ended for {now - last:.0f} s after step "
                         f"{step} (limit {limit:.0f} s, --watchdog): another rank is stopped or gone; ending the "
                         f"run (the records and checkpoints written so far are readable)\n")
            os.kill(parent, signal.SIGKILL)
            return


if __name__ == "__main__":
    signal.signal(signal.SIGINT, signal.SIG_IGN)      # a Ctrl-C is the rank's to handle, not ours
    _watch(int(sys.argv[1]), float(sys.argv[2]), float(sys.argv[3]), int(sys.argv[4]), int(sys.argv[5]))
