"""Pore-spring collapse (eqs. 31-32): a bonded bar pulled apart breaks at the strain beta
implies, and a broken bond never acts again."""
import math

import numpy as np

from cipedem.edem import Body, DEMSolver, Material

from .scenes import SQRT3, layer_for

D = 0.01
BETA = 1.02


def bar(rows=4, cols=40):
    mat = Material(E=1.0e6, nu=0.25, density=1000.0, beta=BETA, damping_ratio=0.1, friction=0.3)
    h = D * SQRT3 / 2.0
    body = Body.rectangle(0.0, 0.05, cols * D, 0.05 + (rows - 1) * h + D, D, mat)
    left = body.x[:, 0] < 2.5 * D
    right = body.x[:, 0] > cols * D - 2.5 * D
    body.clamp(left | right)
    box = ((-0.2, cols * D + 0.2), (-0.2, 0.4))   # no walls: open sides far from the pieces
    return body, left, right, box


def intact_pairs(s):
    P = s.ps.pairs
    row = np.repeat(s.ps["gid"][: s.ps.n], np.diff(P.ptr))
    live = (P["kind"] == 1) & (P["state"] == 1)
    return set(zip(row[live].tolist(), P["gid"][live].tolist()))


def test_tensile_bar_breaks_at_the_strain_beta_implies():
    """Uniaxial stretching of a 6-row bar breaks its bonds at strain beta - 1.

    The grips (2.5 d at each end) move with the homogeneous uniaxial plane-stress velocity
    field v = eps_dot (x - x_c, -nu (y - y_c)), which is also the initial velocity of every
    particle; the affine deformation is the exact (static and dynamic) solution of the bonded
    lattice, free surfaces included, so the axial bonds all carry strain eps_xx and must break
    when eps_xx = beta - 1 (eq. 31), measured on gauge marks 16 d apart.
    """
    body, left, right, box = bar(rows=6)
    nu = body.material.nu
    xc = 0.5 * (body.x[:, 0].min() + body.x[:, 0].max())
    yc = 0.5 * (body.x[:, 1].min() + body.x[:, 1].max())
    s0 = DEMSolver(layer_for(box), box, [body], walls=(), gravity=None)
    eps_dot = (BETA - 1.0) / (2000 * s0.dt_d)
    body.v[:, 0] = eps_dot * (body.x[:, 0] - xc)
    body.v[:, 1] = -nu * eps_dot * (body.x[:, 1] - yc)
    s = DEMSolver(layer_for(box), box, [body], walls=(), gravity=None)
    h = D * SQRT3 / 2.0
    row = np.round((body.x[:, 1] - 0.05 - 0.5 * D) / h).astype(int)
    ga = np.nonzero((row == 2) & (np.abs(body.x[:, 0] - 12 * D) < 0.6 * D))[0]
    gb = np.nonzero((row == 2) & (np.abs(body.x[:, 0] - 28 * D) < 0.6 * D))[0]
    gauge0 = body.x[gb, 0].mean() - body.x[ga, 0].mean()
    n0 = s.count()[0]
    x_prev = x = s.gather(("x",))["x"]
    while s.count()[0] == n0:
        # the forces of a step see the positions at its start: x (breaking), x_prev (not)
        x_prev, x = x, s.gather(("x",))["x"]
        s.substeps(1)
        assert s.n_substeps < 4000
    eps_before = (x_prev[gb, 0].mean() - x_prev[ga, 0].mean()) / gauge0 - 1.0
    eps_at = (x[gb, 0].mean() - x[ga, 0].mean()) / gauge0 - 1.0
    print(f"bonds broke between gauge strain {eps_before:.6f} and {eps_at:.6f}; "
          f"beta - 1 = {BETA - 1:.6f}; {n0 - s.count()[0]} of {n0} bonds broke in that step")
    assert eps_before <= BETA - 1.0 + 1e-9
    assert abs(eps_at / (BETA - 1.0) - 1.0) < 0.01


