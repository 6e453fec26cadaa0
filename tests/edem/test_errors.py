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


@pytest.mark.parametrize("kw, name", [
    (dict(E=1e5, beta=0.99), "beta"),
    (dict(E=1e5, density=-1000.0), "density"),
    (dict(E=-1e5), "E"),
    (dict(k_n=-1.0), "k_n"),
    (dict(k_n=1e5, k_s=-1.0), "k_s"),
    (dict(E=1e5, friction=-0.1), "friction"),
    (dict(E=1e5, damping_ratio=0.8), "damping_ratio"),
    (dict(E=1e5, thickness=0.0), "thickness"),
])
def test_material_refuses_bad_values(kw, name):
    with pytest.raises(ValueError, match=name):
        Material(**kw)


def test_supports_that_hold_no_particle():
    b = block()
    with pytest.raises(ValueError, match="clamp: the mask holds no particle"):
        b.clamp(lambda x: x[:, 0] > 5.0)
    with pytest.raises(ValueError, match="hinge: the mask holds no particle"):
        b.hinge(np.zeros(b.n, bool), (0.2, 0.2))
    with pytest.raises(ValueError, match="pin: point"):
        b.pin((0.9, 0.9))
    b.clamp(lambda x: x[:, 0] < 0.23)
    with pytest.raises(ValueError, match="already clamped"):
        b.hinge(lambda x: x[:, 0] < 0.25, (0.2, 0.25))


def test_bodies_overlapping_each_other_or_a_wall():
    a = block(name="a")
    b = Body.rectangle(0.3, 0.25, 0.5, 0.35, 0.02, Material(E=1e5, nu=0.25), name="b")
    with pytest.raises(ValueError, match="bodies: .* pairs of bodies 'a' and 'b' overlap"):
        DEMSolver(layer_for(BOX), BOX, [a, b])
    low = Body.rectangle(0.2, -0.005, 0.4, 0.1, 0.02, Material(E=1e5, nu=0.25), name="low")
    with pytest.raises(ValueError, match="bodies: body 'low' .* overlaps the wall bottom"):
        DEMSolver(layer_for(BOX), BOX, [low])


def test_solver_refuses_bad_settings():
    for kw, name in ((dict(damping=-1.0), "damping"), (dict(skin=0.0), "skin"), (dict(safety=1.5), "safety"),
                     (dict(bond_tolerance=-0.1), "bond_tolerance"), (dict(walls=("front",)), "walls"),
                     (dict(mass="sphere"), "mass")):
        with pytest.raises(ValueError, match=name):
            DEMSolver(layer_for(BOX), BOX, [block()], **kw)
