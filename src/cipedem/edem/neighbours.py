"""Who interacts with whom: pore springs at start, pair lists, ghosts, migration, leavers.

LAMMPS's neighbour-list scheme (docs/architecture.md, Parallel design) on top of :mod:`cipedem.parallel.particles`:
a pair list holds, for each owned particle, its pore springs (bonds) and every partner within
r_i + r_j + skin (contact candidates); it stays valid until some particle has moved more than
half the skin since the list was built.  Then (:meth:`NeighbourList.rebuild`) the particles
whose centre left the box through an open side are removed, the others migrate to the rank
of their centre with their pair rows ("exchange"), the ghost layer is rebuilt ("borders")
and the pair lists are rebuilt from a cell list with the history carried over by partner
gid (``kernels.edem_neighbours.build_pairs``).  Between rebuilds only the ghosts' x, dx and
dth are resent ("forward", one message per sub-step, carrying the rebuild decision:
:meth:`NeighbourList.forward`).

The ghost layer must reach the longest interaction plus the skin: an intact pore spring at
its breaking length beta (r_i + r_j)(1 + bond_tolerance), or a contact candidate at
r_i + r_j + skin (checked at start-up by :class:`cipedem.edem.solver.DEMSolver`).
"""
from __future__ import annotations

from typing import Optional

import numpy as np

from ..kernels.edem_forces import BOND, Pairs
from ..kernels.edem_integration import outside_open_sides
from ..kernels.edem_neighbours import build_pairs, create_bonds, lead_entries, mirror_entries
from ..parallel.particles import ParticleLayer, ParticleSet

#: fields a ghost needs (all at the ghost build, the dynamic ones also at every refresh)
GHOST_FIELDS = ("r", "m", "mat", "body", "bonded", "dx", "dth")
REFRESH_FIELDS = ("x", "dx", "dth")


