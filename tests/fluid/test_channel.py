"""Open channel: uniform inflow (U = 0.5 m/s, depth 0.2 m) on the left, outflow on the right,
open top, no-slip bed.  Uniform flow must stay uniform for 2 s: the liquid-volume balance
(domain volume minus the net boundary inflow) closes, the depth stays 0.2 m and the
velocity stays near U (no blow-up at the open or outflow sides).
"""
import numpy as np
from cipedem.parallel.grid import Grid
from cipedem.parallel import boundary as bc
from cipedem.fluid.solver import FluidSolver


def test_uniform_channel_flow():
    g = Grid(None, n=(80, 20), extent=((0, 2.0), (0, 0.5)),
             sides={"left": bc.Inflow(velocity=0.5, depth=0.2), "right": bc.Outflow(),
                    "bottom": bc.NoSlip(), "top": bc.Open()})
    fs = FluidSolver(g)
    X, Y = g.cell_centres()
    fs.set_state(0.2 - Y, u=np.full(g.shape_local, 0.5))
    d = fs.run(2.0)
    phi = g.gather(fs.phi_l)
    depth = phi.sum(axis=0) * g.dy
    print(f"drift {d['drift']:.2e}, depth {depth.min():.4f}..{depth.max():.4f} m, max|u| {d['umax']:.3f} m/s")
    assert abs(d["drift"]) < 1e-4
    assert np.abs(depth - 0.2).max() < 0.01
    assert d["umax"] < 0.75
