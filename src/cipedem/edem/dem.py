"""The EDEM stage: bonded and loose disks, parallel through the particle layer.

One sub-step of length dt_d (DESIGN.md §2.2, §2.4; paper eqs. 12-30):

1. forces: pore springs (bonds) and element springs (contacts) of every owned particle
   against owned and ghost partners, and the domain walls (``kernels.dem.pair_forces``);
2. explicit update: velocity, then displacement and rotation (``kernels.dem.integrate``);
3. ghosts: either refresh the positions and increments of the existing ghosts (LAMMPS
   "forward"), or - when some particle has moved more than half the skin since the last
   build - migrate the leavers with their pair rows, rebuild the ghost
   layer and the pair lists (``kernels.dem.build_pairs``: cell lists, history carried over
   by partner gid).

Rank independence: every pair is evaluated on both sides, each side keeping its own copy
of the pair history, and each owned particle sums over a row sorted by partner gid, so
a DEM-only run gives bitwise the same positions and velocities on any number of ranks
(see ``kernels.dem``).  The rebuild decision is a global reduction, so all ranks migrate
together.

Time step: the explicit update with the dashpot on the previous step's velocity (eqs. 14,
25-30) is stable for omega dt < 2 (sqrt(1 + xi^2) - xi) in a mode of frequency omega and
damping ratio xi (Jury's test of x^{n+1} - 2x^n + x^{n-1} = -W^2 x^n - 2 xi W (x^n - x^{n-1}),
W = omega dt).  The highest frequency is bounded by Gershgorin:
omega_max^2 <= 2 z (k_n + 2 k_s)_max / m_min (z = 6 partners in a dense 2D packing; the
factor 2 on k_s covers the rotational degree of freedom, I = m r^2/2); the dashpots
eta = 2 zeta sqrt(m_eff k) are stiffness-proportional, so that mode's damping ratio is
xi = zeta omega_max / omega_pair with omega_pair = sqrt(2 k_n / m_min) (a pair, m_eff = m/2).
dt_crit = 2/omega_max (sqrt(1 + xi^2) - xi) ("stiffest spring, smallest mass"); a
bonded lattice is stable at dt_crit and unstable at about 1.3-1.5 dt_crit without damping
(tests/solid/test_errors.py).  dt above dt_crit is refused; by default dt = ``safety`` *
dt_crit.

Ghost width: the longest interaction is an intact pore spring at its breaking length,
beta (r_i + r_j)(1 + bond_tolerance), or a contact candidate at r_i + r_j + skin; the
ghost layer must be at least max(beta (1 + tol) 2 r_max, 2 r_max) + skin.
"""
from __future__ import annotations

import math
from typing import Iterable, Optional, Sequence

import numpy as np

from ..errors import SimulationStopped
from ..kernels import dem as K
from ..parallel.particles import ParticleLayer, ParticleSet
from .bodies import Body
from .materials import MaterialTable

F8, I8, I32 = np.float64, np.int8, np.int32

FIELDS = {
    "v": (F8, (2,)), "dx": (F8, (2,)), "theta": F8, "omega": F8, "dth": F8,
    "r": F8, "rho": F8, "m": F8, "inertia": F8, "mat": I32, "body": I32,
    "bonded": I8, "fixed": I8, "f_ext": (F8, (2,)),
    "w_state": (I8, (4,)), "w_en": (F8, (4,)), "w_es": (F8, (4,)),
    "n_bonds": F8,
}
PAIR_FIELDS = {"kind": I8, "state": I8, "e_n": F8, "e_s": F8, "L0": F8}
#: fields a ghost needs (static ones at the build, the dynamic ones also at every refresh)
GHOST_FIELDS = ("r", "m", "mat", "body", "bonded", "dx", "dth")
REFRESH_FIELDS = ("x", "dx", "dth")
WALLS = ("left", "right", "bottom", "top")
#: partners of a particle in a dense 2D packing (hexagonal)
Z_MAX = 6


