"""A run owns its output folder: a lock file while it lives, and no other run's
files mixed with its own.

Before this, a second run into a folder replaced the first one's results without a word
(leaving its checkpoint beside the new file), and two runs at once into one folder corrupted
the HDF5 file.  Now the case's command line (:func:`cipedem.case.options`) calls
:func:`claim` on rank 0 before any work:

* **the lock** ``OUTPUT/.cipedem.lock`` (JSON: host, pid, case, start time) is made with
  ``O_CREAT | O_EXCL``, so of two runs started at once exactly one gets it; a lock whose
  process is alive (same host: ``kill(pid, 0)``) refuses the second run, naming its owner;
  one whose process is gone (a ``kill -9``, an ``MPI_Abort``) is stale: named and taken
  over.  A lock of another host cannot be checked and is refused, naming it (delete it by
  hand once that run is known to be gone).  :func:`release` removes it at the end
  (atexit), only if it is still this run's.
* **another run's files** (:data:`RUN_FILES`: the HDF5 records and checkpoints, XDMF, the
  sensor CSVs, results JSON, frames and animations, half-written ``.tmp`` files) make a new
  run (not a ``--restart``) refuse, naming them; ``--overwrite`` deletes them,
  ``--overwrite move`` moves them into ``OUTPUT/previous-YYYYmmddTHHMMSS/``.  Files of
  other kinds and sub-folders are never touched.

Plain file-system calls, no MPI: the caller broadcasts the outcome to the other ranks.
"""
from __future__ import annotations

import datetime
import fnmatch
import json
import os
import shutil
import socket
from typing import List, Optional, Tuple

LOCK = ".cipedem.lock"

#: the kinds of file a run writes into its folder (glob patterns of the names)
RUN_FILES = ("*.h5", "*.xmf", "*.csv", "*_results.json", "*.png", "*.gif", "*.mp4", "*.tmp")


def run_files(folder: str) -> List[str]:
    """Names of the files in ``folder`` that a run writes (sorted; empty if it does not exist)."""
    try:
        names = os.listdir(folder)
    except FileNotFoundError:
        return []
    return sorted(n for n in names if os.path.isfile(os.path.join(folder, n))
                  and any(fnmatch.fnmatch(n, pat) for pat in RUN_FILES))


def _alive(pid: int) -> bool:
    """Whether process ``pid`` lives on this host: a zombie (killed, not yet reaped: common
    in containers whose init reaps nothing, and after ``kill -9`` of an mpiexec's ranks) is
    gone."""
    try:
        os.kill(pid, 0)
    except ProcessLookupError:
        return False
    except PermissionError:      # someone else's process: alive
        pass
    try:
        with open(f"/proc/{pid}/stat") as fh:
            state = fh.read().rsplit(")", 1)[1].split()[0]
        return state not in ("Z", "X")
    except (OSError, IndexError):
        return True


def _describe(owner: dict, path: str) -> str:
    return (f"run of {owner.get('case', '?')!r} started {owner.get('started', '?')} "
            f"(pid {owner.get('pid', '?')} on host {owner.get('host', '?')}; lock file {path})")


def acquire(folder: str, case: str) -> Tuple[Optional[str], Optional[str], Optional[dict]]:
    """Take ``folder``'s lock for this process: ``(problem, note, mine)``.

    ``problem`` says why not (a live owner, another host's lock); ``note`` names a stale lock
    taken over; ``mine`` is the lock's content (give it to :func:`release`)."""
    path = os.path.join(folder, LOCK)
    mine = {"host": socket.gethostname(), "pid": os.getpid(), "case": case,
            "started": datetime.datetime.now(datetime.timezone.utc).isoformat(timespec="seconds")}
    text = json.dumps(mine)
    note = None
    for _ in range(3):
        try:
            fd = os.open(path, os.O_CREAT | os.O_EXCL | os.O_WRONLY, 0o644)
        except FileExistsError:
            try:
                with open(path) as fh:
                    owner = json.load(fh)
            except (OSError, ValueError):
                owner = {}
            if owner.get("host") != mine["host"] and owner.get("host") is not None:
                return (f"is in use by a {_describe(owner, path)}: another host, its process cannot be "
                        f"checked; delete the lock file once that run is known to have ended"), None, None
            pid = int(owner.get("pid", 0) or 0)
            if pid and pid != mine["pid"] and _alive(pid):
                return (f"is in use by a {_describe(owner, path)}, still running; wait for it to end or give "
                        f"another --output"), None, None
            note = f"taking over the stale lock of a {_describe(owner, path)}: that process is gone"
            try:
                os.remove(path)
            except FileNotFoundError:
                pass
            continue
        with os.fdopen(fd, "w") as fh:
            fh.write(text)
        return None, note, mine
    return f"could not take the lock file {path} (another run took it meanwhile)", None, None


def release(folder: str, mine: Optional[dict], made: bool = False) -> None:
    """Remove ``folder``'s lock if it is still ``mine`` (a run that took it over keeps it);
    ``made``: the folder was made for this run, removed if it is empty (a run refused by its
    scene after the claim leaves nothing behind)."""
    if not mine:
        return
    path = os.path.join(folder, LOCK)
    try:
        with open(path) as fh:
            owner = json.load(fh)
        if owner == mine:
            os.remove(path)
    except (OSError, ValueError):
        pass
    if made:
        try:
            os.rmdir(folder)
        except OSError:
            pass


def clear(folder: str, names: List[str], how: str) -> str:
    """Delete (``how='delete'``) or move (``'move'``, into a new ``previous-STAMP`` sub-folder)
    the files ``names`` of ``folder``; returns what was done, for the log."""
    if how == "move":
        stamp = datetime.datetime.now(datetime.timezone.utc).strftime("%Y%m%dT%H%M%S")
        dest = os.path.join(folder, f"previous-{stamp}")
        k = 1
        while os.path.exists(dest):
            k += 1
            dest = os.path.join(folder, f"previous-{stamp}-{k}")
        os.makedirs(dest)
        for n in names:
            shutil.move(os.path.join(folder, n), os.path.join(dest, n))
        return f"moved the earlier run's {len(names)} file(s) into {dest}"
    for n in names:
        os.remove(os.path.join(folder, n))
    return f"deleted the earlier run's {len(names)} file(s): {', '.join(names)}"


def listing(names: List[str], most: int = 8) -> str:
    """``a.h5, b.csv, ... (and 3 more)``: the names for a message."""
    shown = ", ".join(names[:most])
    return shown + (f" (and {len(names) - most} more)" if len(names) > most else "")
