"""Bodies of EDEM particles: packings that fill a region, supports, initial motion.

A :class:`Body` is a group of equal disks of one material: a bonded solid (pore springs are
created at start between touching neighbours, hexagonal packing only) or a loose granular
group (no pore springs; hexagonal, square or random packing).  Regions are polygons; the
outlines come from :mod:`cipedem.geometry` (rectangle, U-shaped concave body, inclined plate).

Hexagonal packing of diameter d: rows along the body's axis (``angle``) with spacing d,
alternate rows shifted by d/2, row spacing d sqrt(3)/2; each disk occupies sqrt(3)/2 d^2.
A disk belongs to the body when its centre lies inside the polygon.
"""
from __future__ import annotations

import math

import numpy as np

from ..geometry import inside_polygon, plate, rectangle, u_shape
from ..kernels.edem_integration import CLAMPED, FREE, HINGED, PINNED, RIGID
from .materials import Material


def lattice(polygon, d: float, packing: str = "hexagonal", angle: float = 0.0,
            origin=None, seed: int = 0) -> np.ndarray:
    """Centres of a packing of diameter ``d`` inside ``polygon`` ((k, 2) vertices, m).

    ``angle`` [rad] turns the lattice rows (the plate axis of an inclined plate); ``origin``
    is a lattice point (default: the first vertex, shifted by d/2 inwards along both axes).
    ``random``: a square lattice of spacing 1.1 d with each centre moved at random by up to
    0.05 d per axis (never overlapping; deterministic for a given ``seed``).
    """
    poly = np.asarray(polygon, dtype=float)
    if not (d > 0):
        raise ValueError(f"d must be > 0, got {d}")
    c, s = math.cos(angle), math.sin(angle)
    o = poly[0] if origin is None else np.asarray(origin, dtype=float)
    # polygon in lattice coordinates
    rel = poly - o
    loc = np.column_stack((c * rel[:, 0] + s * rel[:, 1], -s * rel[:, 0] + c * rel[:, 1]))
    lo, hi = loc.min(axis=0), loc.max(axis=0)
    if packing == "hexagonal":
        h = d * math.sqrt(3.0) / 2.0
        j = np.arange(math.floor(lo[1] / h) - 1, math.ceil(hi[1] / h) + 2)
        i = np.arange(math.floor(lo[0] / d) - 2, math.ceil(hi[0] / d) + 2)
        I, J = np.meshgrid(i, j)
        px = (I + 0.5 * (J % 2)) * d + 0.5 * d
        py = J * h + 0.5 * d
    elif packing in ("square", "random"):
        a = d if packing == "square" else 1.1 * d
        j = np.arange(math.floor(lo[1] / a) - 1, math.ceil(hi[1] / a) + 2)
        i = np.arange(math.floor(lo[0] / a) - 1, math.ceil(hi[0] / a) + 2)
        I, J = np.meshgrid(i, j)
        px = I * a + 0.5 * a
        py = J * a + 0.5 * a
        if packing == "random":
            rng = np.random.default_rng(seed)
            px = px + rng.uniform(-0.05 * d, 0.05 * d, px.shape)
            py = py + rng.uniform(-0.05 * d, 0.05 * d, py.shape)
    else:
        raise ValueError(f"packing must be hexagonal, square or random, got {packing!r}")
    pl = np.column_stack((px.ravel(), py.ravel()))
    # keep centres inside; a centre exactly on a left or bottom edge is out, on a right or top edge in
    eps = 1e-9 * d
    pl = pl[inside_polygon(loc, pl - eps * np.array([1.0, 0.7]))]
    out = np.column_stack((o[0] + c * pl[:, 0] - s * pl[:, 1], o[1] + s * pl[:, 0] + c * pl[:, 1]))
    return out


def rigid_mass(body, m: np.ndarray):
    """(mass M, centre of mass (2,), moment of inertia I about it) of ``body`` as one rigid
    body of disks of masses ``m`` (kg per m): I = Σ (m |x - c|² + ½ m r²), each disk's own."""
    M = float(m.sum())
    c = (m[:, None] * body.x).sum(axis=0) / M
    inertia = float((m * ((body.x - c) ** 2).sum(axis=1) + 0.5 * m * body.r ** 2).sum())
    return M, c, inertia