def test_broken_bond_never_acts_again():
    """A clamped bar pulled in two, pushed back together and pulled apart again.

    The intact bond count never grows, no broken pair ever comes back, the pieces push on
    each other through element springs only, and once apart nothing pulls across the gap.
    (This bar breaks first next to a clamp, where the clamp's lateral constraint raises the
    axial bond strain above the mean strain of the bar.)
    """
    body, left, right, box = bar()
    c_bar = math.sqrt(body.material.E / (1000.0 * math.pi / (2 * SQRT3)))
    transit = body.x[:, 0].max() / c_bar
    v_pull = (BETA - 1.0) * body.x[:, 0].max() / (40.0 * transit)   # quasi-static
    body.v[right, 0] = v_pull
    s = DEMSolver(layer_for(box), box, [body], walls=(), gravity=None, damping=2.0 / transit)
    n0 = s.count()[0]
    pairs = intact_pairs(s)
    history = [n0]
    while s.count()[0] == n0:
        s.substeps(1)
        history.append(s.count()[0])
        assert (s.n_substeps * s.dt_d) < 5 * (BETA - 1.0) * body.x[:, 0].max() / v_pull

    def run(steps):
        nonlocal pairs
        for _ in range(steps):
            s.substeps(1)
            history.append(s.count()[0])
        now = intact_pairs(s)
        assert now <= pairs, "a broken bond came back"
        pairs = now

    def pieces():
        """Connected components of the intact-bond graph, label per gid (union-find)."""
        parent = np.arange(s.n_global)

        def root(a):
            while parent[a] != a:
                parent[a] = parent[parent[a]]
                a = parent[a]
            return a
        for a, b in intact_pairs(s):
            ra, rb = root(a), root(b)
            if ra != rb:
                parent[max(ra, rb)] = min(ra, rb)
        return np.array([root(a) for a in range(s.n_global)])

    def across():
        """(intact bonds, touching contacts) joining different pieces."""
        P = s.ps.pairs
        row = np.repeat(s.ps["gid"][: s.ps.n], np.diff(P.ptr))
        cross = (label[row] != label[P["gid"]]) & (P["state"] == 1)
        return int(np.sum(cross & (P["kind"] == 1))), int(np.sum(cross & (P["kind"] == 0)))

    rclamp = (s.ps["fixed"][: s.ps.n] == 1) & (body.x[s.ps["gid"][: s.ps.n], 0] > 0.2)

    def set_right_velocity(v):
        s.ps["v"][: s.ps.n][rclamp, 0] = v

    steps_gap = int(2 * D / v_pull / s.dt_d)
    run(steps_gap)                      # pull on: the pieces separate
    label = pieces()
    n_pieces = len(np.unique(label))
    apart = across()
    set_right_velocity(-v_pull)
    run(3 * steps_gap)                  # close the gap and push: contacts, not bonds
    pushed = across()
    F_pushed = s.F[rclamp, 0].sum()
    set_right_velocity(v_pull)
    run(3 * steps_gap)                  # pull apart again
    apart2 = across()
    print(f"{n_pieces} pieces; bonds {n0} -> {history[-1]}; (bonds, contacts) "
          f"between pieces: apart {apart}, pushed {pushed} (force on the right clamp "
          f"{F_pushed:.3e} N), apart again {apart2}")
    assert np.all(np.diff(history) <= 0), "the intact bond count must never grow"
    assert n_pieces >= 2 and apart == (0, 0)
    assert pushed[0] == 0 and pushed[1] > 0 and F_pushed > 0.0
    assert apart2 == (0, 0)


def test_spinning_bonded_body_does_not_drift():
    """A bonded disk of 43 particles spins freely through 20 turns at 0.005 rad per step.

    Accumulating the paper's first-order normal increments (12-13) drifts the normal
    springs by -k_n L Theta dth/2 (Theta dth/2 = 0.31 here): measured with that form, the
    bonds end 52 % shorter and 80 % of the angular momentum is lost.  The exact normal forces
    keep the bonds at the small centrifugal strain and conserve the angular momentum.
    """
    mat = Material(E=1.0e6, nu=0.25, density=1000.0, beta=BETA, damping_ratio=0.1)
    c = np.array([0.5, 0.5])
    ang = np.linspace(0.0, 2.0 * math.pi, 13)[:-1]
    disk_poly = c + 0.035 * np.column_stack((np.cos(ang), np.sin(ang)))
    body = Body(disk_poly, D, mat, origin=c - np.array([0.5 * D, 0.5 * D]))
    box = ((0.0, 1.0), (0.0, 1.0))
    s0 = DEMSolver(layer_for(box), box, [body], walls=(), gravity=None)
    omega = 0.005 / s0.dt_d
    body.spin(omega)
    s = DEMSolver(layer_for(box), box, [body], walls=(), gravity=None)
    n0 = s.count()[0]
    m = mat.density * math.pi * (0.5 * D) ** 2

    def angular_momentum():
        g = s.gather(("x", "v", "omega"))
        rel = g["x"] - g["x"].mean(axis=0)
        return m * np.sum(rel[:, 0] * g["v"][:, 1] - rel[:, 1] * g["v"][:, 0]) \
            + 0.5 * m * (0.5 * D) ** 2 * g["omega"].sum()
    H0 = angular_momentum()
    s.substeps(int(20 * 2 * math.pi / (omega * s.dt_d)))
    P = s.ps.pairs
    row = np.repeat(np.arange(s.ps.n), np.diff(P.ptr))
    b = P["kind"] == 1
    L = np.linalg.norm(s.ps["x"][s.partner[b]] - s.ps["x"][row[b]], axis=1)
    strain = np.abs(L / P["L0"][b] - 1.0).max()
    H = angular_momentum()
    print(f"{body.n} particles, {n0} bonds -> {s.count()[0]}, max bond strain {strain:.2e}, "
          f"angular momentum {H / H0:.6f} of the initial")
    assert s.count()[0] == n0
    assert strain < 0.005
    assert abs(H / H0 - 1.0) < 1e-3
