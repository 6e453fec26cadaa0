"""Per-step fluid diagnostics and the run's stop conditions (DESIGN.md §6 stability)."""
from __future__ import annotations

import math

from ..errors import SimulationStopped


class FluidStop(SimulationStopped):
    """A run stopped on purpose: NaN, runaway velocity or liquid-volume drift. Output is kept
    (the driver, :mod:`cipedem.simulation`, writes a last record and closes the file)."""


HEADER = ("{:>6} {:>10} {:>9} {:>6} {:>12} {:>12} {:>10} {:>10} {:>9} {:>4} {:>9} {:>10}".format(
    "step", "t [s]", "dt [s]", "CFL", "V_liq [m2]", "V_gas [m2]", "V_sol [m2]", "drift", "max|div|", "its",
    "resid", "KE [J/m]"))


def format_line(d):
    return ("{step:6d} {t:10.5f} {dt:9.3e} {cfl:6.3f} {V_liquid:12.6e} {V_gas:12.6e} {V_solid:10.4e} "
            "{drift:10.2e} {max_div:9.2e} {ksp_its:4d} {ksp_res:9.2e} {KE:10.4e}".format(**d))


def check(d, u_limit, drift_limit):
    """Raise :class:`FluidStop` with a clear message if the state in ``d`` is unusable."""
    vals = (d["umax"], d["KE"], d["V_liquid"], d["max_div"])
    if any(not math.isfinite(x) for x in vals):
        raise FluidStop(f"NaN/Inf in the flow at step {d['step']}, t = {d['t']:.6g} s")
    if d["umax"] > u_limit:
        raise FluidStop(f"runaway velocity |u| = {d['umax']:.3g} m/s > {u_limit} m/s at step {d['step']}, "
                        f"t = {d['t']:.6g} s")
    if abs(d["drift"]) > drift_limit:
        raise FluidStop(f"liquid volume drift {100 * d['drift']:.3f} % exceeds {100 * drift_limit:.2f} % "
                        f"at step {d['step']}, t = {d['t']:.6g} s")
