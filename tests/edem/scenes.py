"""Scenes shared by the EDEM tests (and launched by run_mpi for the rank comparisons)."""
import math

import numpy as np
from mpi4py import MPI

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


def granular_run(steps=1000, split=None):
    """Rank-comparison target: the column collapse, rank blocks split at x = ``split``."""
    comm = MPI.COMM_WORLD
    d, wide = 0.002, 15
    W = wide * 1.1 * d
    edges = None
    if split is not None:
        edges = np.concatenate(([0.0], split * W + np.arange(comm.size - 1) * 2 * d, [4 * W]))
    s = granular_collapse(wide=wide, d=d, edges=edges)
    s.substeps(steps)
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
    s.substeps(steps)
    out = s.gather(("x", "v", "omega"))
    out["bonds"] = np.array(s.count())
    out["n_local"] = np.array(comm.allgather(s.ps.n))
    return out
