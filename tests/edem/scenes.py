"""Scenes shared by the EDEM tests (and launched by run_mpi for the rank comparisons)."""
import math

import numpy as np
from mpi4py import MPI

from cipedem.clock import Clock
from cipedem.parallel.particles import ParticleLayer
from cipedem.edem import Body, DEMSolver, Material

SQRT3 = math.sqrt(3.0)


def layer_for(box, nprocs_x=None):
    """Particle layer splitting ``box`` in x into equal blocks, one per rank."""
    comm = MPI.COMM_WORLD
    (x0, x1), (y0, y1) = box
    return ParticleLayer(comm, np.linspace(x0, x1, comm.size + 1), [y0, y1])


def granular_material(d=0.002, restitution=0.5, friction=0.5, rho=2500.0, k_n=1.0e5):
    """Linear spring-dashpot grains: k_s = 2/7 k_n, zeta for the given restitution."""
    from cipedem.edem import damping_ratio_for_restitution
    return Material(k_n=k_n, k_s=2.0 / 7.0 * k_n, density=rho, friction=friction,
                    damping_ratio=damping_ratio_for_restitution(restitution))


def contact_dt(mat, d):
    """1/10 of the undamped binary contact duration pi sqrt(m_eff/k_n)."""
    m = mat.density * math.pi * (0.5 * d) ** 2
    return 0.1 * math.pi * math.sqrt(0.5 * m / mat.k_n)


def granular_collapse(wide=15, high=30, d=0.002, floor=4.0, edges=None, **kw):
    """A randomly packed column of loose disks at the left wall of a floor ``floor`` times
    as wide, collapsing under gravity (left, right and bottom walls)."""
    mat = granular_material(d)
    W = wide * 1.1 * d
    box = ((0.0, floor * W), (0.0, 1.2 * high * 1.1 * d + d))
    body = Body.granular(0.0, 0.0, W, high * 1.1 * d, d, mat, packing="random", seed=1)
    layer = layer_for(box) if edges is None else ParticleLayer(MPI.COMM_WORLD, edges, box[1])
    return DEMSolver(layer, box, [body], walls=("left", "right", "bottom"),
                     dt_d=contact_dt(mat, d), skin=0.5 * d, **kw)


def granular_run(steps=1000, split=None, balance=False, margin=None):
    """Rank-comparison target: the column collapse, rank blocks split at x = ``split``;
    ``balance``: the blocks follow the particles (``DEMSolver(balance=True)``); ``margin``:
    ``DEMSolver(migrate_margin=...)``.  Also returns the margin used and the largest
    distance by which an owned particle's centre lay outside its rank's block at a rebuild."""
    comm = MPI.COMM_WORLD
    d, wide = 0.002, 15
    W = wide * 1.1 * d
    edges = None
    if split is not None:
        edges = np.concatenate(([0.0], split * W + np.arange(comm.size - 1) * 2 * d, [4 * W]))
    s = granular_collapse(wide=wide, d=d, edges=edges, balance=balance, migrate_margin=margin)
    worst = [0.0]
    rebuild = s.neighbours.rebuild

    def watched(ps, *a, **k):
        got = rebuild(ps, *a, **k)
        (xl, xh), (yl, yh) = s.layer.box
        x = ps["x"][: ps.n]
        if ps.n:
            worst[0] = max(worst[0], float(np.max(np.maximum(np.maximum(xl - x[:, 0], x[:, 0] - xh),
                                                             np.maximum(yl - x[:, 1], x[:, 1] - yh)))))
        return got
    s.neighbours.rebuild = watched
    s.substeps(steps)
    out = s.gather(("x", "v", "omega"))
    out["margin"] = np.array([s.neighbours.margin])
    out["outside"] = np.array([comm.allreduce(worst[0], op=MPI.MAX)])
    out["n_local"] = np.array(comm.allgather(s.ps.n))
    out["n_balanced"] = np.array([s.n_balanced])
    out["complete"] = np.array([s.neighbours.complete])
    return out


