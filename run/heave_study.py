"""The free heave of a floating rectangle against linear radiation theory, and where its energy goes.

Runs the scene of ``tests/coupling/test_floating.py`` (beam B = 50 mm, ρ_s = 500, released
0.2 drafts below its equilibrium in water 0.2 m deep in a 1 m tank) for each ``--cases``
entry ``B/T:CELLS:CFL`` (cells across the beam, the fluid's CFL number), in this process on
one rank, and prints one table: the natural period and the logarithmic decrement fitted over
the first ``--end`` seconds against linear theory's free decay fitted alike
(:func:`tests.coupling.radiation.free_decay`), the liquid
volume the redefinition moved from the free surface (against the body's stroke area
B · 0.2 T), and the share of the energy the body lost by ``--energy-at`` that the waves
outside it hold, ρ g ∫ (η − η̄)² dx (potential and kinetic energy of progressive waves; in
linear theory all of it).  ``--slosh`` adds a standing wave of the radiated length (mode 7
of the tank) 1 mm high on the same grid, without a body: its frequency against the
dispersion relation and its decrement (the free surface's own damping).

    python run/heave_study.py [--cases 4:20:0.5,2:20:0.5] [--end 0.9] [--energy-at 0.5] [--slosh]
                              [--fluid air|light-gas|sharp|inviscid] [--rho-s 500] [--moves y]
                              [--rigid-projection]

Each 20-cell case takes 15-45 s on one core, a 40-cell one at CFL 0.125 about 10 min.
"""
from __future__ import annotations

import argparse
import math
import os
import sys
import time

import numpy as np

ROOT = os.path.abspath(os.path.join(os.path.dirname(__file__), ".."))
sys.path.insert(0, os.path.join(ROOT, "src"))
sys.path.insert(0, ROOT)

import cipedem  # noqa: E402,F401  (first: PETSc's initialisation)
from tests.coupling import radiation, scenes  # noqa: E402
from tests.coupling.test_floating import _damped_fit  # noqa: E402

B, DEPTH, WIDTH, OFFSET, RHO_S = 0.05, 0.2, 1.0, 0.2, 500.0


#: the fluid variants of ``--fluid`` (what the B/T = 4 period's excess is not: validation.md)
FLUIDS = ("air", "light-gas", "sharp", "inviscid")


def fluid_options(name):
    """The FluidSolver keywords of a ``--fluid`` variant: air and water; a gas 100 times lighter
    than air; a sharper interface (THINC β = 7 for 3.5); no viscosity."""
    from cipedem.fluid import Phase
    from cipedem.fluid.thinc import Thinc
    return {"air": {}, "light-gas": {"gas": Phase(0.012, 1.8e-7, 340.0, "light gas")},
            "sharp": {"interface": Thinc(beta=7.0)}, "inviscid": {"viscous": False}}[name]


def heave(beam_over_draft, cells, cfl, end, energy_at, rigid=False, exchange="direct", fluid="air", rho_s=RHO_S,
          moves="xyθ", rigid_projection=False):
    """One case: the fitted heave, the moved liquid, and the wave energy's share at ``energy_at``;
    the theory's period and decrement are those of its free decay fitted alike
    (:func:`tests.coupling.radiation.free_decay`), as the tests take them."""
    T = B / beam_over_draft
    theory = dict(radiation.free_heave(B, T, DEPTH))
    t_th, x_th, _, _ = radiation.free_decay(B, T, DEPTH, -OFFSET * T, end, mass=rho_s * B * 2 * T)
    theory["period"], theory["log_decrement"], _ = _damped_fit(t_th[::20], x_th[::20])
    t0 = time.perf_counter()
    r = scenes.free_heave(beam=B, draft=T, cells_per_beam=cells, end=end, width=WIDTH, depth=DEPTH, cfl=cfl,
                          profile_at=energy_at or None, rigid=rigid, exchange=exchange,
                          fluid_options=fluid_options(fluid), rho_s=rho_s, moves=moves,
                          rigid_projection=rigid_projection)
    wall = time.perf_counter() - t0
    period, decrement, _ = _damped_fit(r["t"], r["y"])
    share = math.nan
    if energy_at:
        m = rho_s * B * 2 * T
        k = scenes.RHO_WATER * scenes.G * B * WIDTH / (WIDTH - B)       # the tank's restoring stiffness
        a = k / (2 * math.pi / theory["period"]) ** 2 - m               # theory's added mass at its period
        E = 0.5 * (m + a) * r["v"] ** 2 + 0.5 * k * (r["y"] - float(r["y_rest"])) ** 2
        lost = E[0] - np.interp(float(r["t_profile"]), r["t"], E)
        eta = r["column"] - DEPTH
        outside = np.abs(r["x"] - 0.5 * WIDTH) > 0.5 * B + 3 * float(r["dx"])
        waves = scenes.RHO_WATER * scenes.G * float(((eta[outside] - eta[outside].mean()) ** 2).sum()) * float(r["dx"])
        share = waves / lost
    return {"period": period, "P_err": period / theory["period"] - 1, "dec": decrement,
            "D_err": decrement / theory["log_decrement"] - 1, "moved": float(np.abs(r["moved"]).max()),
            "stroke": B * OFFSET * T, "share": share, "wall": wall, "theory": theory}


