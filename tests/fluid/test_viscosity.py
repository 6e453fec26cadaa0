"""Viscous stage (eq. 7): a decaying shear wave u = U sin(k y) in a periodic box of liquid.

u·∇u = 0 and ∇p = 0 for this flow, so only the viscous term acts and the amplitude decays as
exp(-ν k² t).  The measured amplitude after one e-folding must match to 1 % on 32² and
converge at second order (16², 32², 64², Δt ∝ Δx² from the viscous limit).  A second run with the same fluid split
into two phases of equal properties except μ (top half 4x more viscous) checks that the
phase-dependent viscosity enters: the decay lies between the two single-phase rates.
"""
import numpy as np
from cipedem.parallel.grid import Grid
from cipedem.parallel import boundary as bc
from cipedem.fluid.solver import FluidSolver

NU = 0.01
RHO = 1000.0


def _decay(n, mu_gas=None):
    g = Grid(None, n=(n, n), extent=((0, 1), (0, 1)), sides={s: bc.Periodic() for s in bc.SIDES})
    liquid = dict(rho=RHO, mu=NU * RHO, c=1500.0)
    gas = dict(rho=RHO, mu=(mu_gas if mu_gas is not None else NU * RHO), c=1500.0)
    # Δt set by the explicit viscous limit 0.2 Δx²/ν: time and space errors both O(Δx²)
    fs = FluidSolver(g, liquid=liquid, gas=gas, gravity=(0.0, 0.0), cfl=0.25, dt_max=1.0)
    X, Y = g.cell_centres()
    k = 2 * np.pi
    # liquid everywhere, or liquid in the bottom half only (the 'gas' has the same ρ)
    psi = np.full(g.shape_local, 10.0) if mu_gas is None else 0.5 - np.abs(Y - 0.5) - 0.25
    fs.set_state(psi, u=np.sin(k * Y))
    # amplitude as the discrete Fourier coefficient of sin(k y) (the node maximum would carry
    # an O(Δy²) sampling error of its own)
    mode = np.sin(k * Y)[g.interior]

    def amplitude():
        return g.sum(float((fs.u.f.a[g.interior] * mode).sum())) / g.sum(float((mode * mode).sum()))

    a0 = amplitude()
    fs.run(1.0 / (NU * k * k))
    return amplitude() / a0, float(np.exp(-1.0)), fs


def test_shear_wave_decay_second_order():
    errs = []
    for n in (16, 32, 64):
        amp, exact, _ = _decay(n)
        errs.append(abs(amp / exact - 1.0))
    order = -np.polyfit(np.log([16, 32, 64]), np.log(errs), 1)[0]
    print("relative amplitude errors", errs, "order", order)
    assert errs[1] < 0.01
    assert order > 1.8


def test_phase_dependent_viscosity():
    amp_mix, _, _ = _decay(32, mu_gas=4 * NU * RHO)
    amp_one = np.exp(-1.0)
    amp_four = np.exp(-4.0)
    print("amplitude two-viscosity layer", amp_mix, "single-phase", amp_one, "4x viscous", amp_four)
    assert amp_four < amp_mix < amp_one