def block_run(steps=1000):
    """Rank-comparison target: a bonded block flying across the rank boundary onto the floor,
    breaking some bonds (blocks split in x at the domain's middle)."""
    comm = MPI.COMM_WORLD
    d = 0.01
    mat = Material(E=2.0e5, nu=0.25, density=1000.0, beta=1.01, damping_ratio=0.1, friction=0.5)
    box = ((0.0, 1.0), (0.0, 0.5))
    body = Body.rectangle(0.30, 0.05, 0.48, 0.15, d, mat, velocity=(3.0, -2.0))
    grains = Body.granular(0.55, 0.0, 0.70, 0.04, d, granular_material(d, k_n=2.0e5),
                           packing="square")
    s = DEMSolver(layer_for(box), box, [body, grains], walls=("left", "right", "bottom"))
    s.substeps(steps)
    out = s.gather(("x", "v", "omega"))
    out["bonds"] = np.array(s.count())
    out["n_local"] = np.array(comm.allgather(s.ps.n))
    return out


def hinged_plate(group="end", periods=2.0, theta0=0.05, E=1.0e8, samples=400):
    """A bonded plate (0.2 m x 3 rows, d = 1 cm) hanging from a hinge at its top end, let go
    at ``theta0`` from the vertical under gravity.  ``group``: 'end' holds the particles within
    1.5 d of the top end as the rigid hinge group (the rest hangs on its pore springs), 'all'
    makes the whole plate the group.  The hinge point is the top end's centre, x = 0.5, on the
    rank boundary of two ranks.  Returns the angle of the centre of mass from the vertical
    every T/``samples``, the physical-pendulum period 2 pi sqrt(I_p/(M g l)) of the discrete
    plate, and the final particles."""
    d, length = 0.01, 0.2
    mat = Material(E=E, nu=0.25, density=1000.0, beta=10.0, damping_ratio=0.1)
    point = np.array([0.5, 0.5])
    axis = np.array([math.sin(theta0), -math.cos(theta0)])   # down the plate, theta0 off the vertical
    centre = point + 0.5 * length * axis
    body = Body.inclined_plate(tuple(centre), length, 2 * d * SQRT3 / 2 + 0.5 * d, math.atan2(axis[1], axis[0]),
                               d, mat, name="plate")
    along = (body.x - point) @ axis
    mask = along < 1.5 * d if group == "end" else np.ones(body.n, bool)
    body.hinge(mask, point)
    box = ((0.0, 1.0), (0.0, 1.0))
    s = DEMSolver(layer_for(box), box, [body], walls=(), gravity=(0.0, -9.81))
    m = s.gather(("m",))["m"]
    rel = body.x - point
    inertia_p = float(np.sum(m * np.sum(rel ** 2, axis=1)) + np.sum(0.5 * m * (0.5 * d) ** 2))
    M = float(m.sum())
    l_cm = float(np.linalg.norm((m[:, None] * rel).sum(axis=0) / M))
    T = 2.0 * math.pi * math.sqrt(inertia_p / (M * 9.81 * l_cm))
    chunk = max(1, int(T / samples / s.dt_d))
    angle, t = [], []
    for _ in range(int(periods * T / (chunk * s.dt_d))):
        s.substeps(chunk)
        g = s.gather(("x",))["x"]
        c = (m[:, None] * g).sum(axis=0) / M - point
        angle.append(math.atan2(c[0], -c[1]))
        t.append(s.n_substeps * s.dt_d)
    out = s.gather(("x", "v", "omega"))
    out.update(t=np.array(t), angle=np.array(angle), T=np.array(T), n_local=np.array(MPI.COMM_WORLD.allgather(s.ps.n)),
               bonds=np.array(s.count()[0]), bonds0=np.array(s.n_bonds0), n_group=np.array(int(mask.sum())))
    return out


