"""The fluid's stop conditions (docs/method.md §1, the liquid volume): NaN, runaway velocity, lost volume.

A stop names what went wrong where: the field, the node (global indices and coordinates)
and the value (:meth:`cipedem.parallel.grid.Grid.where_max` finds it on every rank alike);
the liquid-volume drift is a global figure and has no place.
"""
from __future__ import annotations

import math

import numpy as np

from ..errors import SimulationStopped


class FluidStop(SimulationStopped):
    """A run stopped on purpose: NaN, runaway velocity or liquid-volume drift.  The driver
    (:mod:`cipedem.simulation`) adds the time and step, writes a last record and closes
    the files, so the output so far stays readable."""


def _place(field, i, j, x, y):
    node = {"x": "x face", "y": "y face"}.get(field.loc, "cell")
    return f"{node} (i, j) = ({i}, {j}) at (x, y) = ({x:.6g}, {y:.6g}) m"


def first_nonfinite(fields):
    """``' first in FIELD = VALUE on ...'`` for the first of ``fields`` (grid Fields) holding
    a NaN or Inf, its lowest (j, i) node; '' if all are finite.  Collective."""
    for f in fields:
        g = f.grid
        block = f.a[g.interior]
        bad, val, i, j, x, y = g.where_max((~np.isfinite(block)).astype(float), block, f.loc)
        if bad > 0:
            return f"first in {f.name} = {val} on the {_place(f, i, j, x, y)}"
    return ""


def fastest(fields):
    """``'u = VALUE m/s on ...'``: the largest |value| over the velocity ``fields``.  Collective."""
    best = None
    for f in fields:
        g = f.grid
        block = f.a[g.interior]
        found = g.where_max(np.abs(block), block, f.loc)
        if best is None or found[0] > best[1][0]:
            best = (f, found)
    f, (_, val, i, j, x, y) = best
    return f"{f.name} = {val:.4g} m/s on the {_place(f, i, j, x, y)}"


def check(d, limits, velocities=(), fields=()):
    """Raise :class:`FluidStop` with a clear message if the step's diagnostics ``d`` show an
    unusable state (``limits``: :class:`cipedem.fluid.solver.Limits`); ``velocities`` (u, v)
    and ``fields`` (every field a NaN may be in) are searched for the place (collective)."""
    vals = (d["umax"], d["KE"], d["V_liquid"], d["max_div"])
    if any(not math.isfinite(x) for x in vals):
        where = first_nonfinite(fields)
        raise FluidStop(f"NaN/Inf in the flow{': ' + where if where else ''} "
                        f"(max|u| = {d['umax']}, KE = {d['KE']}, V_liquid = {d['V_liquid']})")
    if d["umax"] > limits.u_limit:
        where = f": {fastest(velocities)}" if velocities else ""
        raise FluidStop(f"runaway velocity |u| = {d['umax']:.3g} m/s > u_limit = {limits.u_limit} m/s{where}")
    if abs(d["drift"]) > limits.drift_limit:
        raise FluidStop(f"liquid volume drift {100 * d['drift']:.3g} % exceeds drift_limit = "
                        f"{100 * limits.drift_limit:.3g} %")
