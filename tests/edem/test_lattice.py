"""Bonded hexagonal lattices against continuum mechanics (docs/method.md §2, docs/validation.md).

The E, nu -> k_n, k_s mapping is tested mechanically: a clamped cantilever's static tip
deflection and first natural frequency against Euler-Bernoulli, and the P-wave speed of a
wide bonded block against the lattice's long-wave value.
"""
import json
import math

import numpy as np
import pytest

from cipedem.edem import Body, DEMSolver, Material
from cipedem.testing import run_script

from .scenes import SQRT3, layer_for


@pytest.fixture(scope="module")
def cantilever(tmp_path_factory):
    """cases/cantilever.py through its command line: dynamic relaxation for the fixed 4 T_1,
    then the free vibration after unloading (12 rows, L/H = 10, E = 1 MPa, nu = 0.25).
    The remaining deviation is the lattice's surface effect: the outer rows lack half their
    diagonal bonds, which softens bending by O(d/H) (about 0.5/rows for nu = 0.25)."""
    out = str(tmp_path_factory.mktemp("cantilever"))
    run_script(1, "cases/cantilever.py", "--output", out, "--quiet")
    with open(f"{out}/cantilever_results.json") as fh:
        return json.load(fh)


def test_cantilever_relaxation_converged(cantilever):
    """The fixed relaxation time leaves the deflection unchanged over its last T_1/4."""
    print(f"relative change of the tip deflection over the last T_1/4: {cantilever['relaxation_change']:.3e}")
    assert cantilever["relaxation_change"] < 1e-6


def test_cantilever_static_tip_deflection(cantilever):
    """Within 5 % of Euler-Bernoulli (docs/validation.md); measured +3.74 %, and a change of the
    lattice mechanics beyond 0.1 % of the deflection fails too."""
    err = cantilever["deflection_error"]
    print(f"tip deflection {cantilever['static_deflection']:.6e} m, Euler-Bernoulli "
          f"{cantilever['deflection_eb']:.6e} m ({100 * err:+.2f} %)")
    assert abs(err) < 0.05
    assert abs(err - 0.0374) < 1e-3


def test_cantilever_first_natural_frequency(cantilever):
    """Within 5 % of Euler-Bernoulli; measured -3.04 % (regression band 0.1 %)."""
    err = cantilever["frequency_error"]
    print(f"first frequency {cantilever['frequency']:.5f} Hz, Euler-Bernoulli {cantilever['frequency_eb']:.5f} Hz "
          f"({100 * err:+.2f} %)")
    assert abs(err) < 0.05
    assert abs(err + 0.0304) < 1e-3


def p_wave(nu=0.25, rows=100, cols=90, d=0.01, E=1.0e6, rho=1000.0):
    """Arrival of a pressure step at two stations on the centre line of a wide block.

    Lattice P-wave speed (long waves, plane stress): the hexagonal lattice's
    C11 = lambda + 2 mu = E/(1 - nu^2) = sqrt(3)(3 k_n + k_s)/4 (per unit thickness) and its
    areal density rho_eff = m/(sqrt(3)/2 d^2), so c_P^2 = C11/rho_eff = 3 (3 k_n + k_s) d^2/(8 m).
    The left face of every row is pushed by a constant force; the arrival time is when the
    mean velocity of the station particles reaches half of the plateau sigma/(rho_eff c_P).
    The stations (25 d and 60 d) lie closer to the face than the release waves from the
    block's free top and bottom corners reach the centre line during the rise of the front.
    """
    mat = Material(E=E, nu=nu, density=rho, beta=10.0, damping_ratio=0.0)
    h = d * SQRT3 / 2.0
    W, Hb = cols * d, (rows - 1) * h + d
    box = ((0.0, W + 0.1), (0.0, Hb + 0.1))
    body = Body.rectangle(0.0, 0.05, W, 0.05 + Hb, d, mat)
    row = np.round((body.x[:, 1] - 0.05 - 0.5 * d) / h).astype(int)
    first = np.array([np.nonzero(row == j)[0][np.argmin(body.x[row == j, 0])] for j in range(rows)])
    sigma = 1.0e-4 * E                        # N/m: stress per unit thickness
    body.f_ext[first, 0] = sigma * h          # each row carries a height h
    m = rho * math.pi * (0.5 * d) ** 2
    c_p = math.sqrt(3.0 * (3.0 * mat.k_n + mat.k_s) * d * d / (8.0 * m))
    assert abs(c_p ** 2 - E / (1 - nu ** 2) / (m / (SQRT3 / 2 * d * d))) < 1e-9 * c_p ** 2
    v_half = 0.5 * sigma / (m / (SQRT3 / 2 * d * d) * c_p)
    mid = np.abs(row - rows // 2) <= 2
    stations = [25 * d, 60 * d]
    sel = [np.nonzero(mid & (np.abs(body.x[:, 0] - xs) < 0.75 * d))[0] for xs in stations]
    xpos = [body.x[q, 0].mean() for q in sel]
    s = DEMSolver(layer_for(box), box, [body], walls=(), gravity=None, safety=0.5)
    arrival = [None, None]
    prev = [0.0, 0.0]
    while arrival[1] is None:
        t_prev = (s.n_substeps * s.dt_d)
        s.substeps(1)
        v = s.gather(("v",))["v"]
        for k in range(2):
            vk = v[sel[k], 0].mean()
            if arrival[k] is None and vk >= v_half:
                arrival[k] = t_prev + (v_half - prev[k]) / (vk - prev[k]) * s.dt_d
            prev[k] = vk
        assert (s.n_substeps * s.dt_d) < 5 * stations[1] / c_p
    return (xpos[1] - xpos[0]) / (arrival[1] - arrival[0]), c_p


@pytest.mark.parametrize("nu", [0.0, 0.25])
def test_p_wave_speed(nu):
    c, c_p = p_wave(nu=nu)
    print(f"nu = {nu}: measured P-wave speed {c:.5f} m/s, lattice c_P {c_p:.5f} m/s "
          f"({100 * (c / c_p - 1):+.2f} %)")
    assert abs(c / c_p - 1.0) < 0.05