class Body:
    """Equal disks of diameter ``d`` of one ``material`` filling ``polygon``.

    ``bonded``: pore springs between touching neighbours at start (hexagonal only).
    ``rigid``: the body moves as one rigid body (2-D: x, y, θ) under the sum of its particles'
    forces and moments (fluid, contacts, gravity; :mod:`cipedem.kernels.edem_integration`):
    no pore springs, so no lattice to sub-step (a body stiff enough not to deform, "skip what a
    scene does not need"); its particles still touch walls and other bodies through their
    element springs, and the coupling sees it as a solid like a bonded body (any packing).
    ``moves``: the rigid body's degrees of freedom, any of ``"x"``, ``"y"``, ``"θ"`` (or
    ``"t"``): by default all three; ``moves="y"`` is a body on vertical guides (heave only, the
    free-decay experiments' and linear theory's single mode), the guide taking every force and
    moment along the others.
    ``velocity``: initial (vx, vy) of every particle (:meth:`spin` adds a rigid rotation).
    Supports (docs/method.md §2, docs/scenes.md): :meth:`clamp` (no translation nor rotation, e.g. a wall
    glued to the floor), :meth:`pin` (the particle nearest a point keeps its place but
    rotates) and :meth:`hinge` (a group of particles turns as one rigid piece about a fixed
    point: a plate held about a hinge).  A particle has one support at most.
    """

    def __init__(self, polygon, d: float, material: Material, bonded: bool = True,
                 packing: str = "hexagonal", angle: float = 0.0, origin=None,
                 velocity=(0.0, 0.0), seed: int = 0, name: str = "body", rigid: bool = False,
                 moves: str = "xyθ"):
        material.check_packing(packing, bonded and not rigid)
        self.rigid = bool(rigid)
        dofs = str(moves).replace("t", "θ")
        if not dofs or any(ch not in "xyθ" for ch in dofs) or len(set(dofs)) != len(dofs):
            raise ValueError(f"body {name!r}: moves must be a combination of 'x', 'y' and 'θ' (or 't'), got {moves!r}")
        if dofs != "xyθ" and not self.rigid:
            raise ValueError(f"body {name!r}: moves={moves!r} guides a rigid body; this one is not rigid (rigid=True)")
        #: the rigid body's degrees of freedom (x, y, θ) that move
        self.moves = tuple(ch in dofs for ch in "xyθ")
        # a rigid body is a solid for the coupling (its own divergence source, eq. 6), not grains
        bonded = bool(bonded) or self.rigid
        self.polygon = np.asarray(polygon, dtype=float)
        self.d, self.material, self.bonded, self.packing = float(d), material, bool(bonded), packing
        self.name, self.angle = name, float(angle)
        self.x = lattice(self.polygon, d, packing, angle, origin, seed)
        if len(self.x) == 0:
            raise ValueError(f"polygon of body {name!r} holds no particle of diameter d = {d}")
        self.r = np.full(len(self.x), 0.5 * d)
        self.v = np.tile(np.asarray(velocity, dtype=float), (len(self.x), 1))
        self.omega = np.zeros(len(self.x))
        self.fixed = np.full(len(self.x), RIGID if self.rigid else FREE, dtype=np.int8)
        self.f_ext = np.zeros((len(self.x), 2))
        self.hinges = []   # (particle indices, point) of each rigid hinge group

    def spin(self, omega: float, centre=None) -> "Body":
        """Add a rigid rotation at ``omega`` [rad/s] about ``centre`` (default: the centroid)."""
        c = self.x.mean(axis=0) if centre is None else np.asarray(centre, dtype=float)
        rel = self.x - c
        self.v += omega * np.column_stack((-rel[:, 1], rel[:, 0]))
        self.omega += omega
        return self

    @property
    def n(self) -> int:
        return len(self.x)

    @property
    def cell_area(self) -> float:
        """Area one disk occupies in the packing (m^2 per m depth)."""
        a = {"hexagonal": math.sqrt(3.0) / 2.0, "square": 1.0, "random": 1.21}[self.packing]
        return a * self.d * self.d

    @property
    def area(self) -> np.ndarray:
        """Area each disk occupies in its packing (m^2 per m depth), per particle: the volume
        the coupling deposits as phi_s (docs/method.md §3)."""
        return np.full(self.n, self.cell_area)

    def _select(self, mask, what: str) -> np.ndarray:
        if self.rigid:
            raise ValueError(f"{what}: body {self.name!r} is rigid; a support of part of it would "
                             "hold all of it (clamp or hinge a bonded body instead)")
        m = mask(self.x) if callable(mask) else np.asarray(mask, dtype=bool)
        if m.shape != (self.n,):
            raise ValueError(f"{what}: mask must select among the {self.n} particles of body "
                             f"{self.name!r}, got shape {m.shape}")
        if not m.any():
            raise ValueError(f"{what}: the mask holds no particle of body {self.name!r}")
        taken = m & (self.fixed != FREE)
        if taken.any():
            raise ValueError(f"{what}: {int(taken.sum())} particles of body {self.name!r} are "
                             "already clamped, pinned or hinged")
        return m

    def clamp(self, mask) -> "Body":
        """Clamp the particles where ``mask`` (bool array, or callable of x (n, 2)) holds:
        no translation (beyond a prescribed velocity set in ``v``) and no rotation."""
        m = self._select(mask, "clamp")
        self.fixed[m] = CLAMPED
        self.v[m] = 0.0
        return self

    def pin(self, point) -> "Body":
        """Pin the particle nearest ``point``: fixed position, free rotation.  The point
        must lie within a diameter of that particle's centre."""
        p = np.asarray(point, dtype=float)
        dist = np.sqrt(np.sum((self.x - p) ** 2, axis=1))
        k = int(np.argmin(dist))
        if dist[k] > self.d:
            raise ValueError(f"pin: point {tuple(p)} is {dist[k]:.4g} m from the nearest particle of "
                             f"body {self.name!r} (more than its diameter {self.d:.4g} m): it holds no particle")
        mask = np.zeros(self.n, dtype=bool)
        mask[k] = True
        self._select(mask, "pin")
        self.fixed[k] = PINNED
        self.v[k] = 0.0
        return self

    def hinge(self, mask, point) -> "Body":
        """Hold the particles where ``mask`` holds as one rigid group turning about the fixed
        ``point`` (m): the group's angular acceleration is the torque of all forces on it
        about the point over its moment of inertia about the point (its particles' m |x - p|^2
        plus their own I), and its particles move with v = omega x (x - point).  The rest of
        the body is carried by its pore springs to the group (a plate held about a hinge,
        docs/scenes.md, scene 3.5).  The same on any rank count (``kernels.edem_integration``)."""
        m = self._select(mask, "hinge")
        p = np.asarray(point, dtype=float).reshape(2)
        if not np.all(np.isfinite(p)):
            raise ValueError(f"hinge: point must be finite, got {tuple(p)}")
        idx = np.nonzero(m)[0]
        if np.max(np.sum((self.x[idx] - p) ** 2, axis=1)) == 0.0:
            raise ValueError("hinge: a group of one particle centred on its point has no moment "
                             "of arm; pin it instead")
        self.fixed[m] = HINGED
        rel = self.x[m] - p
        # start in rigid rotation about the point with the group's mean angular velocity
        w = float(np.mean((rel[:, 0] * self.v[m, 1] - rel[:, 1] * self.v[m, 0]) /
                          np.maximum(np.sum(rel ** 2, axis=1), 1e-300)))
        self.v[m] = w * np.column_stack((-rel[:, 1], rel[:, 0]))
        self.omega[m] = w
        self.hinges.append((idx, p))
        return self

    @classmethod
    def from_points(cls, x, d, material, bonded=False, packing="random", **kw):
        """A body of given centres ``x`` (n, 2), e.g. a settled packing from an earlier run."""
        x = np.asarray(x, dtype=float)
        lo, hi = x.min(axis=0) - d, x.max(axis=0) + d
        b = cls(rectangle(lo[0], lo[1], hi[0], hi[1]), d, material, bonded=bonded,
                packing=packing, **kw)
        v0 = b.v[0].copy()
        b.x = x.copy()
        b.r = np.full(len(x), 0.5 * d)
        b.v = np.tile(v0, (len(x), 1))
        b.omega = np.zeros(len(x))
        b.fixed = np.full(len(x), RIGID if b.rigid else FREE, dtype=np.int8)
        b.f_ext = np.zeros((len(x), 2))
        b.hinges = []
        return b

    @classmethod
    def rectangle(cls, x0, y0, x1, y1, d, material, **kw):
        return cls(rectangle(x0, y0, x1, y1), d, material, origin=(x0, y0), **kw)

    @classmethod
    def u_shape(cls, x0, y0, width, height, wall, base, d, material, **kw):
        return cls(u_shape(x0, y0, width, height, wall, base), d, material, origin=(x0, y0), **kw)

    @classmethod
    def inclined_plate(cls, centre, length, thickness, angle, d, material, **kw):
        poly = plate(centre, length, thickness, angle)
        return cls(poly, d, material, angle=angle, origin=poly[0], **kw)

    @classmethod
    def granular(cls, x0, y0, x1, y1, d, material, packing="square", **kw):
        return cls(rectangle(x0, y0, x1, y1), d, material, bonded=False, packing=packing,
                   origin=(x0, y0), **kw)
