"""Zalesak's slotted disk (DESIGN.md §5): one rigid rotation of the liquid phase function.

Domain 100 x 100, disk radius 15 centred at (50, 75), slot 5 wide and 25 long, rotation
about (50, 50) with period 628, Δt = Δx (Courant ≤ 0.4 on the disk).  The liquid phase
function is either the solver's default THINC/WLIC volume fraction (initial cell fractions
from 4 x 4 sub-samples) or H_ε(ψ) of the CIP-advected level set with the volume-conserving
shift.  Shape error E = Σ|H_T - H_0| / Σ H_0 and area change must beat the plain unsplit CIP
of the colour function: E = 0.11 and -6 % on 100², E = 0.054 and -3 % on 200².
Measured: THINC 0.053 / 0.030, area change < 1e-9; level set 0.028 / 0.0097, area 0 (with
the second-order departure point in the CIP kernel; with the node velocity alone the level
set gave 0.108 / 0.056).
"""
import numpy as np
import pytest
from cipedem.parallel.grid import Grid
from cipedem.parallel import boundary as bc
from cipedem.fluid.levelset import LevelSet
from cipedem.fluid.thinc import VolumeFraction
from cipedem.kernels.levelset import heaviside

BASELINE = {100: (0.11, -0.06), 200: (0.054, -0.03)}


def slotted_disk(X, Y):
    """Signed distance (approximate at the slot corners) to the slotted disk, > 0 inside."""
    d_disk = 15.0 - np.hypot(X - 50, Y - 75)
    ex, ey = 2.5 - np.abs(X - 50), np.minimum(Y - 60.0, 85.0 - Y)
    slot = np.where((ex > 0) & (ey > 0), np.minimum(ex, ey), -np.hypot(np.minimum(ex, 0), np.minimum(ey, 0)))
    return np.minimum(d_disk, -slot)


def rotate_disk(n, **ls_kw):
    g = Grid(None, n=(n, n), extent=((0, 100), (0, 100)), sides={s: bc.Outflow() for s in bc.SIDES})
    ls = LevelSet(g, **ls_kw)
    X, Y = g.cell_centres()
    w = np.full(g.shape_local, g.dx * g.dy)
    ls.set(slotted_disk(X, Y), w)
    H = np.vectorize(lambda p: heaviside(p, ls.eps))
    h0 = H(ls.a[g.interior])
    om = 2 * np.pi / 628.0
    uc, vc = -om * (Y - 50), om * (X - 50)
    nsteps = int(round(628 / g.dx))
    for _ in range(nsteps):
        g.halo(*ls.psi.fields())
        ls.step(uc, vc, 628.0 / nsteps, w)
    h = H(ls.a[g.interior])
    shape = g.sum(float(np.abs(h - h0).sum())) / g.sum(float(h0.sum()))
    area = g.sum(float(h.sum())) / g.sum(float(h0.sum())) - 1.0
    return shape, area


def rotate_fraction(n, beta=3.5):
    g = Grid(None, n=(n, n), extent=((0, 100), (0, 100)), sides={s: bc.Outflow() for s in bc.SIDES})
    vf = VolumeFraction(g, beta=beta)
    X, Y = g.cell_centres()
    C0 = np.zeros(g.shape_local)
    sub = (-0.375, -0.125, 0.125, 0.375)
    for a in sub:
        for b in sub:
            C0 += (slotted_disk(X + a * g.dx, Y + b * g.dy) > 0) / 16.0
    vf.set(C0)
    h0 = vf.a[g.interior].copy()
    om = 2 * np.pi / 628.0
    u, v = -om * (Y - 50), om * (X - 50)   # face velocities: u(y) on x-faces, v(x) on y-faces
    nsteps = int(round(628 / g.dx))
    for _ in range(nsteps):
        vf.step(u, v, 628.0 / nsteps)
    h = vf.a[g.interior]
    shape = g.sum(float(np.abs(h - h0).sum())) / g.sum(float(h0.sum()))
    area = g.sum(float(h.sum())) / g.sum(float(h0.sum())) - 1.0
    return shape, area


@pytest.mark.parametrize("n", [100, pytest.param(200, marks=pytest.mark.slow)])
def test_zalesak_thinc(n):
    shape, area = rotate_fraction(n)
    print(f"Zalesak THINC {n}^2: shape error {shape:.4f}, area change {100 * area:.2e} %")
    assert shape < BASELINE[n][0]
    assert abs(area) < 1e-6


def test_zalesak_levelset_100():
    shape, area = rotate_disk(100)
    print(f"Zalesak 100^2: shape error {shape:.4f}, area change {100 * area:.3f} %")
    assert shape < BASELINE[100][0]
    assert abs(area) < 1e-6


@pytest.mark.slow
def test_zalesak_levelset_200():
    shape, area = rotate_disk(200)
    print(f"Zalesak 200^2: shape error {shape:.4f}, area change {100 * area:.3f} %")
    assert abs(area) < 1e-6
    assert shape < BASELINE[200][0]


def test_zalesak_levelset_without_correction_100():
    """The CIP level set alone (no volume shift): measured area change -0.09 %, shape 0.028."""
    shape, area = rotate_disk(100, mass_correction=False)
    print(f"Zalesak level set, no correction, 100^2: shape error {shape:.4f}, area change {100 * area:.3f} %")
    assert shape < BASELINE[100][0]
    assert abs(area) < 0.005