def slosh(cells, cfl, end=1.5, mode=7, height=1e-3):
    """A standing wave ``height`` high of ``mode`` in the 1 m tank, no body: (ω, its error, decrement)."""
    from cipedem.parallel import boundary
    from cipedem.sensors import SurfaceHeight
    from cipedem.simulation import Output, Simulation
    n = int(round(cells * WIDTH / B))
    grid, fluid = scenes._tank(n, ((0.0, WIDTH), (0.0, DEPTH + 0.1)), sides={"top": boundary.Open()}, level=DEPTH,
                               cfl=cfl)
    k = mode * math.pi / WIDTH
    X, Y = grid.cell_centres()
    fluid.set_state(DEPTH + height * np.cos(k * X) - Y)
    sim = Simulation(grid, fluid=fluid, end_time=end, output=Output(progress=False),
                     sensors=[SurfaceHeight(fluid, [0.5 * grid.dx], name="wall")])
    sim.run()
    tab = sim.sensor_table("wall")
    omega = math.sqrt(scenes.G * k * math.tanh(k * DEPTH))
    period, decrement, _ = _damped_fit(tab["t"], tab["eta"] - DEPTH)
    return 2 * math.pi / period, 2 * math.pi / period / omega - 1, decrement


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0], allow_abbrev=False)
    ap.add_argument("--cases", default="4:20:0.5,4:20:0.125,2:20:0.5,2:20:0.125",
                    help="comma-separated B/T:CELLS:CFL[:rigid|:slip] entries (rigid: Body(rigid=True) instead "
                         "of the bonded lattice; slip: rigid, with the free-slip exchange, cipedem.exchange.FreeSlip)")
    ap.add_argument("--end", type=float, default=0.9, help="the fit's window from the release (s)")
    ap.add_argument("--energy-at", type=float, default=0.0,
                    help="also the waves' share of the body's lost energy at this time (s, within --end; 0: skip)")
    ap.add_argument("--slosh", action="store_true", help="add the standing wave without a body")
    ap.add_argument("--fluid", choices=FLUIDS, default="air",
                    help="the fluid: air and water (default), a gas 100 times lighter, a sharper interface "
                         "(THINC beta 7 for 3.5), no viscosity")
    ap.add_argument("--rho-s", type=float, default=RHO_S,
                    help="the body's density (kg/m³); above 500 the rest of its weight is carried by a steady "
                         "lift, so that it floats at the same draft and the theory takes its mass")
    ap.add_argument("--moves", default="xyθ",
                    help="the rigid body's degrees of freedom (x, y, θ or t): 'y' holds it on vertical guides "
                         "(heave only, as linear theory's single mode; B/T = 2 at ρ_s = 500 is unstable in roll)")
    ap.add_argument("--rigid-projection", action="store_true",
                    help="the rigid body's velocity an unknown of the pressure equation (Coupling(rigid_projection="
                         "True), cipedem.rigid) instead of the mean of its particles' increments")
    args = ap.parse_args(argv)
    if not args.rho_s >= RHO_S:
        ap.error(f"--rho-s must be at least {RHO_S:g} (the floating body's), got {args.rho_s:g}")
    print("| B/T | body | cells | CFL | period (s) | theory | error | decrement | theory | error | moved liquid / stroke "
          "| waves' share of the lost energy | wall (s) |")
    print("|---|---|---|---|---|---|---|---|---|---|---|---|---|")
    for entry in args.cases.split(","):
        bt, cells, cfl, *kind = entry.split(":")
        rigid = kind in (["rigid"], ["slip"])
        exchange = "slip" if kind == ["slip"] else "direct"
        r = heave(float(bt), int(cells), float(cfl), args.end, args.energy_at, rigid=rigid, exchange=exchange,
                  fluid=args.fluid, rho_s=args.rho_s, moves=args.moves if rigid else "xyθ",
                  rigid_projection=args.rigid_projection)
        th = r["theory"]
        print(f"| {float(bt):g} | {'+'.join(kind) or 'bonded'} | {cells} | {float(cfl):g} | {r['period']:.4f} | {th['period']:.4f} | "
              f"{100 * r['P_err']:+.1f} % | {r['dec']:.3f} | {th['log_decrement']:.3f} | {100 * r['D_err']:+.0f} % | "
              f"{r['moved'] / r['stroke']:.2f} | {r['share']:.2f} | {r['wall']:.0f} |", flush=True)
    if args.slosh:
        omega, err, dec = slosh(20, 0.5)
        print(f"\nstanding wave (mode 7, 1 mm high, 20 cells per beam, CFL 0.5): ω {omega:.3f} rad/s "
              f"({100 * err:+.2f} % of the dispersion relation's), decrement {dec:.4f}")


if __name__ == "__main__":
    main()