class NeighbourList:
    """Pair lists of the owned particles and the ghost layer they need.

    ``layer``: the particle layer (migration, ghosts, reductions); ``skin`` (m);
    ``ghost_width`` (m); ``box`` (x0, x1, y0, y1) and ``open_sides`` int8[4] (left, right,
    bottom, top: 1 where a particle whose centre leaves the box is removed); ``margin`` (m):
    how far outside its rank's block an owned particle may stay at a rebuild
    (:meth:`ParticleLayer.migrate`); the ghost layer is built ``ghost_width + margin`` wide.

    Derived arrays (rebuilt, never migrated): ``partner`` the local index of each pair
    entry's partner, ``link`` for a contact entry the entry of the same partner's bond (-1
    if none), ``mirror`` for an entry whose partner is owned too the partner's entry of the
    same pair (-1 for a ghost partner), ``lead_ptr``/``lead`` the entries this rank computes
    (each owned pair once), ``back`` (entries, 3) each entry's share of its pair's force and
    moment (zero where the pair does not act, see ``kernels.edem_forces.pair_forces``);
    ``plan`` the ghost plan.
    Counters: ``n_rebuilds``, ``n_removed`` (global).
    """

    def __init__(self, layer: ParticleLayer, skin: float, ghost_width: float, box, open_sides,
                 margin: float = 0.0, rigid_bodies=(False,)):
        self.layer, self.skin, self.ghost_width = layer, float(skin), float(ghost_width)
        #: per body: rigid (its disks are never each other's partners)
        self.rigid_bodies = np.asarray(rigid_bodies, dtype=bool)
        self.margin = float(margin)
        self.box, self.open_sides = np.asarray(box, dtype=float), np.asarray(open_sides, dtype=np.int8)
        #: squared displacement since the build that makes the list stale: (skin/2)^2
        self.reach2 = (0.5 * self.skin) ** 2
        self.n_rebuilds = 0
        self.n_removed = 0
        self.partner = np.zeros(0, np.int64)
        self.link = np.zeros(0, np.int64)
        self.mirror = np.zeros(0, np.int64)
        self.lead_ptr = np.zeros(1, np.int64)
        self.lead = np.zeros(0, np.int64)
        self.back = np.zeros((0, 3))
        self.plan = None

    # ---------------------------------------------------------------- set-up
    def create_bonds(self, ps: ParticleSet, tolerance: float, makes_bonds: np.ndarray) -> None:
        """Pore springs between touching neighbours of the same bonded body (eqs. 31-32:
        natural length = initial distance); ``makes_bonds[k]``: whether body k has pore
        springs (a rigid body has none); the ghosts must be built."""
        bonds = (ps["bonded"] != 0) & np.asarray(makes_bonds, dtype=bool)[ps["body"]]
        ptr, pgid, L0 = create_bonds(ps.n, ps.n_total, ps["x"], ps["r"], ps["gid"], ps["body"],
                                     bonds.astype(np.int8), tolerance)
        ps.set_pairs(ptr, gid=pgid, kind=np.full(len(pgid), BOND, np.int8),
                     state=np.ones(len(pgid), np.int8), L0=L0)

    # --------------------------------------------------------------- rebuild
    def build_ghosts(self, ps: ParticleSet) -> None:
        if self.plan is not None:
            self.plan.free()
        # an owned particle of any rank lies at most ``margin`` outside its block
        self.plan = self.layer.build_ghosts(ps, self.ghost_width + self.margin, fields=GHOST_FIELDS)

    def build_pairs(self, ps: ParticleSet) -> int:
        """Pair rows from a cell list over owned and ghost particles, history carried over by
        partner gid; returns the number of intact bonds dropped (partner no longer present)."""
        P = ps.pairs
        body = ps["body"]
        rigid = np.where(self.rigid_bodies[body], body, -1).astype(np.int64)
        (ptr, pgid, self.partner, kind, state, e_n, e_s, L0, self.link, dropped) = build_pairs(
            ps.n, ps.n_total, ps["x"], ps["r"], ps["gid"], rigid, self.skin, P.ptr, P["gid"],
            P["kind"], P["state"], P["e_n"], P["e_s"], P["L0"])
        ps.set_pairs(ptr, take=True, gid=pgid, kind=kind, state=state, e_n=e_n, e_s=e_s, L0=L0)
        # each owned pair is computed once, from the row of its lower local index
        self.mirror = mirror_entries(ps.n, ptr, self.partner, kind, pgid, ps["gid"])
        self.lead_ptr, self.lead = lead_entries(ps.n, ptr, self.partner, self.mirror)
        m = len(pgid)
        if self.back.shape[0] < m:     # reused, grown by a quarter
            self.back = np.empty((m + m // 4, 3))
        # the force kernel writes a share only where it acts or stops acting: none yet
        self.back[:m] = 0.0
        return dropped

    def remove_leavers(self, ps: ParticleSet) -> int:
        """Remove the owned particles whose centre left the box through an open side, with
        their pair rows (their partners drop their entries at the pair rebuild that follows).
        Returns how many this rank removed."""
        ps.drop_ghosts()
        keep = np.ones(ps.n, dtype=np.bool_)
        gone = outside_open_sides(ps.n, ps["x"], self.box, self.open_sides, keep)
        if gone:
            ps.reorder(np.nonzero(keep)[0])
        return gone

    def rebuild(self, ps: ParticleSet, mark_build: bool = True) -> int:
        """Remove leavers, migrate, rebuild the ghost layer and the pair lists (LAMMPS
        exchange + borders).  ``mark_build``: positions become the reference for the next
        rebuild decision (not on a restart, which keeps the checkpoint's, so that the restarted
        run rebuilds on the same sub-steps).  Collective; returns the bonds dropped here."""
        gone = self.remove_leavers(ps) if self.open_sides.any() else 0
        self.n_removed += self.layer.migrate(ps, tally=gone, margin=self.margin)   # the global count travels along
        self.build_ghosts(ps)
        dropped = self.build_pairs(ps)
        if mark_build:
            ps["x_build"][: ps.n] = ps["x"][: ps.n]
            self.n_rebuilds += 1
        return dropped

    def refresh(self, ps: ParticleSet, d2: Optional[float] = None) -> Optional[float]:
        """LAMMPS "forward": the new x, dx, dth of the existing ghosts, one message.

        ``d2`` (only when every rank is a neighbour of every other, :attr:`complete`): this
        rank's largest squared displacement since the build, sent along; returns the global
        largest, the rebuild decision without a reduction."""
        return self.layer.refresh_ghosts(ps, self.plan, REFRESH_FIELDS, d2)

    def forward(self, ps: ParticleSet, d2: float) -> bool:
        """After a sub-step: whether the lists are stale on some rank (a rebuild is due), else
        the ghosts refreshed.  ``d2``: this rank's largest squared displacement since the
        build (infinity for a leaver or a NaN).  When every rank is a neighbour of every other
        (:attr:`complete`, on one rank vacuously) the decision travels with the refresh (one
        round of messages, no reduction; a rebuild then follows a refresh, which it drops);
        otherwise a one-float reduction takes it first, and a rebuild skips the refresh."""
        if self.complete:
            return self.refresh(ps, d2) > self.reach2
        if self.layer.max(d2) > self.reach2:
            return True
        self.refresh(ps)
        return False

    @property
    def complete(self) -> bool:
        """Every rank exchanges ghosts with every other (same on all ranks; on one rank too)."""
        return self.plan is not None and self.plan.complete

    def pairs(self, ps: ParticleSet) -> Pairs:
        """The kernels' bundle of the pair rows (valid until the next rebuild)."""
        P = ps.pairs
        return Pairs(P.ptr, self.partner, P["kind"], P["state"], P["e_n"], P["e_s"], P["L0"], self.link,
                     self.mirror, self.back, self.lead_ptr, self.lead)
