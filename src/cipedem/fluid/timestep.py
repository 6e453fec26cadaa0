"""Adaptive fluid time step Δt_c (docs/method.md §4): CFL, viscous and gravity-wave limits."""
import math


def fluid_dt(umax, vmax, nu_max, dx, dy, gravity, cfl=0.25, visc=0.2, dt_max=1e-2, dt_last=None,
             growth=1.2, start=0.05):
    """Δt = min(cfl·min(Δx/|u|, Δy/|v|), visc·min(Δx,Δy)²/ν, cfl·√(h/|g|), dt_max, growth·Δt_last).

    The √(h/|g|) limit keeps a fluid starting from rest (dam break) from jumping a cell in
    its first steps, before |u| says so; the first step is ``start``·√(h/|g|) and the growth
    cap lets Δt rise from there, so the start of a collapse is resolved in time (a 0.01 s
    first step put the dam-break front 9 % behind the data at T = 0.4); the growth cap also
    keeps Δt from oscillating.  ``dt_last``: this limit's own value for the last step (the
    clock's proposal, :meth:`~cipedem.clock.Clock.proposal`; None before the first).
    """
    h = min(dx, dy)
    dt = dt_max
    if umax > 0:
        dt = min(dt, cfl * dx / umax)
    if vmax > 0:
        dt = min(dt, cfl * dy / vmax)
    if nu_max > 0:
        dt = min(dt, visc * h * h / nu_max)
    gmag = math.hypot(*gravity)
    if gmag > 0:
        dt = min(dt, cfl * math.sqrt(h / gmag))
    if dt_last is not None:
        dt = min(dt, growth * dt_last)
    elif gmag > 0:
        dt = min(dt, start * math.sqrt(h / gmag))
    return dt
