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