class DEMSolver:
    """Explicit EDEM of the particles of ``bodies`` in the box ``box`` = ((x0, x1), (y0, y1)).

    Parameters
    ----------
    layer : ParticleLayer (migration, ghosts, reductions); its blocks cover ``box``
    box : domain extent (m); the sides named in ``walls`` are contact walls
    bodies : list of :class:`~cipedem.solid.bodies.Body` (global ids in this order)
    gravity : (gx, gy) m/s^2, or None for no gravity
    dt : sub-step dt_d (s); default ``safety`` * dt_crit; above dt_crit is an error
    skin : neighbour-list skin (m); default half the smallest diameter
    ghost_width : ghost-layer width (m); default the smallest that is safe
    damping : background (mass-proportional) damping rate gamma (1/s), 0 by default
    bond_tolerance : pore springs join neighbours with L <= (r_i + r_j)(1 + tol) at start
    mass : 'disk' (m = rho pi r^2, default) or 'cell' (m = rho times the area a disk occupies
        in its packing, sqrt(3)/2 d^2 hexagonal: a body then has the mass rho times its area,
        which the coupling's phi_s = 1 in a full cell implies, DESIGN.md §2.3)

    Attributes: ``ps`` the ParticleSet (owned, then ghosts; fields ``FIELDS``, pair columns
    ``PAIR_FIELDS``); ``F``, ``M`` the spring forces and moments on the owned particles in
    the last step (work arrays, rebuilt with the neighbour lists, not migrated); ``dt``,
    ``dt_crit``, ``time``, ``step_count``, ``n_rebuilds``, ``n_broken``.
    """

    def __init__(self, layer: ParticleLayer, box, bodies: Sequence[Body],
                 walls: Iterable[str] = ("left", "right", "bottom"),
                 gravity=(0.0, -9.81), dt: Optional[float] = None, skin: Optional[float] = None,
                 ghost_width: Optional[float] = None, damping: float = 0.0,
                 bond_tolerance: float = 0.01, safety: float = 0.5, mass: str = "disk"):
        self.layer = layer
        (x0, x1), (y0, y1) = box
        self.box = np.array([x0, x1, y0, y1], dtype=float)
        walls = tuple(walls)
        for w in walls:
            if w not in WALLS:
                raise ValueError(f"walls: unknown side {w!r}, expected some of {WALLS}")
        self.walls = np.array([w in walls for w in WALLS], dtype=np.int8)
        if not bodies:
            raise ValueError("bodies: at least one body is needed")
        for b in bodies:
            # a disk may touch a wall with a small overlap (a settled packing); 10 % of r
            lo = (b.x - 0.9 * b.r[:, None]).min(axis=0)
            hi = (b.x + 0.9 * b.r[:, None]).max(axis=0)
            if lo[0] < x0 or hi[0] > x1 or lo[1] < y0 or hi[1] > y1:
                raise ValueError(f"bodies: body {b.name!r} spans x [{lo[0]:.6g}, {hi[0]:.6g}], "
                                 f"y [{lo[1]:.6g}, {hi[1]:.6g}], outside the domain {box}")
        if not (bond_tolerance >= 0):
            raise ValueError(f"bond_tolerance must be >= 0, got {bond_tolerance}")
        mats = []
        for b in bodies:
            if all(b.material is not m for m in mats):
                mats.append(b.material)
        self.table = MaterialTable(mats)
        self.gravity = np.zeros(2) if gravity is None else np.asarray(gravity, dtype=float)
        self.gamma = float(damping)
        if self.gamma < 0:
            raise ValueError(f"damping must be >= 0, got {damping}")

        r_all = np.concatenate([b.r for b in bodies])
        rho_all = np.concatenate([np.full(b.n, b.material.density) for b in bodies])
        if mass not in ("disk", "cell"):
            raise ValueError(f"mass must be 'disk' or 'cell', got {mass!r}")
        if mass == "disk":                               # the disk's own area per unit depth
            m_all = rho_all * math.pi * r_all ** 2
        else:                                            # the area the disk occupies in its packing
            m_all = rho_all * np.concatenate([np.full(b.n, b.cell_area) for b in bodies])
        r_max, r_min = float(r_all.max()), float(r_all.min())
        # --- stability limit (module docstring)
        m_min = float(m_all.min())
        k_eff = max(mt.k_n + 2.0 * mt.k_s for mt in mats)
        omega_max = math.sqrt(2.0 * Z_MAX * k_eff / m_min)
        omega_pair = math.sqrt(2.0 * max(mt.k_n for mt in mats) / m_min)
        xi = max(mt.damping_ratio for mt in mats) * omega_max / omega_pair
        self.dt_crit = 2.0 / omega_max * (math.sqrt(1.0 + xi * xi) - xi)
        if dt is None:
            dt = safety * self.dt_crit
        if not (0 < dt <= self.dt_crit):
            raise ValueError(f"dt = {dt:.6g} s must be > 0 and not above the stability limit "
                             f"dt_crit = {self.dt_crit:.6g} s (stiffest spring, smallest mass)")
        self.dt = float(dt)
        self._dt_last = self.dt
        # --- neighbour skin and ghost width
        self.skin = float(skin) if skin is not None else r_min
        if not (self.skin > 0):
            raise ValueError(f"skin must be > 0, got {skin}")
        beta_max = max((b.material.beta for b in bodies if b.bonded), default=1.0)
        self.bond_tolerance = float(bond_tolerance)
        reach = max(2.0 * r_max, beta_max * (1.0 + bond_tolerance) * 2.0 * r_max)
        self.ghost_needed = reach + self.skin
        if ghost_width is None:
            ghost_width = self.ghost_needed
        if ghost_width < self.ghost_needed:
            raise ValueError(f"ghost_width = {ghost_width:.6g} m is thinner than the longest "
                             f"interaction plus skin, {self.ghost_needed:.6g} m")
        if layer.comm.size > 1 and ghost_width > layer.min_block:
            raise ValueError(f"ghost_width = {ghost_width:.6g} m exceeds the narrowest rank block "
                             f"{layer.min_block:.6g} m: use fewer ranks or smaller particles")
        self.ghost_width = float(ghost_width)

        # --- particles: rank 0 creates them, migration distributes them
        ps = ParticleSet.empty(layer.comm, fields=FIELDS, pair_fields=PAIR_FIELDS)
        if layer.comm.rank == 0:
            x = np.concatenate([b.x for b in bodies])
            mat = np.concatenate([np.full(b.n, mats.index(b.material)) for b in bodies])
            ps.append(gid=np.arange(len(x), dtype=np.int64), x=x,
                      v=np.concatenate([b.v for b in bodies]),
                      omega=np.concatenate([b.omega for b in bodies]), r=r_all, rho=rho_all, m=m_all,
                      inertia=0.5 * m_all * r_all ** 2, mat=mat,
                      body=np.concatenate([np.full(b.n, k) for k, b in enumerate(bodies)]),
                      bonded=np.concatenate([np.full(b.n, b.bonded) for b in bodies]),
                      fixed=np.concatenate([b.fixed for b in bodies]),
                      f_ext=np.concatenate([b.f_ext for b in bodies]))
        self.ps = ps
        self.n_global = int(layer.sum(ps.n))
        layer.migrate(ps)
        self._build_ghosts()
        # pore springs at start (eqs. 31-32: natural length = initial distance)
        ptr, pgid, L0 = K.create_bonds(ps.n, ps.n_total, ps["x"], ps["r"], ps["gid"],
                                       ps["body"], ps["bonded"], self.bond_tolerance)
        ps.set_pairs(ptr, gid=pgid, kind=np.ones(len(pgid), I8), state=np.ones(len(pgid), I8),
                     L0=L0)
        self._build_pairs()
        self.n_bonds0 = self.count()[0]
        self.step_count = 0
        self.time = 0.0
        self.n_rebuilds = 0
        self.n_broken = 0

    # ------------------------------------------------------------------ state
    def _build_pairs(self) -> int:
        ps, P = self.ps, self.ps.pairs
        (ptr, pgid, self.pj, kind, state, e_n, e_s, L0, self.link, dropped) = K.build_pairs(
            ps.n, ps.n_total, ps["x"], ps["r"], ps["gid"], self.skin, P.ptr, P["gid"],
            P["kind"], P["state"], P["e_n"], P["e_s"], P["L0"])
        ps.set_pairs(ptr, gid=pgid, kind=kind, state=state, e_n=e_n, e_s=e_s, L0=L0)
        # per-step work arrays of the owned particles (not migrated: rebuilt here)
        self.x_build = ps["x"][: ps.n].copy()
        self.F = np.zeros((ps.n, 2))
        self.M = np.zeros(ps.n)
        return dropped

    def check_state(self) -> None:
        """Stop cleanly (SimulationStopped, a RuntimeError, on every rank) on NaN or a runaway
        particle, one that moved more than its radius in one step (contacts would be missed)."""
        ps = self.ps
        n = ps.n
        step2 = np.max(np.sum(ps["dx"][:n] ** 2, axis=1) / ps["r"][:n] ** 2) if n else 0.0
        finite = bool(np.all(np.isfinite(ps["x"][:n]))) and np.isfinite(step2)
        worst = self.layer.max(math.inf if not finite else float(step2))
        if not worst <= 1.0:
            raise SimulationStopped(f"EDEM stopped at step {self.step_count} (t = {self.time:.6e} s): "
                               + ("NaN in the particle state" if worst == math.inf else
                                  f"a particle moved {math.sqrt(worst):.3g} radii in one step "
                                  f"(runaway velocity; dt_d = {self.dt:.3e} s too large?)"))

    def _build_ghosts(self) -> None:
        self.plan = self.layer.build_ghosts(self.ps, self.ghost_width, fields=GHOST_FIELDS)

    def rebuild(self) -> None:
        """Migrate, rebuild the ghost layer and the pair lists (LAMMPS exchange + borders)."""
        self.check_state()
        self.layer.migrate(self.ps)
        self._build_ghosts()
        self._build_pairs()
        self.n_rebuilds += 1

    # ------------------------------------------------------------------ step
    def step(self) -> None:
        """One EDEM sub-step dt_d (module docstring)."""
        ps, P, t = self.ps, self.ps.pairs, self.table
        n = ps.n
        broken = K.pair_forces(n, ps["x"], ps["dx"], ps["dth"], ps["r"], ps["m"], ps["mat"],
                               P.ptr, self.pj, P["kind"], P["state"], P["e_n"], P["e_s"],
                               P["L0"], self.link, t.kn, t.ks, t.cn, t.cs, t.mu, t.kn_b, t.ks_b, t.cn_b,
                               t.cs_b, t.beta, self.walls, self.box, ps["w_state"],
                               ps["w_en"], ps["w_es"], self._dt_last, self.F, self.M)
        d2 = K.integrate(n, ps["x"], ps["v"], ps["theta"], ps["omega"], ps["dx"], ps["dth"],
                         self.F, self.M, ps["f_ext"], ps["m"], ps["inertia"], ps["fixed"],
                         self.gravity[0], self.gravity[1], self.gamma, self.dt, self.x_build)
        # one reduction decides for every rank: somebody moved beyond half the skin
        # (NaN counts as infinitely far, so a blow-up is caught by the rebuild's check)
        self.n_broken += broken
        if not d2 <= (0.5 * self.skin) ** 2:
            d2 = math.inf
        if self.layer.max(d2) > (0.5 * self.skin) ** 2:
            self.rebuild()
        else:
            # LAMMPS "forward": new x, dx, dth of the existing ghosts, one message
            self.layer.refresh_ghosts(self.ps, self.plan, REFRESH_FIELDS)
        # the dashpots of the next step divide dx by the dt that produced it (eqs. 14, 17)
        self._dt_last = self.dt
        self.step_count += 1
        self.time += self.dt

    def run(self, n_steps: int) -> None:
        for _ in range(int(n_steps)):
            self.step()

    def advance(self, dt_c: float) -> int:
        """Advance by a fluid step dt_c in N_d = ceil(dt_c/dt_d) equal sub-steps (eq. 40)."""
        n_d = max(1, math.ceil(dt_c / self.dt * (1.0 - 1e-12)))
        dt_keep = self.dt
        self.dt = dt_c / n_d
        try:
            self.run(n_d)
        finally:
            self.dt = dt_keep
        return n_d

    # ------------------------------------------------------------ diagnostics
    def kinetic_energy(self) -> float:
        ps = self.ps
        return float(self.layer.sum(K.kinetic_energy(ps.n, ps["v"], ps["omega"], ps["m"],
                                                     ps["inertia"])))

    def count(self):
        """Global (intact bonds, touching contacts), each pair counted once."""
        P = self.ps.pairs
        nb, nc = K.count_pairs(self.ps.n, P.ptr, P["kind"], P["state"])
        return int(self.layer.sum(nb)) // 2, int(self.layer.sum(nc)) // 2

    def update_bond_counts(self) -> None:
        """Per-particle count of intact bonds into the float field ``n_bonds`` (output)."""
        ps, P = self.ps, self.ps.pairs
        live = ((P["kind"] == 1) & (P["state"] == 1)).astype(float)
        row = np.repeat(np.arange(ps.n), np.diff(P.ptr))
        ps["n_bonds"][: ps.n] = np.bincount(row, weights=live, minlength=ps.n)

    #: particle fields written to the HDF5/XDMF output (float fields and the gid)
    OUTPUT_FIELDS = ("x", "v", "omega", "theta", "r", "n_bonds")

    def write(self, writer) -> None:
        """Write the owned particles at the current step (``cipedem.io.Writer``, collective)."""
        _, particles, names = self.output()
        writer.write(self.step_count, self.time, particles=particles, particle_fields=names)

    # ------------------------------------------- stage protocol (cipedem.simulation)
    def output(self):
        """(fields, particles, names) for the driver's output records."""
        self.update_bond_counts()
        return {}, self.ps, self.OUTPUT_FIELDS

    def diagnostics(self) -> dict:
        nb, nc = self.count()
        return {"KE": self.kinetic_energy(), "bonds": nb, "contacts": nc, "rebuilds": self.n_rebuilds}

    def describe(self) -> str:
        return (f"EDEM: {self.ps.global_count()} disks, dt_d = {self.dt:.3e} s "
                f"(limit {self.dt_crit:.3e} s), {self.n_bonds0} pore springs at start, "
                f"ghost width {self.ghost_width:.4g} m, skin {self.skin:.4g} m")

    def gather(self, names=("x", "v")):
        """All particles sorted by gid (every rank gets the same arrays)."""
        return self.layer.gather(self.ps, names)

    def log(self) -> str:
        """One diagnostic line; collective (call it on every rank, print on one)."""
        d = self.diagnostics()
        return (f"step {self.step_count:7d}  t = {self.time:.6e} s  dt_d = {self.dt:.3e} s  "
                f"KE = {d['KE']:.6e} J/m  bonds = {d['bonds']} / {self.n_bonds0}  "
                f"contacts = {d['contacts']}  rebuilds = {d['rebuilds']}")
