"""The EDEM stage: bonded and loose disks, sub-stepping inside a fluid step.

One sub-step of length Δt_d (docs/method.md §2, §4; paper eqs. 12-30):

1. forces: pore springs (bonds) and element springs (contacts) of every owned particle
   against owned and ghost partners, and the domain walls (:mod:`cipedem.edem.forces`);
2. explicit update: velocity, then displacement and rotation, supports and rigid groups
   (hinge groups and rigid bodies)
   (:mod:`cipedem.edem.integration`);
3. neighbours: either refresh the ghosts' x, dx, dth (LAMMPS "forward"), or - when some
   particle has moved more than half the skin since the last build, or left the box through
   an open side - remove the leavers, migrate, rebuild the ghost layer and the pair lists
   (:mod:`cipedem.edem.neighbours`).

:meth:`DEMSolver.advance` runs N_d = ceil(Δt/Δt_d) equal sub-steps of a fluid step Δt
(eq. 40); the sub-step is passed to the kernels, never kept.  Δt_d comes from the rules of
:mod:`cipedem.edem.timestep`, per body.

One algorithm on any number of ranks (:meth:`DEMSolver.substeps`), as PetClaw's solver is
PyClaw's with the exchanges made parallel: numba runs the sub-steps up to the next message,
then the message goes.  There are three: the rigid groups' sums over ranks, between a
sub-step's forces and its motion; the ghost refresh after a sub-step, which carries the
rebuild decision (each rank's largest displacement) when every rank is a neighbour of every
other, else a one-float reduction takes it first; and the rebuild when it is due.  On one rank
the first two are no-ops, so one numba call runs every sub-step up to a rebuild; on several
ranks a call is one sub-step (half of one with rigid groups).

Rank independence: every pair is evaluated as if from both sides, each side keeping its own
copy of the pair history (a pair of two owned particles is computed once and both copies
written: from either side the numbers are bitwise the same), and each owned particle sums
over a row sorted by partner gid, so a
DEM-only run gives bitwise the same positions and velocities on any number of ranks
(:mod:`cipedem.kernels.edem_forces`); the rigid groups' sums run in gid order too.

For the coupling: the fluid force on each particle goes into the field ``f_fluid``
(N per m depth, (n, 2)), which every sub-step adds to the spring forces, the user load
``f_ext`` and gravity; ``area`` is the lattice area each disk occupies (for phi_s, eq. 33);
``dx`` is the last sub-step's displacement.
"""
from __future__ import annotations

import math
from typing import Dict, Iterable, Optional, Sequence

import numpy as np

from ..errors import SimulationStopped
from ..kernels.edem_integration import kinetic_energy, rigid_approach, rigid_velocities, run_substeps, worst_motion
from ..kernels.edem_neighbours import worst_overlap
from ..parallel.particles import ParticleLayer, ParticleSet
from ..stage import BaseStage, Record, State
from .bodies import Body
from .forces import SIDES, WALL_NORMALS, SpringForces
from .integration import Integrator, rigid_groups
from .neighbours import NeighbourList
from .timestep import body_limits

F8, I8, I32, I64 = np.float64, np.int8, np.int32, np.int64

FIELDS = {
    "v": (F8, (2,)), "dx": (F8, (2,)), "theta": F8, "omega": F8, "dth": F8,
    "r": F8, "rho": F8, "m": F8, "inertia": F8, "area": F8, "mat": I32, "body": I32,
    "bonded": I8, "fixed": I8, "f_ext": (F8, (2,)), "f_fluid": (F8, (2,)),
    "w_state": (I8, (4,)), "w_en": (F8, (4,)), "w_es": (F8, (4,)),
    "n_bonds": F8, "strain": F8, "x_build": (F8, (2,)), "group": I32, "group_slot": I64,
}
PAIR_FIELDS = {"kind": I8, "state": I8, "e_n": F8, "e_s": F8, "L0": F8}
#: a disk may overlap a wall (or a disk of another body) at start by this fraction of its
#: radius (a settled packing pressed on the floor); more is refused
START_OVERLAP = 0.1