def leaving_run(duration=0.12):
    """A bonded bar and a few loose grains drift to the right (no gravity) through the open
    right side of the box (walls left, bottom, top); the rank boundary is at x = 0.5."""
    d = 0.01
    mat = Material(E=2.0e5, nu=0.25, density=1000.0, beta=1.5, damping_ratio=0.1, friction=0.5)
    box = ((0.0, 1.0), (0.0, 0.5))
    bar = Body.rectangle(0.60, 0.10, 0.90, 0.13, d, mat, velocity=(2.0, 0.0), name="bar")
    grains = Body.granular(0.70, 0.30, 0.90, 0.32, d, granular_material(d, k_n=2.0e5), packing="square",
                           velocity=(2.0, 0.0), name="grains")
    s = DEMSolver(layer_for(box), box, [bar, grains], walls=("left", "bottom", "top"), gravity=None)
    history = []
    for _ in range(10):
        s.substeps(int(duration / s.dt_d) // 10)
        history.append(s.diagnostics()["removed"])
    out = s.gather(("x", "v"))
    P = s.ps.pairs
    row = np.repeat(s.ps["gid"][: s.ps.n], np.diff(P.ptr))
    live = (P["kind"] == 1) & (P["state"] == 1)
    pairs = np.concatenate(MPI.COMM_WORLD.allgather(np.column_stack((row[live], P["gid"][live]))))
    out.update(removed=np.array(history), n_created=np.array(s.n_global), bonds=np.array(s.count()[0]),
               bond_pairs=pairs[np.lexsort(pairs.T[::-1])], n_local=np.array(MPI.COMM_WORLD.allgather(s.ps.n)))
    return out


def fluid_force_run(steps=2000):
    """A loose grain and a bonded block pushed by a constant f_fluid (no gravity, no walls
    touched) across the rank boundary x = 0.5; f_ext stays zero."""
    d = 0.01
    mat = Material(E=2.0e5, nu=0.25, density=1000.0, beta=1.5, damping_ratio=0.1)
    box = ((0.0, 1.0), (0.0, 0.5))
    block = Body.rectangle(0.40, 0.20, 0.46, 0.26, d, mat, name="block")
    grain = Body.granular(0.40, 0.05, 0.41, 0.06, d, granular_material(d, k_n=2.0e5), packing="square", name="grain")
    s = DEMSolver(layer_for(box), box, [block, grain], walls=("left", "right", "bottom", "top"), gravity=None)
    ps = s.ps
    assert np.all(ps["f_fluid"] == 0.0)
    a = np.array([3.0, 1.0])                        # m/s^2 on every particle
    ps["f_fluid"][: ps.n] = ps["m"][: ps.n, None] * a
    s.substeps(steps)
    out = s.gather(("x", "v", "f_fluid", "f_ext", "m"))
    out.update(t=np.array(steps * s.dt_d), a=a, n_local=np.array(MPI.COMM_WORLD.allgather(s.ps.n)))
    return out


def rigid_block(rigid=True, end=0.35, dt=1e-3, spin=2.0, grains=False, E=1e6, moves="xyθ"):
    """A block 50 x 24 mm (d = 1.25 mm, ρ = 800, E = ``E``, ζ = 0.1) thrown at (0.3, 0) m/s
    and spinning at ``spin`` rad/s from 0.1 m above the floor of a 0.4 m box (walls left,
    right, bottom; gravity), its centre on the rank boundary x = 0.2 of two ranks; it falls,
    hits the floor and bounces.  ``rigid``: ``Body(rigid=True)``, else a bonded lattice;
    ``grains``: a layer of loose disks on the floor where it lands; ``moves``: the rigid
    body's degrees of freedom (``Body(moves=...)``).  Advanced in steps of
    ``dt`` as a coupled scene's fluid steps; returns the particles at the end, the centre of
    mass and its velocity every step, the sub-steps per step and the wall force on the block
    (N/m, its particles' spring forces summed)."""
    d, rho = 0.00125, 800.0
    mat = Material(E=E, nu=0.25, density=rho, beta=10.0, damping_ratio=0.1)
    box = ((0.0, 0.4), (0.0, 0.4))
    block = Body.rectangle(0.175, 0.1, 0.225, 0.124, d, mat, rigid=rigid, velocity=(0.3, 0.0), name="block",
                           moves=moves)
    if spin:
        block.spin(spin)
    bodies = [block]
    if grains:
        bodies.append(Body.granular(0.15, 0.0, 0.3, 4 * d, d, granular_material(d, rho=2500.0, k_n=2e5),
                                    name="grains"))
    s = DEMSolver(layer_for(box), box, bodies, walls=("left", "right", "bottom"), gravity=(0.0, -9.81),
                  mass="cell")
    m = s.gather(("m", "body"))
    mine = m["body"] == 0
    M = float(m["m"][mine].sum())
    t, c, v, n_d = [], [], [], []
    clock = Clock()
    for k in range(int(round(end / dt))):
        s.advance(dt, clock)
        clock.tick(dt)
        g = s.gather(("x", "v"))
        t.append((k + 1) * dt)
        c.append((m["m"][mine, None] * g["x"][mine]).sum(axis=0) / M)
        v.append((m["m"][mine, None] * g["v"][mine]).sum(axis=0) / M)
        n_d.append(s.last_n_d)
    out = s.gather(("x", "v", "omega"))
    out.update(t=np.array(t), centre=np.array(c), velocity=np.array(v), n_d=np.array(n_d), mass=np.array(M),
               substeps=np.array(s.n_substeps), mine=mine)
    return out
