"""Zalesak's slotted disk (docs/validation.md): one rigid rotation of the liquid phase function.

Domain 100 x 100, disk radius 15 centred at (50, 75), slot 5 wide and 25 long, rotation
about (50, 50) with period 628, Δt = Δx (Courant ≤ 0.4 on the disk).  The liquid phase
function is either the solver's default THINC/WLIC volume fraction (initial cell fractions
from 4 x 4 sub-samples) or H_ε(ψ) of the CIP-advected level set with the volume-conserving
shift.  Shape error E = Σ|H_T - H_0| / Σ H_0 and area change must beat the plain unsplit CIP
of the colour function: E = 0.11 and -6 % on 100², E = 0.054 and -3 % on 200².
Measured (bounded-CIP commit 91f109d; the interface kernels did not change): THINC 0.0532 /
0.0301, area change 8e-10 / 4e-11; level set 0.0283 / 0.0097, area to round-off (with the
second-order departure point in the CIP kernel; with the node velocity alone the level set
gave 0.108 / 0.056); level set without the shift 0.0284 and -0.091 % on 100².
"""
import numpy as np
import pytest
from cipedem.parallel.grid import Grid
from cipedem.parallel import boundary as bc
from cipedem.fluid.levelset import LevelSet
from cipedem.fluid.thinc import Thinc
from cipedem.kernels.levelset import heaviside

BASELINE = {100: (0.11, -0.06), 200: (0.054, -0.03)}


def slotted_disk(X, Y):
    """Signed distance (approximate at the slot corners) to the slotted disk, > 0 inside."""
    d_disk = 15.0 - np.hypot(X - 50, Y - 75)
    ex, ey = 2.5 - np.abs(X - 50), np.minimum(Y - 60.0, 85.0 - Y)
    slot = np.where((ex > 0) & (ey > 0), np.minimum(ex, ey), -np.hypot(np.minimum(ex, 0), np.minimum(ey, 0)))
    return np.minimum(d_disk, -slot)


def rotate_disk(n, **ls_kw):
    g = Grid(n=(n, n), extent=((0, 100), (0, 100)), sides={s: bc.Outflow() for s in bc.SIDES})
    ls = LevelSet(**ls_kw).build(g)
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
    g = Grid(n=(n, n), extent=((0, 100), (0, 100)), sides={s: bc.Outflow() for s in bc.SIDES})
    vf = Thinc(beta=beta).build(g)
    w = np.full(g.shape_local, g.dx * g.dy)
    X, Y = g.cell_centres()
    C0 = np.zeros(g.shape_local)
    sub = (-0.375, -0.125, 0.125, 0.375)
    for a in sub:
        for b in sub:
            C0 += (slotted_disk(X + a * g.dx, Y + b * g.dy) > 0) / 16.0
    vf.set(None, w, fraction=C0)
    h0 = vf.a[g.interior].copy()
    om = 2 * np.pi / 628.0
    u, v = -om * (Y - 50), om * (X - 50)   # face velocities: u(y) on x-faces, v(x) on y-faces
    nsteps = int(round(628 / g.dx))
    for _ in range(nsteps):
        vf.advect(u, v, None, None, 628.0 / nsteps, w)
    h = vf.a[g.interior]
    shape = g.sum(float(np.abs(h - h0).sum())) / g.sum(float(h0.sum()))
    area = g.sum(float(h.sum())) / g.sum(float(h0.sum())) - 1.0
    return shape, area


#: measured (shape error, area change) per interface and grid; asserted within a few per cent
#: of the shape error and at the measured size of the area change
MEASURED = {("thinc", 100): (0.05323, 8.24e-10), ("thinc", 200): (0.03007, 4.20e-11),
            ("levelset", 100): (0.02834, 1.8e-15), ("levelset", 200): (0.009686, 8.9e-16),
            ("levelset-nocorr", 100): (0.02842, -9.14e-4)}


def _check(key, shape, area):
    n = key[1]
    ref_shape, ref_area = MEASURED[key]
    print(f"Zalesak {key[0]} {n}^2: shape error {shape:.5f} (measured {ref_shape}, plain CIP {BASELINE[n][0]}), "
          f"area change {area:.3e} (measured {ref_area:.2e})")
    assert shape < BASELINE[n][0]
    assert abs(shape / ref_shape - 1.0) < 0.02, f"shape error {shape:.5f}, measured {ref_shape}"
    return ref_area


@pytest.mark.parametrize("n", [100, 200])
def test_zalesak_thinc(n):
    """THINC/WLIC: shape 0.0532 / 0.0301 on 100² / 200²; area kept to 8e-10 / 4e-11 (the
    clip of C to [0, 1] after the sweeps, not round-off)."""
    shape, area = rotate_fraction(n)
    ref_area = _check(("thinc", n), shape, area)
    assert abs(area) < 1.25 * abs(ref_area), f"area change {area:.3e}"


@pytest.mark.parametrize("n", [100, 200])
def test_zalesak_levelset(n):
    """CIP level set with the volume-preserving shift: shape 0.0283 / 0.0097; area to round-off."""
    shape, area = rotate_disk(n)
    _check(("levelset", n), shape, area)
    assert abs(area) < 1e-14, f"area change {area:.3e}"


def test_zalesak_levelset_without_correction_100():
    """The CIP level set alone (no volume shift): area change -0.0914 %, shape 0.0284."""
    shape, area = rotate_disk(100, mass_correction=False)
    ref_area = _check(("levelset-nocorr", 100), shape, area)
    assert abs(area / ref_area - 1.0) < 0.02, f"area change {area:.4e}, measured {ref_area:.3e}"
