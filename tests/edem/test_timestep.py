"""Sub-step rules per body (cipedem.edem.timestep): loose contacts a tenth
of the contact duration, bonded lattices a fraction of their own lattice's stability bound
(sharp: stable below it, unstable just above), the smallest over the bodies."""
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
    """A bonded block next to a loose column: the block's rule (0.7 of its lattice bound, or
    its wall contacts' t_c/10) is the sub-step; the describe() line names the rule of both
    bodies and of their contacts."""
    box, grains = column()
    block = Body.rectangle(0.15, 0.0, 0.20, 0.05, D, Material(E=1e7, nu=0.25, density=2500.0), name="block")
    s = DEMSolver(layer_for(box), box, [grains, block], skin=0.5 * D)
    rules = {lim.name: lim for lim in s.limits}
    print(s.describe())
    assert set(rules) == {"column", "block", "column-block"}
    assert rules["block"].kind == "bonded" and rules["column"].kind == "loose"
    assert s.dt_d == min(lim.default for lim in s.limits) == rules["block"].default
    # 0.7 of the lattice bound (the default safety), or its wall contacts' t_c/10 if smaller
    m = 2500.0 * math.pi * (0.5 * D) ** 2
    tc_wall = 0.1 * math.pi * math.sqrt(m / block.material.k_n)
    assert rules["block"].default == min(0.7 * rules["block"].limit, tc_wall)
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


def test_lattice_bound_of_one_bond_is_the_pairs_normal_mode():
    """Two bonded disks: the stiffest mode is the bond's stretch, ω² = 2 k_n/m with the
    damping ratio ζ of its dashpot (η = 2 ζ sqrt(k_n m/2)), so the bound is
    2/ω (sqrt(1 + ζ²) - ζ); the shear-and-turn mode (ω² = 6 k_s/m, ξ = ζ sqrt(3)) is softer
    for nu = 0.25 (k_s = k_n/5)."""
    mat = Material(E=1e5, nu=0.25, damping_ratio=0.1)
    body = Body.from_points(np.array([[0.3, 0.5], [0.3 + 0.02, 0.5]]), 0.02, mat, bonded=True, packing="hexagonal")
    s = DEMSolver(layer_for(((0.0, 1.0), (0.0, 1.0))), ((0.0, 1.0), (0.0, 1.0)), [body], gravity=None, walls=())
    m = s.ps["m"][0]
    omega = math.sqrt(2.0 * mat.k_n / m)
    exact = 2.0 / omega * (math.sqrt(1.0 + 0.1 ** 2) - 0.1)
    print(s.describe())
    print(f"one bond: bound {s.dt_d_limit:.9e} s, 2/ω (sqrt(1 + ζ²) - ζ) = {exact:.9e} s, "
          f"relative {s.dt_d_limit / exact - 1:+.1e}")
    assert abs(s.dt_d_limit / exact - 1.0) < 1e-9


@pytest.mark.parametrize("nu, zeta", [(0.25, 0.1), (0.0, 0.5), (0.25, 0.3)],
                         ids=["nu0.25-zeta0.1", "nu0-zeta0.5", "nu0.25-zeta0.3"])
def test_lattice_sub_step_is_stable_and_its_bound_sharp(nu, zeta):
    """A free bonded block (60 disks) with random velocities: at 0.95 of the lattice bound
    (above the default 0.7) its kinetic energy never exceeds its start over 10⁵ sub-steps;
    at 1.08 of it the block runs away within them.  The bound is found on the lattice with
    its dashpots (the shear dashpots are not proportional to their springs for nu != 0);
    Gershgorin's estimate, the rule before, sat at 0.55-0.65 of it."""
    kinetic = {}
    for fraction in (0.95, 1.08):
        body = Body.rectangle(0.2, 0.2, 0.4, 0.3, 0.02, Material(E=1e5, nu=nu, damping_ratio=zeta))
        body.v[:] = np.random.default_rng(0).normal(size=body.v.shape) * 1e-3
        s = DEMSolver(layer_for(((0.0, 1.0), (0.0, 1.0))), ((0.0, 1.0), (0.0, 1.0)), [body], gravity=None,
                      walls=())
        assert s.dt_d == 0.7 * s.dt_d_limit
        s.dt_d = fraction * s.dt_d_limit
        ke0, peak = s.kinetic_energy(), 0.0
        try:
            for _ in range(100):
                s.substeps(1000)
                peak = max(peak, s.kinetic_energy())
        except RuntimeError:          # the motion check stopped the run: a runaway
            peak = math.inf
        kinetic[fraction] = peak / ke0
        print(f"nu {nu}, zeta {zeta}: sub-step {s.dt_d:.4e} s ({fraction:.2f} of the bound), "
              f"largest kinetic energy over 1e5 sub-steps / start {peak / ke0:.3g}")
    assert kinetic[0.95] <= 1.0                      # measured 0.0147: the lattice modes damped, the rigid motion left
    assert kinetic[1.08] > 1e3                       # measured 1.2e4, 5.0e5 or a stopped run
