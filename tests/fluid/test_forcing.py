"""External forcing and no-slip walls: plane Poiseuille flow driven by a body force.

Liquid (ρ = 1000, ν = 0.01 m²/s) between no-slip walls H = 1 m apart, periodic along x,
pushed by a uniform force density f_x = 10 N/m³ (:class:`cipedem.fluid.BodyForce`), from
rest for 12 viscous times τ = H²/(π² ν) (the slowest transient then 6e-6 of the profile).
Steady solution u(y) = f y (H - y) / (2 μ).  The viscous stress (7) with the wall's odd
ghost is second order at the wall row.  Measured max |u - exact| / max u on 8, 16, 32
cells across: 1.587e-2, 3.921e-3, 9.772e-4 (orders 2.02, 2.00).
"""
import numpy as np

from cipedem.fluid import BodyForce, FluidSolver, Phase, TimeStep
from cipedem.parallel import boundary as bc
from cipedem.parallel.grid import Grid
from cipedem.simulation import Output, Simulation

NU, RHO, F, H = 0.01, 1000.0, 10.0, 1.0


def _poiseuille_error(n):
    sides = {"left": bc.Periodic(), "right": bc.Periodic(), "bottom": bc.NoSlip(), "top": bc.NoSlip()}
    g = Grid(n=(4, n), extent=((0, 4 * H / n), (0, H)), sides=sides)
    liquid = Phase(RHO, NU * RHO, 1500.0, "liquid")
    force = BodyForce(g)
    force.fx.a[...] = F
    fs = FluidSolver(g, liquid=liquid, gas=liquid, gravity=(0.0, 0.0), forcing=force,
                     time_step=TimeStep(cfl=0.25, dt_max=1.0))
    fs.set_state(np.full(g.shape_local, 1.0))
    Simulation(g, fluid=fs, end_time=12 * H * H / (np.pi ** 2 * NU), output=Output(progress=False)).run()
    u = g.gather(fs.u.f)
    y = (np.arange(n) + 0.5) * H / n
    exact = F / (2 * RHO * NU) * y * (H - y)
    assert np.abs(u - u[:, :1]).max() == 0.0   # uniform along x
    return np.abs(u[:, 0] - exact).max() / exact.max()


def test_poiseuille_flow_second_order():
    errs = [_poiseuille_error(n) for n in (8, 16, 32)]
    orders = np.log2(np.array(errs[:-1]) / np.array(errs[1:]))
    print(f"relative max errors {errs}, orders {orders}")
    assert errs[-1] < 1.02 * 9.772e-4, f"32 cells: {errs[-1]:.4e} (measured 9.772e-4)"
    assert np.all(np.abs(orders - 2.0) < 0.05), f"orders {orders} (measured 2.02, 2.00)"
