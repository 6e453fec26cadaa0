"""The fluid's stop conditions (DESIGN.md §6 stability): NaN, runaway velocity, lost volume."""
from __future__ import annotations

import math

from ..errors import SimulationStopped


class FluidStop(SimulationStopped):
    """A run stopped on purpose: NaN, runaway velocity or liquid-volume drift.  The driver
    (:mod:`cipedem.simulation`) adds the time and step, writes a last record and closes
    the files, so the output so far stays readable."""


def check(d, limits):
    """Raise :class:`FluidStop` with a clear message if the step's diagnostics ``d`` show an
    unusable state (``limits``: :class:`cipedem.fluid.solver.Limits`)."""
    vals = (d["umax"], d["KE"], d["V_liquid"], d["max_div"])
    if any(not math.isfinite(x) for x in vals):
        raise FluidStop(f"NaN/Inf in the flow (max|u| = {d['umax']}, KE = {d['KE']}, V_liquid = {d['V_liquid']})")
    if d["umax"] > limits.u_limit:
        raise FluidStop(f"runaway velocity |u| = {d['umax']:.3g} m/s > u_limit = {limits.u_limit} m/s")
    if abs(d["drift"]) > limits.drift_limit:
        raise FluidStop(f"liquid volume drift {100 * d['drift']:.3g} % exceeds drift_limit = "
                        f"{100 * limits.drift_limit:.3g} %")
