"""Sub-step rules per body (cipedem.edem.timestep): loose contacts a tenth
of the contact duration, bonded lattices their lattice bound, the smallest over the bodies."""
import math

import numpy as np
import pytest

from cipedem.edem import Body, DEMSolver, Material, damping_ratio_for_restitution

from .scenes import layer_for

D = 0.002
M_PEER = 1.047e-5                     # the peer's scene: the mass of a 2 mm sphere


def peer_grain():
    """LIGGGHTS's scene material: k_n = k_t = 945.8 N/m, restitution 0.5, friction 0.5."""
    return Material(k_n=945.8, k_s=945.8, density=M_PEER / (math.pi * (0.5 * D) ** 2), friction=0.5,
                    damping_ratio=damping_ratio_for_restitution(0.5), name="grain")


def column(wide=20, high=40, mat=None):
    W, H = wide * 1.1 * D, high * 1.1 * D
    box = ((0.0, 0.3), (0.0, 1.3 * H))
    return box, Body.granular(0.0, 0.0, W, H, D, mat or peer_grain(), packing="random", seed=1, name="column")


def test_peer_scene_sub_step_is_accepted():
    """Default t_c/10 = pi/10 sqrt(m/(2 k_n)) = 2.337e-5 s; the peer's 2.4e-5 s is accepted
    (limit: the normal springs' bound 3.37e-5 s); above the limit is refused, naming the body."""
    box, body = column()
    s = DEMSolver(layer_for(box), box, [body], skin=0.5 * D)
    t_c = math.pi * math.sqrt(0.5 * M_PEER / 945.8)
    print(s.describe())
    assert s.dt_d == 0.1 * math.pi * math.sqrt(0.5 * s.ps["m"][0] / 945.8)
    assert abs(s.dt_d / (0.1 * t_c) - 1.0) < 1e-12 and abs(s.dt_d - 2.337e-5) < 1e-8
    assert abs(s.dt_d_limit - 3.366e-5) < 1e-8
    DEMSolver(layer_for(box), box, [body], skin=0.5 * D, dt_d=2.4e-5)
    with pytest.raises(ValueError, match="dt_d = .* limit .* of column \\(loose\\)"):
        DEMSolver(layer_for(box), box, [body], skin=0.5 * D, dt_d=1.01 * s.dt_d_limit)


def test_each_body_has_its_rule_and_the_smallest_wins():
    """A bonded block next to a loose column: the block's lattice bound (x safety) is the
    sub-step; the describe() line names the rule of both bodies and of their contacts."""
    box, grains = column()
    block = Body.rectangle(0.15, 0.0, 0.20, 0.05, D, Material(E=1e6, nu=0.25, density=2500.0), name="block")
    s = DEMSolver(layer_for(box), box, [grains, block], skin=0.5 * D)
    rules = {lim.name: lim for lim in s.limits}
    print(s.describe())
    assert set(rules) == {"column", "block", "column-block"}
    assert rules["block"].kind == "bonded" and rules["column"].kind == "loose"
    assert s.dt_d == min(lim.default for lim in s.limits) == rules["block"].default
    assert rules["block"].default == 0.5 * rules["block"].limit
    text = s.describe()
    assert "column (loose): contact t_c/10" in text and "block (bonded): lattice bound" in text


def test_loose_pile_comes_to_rest_at_the_accepted_limit():
    """Stability of the loose rule: an 800-grain column of the peer's grains (k_t = k_n)
    collapses and comes to rest at the default t_c/10 and at the largest accepted sub-step
    (the normal springs' bound, 1.44 t_c/10): the kinetic energy ends 5 to 8 orders below
    its peak; only the shear springs, capped by friction, are outside the
    bound (at 2 t_c/10 the pile keeps a jitter of 1e-4 of the peak)."""
    out = {}
    for label in ("default", "limit"):
        box, body = column()
        s = DEMSolver(layer_for(box), box, [body], skin=0.5 * D)
        if label == "limit":
            s = DEMSolver(layer_for(box), box, [body], skin=0.5 * D, dt_d=s.dt_d_limit)
        ke = []
        for _ in range(15):
            s.substeps(int(0.1 / s.dt_d))
            ke.append(s.kinetic_energy())
        out[label] = np.array(ke)
        print(f"{label}: dt_d = {s.dt_d:.4g} s, KE peak {max(ke):.3e} J/m, last three {ke[-3:]}")
    ratio = {k: v[-1] / v.max() for k, v in out.items()}
    print(f"final over peak kinetic energy: {ratio}")
    assert ratio["default"] < 1e-7          # measured 1.8e-8 (a disk still rolling on the floor)
    assert ratio["limit"] < 2e-5            # measured 8.9e-6
