"""The EDEM solver's settings refused by name, and a sub-step above the limit stopping cleanly.

The refusals of materials, bodies and supports (nu, beta, densities and moduli, bodies
outside the domain or overlapping, ghost layers, clamps that hold nothing ...) are in
tests/cases/test_bad_input.py's ``API`` list, with the table of docs/running.md made from it.
"""
import numpy as np
import pytest

from cipedem.edem import Body, DEMSolver, Material

from .scenes import layer_for

BOX = ((0.0, 1.0), (0.0, 1.0))


def block(**kw):
    return Body.rectangle(0.2, 0.2, 0.4, 0.3, 0.02, Material(E=1e5, nu=0.25), **kw)


def test_blow_up_stops_cleanly():
    """dt forced to 3 dt_d_limit after the checks: the run must stop with a clear error."""
    b = block()
    b.v[:] = np.random.default_rng(0).normal(size=b.v.shape) * 0.01
    s = DEMSolver(layer_for(BOX), BOX, [b], gravity=None, walls=())
    s.dt_d = 3.0 * s.dt_d_limit
    with pytest.raises(RuntimeError, match="EDEM stopped"):
        s.substeps(5000)


def test_solver_refuses_bad_settings():
    for kw, name in ((dict(damping=-1.0), "damping"), (dict(skin=0.0), "skin"), (dict(safety=1.5), "safety"),
                     (dict(bond_tolerance=-0.1), "bond_tolerance"), (dict(walls=("front",)), "walls"),
                     (dict(mass="sphere"), "mass")):
        with pytest.raises(ValueError, match=name):
            DEMSolver(layer_for(BOX), BOX, [block()], **kw)
