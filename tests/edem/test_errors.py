"""Bad input -> ValueError naming the parameter, before any work (CONVENTIONS.md)."""
import numpy as np
import pytest

from cipedem.edem import Body, DEMSolver, Material

from .scenes import layer_for

BOX = ((0.0, 1.0), (0.0, 1.0))


def block(**kw):
    return Body.rectangle(0.2, 0.2, 0.4, 0.3, 0.02, Material(E=1e5, nu=0.25), **kw)


def test_nu_outside_hexagonal_range():
    with pytest.raises(ValueError, match="nu"):
        Material(E=1e5, nu=0.4)
    with pytest.raises(ValueError, match="nu"):
        Material(E=1e5, nu=-1.0)


def test_bonded_body_needs_hexagonal_packing():
    with pytest.raises(ValueError, match="packing"):
        Body.rectangle(0.2, 0.2, 0.4, 0.3, 0.02, Material(E=1e5, nu=0.25), packing="square")


def test_body_outside_domain():
    b = Body.rectangle(0.9, 0.2, 1.2, 0.3, 0.02, Material(E=1e5, nu=0.25))
    with pytest.raises(ValueError, match="bodies"):
        DEMSolver(layer_for(BOX), BOX, [b])


def test_ghost_layer_too_thin():
    with pytest.raises(ValueError, match="ghost_width"):
        DEMSolver(layer_for(BOX), BOX, [block()], ghost_width=0.02)


def test_dt_above_stability_limit():
    s = DEMSolver(layer_for(BOX), BOX, [block()])
    with pytest.raises(ValueError, match="dt"):
        DEMSolver(layer_for(BOX), BOX, [block()], dt_d=1.01 * s.dt_d_limit)


def test_blow_up_stops_cleanly():
    """dt forced to 3 dt_d_limit after the checks: the run must stop with a clear error."""
    b = block()
    b.v[:] = np.random.default_rng(0).normal(size=b.v.shape) * 0.01
    s = DEMSolver(layer_for(BOX), BOX, [b], gravity=None, walls=())
    s.dt_d = 3.0 * s.dt_d_limit
    with pytest.raises(RuntimeError, match="EDEM stopped"):
        s.substeps(5000)


def test_time_step_limit_is_tight():
    """The same block is stable at dt_d_limit (kinetic energy does not grow), so the limit
    is a real bound, not an arbitrary fraction."""
    b = block()
    b.v[:] = np.random.default_rng(0).normal(size=b.v.shape) * 0.01
    s = DEMSolver(layer_for(BOX), BOX, [b], gravity=None, walls=(), safety=1.0)
    ke0 = s.kinetic_energy()
    s.substeps(3000)
    assert s.kinetic_energy() <= ke0
