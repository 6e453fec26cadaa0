"""Viscous stage (eq. 7): a decaying shear wave u = U sin(k y) in a periodic box of liquid.

u·∇u = 0 and ∇p = 0 for this flow, so only the viscous term acts and the amplitude decays as
exp(-ν k² t).  The amplitude after one e-folding (run by the driver, whose last step lands
on t = 1/(ν k²)) against exp(-1): measured relative errors 7.6e-3, 5.8e-4, 1.38e-4 on 16²,
32², 64² (Δt ∝ Δx² from the viscous limit), order 2.06 between the two finer grids.  A
second run with the same fluid split into two phases of equal properties except μ (the
outer half 4x more viscous) checks that the phase-dependent viscosity enters: the decay lies
between the two single-phase rates, measured amplitude 0.10675 = exp(-2.237) on 32².
"""
import numpy as np
from cipedem.parallel.grid import Grid
from cipedem.parallel import boundary as bc
from cipedem.fluid import FluidSolver, Phase, TimeStep
from cipedem.simulation import Output, Simulation

NU = 0.01
RHO = 1000.0


def _decay(n, mu_gas=None):
    g = Grid(n=(n, n), extent=((0, 1), (0, 1)), sides={s: bc.Periodic() for s in bc.SIDES})
    liquid = Phase(RHO, NU * RHO, 1500.0, "liquid")
    gas = Phase(RHO, mu_gas if mu_gas is not None else NU * RHO, 1500.0, "gas")
    # Δt set by the explicit viscous limit 0.2 Δx²/ν (no viscous sub-steps, so it is the fluid
    # step's limit): time and space errors both O(Δx²).  With the default 16 sub-steps the
    # CFL limit (∝ Δx) sets Δt and the errors 7.6e-3, 7.2e-4, 7.3e-5 show an "order" of 3.3
    # that is a cancellation of time and space errors, not a convergence order.
    fs = FluidSolver(g, liquid=liquid, gas=gas, gravity=(0.0, 0.0),
                     time_step=TimeStep(cfl=0.25, dt_max=1.0, viscous_substeps=1))
    X, Y = g.cell_centres()
    k = 2 * np.pi
    # liquid everywhere, or liquid in the middle half |y - ½| < ¼ only (the "gas" has the same ρ)
    psi = np.full(g.shape_local, 10.0) if mu_gas is None else 0.5 - np.abs(Y - 0.5) - 0.25
    fs.set_state(psi, u=np.sin(k * Y))
    # amplitude as the discrete Fourier coefficient of sin(k y) (the node maximum would carry
    # an O(Δy²) sampling error of its own)
    mode = np.sin(k * Y)[g.interior]

    def amplitude():
        return g.sum(float((fs.u.f.a[g.interior] * mode).sum())) / g.sum(float((mode * mode).sum()))

    a0 = amplitude()
    Simulation(g, fluid=fs, end_time=1.0 / (NU * k * k), output=Output(progress=False)).run()
    return amplitude() / a0, float(np.exp(-1.0)), fs


def test_shear_wave_decay_second_order():
    errs = []
    for n in (16, 32, 64):
        amp, exact, _ = _decay(n)
        errs.append(abs(amp / exact - 1.0))
    order = np.log2(errs[1] / errs[2])
    print(f"relative amplitude errors {errs}, order 32-64 {order:.3f}")
    assert errs[1] < 6.1e-4, f"32^2 error {errs[1]:.3e} (measured 5.76e-4)"
    assert errs[2] < 1.45e-4, f"64^2 error {errs[2]:.3e} (measured 1.378e-4)"
    assert 1.95 < order < 2.15, f"order {order:.3f} (measured 2.06)"


def test_phase_dependent_viscosity():
    amp_mix, _, _ = _decay(32, mu_gas=4 * NU * RHO)
    amp_one = np.exp(-1.0)
    amp_four = np.exp(-4.0)
    print("amplitude two-viscosity layer", amp_mix, "single-phase", amp_one, "4x viscous", amp_four)
    assert amp_four < amp_mix < amp_one
    assert abs(amp_mix / 0.106747 - 1.0) < 2e-3, f"amplitude {amp_mix:.6f} (measured 0.106747)"
