"""Spring forces of the EDEM: element springs (contacts), pore springs (bonds), walls.

The arithmetic is in :mod:`cipedem.kernels.edem_forces` (eqs. 12-21, 31-32); this module
holds what the kernel reads besides the particles and their pair rows: the material pair
table (:func:`cipedem.edem.materials.pair_table`), the domain walls, and the resultant
force F and moment M of the last sub-step on every owned particle (work arrays, resized at
each neighbour rebuild, never migrated).
"""
from __future__ import annotations

from typing import Sequence, Tuple

import numpy as np

from ..kernels.analysis import bond_strain_per_particle
from ..kernels.edem_forces import Walls, bonds_per_particle, count_pairs
from ..parallel.particles import ParticleSet
from .materials import Material, pair_table

#: the sides of the box, in the kernels' wall order
SIDES = ("left", "right", "bottom", "top")
#: each side's unit normal from a particle to the wall (the kernels' wall law)
WALL_NORMALS = {"left": (-1.0, 0.0), "right": (1.0, 0.0), "bottom": (0.0, -1.0), "top": (0.0, 1.0)}


class SpringForces:
    """Forces of the springs and walls on the owned particles (eqs. 12-21).

    ``materials``: the materials in table order (a particle's ``mat`` indexes them);
    ``walls``: the sides of ``box`` (x0, x1, y0, y1) that are contact walls.
    """

    def __init__(self, materials: Sequence[Material], walls: Sequence[str], box):
        for w in walls:
            if w not in SIDES:
                raise ValueError(f"walls: unknown side {w!r}, expected some of {SIDES}")
        self.materials = list(materials)
        self.table = pair_table(self.materials)
        self.active = np.array([s in walls for s in SIDES], dtype=np.int8)
        self.box = np.asarray(box, dtype=float)
        self.F = np.zeros((0, 2))
        self.M = np.zeros(0)

    def resize(self, n: int) -> None:
        """Work arrays for ``n`` owned particles (after a rebuild)."""
        if self.F.shape[0] != n:
            self.F, self.M = np.zeros((n, 2)), np.zeros(n)

    def walls(self, ps: ParticleSet) -> Walls:
        """The kernels' wall bundle with the particles' wall-contact histories."""
        return Walls(self.active, self.box, ps["w_state"], ps["w_en"], ps["w_es"])

    @staticmethod
    def count(ps: ParticleSet) -> Tuple[int, int]:
        """(intact bonds, touching contacts) of this rank's rows, each pair once per side."""
        P = ps.pairs
        return count_pairs(ps.n, P.ptr, P["kind"], P["state"])

    @staticmethod
    def bond_counts(ps: ParticleSet) -> None:
        """Intact bonds of each owned particle into the field ``n_bonds`` (output)."""
        P = ps.pairs
        bonds_per_particle(ps.n, P.ptr, P["kind"], P["state"], ps["n_bonds"])

    @staticmethod
    def bond_strains(ps: ParticleSet, partner) -> None:
        """The largest strain |L/L0 - 1| of each owned particle's intact pore springs into the
        field ``strain`` (output: the frames colour the disks by it); ``partner`` the pair
        entries' local partner indices (ghosts' positions current, as after a sub-step)."""
        P = ps.pairs
        bond_strain_per_particle(ps.n, ps["x"], P.ptr, partner, P["kind"], P["state"], P["L0"], ps["strain"])
