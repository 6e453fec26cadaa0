"""Fixed solid obstacle from a given φ_s field: a dam break (40², to t = 0.3 s) runs over a
block (ρ_s = 2500 kg/m³) on the floor.  The solid stays still, no liquid enters it, the
liquid volume is conserved and the run stays stable.
"""
import numpy as np
from cipedem.parallel.grid import Grid
from cipedem.parallel import boundary as bc
from cipedem.fluid.solver import FluidSolver


def test_dam_break_over_fixed_block():
    grid = Grid(None, n=(40, 40), extent=((0, 0.584), (0, 0.584)), sides={"top": bc.Open()})
    fs = FluidSolver(grid, solid=dict(rho=2500.0, mu=1.0e-3, c=3000.0), cfl=0.5)
    X, Y = grid.cell_centres()
    phi_s = ((X > 0.3) & (X < 0.36) & (Y < 0.06)).astype(float)
    dxo, dyo = X - 0.146, Y - 0.292
    psi = np.where((dxo <= 0) & (dyo <= 0), -np.maximum(dxo, dyo),
                   -np.hypot(np.maximum(dxo, 0), np.maximum(dyo, 0)))
    fs.set_state(psi, phi_s=phi_s)
    d = fs.run(0.3)
    solid = grid.gather(fs.phi_s) > 0.99
    grid.halo(fs.u.f, fs.v.f)
    u, v = grid.gather(fs.u.f), grid.gather(fs.v.f)
    print(f"drift {d['drift']:.2e}, max|u| in solid {np.abs(u[solid]).max():.2e}, "
          f"liquid in solid {grid.gather(fs.phi_l)[solid].max():.2e}")
    assert np.abs(u[solid]).max() == 0.0 and np.abs(v[solid]).max() == 0.0
    assert grid.gather(fs.phi_l)[solid].max() == 0.0
    assert abs(d["drift"]) < 5e-3
