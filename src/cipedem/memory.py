"""Memory estimates of a run, checked against the machine before anything is allocated
(without them ``--cells 20000`` under a 6 GB limit gives no estimate, then a PETSc malloc
failure reported as a decomposition problem on 1 rank and PETSc error 34 after 66 s on 2).

The estimates are measured, not derived: the peak resident memory of ``cases/dam_break.py
--max-steps 2`` grows by 1.0 kB per cell from 32² to 512² on one rank (the fluid's fields, the
pressure matrix and hypre's AMG hierarchy), on top of about 210 MB per rank (Python, PETSc,
numba).  The grid alone (its DMDA and coordinates) is taken as 64 B per cell.  The machine's
memory is the least of ``MemAvailable`` and the cgroup's limit less its usage; the ranks of a
run share one machine here.
"""
from __future__ import annotations

from typing import Optional

#: bytes per cell of a grid (DMDA maps, coordinates) and of a fluid on it (measured, see above)
GRID_BYTES_PER_CELL = 64
FLUID_BYTES_PER_CELL = 1000
#: bytes of each rank before any grid (Python, PETSc, numba's kernels)
RANK_BYTES = 210_000_000


def _read_int(path: str) -> Optional[int]:
    try:
        with open(path) as fh:
            text = fh.read().strip()
        return None if text in ("", "max") else int(text)
    except (OSError, ValueError):
        return None


def available() -> Optional[int]:
    """Bytes this process may still allocate on this machine (None if unknown)."""
    found = []
    try:
        with open("/proc/meminfo") as fh:
            for line in fh:
                if line.startswith("MemAvailable:"):
                    found.append(int(line.split()[1]) * 1024)
    except (OSError, ValueError, IndexError):
        pass
    for limit, usage in (("/sys/fs/cgroup/memory.max", "/sys/fs/cgroup/memory.current"),
                         ("/sys/fs/cgroup/memory/memory.limit_in_bytes", "/sys/fs/cgroup/memory/memory.usage_in_bytes")):
        lim, use = _read_int(limit), _read_int(usage)
        if lim is not None and lim < 1 << 60:
            found.append(lim - (use or 0))
    return min(found) if found else None


def estimate(cells: int, per_cell: int) -> int:
    return int(cells) * int(per_cell)


def refuse_if_over(n, per_cell: int, what: str) -> int:
    """The estimate (bytes) of ``what`` on a grid of ``n = (nx, ny)`` cells; ValueError naming
    the grid, the estimate and the memory available if it does not fit."""
    nx, ny = n
    need, have = estimate(nx * ny, per_cell), available()
    if have is not None and need > have:
        raise ValueError(f"n = ({nx}, {ny}): the memory estimate {need / 1e9:.3g} GB ({per_cell} B a cell for "
                         f"{what}) exceeds the {have / 1e9:.3g} GB available on this machine; use fewer cells "
                         f"(--cells)")
    return need


def describe(n, fluid: bool, ranks: int = 1) -> str:
    """``memory estimate X MB (...) of Y MB available``: the start-up line's memory part."""
    per_cell = GRID_BYTES_PER_CELL + (FLUID_BYTES_PER_CELL if fluid else 0)
    have = available()
    need = estimate(n[0] * n[1], per_cell) + ranks * RANK_BYTES
    return (f"memory estimate {need / 1e6:.0f} MB ({per_cell} B a cell"
            + (", with the fluid" if fluid else "") + f", {RANK_BYTES / 1e6:.0f} MB a rank)"
            + (f" of {have / 1e6:.0f} MB available" if have is not None else ""))
