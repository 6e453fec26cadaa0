"""Open channel: uniform inflow (U = 0.5 m/s, depth 0.2 m) on the left, outflow on the right,
open top, no-slip bed, run by the driver for 2 s on 80 x 20 cells.

Uniform flow must stay uniform: the liquid-volume balance (liquid in the domain minus the net
volume in through the sides, counted with THINC's own boundary fluxes) closes, the depth
stays 0.2 m and the velocity stays near U (no blow-up at the open or outflow sides).
Measured (204 steps): drift 6.49e-7 (not round-off: THINC clips C to [0, 1] after its
sweeps), net inflow 5.94e-5 m², depth 0.20001..0.20006 m, max|u| 0.5574 m/s (the no-slip
bed slows the bottom row, the flow above speeds up to carry the same flux).
"""
import numpy as np

from cipedem.fluid import FluidSolver
from cipedem.parallel import boundary as bc
from cipedem.parallel.grid import Grid
from cipedem.simulation import Output, Simulation


def test_uniform_channel_flow():
    g = Grid(n=(80, 20), extent=((0, 2.0), (0, 0.5)),
             sides={"left": bc.Inflow(velocity=0.5, depth=0.2), "right": bc.Outflow(),
                    "bottom": bc.NoSlip(), "top": bc.Open()})
    fs = FluidSolver(g)
    X, Y = g.cell_centres()
    fs.set_state(0.2 - Y, u=np.full(g.shape_local, 0.5))
    sim = Simulation(g, fluid=fs, end_time=2.0, output=Output(progress=False)).run()
    d = fs.last
    depth = g.gather(fs.mixture.phi_l).sum(axis=0) * g.dy
    print(f"{sim.step_count} steps: drift {d['drift']:.3e}, V_inflow {d['V_inflow']:.4e} m², "
          f"depth {depth.min():.5f}..{depth.max():.5f} m, max|u| {d['umax']:.4f} m/s")
    assert abs(d["drift"]) < DRIFT, f"drift {d['drift']:.3e}"
    assert np.abs(depth - 0.2).max() < DEPTH, f"depth {depth.min()}..{depth.max()} m"
    assert abs(d["umax"] / UMAX - 1.0) < 0.01, f"max|u| {d['umax']:.4f} m/s (measured {UMAX})"


#: bounds near the measured: |drift| (6.49e-7), max |depth - 0.2| (6e-5 m); max|u| (m/s)
DRIFT, DEPTH, UMAX = 7e-7, 7e-5, 0.5574