class DEMSolver(BaseStage):
    """Explicit EDEM of the particles of ``bodies`` in the box ``box`` = ((x0, x1), (y0, y1)).

    Parameters
    ----------
    layer : ParticleLayer (migration, ghosts, reductions); its blocks cover ``box``
    box : domain extent (m)
    bodies : list of :class:`~cipedem.edem.bodies.Body` (global ids in this order)
    walls : the sides of the box that are contact walls; on the other sides particles whose
        centre leaves the box are removed (open and outflow sides of a coupled scene)
    gravity : (gx, gy) m/s^2, or None for no gravity
    dt_d : sub-step Δt_d (s); default the smallest of the bodies' rules
        (:mod:`cipedem.edem.timestep`); above the smallest limit is an error
    skin : neighbour-list skin (m); default half the smallest diameter
    ghost_width : ghost-layer width (m); default the smallest that is safe
    damping : background (mass-proportional) damping rate gamma (1/s), 0 by default
    bond_tolerance : pore springs join neighbours with L <= (r_i + r_j)(1 + tol) at start
    safety : sub-step of a bonded body as a fraction of its lattice's stability bound (the bound
        is sharp, :mod:`cipedem.edem.timestep`; the margin is for large deformations)
    mass : 'disk' (m = rho pi r^2, default) or 'cell' (m = rho times the area a disk occupies
        in its packing, sqrt(3)/2 d^2 hexagonal: a body then has the mass rho times its area,
        which the coupling's phi_s = 1 in a full cell implies, docs/method.md §3)
    balance : particle-only scenes with rank blocks in x: at a neighbour rebuild, move the
        blocks' x breakpoints so that each holds about as many particles
        (:meth:`ParticleLayer.balance_x`, when the fullest holds 5 % more than the mean).
        The results do not change (a DEM-only run is bitwise the same on any blocks); a
        coupled scene keeps the grid's blocks (False, the default)
    migrate_margin : how far (m) an owned particle's centre may lie outside its rank's block
        before a rebuild migrates it (:meth:`ParticleLayer.migrate` with ``margin``; the ghost
        layer is that much wider).  Most rebuilds then move no particle and keep every rank's
        rows as they are.  Default: two largest diameters with ``balance`` (particle-only
        scenes), else 0: a coupled scene's particles stay in the block whose grid cells
        (ghosts included) take their deposits.  The results do not depend on it (bitwise)

    Attributes: ``ps`` the ParticleSet (owned, then ghosts; fields ``FIELDS``, pair columns
    ``PAIR_FIELDS``), ``layer``, ``neighbours`` (pair lists: ``partner``, ``link``),
    ``forces`` (``F``, ``M`` of the last sub-step), ``integrator``, ``limits`` (the sub-step
    rule of every body), ``dt_d``, ``dt_d_limit``, counters ``n_substeps``,
    ``last_n_d``, ``n_broken`` and, on ``neighbours``, ``n_rebuilds``, ``n_removed``.
    """

    name = "edem"
    #: particle fields written to the output records
    OUTPUT_FIELDS = ("x", "v", "omega", "theta", "r", "body", "n_bonds", "strain", "f_fluid")

    def __init__(self, layer: ParticleLayer, box, bodies: Sequence[Body],
                 walls: Iterable[str] = ("left", "right", "bottom"),
                 gravity=(0.0, -9.81), dt_d: Optional[float] = None, skin: Optional[float] = None,
                 ghost_width: Optional[float] = None, damping: float = 0.0,
                 bond_tolerance: float = 0.01, safety: float = 0.7, mass: str = "disk",
                 balance: bool = False, migrate_margin: Optional[float] = None):
        self.layer = layer
        self.balance = bool(balance)
        #: neighbour rebuilds at which ``balance`` moved the rank blocks
        self.n_balanced = 0
        (x0, x1), (y0, y1) = box
        self.box = np.array([x0, x1, y0, y1], dtype=float)
        walls = tuple(walls)
        if not bodies:
            raise ValueError("bodies: at least one body is needed")
        mats = []
        for b in bodies:
            if all(b.material is not m for m in mats):
                mats.append(b.material)
        self.forces = SpringForces(mats, walls, self.box)
        open_sides = 1 - self.forces.active
        self._check_bodies(bodies, box)
        if not (bond_tolerance >= 0):
            raise ValueError(f"bond_tolerance must be >= 0, got {bond_tolerance}")
        if not (0 < safety <= 1):
            raise ValueError(f"safety must be in (0, 1], got {safety}")
        if mass not in ("disk", "cell"):
            raise ValueError(f"mass must be 'disk' or 'cell', got {mass!r}")
        offsets = np.concatenate(([0], np.cumsum([b.n for b in bodies]))).astype(np.int64)

        r_all = np.concatenate([b.r for b in bodies])
        rho_all = np.concatenate([np.full(b.n, b.material.density) for b in bodies])
        area_all = np.concatenate([b.area for b in bodies])
        if mass == "disk":                               # the disk's own area per unit depth
            m_all = rho_all * math.pi * r_all ** 2
        else:                                            # the area the disk occupies in its packing
            m_all = rho_all * area_all
        r_max, r_min = float(r_all.max()), float(r_all.min())
        self.r_max = r_max
        masses = [m_all[offsets[k]:offsets[k + 1]] for k in range(len(bodies))]
        groups, group_gids = rigid_groups(bodies, offsets[:-1], masses)
        self.integrator = Integrator(layer, gravity, damping, groups, open_sides)

        # --- sub-step: the rule of every body and pair of bodies (timestep.py)
        mat_index = [mats.index(b.material) for b in bodies]
        self.limits = body_limits(bodies, masses, self.forces.table, mat_index, safety, float(bond_tolerance),
                                  [WALL_NORMALS[w] for w in walls])
        binding = min(self.limits, key=lambda lim: lim.limit)
        self.dt_d_limit = binding.limit
        # a rigid body's contact rules apply while a contact may act (advance): the sub-step is
        # chosen per fluid step unless the user fixed it
        self.adaptive = dt_d is None and any(lim.contact_only for lim in self.limits)
        self.dt_d_always = min((lim.default for lim in self.limits if not lim.contact_only), default=math.inf)
        self.dt_d_contact = min((lim.default for lim in self.limits if lim.contact_only), default=math.inf)
        if dt_d is None:
            dt_d = min(lim.default for lim in self.limits)
        if not (0 < dt_d <= self.dt_d_limit):
            raise ValueError(f"dt_d = {dt_d:.6g} s must be > 0 and not above the limit "
                             f"{self.dt_d_limit:.6g} s of {binding.describe()}")
        self.dt_d = float(dt_d)
        # --- neighbour skin and ghost width
        skin = float(skin) if skin is not None else r_min
        if not (skin > 0):
            raise ValueError(f"skin must be > 0, got {skin}")
        beta_max = max((b.material.beta for b in bodies if b.bonded and not b.rigid), default=1.0)
        self.bond_tolerance = float(bond_tolerance)
        reach = max(2.0 * r_max, beta_max * (1.0 + bond_tolerance) * 2.0 * r_max)
        self.ghost_needed = reach + skin
        if ghost_width is None:
            ghost_width = self.ghost_needed
        if ghost_width < self.ghost_needed:
            raise ValueError(f"ghost_width = {ghost_width:.6g} m is thinner than the longest "
                             f"interaction (the longest unbroken pore spring, beta_max = {beta_max:g}) "
                             f"plus the skin, {self.ghost_needed:.6g} m")
        if ghost_width > layer.max_ghost_width:
            raise ValueError(f"ghost_width = {ghost_width:.6g} m exceeds the narrowest rank block "
                             f"{layer.max_ghost_width:.6g} m: use fewer ranks or smaller particles")
        if migrate_margin is None:
            # automatic: up to two diameters, as far as the narrowest block leaves room
            room = layer.max_ghost_width - ghost_width
            migrate_margin = max(0.0, min(4.0 * r_max, room)) if self.balance else 0.0
        migrate_margin = float(migrate_margin)
        if not (0.0 <= migrate_margin < math.inf):
            raise ValueError(f"migrate_margin must be a finite length >= 0 (m), got {migrate_margin}")
        if ghost_width + migrate_margin > layer.max_ghost_width:
            # a particle that far outside its block, plus its reach, would pass the neighbour
            raise ValueError(f"ghost_width + migrate_margin = {ghost_width + migrate_margin:.6g} m exceeds the "
                             f"narrowest rank block {layer.max_ghost_width:.6g} m: use a smaller migrate_margin, "
                             f"fewer ranks or smaller particles")
        self.neighbours = NeighbourList(layer, skin, ghost_width, self.box, open_sides, margin=migrate_margin,
                                        rigid_bodies=[b.rigid for b in bodies])

        # --- particles: rank 0 creates them, migration distributes them
        ps = ParticleSet.empty(layer.comm, fields=FIELDS, pair_fields=PAIR_FIELDS)
        if layer.rank0:
            x = np.concatenate([b.x for b in bodies])
            n = len(x)
            group, slot = np.full(n, -1, np.int32), np.full(n, -1, np.int64)
            for h, g in enumerate(group_gids):
                group[g] = h
                slot[g] = groups.offsets[h] + np.arange(len(g))
            ps.append(gid=np.arange(n, dtype=np.int64), x=x,
                      v=np.concatenate([b.v for b in bodies]),
                      omega=np.concatenate([b.omega for b in bodies]), r=r_all, rho=rho_all, m=m_all,
                      inertia=0.5 * m_all * r_all ** 2, area=area_all,
                      mat=np.concatenate([np.full(b.n, a) for b, a in zip(bodies, mat_index)]),
                      body=np.concatenate([np.full(b.n, k) for k, b in enumerate(bodies)]),
                      bonded=np.concatenate([np.full(b.n, b.bonded) for b in bodies]),
                      fixed=np.concatenate([b.fixed for b in bodies]),
                      f_ext=np.concatenate([b.f_ext for b in bodies]), x_build=x,
                      group=group, group_slot=slot)
        self.ps = ps
        self.bodies = [(b.name, b.n, "rigid" if b.rigid else "bonded" if b.bonded else "loose") for b in bodies]
        self.n_global = int(offsets[-1])
        layer.migrate(ps)
        self.neighbours.build_ghosts(ps)
        self.neighbours.create_bonds(ps, self.bond_tolerance, [not b.rigid for b in bodies])   # eqs. 31-32
        self.neighbours.build_pairs(ps)
        self._ready()
        rigid_velocities(ps.n, self._particles, groups)   # a rigid body starts in rigid motion
        self.n_bonds0 = self.count()[0]
        self.n_substeps = 0
        self.last_n_d = 0            # N_d of the last advance(dt)
        self.n_broken = 0

    # ---------------------------------------------------------------- checks
    def _check_bodies(self, bodies, box):
        """Every body inside the box (a disk may overlap a wall by START_OVERLAP of its
        radius), no two bodies overlapping, before any work."""
        (x0, x1), (y0, y1) = box
        for b in bodies:
            lo = (b.x - (1.0 - START_OVERLAP) * b.r[:, None]).min(axis=0)
            hi = (b.x + (1.0 - START_OVERLAP) * b.r[:, None]).max(axis=0)
            for side, bad in zip(SIDES, (lo[0] < x0, hi[0] > x1, lo[1] < y0, hi[1] > y1)):
                if bad:
                    what = "overlaps the wall" if self.forces.active[SIDES.index(side)] else "crosses the open side"
                    raise ValueError(f"bodies: body {b.name!r} (x in [{lo[0]:.6g}, {hi[0]:.6g}], y in "
                                     f"[{lo[1]:.6g}, {hi[1]:.6g}] to {1 - START_OVERLAP:g} r) {what} "
                                     f"{side} of the domain {box} at start")
        if len(bodies) > 1:
            x = np.concatenate([b.x for b in bodies])
            r = np.concatenate([b.r for b in bodies])
            body = np.concatenate([np.full(b.n, k, np.int64) for k, b in enumerate(bodies)])
            count, i, j, depth = worst_overlap(len(x), x, r, body, START_OVERLAP)
            if count:
                raise ValueError(f"bodies: {count} disk pairs of bodies {bodies[body[i]].name!r} and "
                                 f"{bodies[body[j]].name!r} overlap at start (deepest {depth:.3g} m at "
                                 f"({x[i, 0]:.4g}, {x[i, 1]:.4g}) m, more than {START_OVERLAP:g} r)")

    def _motion_check(self, when: str) -> None:
        """Stop cleanly (SimulationStopped on every rank) on a non-finite particle state or a
        runaway particle (one that moved more than its radius in a sub-step: contacts would
        be missed).  Collective; the message names the particle."""
        ps = self.ps
        k, worst = worst_motion(ps.n, ps["x"], ps["v"], ps["dx"], ps["r"], ps["fixed"])
        if self.layer.max(worst) <= 1.0:
            return
        row = np.array([worst, -1.0, np.nan, np.nan, np.nan])
        if k >= 0:
            row[1:] = (ps["gid"][k], ps["x"][k, 0], ps["x"][k, 1], math.hypot(*ps["v"][k]))
        rows = self.layer.allgather_row(row)
        rows = rows[rows[:, 1] >= 0]
        best = rows[np.lexsort((rows[:, 1], -rows[:, 0]))[0]]
        worst, gid, px, py, speed = best
        where = f"EDEM stopped {when}: particle gid {int(gid)} at ({px:.6g}, {py:.6g}) m"
        if math.isinf(worst):
            raise SimulationStopped(f"{where} has a non-finite position or velocity (|v| = {speed:.3g} m/s)")
        raise SimulationStopped(f"{where} moved {worst:.3g} radii in one sub-step (|v| = {speed:.3g} m/s): "
                                f"runaway velocity; is dt_d = {self.dt_d:.3e} s too large?")

    def check(self) -> None:
        self._motion_check(f"after {self.n_substeps} sub-steps")

    # ------------------------------------------------------------ neighbours
    def _ready(self) -> None:
        """Work arrays and kernel bundles after a rebuild (the arrays were replaced)."""
        ps = self.ps
        self.forces.resize(ps.n)
        self._particles = self.integrator.particles(ps)
        self._pairs = self.neighbours.pairs(ps)
        self._walls = self.forces.walls(ps)

    def rebuild(self) -> None:
        """Check, remove leavers, (``balance``) move the rank blocks to even out the particle
        counts, migrate, rebuild the ghost layer and the pair lists."""
        self._motion_check(f"at sub-step {self.n_substeps}")
        if self.balance:
            ps = self.ps
            # blocks at least as wide as the ghost layer, margin included
            nb = self.neighbours
            self.n_balanced += self.layer.balance_x(ps["x"][: ps.n], nb.ghost_width + nb.margin)
        self.neighbours.rebuild(self.ps)
        self._ready()

    # ------------------------------------------------------------------ steps
    def advance(self, dt: float, clock) -> None:
        """Advance by a fluid step Δt in N_d = ceil(Δt/Δt_d) equal sub-steps (eq. 40), Δt_d
        from :meth:`substep_for`.  The first sub-step's dashpots take the particles' last
        increments over the clock's last sub-step (``clock.last_substep``; before the clock's
        first, over ``dt_d``: the start, where they are zero, or a relaxation of
        :meth:`substeps` calls), the others over Δt/N_d, which the clock then notes."""
        n_d = max(1, math.ceil(dt / self.substep_for(dt) * (1.0 - 1e-12)))
        h = dt / n_d
        self.substeps(n_d, h, dt_dx=clock.last_substep or self.dt_d)
        clock.note_substep(h)
        self.last_n_d = n_d

    def substep_for(self, dt: float) -> float:
        """Δt_d of the coming fluid step Δt, and how the rigid bodies move in it.

        Without rigid bodies it is ``dt_d``.  A rigid body has no lattice: its contact rules
        (``timestep``) apply when a contact may act within Δt, i.e. when some disk of a rigid
        body is closer to a wall or to a disk of another body than twice the distance the two
        can close in Δt, D = 2 (v_max + a_max Δt) Δt (v_max, a_max the largest particle speed
        and acceleration, springs, fluid, load and gravity; the factor 2 is a safety).  The
        walls are always seen; of the other bodies' disks the listed partners are, and one not
        listed was farther than the skin at the last build, so it is at least skin - 2 s_max
        away (s_max the largest move since): when that bound is below 2 D the lists are
        rebuilt first (s_max = 0).  The other bodies' rules always apply.  A floating body away
        from walls and other bodies then moves in one sub-step per fluid step, drift then kick
        (:func:`~cipedem.kernels.edem_integration.group_motion`); where a contact may act, kick
        then drift.  A sub-step the user gave (``dt_d``) is kept."""
        if not self.integrator.n_rigid:
            return self.dt_d
        v_max, a_max, gap, moved = self._approach()
        closing = 4.0 * (v_max + a_max * dt) * dt
        if len(self.bodies) > 1:
            skin = self.neighbours.skin
            if skin - 2.0 * moved < closing and moved > 0.0:
                self.rebuild()
                v_max, a_max, gap, moved = self._approach()
            gap = min(gap, skin - 2.0 * moved)
        contact = gap < closing
        self.integrator.groups.drift_first[0] = 0 if contact else 1
        if not self.adaptive:
            return self.dt_d
        h = self.dt_d_contact if contact else math.inf
        return min(h, self.dt_d_always, dt)

    def _approach(self):
        """(v_max, a_max, the smallest gap of a rigid body's disk to a wall or a listed
        partner of another body, the largest move since the last build) over all ranks."""
        ps, ig, nb = self.ps, self.integrator, self.neighbours
        gx, gy = ig.gravity
        v_max, a_max, gap, moved = rigid_approach(ps.n, self._particles, self.F, ps["r"], ps["body"],
                                                  ps.pairs.ptr, nb.partner, self.forces.active, self.box, gx, gy)
        v_max, a_max, minus_gap, moved = self.layer.max(np.array([v_max, a_max, -gap, moved]))
        return float(v_max), float(a_max), float(-minus_gap), float(moved)

    def substeps(self, n: int, dt_d: Optional[float] = None, dt_dx: Optional[float] = None) -> None:
        """``n`` sub-steps of length ``dt_d`` (default the solver's Δt_d); ``dt_dx`` is the
        length of the sub-step that made the particles' last increments dx, dth, which the
        first sub-step's dashpots divide them by (eqs. 14, 17; default ``dt_d``: a call's
        sub-steps as long as the call's before, as in a relaxation or a DEM-only test).

        One algorithm on any number of ranks: numba runs the sub-steps up to the next message
        (:func:`~cipedem.kernels.edem_integration.run_substeps`), then the message goes: the
        rigid groups' sums over ranks between a sub-step's forces and its motion, or after a
        sub-step the ghost refresh with the rebuild decision (:meth:`NeighbourList.forward`)
        and, when it is due, the rebuild.  On one rank every exchange is a no-op, so numba runs
        all the sub-steps up to a rebuild in one call; on several ranks a call is one sub-step
        (half of one with rigid groups, whose sums must travel before their motion)."""
        n = int(n)
        h = self.dt_d if dt_d is None else float(dt_d)
        dt_dx = h if dt_dx is None else float(dt_dx)
        ps, fc, ig, nb = self.ps, self.forces, self.integrator, self.neighbours
        gx, gy = ig.gravity
        batch = n if self.layer.local else 1           # sub-steps without a message between them
        sums_between = ig.sums_travel
        done, resume = 0, False
        while done < n:
            k, broken, d2, resume = run_substeps(min(batch, n - done), ps.n, ps["x"], ps["r"], ps["mat"],
                                                 self._particles, self._pairs, fc.table, self._walls, h, dt_dx,
                                                 fc.F, fc.M, gx, gy, ig.gamma, ig.groups, ig.open_sides,
                                                 nb.reach2, resume, sums_between)
            self.n_broken += broken
            if resume:                 # a sub-step's forces are in: the groups' sums, then its motion
                ig.sum_group_contributions()
                continue
            done += k
            self.n_substeps += k
            dt_dx = h
            if nb.forward(ps, d2):     # the ghosts refreshed, or a rebuild due on some rank
                self.rebuild()

    # ------------------------------------------------------------ diagnostics
    @property
    def partner(self) -> np.ndarray:
        """Local index of the partner of each pair entry (valid until the next rebuild)."""
        return self.neighbours.partner

    @property
    def F(self) -> np.ndarray:
        return self.forces.F

    @property
    def M(self) -> np.ndarray:
        return self.forces.M

    @property
    def skin(self) -> float:
        return self.neighbours.skin

    @property
    def gravity(self) -> np.ndarray:
        """(gx, gy) acting on the particles (m/s^2); a coupling that hands the particles the
        grid's gravity sets it to zero (eq. 37)."""
        return self.integrator.gravity

    @gravity.setter
    def gravity(self, value) -> None:
        self.integrator.gravity = np.zeros(2) if value is None else np.asarray(value, dtype=float).reshape(2)

    def add_particle_field(self, name: str, dtype=np.float64, shape=()) -> None:
        """A per-particle field of another stage (e.g. the coupling's pressure force), zero
        at first, migrated and checkpointed with the particles (declare it before a restart)."""
        self.ps.add_field(name, dtype, shape)
        self._ready()

    @property
    def gamma(self) -> float:
        return self.integrator.gamma

    @gamma.setter
    def gamma(self, value: float) -> None:
        if not (value >= 0):
            raise ValueError(f"damping must be >= 0, got {value}")
        self.integrator.gamma = float(value)

    def add_velocity(self, dv: np.ndarray) -> None:
        """The coupling's velocity increment ``dv`` (owned rows, m/s, eq. 36): free particles
        take it; a rigid body takes the linear and angular momentum its particles' increments
        carry; supported and hinged particles ignore it.  Collective with rigid bodies."""
        self.integrator.add_velocity(self.ps, self._particles, dv)

    def stop_motion(self) -> None:
        """Every particle and rigid group at rest (after a relaxation, :meth:`Coupling.settle`)."""
        ps, gr = self.ps, self.integrator.groups
        ps["v"][: ps.n] = 0.0
        ps["omega"][: ps.n] = 0.0
        gr.velocity[...] = 0.0
        gr.omega[...] = 0.0

    def kinetic_energy(self) -> float:
        ps = self.ps
        return float(self.layer.sum(kinetic_energy(ps.n, ps["v"], ps["omega"], ps["m"], ps["inertia"])))

    def count(self):
        """Global (intact bonds, touching contacts), each pair counted once."""
        nb, nc = self.forces.count(self.ps)
        both = self.layer.sum(np.array([nb, nc], dtype=np.int64))
        return int(both[0]) // 2, int(both[1]) // 2

    def gather(self, names=("x", "v")):
        """All particles sorted by gid (every rank gets the same arrays)."""
        return self.layer.gather(self.ps, names)

    # ------------------------------------------------------- stage protocol
    def dt_limit(self, clock=None) -> float:
        """No limit on the fluid step: the EDEM sub-steps inside it (eq. 40)."""
        return math.inf

    def output(self) -> Record:
        self.forces.bond_counts(self.ps)
        self.forces.bond_strains(self.ps, self.neighbours.partner)
        return Record(particles=self.ps, particle_fields=self.OUTPUT_FIELDS)

    def diagnostics(self) -> Dict[str, float]:
        nb, nc = self.count()
        return {"KE_edem": self.kinetic_energy(), "bonds": nb, "contacts": nc,
                "rebuilds": self.neighbours.n_rebuilds, "N_d": self.last_n_d,
                "removed": self.neighbours.n_removed}

    def describe(self) -> str:
        walls = [s for s, a in zip(SIDES, self.forces.active) if a]
        lines = [f"EDEM: {self.n_global} disks in {len(self.bodies)} bodies, sub-step dt_d = {self.dt_d:.4g} s "
                 f"(limit {self.dt_d_limit:.4g} s), {self.n_bonds0} pore springs at start, ghost width "
                 f"{self.neighbours.ghost_width:.4g} m (+ migration margin {self.neighbours.margin:.4g} m), "
                 f"skin {self.neighbours.skin:.4g} m, walls "
                 f"{', '.join(walls) or 'none'}, {self.integrator.n_groups - self.integrator.n_rigid} hinge groups, "
                 f"{self.integrator.n_rigid} rigid bodies"
                 + (" (sub-step chosen per fluid step: a rigid body's contact rule only while a contact may act)"
                    if self.adaptive else "")]
        for lim in self.limits:
            lines.append(f"    sub-step rule of {lim.describe()}")
        return "\n".join(lines)

    def state(self) -> State:
        ig, nb = self.integrator, self.neighbours
        scalars = {"n_substeps": self.n_substeps, "last_n_d": self.last_n_d,
                   "n_broken": self.n_broken, "n_bonds0": self.n_bonds0,
                   "n_rebuilds": nb.n_rebuilds, "n_removed": nb.n_removed, "damping": ig.gamma}
        gr = ig.groups
        for h in range(ig.n_groups):
            for name, value in (("omega", gr.omega[h]), ("phi", gr.phi[h]), ("dphi", gr.dphi[h]),
                                ("x", gr.point[h, 0]), ("y", gr.point[h, 1]), ("vx", gr.velocity[h, 0]),
                                ("vy", gr.velocity[h, 1]), ("shift_x", gr.shift[h, 0]), ("shift_y", gr.shift[h, 1])):
                scalars[f"group{h}_{name}"] = float(value)
        return State(particles=self.ps, scalars=scalars)

    def restore(self, scalars) -> None:
        """After the checkpoint's particles (with their pair rows) were read: counters, the
        rigid groups' motion, then migration, ghosts and pair lists (the length of the
        sub-step that made the particles' increments is the clock's).  The reference positions of the rebuild decision (``x_build``) are the checkpoint's,
        so the restarted run rebuilds on the same sub-steps: bit for bit on the same ranks."""
        ig, nb = self.integrator, self.neighbours
        self.n_substeps = int(scalars["n_substeps"])
        self.last_n_d = int(scalars["last_n_d"])
        self.n_broken = int(scalars["n_broken"])
        self.n_bonds0 = int(scalars["n_bonds0"])
        nb.n_rebuilds, nb.n_removed = int(scalars["n_rebuilds"]), int(scalars["n_removed"])
        ig.gamma = float(scalars["damping"])
        gr = ig.groups
        for h in range(ig.n_groups):
            g = {k: float(scalars[f"group{h}_{k}"]) for k in ("omega", "phi", "dphi", "x", "y", "vx", "vy",
                                                              "shift_x", "shift_y")}
            gr.omega[h], gr.phi[h], gr.dphi[h] = g["omega"], g["phi"], g["dphi"]
            gr.point[h] = (g["x"], g["y"])
            gr.velocity[h] = (g["vx"], g["vy"])
            gr.shift[h] = (g["shift_x"], g["shift_y"])
        self.layer.migrate(self.ps)
        nb.build_ghosts(self.ps)
        nb.build_pairs(self.ps)
        self._ready()
