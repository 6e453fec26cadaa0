"""Scenes shared by the EDEM tests (and launched by run_mpi for the rank comparisons)."""
import math

import numpy as np
from mpi4py import MPI

from cipedem.parallel.particles import ParticleLayer
from cipedem.solid import Body, DEMSolver, Material

SQRT3 = math.sqrt(3.0)


def layer_for(box, nprocs_x=None):
    """Particle layer splitting ``box`` in x into equal blocks, one per rank."""
    comm = MPI.COMM_WORLD
    (x0, x1), (y0, y1) = box
    return ParticleLayer(comm, np.linspace(x0, x1, comm.size + 1), [y0, y1])


class Cantilever:
    """Hexagonally packed bonded beam of ``rows`` rows and length ratio L/H, clamped at x = 0.

    The clamp is the first 2.5 d; L runs from the mean centre of the last clamped particle
    of each row to the mean centre of the tip particles (the last of each row), where the
    load P acts (P / rows on each).  H = rows sqrt(3)/2 d is the height the lattice's area
    gives (each disk occupies sqrt(3)/2 d^2), I = H^3/12, mass per length rows m / d.
    """

    def __init__(self, rows=12, ratio=10.0, d=0.01, E=1.0e6, nu=0.25, rho=1000.0, zeta=0.05,
                 load=1e-4):
        self.E, self.nu, self.rho, self.d = E, nu, rho, d
        self.mat = Material(E=E, nu=nu, density=rho, beta=10.0, damping_ratio=zeta)
        h = d * SQRT3 / 2.0
        self.H = rows * h
        Lt = ratio * self.H + 2.5 * d
        y0 = 0.1
        body = Body.rectangle(0.0, y0, Lt, y0 + (rows - 1) * h + d, d, self.mat)
        body.clamp(lambda x: x[:, 0] < 2.5 * d)
        row = np.round((body.x[:, 1] - y0 - 0.5 * d) / h).astype(int)
        tip, last = [], []
        for j in range(rows):
            sel = np.nonzero(row == j)[0]
            tip.append(sel[np.argmax(body.x[sel, 0])])
            last.append(body.x[sel[body.fixed[sel] == 1], 0].max())
        self.tip = np.array(tip)
        self.L = float(body.x[self.tip, 0].mean() - np.mean(last))
        self.I = self.H ** 3 / 12.0
        self.P = load * E * self.H ** 3 / self.L ** 2
        body.f_ext[self.tip, 1] = -self.P / rows
        self.body = body
        self.y_tip0 = float(body.x[self.tip, 1].mean())
        self.delta_eb = self.P * self.L ** 3 / (3.0 * E * self.I)
        G = E / (2.0 * (1.0 + nu))
        self.delta_timoshenko = self.delta_eb + self.P * self.L / (5.0 / 6.0 * G * self.H)
        m = rho * math.pi * (0.5 * d) ** 2
        self.rhoA = m * rows / d
        self.omega1 = 1.875104069 ** 2 * math.sqrt(E * self.I / (self.rhoA * self.L ** 4))
        self.box = ((0.0, Lt + 0.1), (0.0, 0.3))

    def solver(self, **kw):
        return DEMSolver(layer_for(self.box), self.box, [self.body], walls=(), gravity=None, **kw)

    def tip_deflection(self, s):
        g = s.gather(("x",))
        return float(g["x"][self.tip, 1].mean() - self.y_tip0)


def granular_material(d=0.002, restitution=0.5, friction=0.5, rho=2500.0, k_n=1.0e5):
    """Linear spring-dashpot grains: k_s = 2/7 k_n, zeta for the given restitution."""
    from cipedem.solid import damping_ratio_for_restitution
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
                     dt=contact_dt(mat, d), skin=0.5 * d, **kw)


def granular_run(steps=1000, split=None):
    """Rank-comparison target: the column collapse, rank blocks split at x = ``split``."""
    comm = MPI.COMM_WORLD
    d, wide = 0.002, 15
    W = wide * 1.1 * d
    edges = None
    if split is not None:
        edges = np.concatenate(([0.0], split * W + np.arange(comm.size - 1) * 2 * d, [4 * W]))
    s = granular_collapse(wide=wide, d=d, edges=edges)
    s.run(steps)
    out = s.gather(("x", "v", "omega"))
    out["n_local"] = np.array(comm.allgather(s.ps.n))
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
    s.run(steps)
    out = s.gather(("x", "v", "omega"))
    out["bonds"] = np.array(s.count())
    out["n_local"] = np.array(comm.allgather(s.ps.n))
    return out
