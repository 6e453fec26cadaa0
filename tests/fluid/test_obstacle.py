"""Fixed solid obstacle from a given φ_s field: a dam break (40², to t = 0.3 s, run by the
driver) runs over a block (ρ_s = 2500 kg/m³, 0.06 x 0.06 m) on the floor at x = 0.30 m.

Every face next to the block is closed, so the solid stays still and no liquid enters it,
and THINC carries the liquid round it.  Measured (113 steps): u = v = 0 on all 40 closed
faces and φ_l = 0 in the 16 block cells, exactly; liquid volume drift -1.92e-4 (THINC's clip
of C to [0, 1] in the splash over the block; -4.4e-5 without the block at step 30).
"""
import numpy as np

from cipedem.fluid import FluidSolver, Phase, TimeStep
from cipedem.geometry import Rectangle
from cipedem.parallel import boundary as bc
from cipedem.parallel.grid import Grid
from cipedem.simulation import Output, Simulation

A = 0.146


def test_dam_break_over_fixed_block():
    grid = Grid(n=(40, 40), extent=((0, 4 * A), (0, 4 * A)), sides={"top": bc.Open()})
    fs = FluidSolver(grid, solid=Phase(2500.0, 1.0e-3, 3000.0, "block"), time_step=TimeStep(cfl=0.5))
    X, Y = grid.cell_centres()
    phi_s = ((X > 0.3) & (X < 0.36) & (Y < 0.06)).astype(float)
    fs.set_state(Rectangle(-np.inf, -np.inf, A, 2 * A).signed_distance(X, Y), phi_s=phi_s)
    sim = Simulation(grid, fluid=fs, end_time=0.3, output=Output(progress=False)).run()
    d = fs.last
    solid = grid.gather(fs.phi_s) > 0.99
    grid.halo(fs.u.f, fs.v.f)
    u, v, phi_l = grid.gather(fs.u.f), grid.gather(fs.v.f), grid.gather(fs.mixture.phi_l)
    wx, wy = (grid.gather(w) for w in fs.solid_phase.face_weights)
    closed_u, closed_v = np.abs(u[wx == 0]), np.abs(v[wy == 0])
    print(f"{sim.step_count} steps, {solid.sum()} solid cells: drift {d['drift']:.3e}, "
          f"max|u|, |v| in the solid {np.abs(u[solid]).max():.1e}, {np.abs(v[solid]).max():.1e}, "
          f"on the {closed_u.size + closed_v.size} closed faces {max(closed_u.max(), closed_v.max()):.1e}, "
          f"liquid in the solid {phi_l[solid].max():.1e}, liquid volume {d['V_liquid']:.6e} m²")
    assert solid.sum() == 16
    assert np.abs(u[solid]).max() == 0.0 and np.abs(v[solid]).max() == 0.0
    assert closed_u.size + closed_v.size == 40 and closed_u.max() == 0.0 and closed_v.max() == 0.0
    assert phi_l[solid].max() == 0.0
    assert abs(d["drift"]) < 1.1 * abs(MEASURED_DRIFT), f"drift {d['drift']:.3e} (measured {MEASURED_DRIFT:.3e})"


MEASURED_DRIFT = -1.921e-4
