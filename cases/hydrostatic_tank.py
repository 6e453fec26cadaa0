"""Hydrostatic tank: still water under air in a closed tank must stay still (DESIGN.md §5).

Physics: a tank W x H (0.5 m x 1.0 m) holds water to depth h = 0.6 m under air, no-slip walls
all round (``--open-top`` opens the top to the atmosphere).  Exact solution: u = 0 and
p(y) = p_top + ρ_a g (H_top - h) + ρ_w g (h - y) below the surface.  The C-CUP step balances
gravity and the pressure gradient on the same faces, so the spurious velocity is set by the
solver tolerance only.

Run:   mpiexec -n 2 python cases/hydrostatic_tank.py --cells 20 --end-time 1.0
       (a few seconds).
"""
from __future__ import annotations

import numpy as np

import cipedem  # noqa: F401  (initialises PETSc with the command line)
from cipedem.case import options
from cipedem.fluid.solver import AIR, WATER, FluidSolver
from cipedem.parallel import boundary as bc
from cipedem.parallel.grid import Grid

# ---------------------------------------------------------------- parameters
WIDTH, HEIGHT, DEPTH = 0.5, 1.0, 0.6
G_ACC = 9.81


def simulate(n=20, t_end=1.0, open_top=False, log_every=0):
    """Run the tank on n x 2n cells; returns bottom pressure vs exact, max |u|, volume drift."""
    top = bc.Open() if open_top else bc.NoSlip()
    grid = Grid(None, n=(n, 2 * n), extent=((0.0, WIDTH), (0.0, HEIGHT)), sides={"top": top})
    fs = FluidSolver(grid, liquid=WATER, gas=AIR, gravity=(0.0, -G_ACC), log_every=log_every)
    X, Y = grid.cell_centres()
    fs.set_state(DEPTH - Y)
    umax = 0.0
    while fs.t < t_end - 1e-12:
        d = fs.step(min(fs.dt_max, t_end - fs.t) if fs.dt else None)
        umax = max(umax, d["umax"])
    P = grid.gather(fs.p)
    yb, yt = grid.y0 + 0.5 * grid.dy, grid.y1 - 0.5 * grid.dy
    dp = float(P[0].mean() - P[-1].mean())
    exact = WATER["rho"] * G_ACC * (DEPTH - yb) + AIR["rho"] * G_ACC * (yt - DEPTH)
    return {"dp_bottom_top": dp, "dp_exact": exact, "rel_err": dp / exact - 1.0, "umax_final": d["umax"],
            "umax_run": umax, "drift": d["drift"], "steps": fs.nstep, "p_bottom": float(P[0].mean()),
            "rho_g_h": WATER["rho"] * G_ACC * DEPTH}


def main(argv=None):
    args = options(__doc__, argv, extra=lambda ap: ap.add_argument("--open-top", action="store_true"),
                   use=("cells", "end_time", "log_every"),
                   name="hydrostatic_tank", cells=20, end_time=1.0, log_every=20)
    r = simulate(args.cells, args.end_time, args.open_top, log_every=args.log_every)
    from mpi4py import MPI
    if MPI.COMM_WORLD.rank == 0:
        print(f"{r['steps']} steps: p_bottom - p_top = {r['dp_bottom_top']:.4f} Pa, exact {r['dp_exact']:.4f} Pa "
              f"(rel. error {r['rel_err']:.2e}); max |u| over the run {r['umax_run']:.2e} m/s; "
              f"volume drift {r['drift']:.2e}")


if __name__ == "__main__":
    main()
