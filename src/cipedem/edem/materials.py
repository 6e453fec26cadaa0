"""EDEM materials: elastic constants -> spring constants, damping, friction, collapse.

Hexagonal (triangular) packing of equal disks, nearest-neighbour normal spring k_n and shear
spring k_s per unit thickness t, homogenised in plane stress (docs/method.md §2):

    nu = (k_n - k_s)/(3 k_n + k_s),      E t = 2 sqrt(3) k_n (k_n + k_s)/(3 k_n + k_s)
    k_n = E t/(sqrt(3) (1 - nu)),        k_s = E t (1 - 3 nu)/(sqrt(3) (1 - nu^2))

valid for -1 < nu <= 1/3 (k_s >= 0).  A square packing cannot represent nu != 0 with
nearest-neighbour springs and a random packing has no such mapping, so a bonded body in
either packing is refused.  The same k_n, k_s are used for the element (contact) springs
and for the pore (bond) springs; while a pore spring is intact the element spring of that
pair is off, so an intact lattice is exactly the linear solid the mapping describes (the
paper lets both act in compression, which would make the solid stiffer in compression than
in tension than its stated E; we follow the stated E).

Damping: each spring has a dashpot eta = 2 zeta sqrt(m_eff k) (zeta = ``damping_ratio``).
The element spring cannot pull (f_n = e_n + d_n clipped at 0), so a binary collision
ends when f_n returns to zero, not when the overlap does; its coefficient of restitution
is then (Schwager & Poeschel, Phys. Rev. E 78, 051304, 2008, for zeta < 1/sqrt(2))

    w_d t* = pi - atan(2 zeta sqrt(1-zeta^2)/(1 - 2 zeta^2)),
    e = exp(-zeta w t*) |cos(w_d t*) - zeta/sqrt(1-zeta^2) sin(w_d t*)|,

which exceeds the overlap-based exp(-zeta pi/sqrt(1 - zeta^2)) (given by
:func:`restitution_overlap`); :func:`restitution` is what the code does and what the test
checks.
"""
from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Optional, Sequence

import numpy as np

from ..kernels.edem_forces import PairTable

SQRT3 = math.sqrt(3.0)
PACKINGS = ("hexagonal", "square", "random")


def spring_constants(E: float, nu: float, thickness: float = 1.0):
    """(k_n, k_s) [N/m] of the hexagonal packing for plane-stress E [Pa] and nu (docs/method.md §2)."""
    if not (E > 0.0):
        raise ValueError(f"E must be > 0, got {E}")
    if not (-1.0 < nu <= 1.0 / 3.0):
        raise ValueError(f"nu = {nu} is outside the hexagonal packing's range -1 < nu <= 1/3")
    Et = E * thickness
    return Et / (SQRT3 * (1.0 - nu)), Et * (1.0 - 3.0 * nu) / (SQRT3 * (1.0 - nu * nu))


def lattice_moduli(k_n: float, k_s: float, thickness: float = 1.0):
    """(E, nu) of a hexagonal lattice with springs k_n, k_s: the forward map of docs/method.md §2."""
    return (2.0 * SQRT3 * k_n * (k_n + k_s) / (3.0 * k_n + k_s) / thickness,
            (k_n - k_s) / (3.0 * k_n + k_s))


def restitution(zeta: float) -> float:
    """Normal restitution of the no-tension linear spring-dashpot (module docstring)."""
    if zeta <= 0.0:
        return 1.0
    if zeta >= 1.0 / math.sqrt(2.0):
        # f_n vanishes at once after the maximum compression; not used in practice
        raise ValueError(f"damping_ratio = {zeta} >= 1/sqrt(2) is not supported for contacts")
    sq = math.sqrt(1.0 - zeta * zeta)
    phi = math.pi - math.atan(2.0 * zeta * sq / (1.0 - 2.0 * zeta * zeta))
    wt = phi / sq  # w t*
    return math.exp(-zeta * wt) * abs(math.cos(phi) - zeta / sq * math.sin(phi))


def restitution_overlap(zeta: float) -> float:
    """exp(-zeta pi/sqrt(1-zeta^2)): restitution if the dashpot could pull until overlap 0."""
    return math.exp(-zeta * math.pi / math.sqrt(1.0 - zeta * zeta))


def damping_ratio_for_restitution(e: float) -> float:
    """zeta giving restitution ``e`` for the no-tension contact (bisection on :func:`restitution`)."""
    if not (0.0 < e <= 1.0):
        raise ValueError(f"restitution must be in (0, 1], got {e}")
    lo, hi = 0.0, 1.0 / math.sqrt(2.0) - 1e-12
    for _ in range(200):
        mid = 0.5 * (lo + hi)
        if restitution(mid) > e:
            lo = mid
        else:
            hi = mid
    return 0.5 * (lo + hi)


@dataclass
class Material:
    """An EDEM solid: ``E`` [Pa], ``nu``, ``density`` [kg/m^3], collapse coefficient ``beta``
    (a pore spring breaks when its length exceeds beta times its natural length, eq. 31),
    ``damping_ratio`` zeta of every dashpot, Coulomb ``friction`` mu, ``thickness`` t [m]
    (per unit depth: 1).  ``k_n``, ``k_s`` may be given instead of E and nu (contacts of
    loose particles); then E and nu follow from the forward map.
    """
    E: Optional[float] = None
    nu: float = 0.25
    density: float = 1000.0
    beta: float = 1.05
    damping_ratio: float = 0.1
    friction: float = 0.5
    thickness: float = 1.0
    k_n: Optional[float] = None
    k_s: Optional[float] = None
    name: str = "solid"

    def __post_init__(self):
        if self.k_n is None:
            if self.E is None:
                raise ValueError("Material needs E (with nu) or k_n (with k_s)")
            self.k_n, self.k_s = spring_constants(self.E, self.nu, self.thickness)
        else:
            if not (self.k_n > 0.0):
                raise ValueError(f"k_n must be > 0, got {self.k_n}")
            if self.k_s is None:
                self.k_s = 0.0
            if self.k_s < 0.0:
                raise ValueError(f"k_s must be >= 0, got {self.k_s}")
            self.E, self.nu = lattice_moduli(self.k_n, self.k_s, self.thickness)
        if not (self.thickness > 0.0):
            raise ValueError(f"thickness must be > 0, got {self.thickness}")
        if not (self.density > 0.0):
            raise ValueError(f"density must be > 0, got {self.density}")
        if not (self.beta >= 1.0):
            raise ValueError(f"beta must be >= 1 (break in tension), got {self.beta}")
        if not (0.0 <= self.damping_ratio < 1.0 / math.sqrt(2.0)):
            raise ValueError(f"damping_ratio must be in [0, 1/sqrt(2)), got {self.damping_ratio}")
        if not (self.friction >= 0.0):
            raise ValueError(f"friction must be >= 0, got {self.friction}")

    def check_packing(self, packing: str, bonded: bool) -> None:
        """A bonded body needs the packing the E, nu mapping was derived for."""
        if packing not in PACKINGS:
            raise ValueError(f"packing must be one of {PACKINGS}, got {packing!r}")
        if bonded and packing != "hexagonal":
            raise ValueError(f"packing {packing!r}: the E, nu -> k_n, k_s mapping covers only the "
                             "hexagonal packing; a bonded body must be packed hexagonally")


def pair_table(materials: Sequence[Material]) -> PairTable:
    """The kernels' material pair table (:class:`cipedem.kernels.edem_forces.PairTable`):
    2-D arrays [a, b] over the indices of ``materials``.

    Unlike pairs use the harmonic mean of the stiffnesses (springs of the two halves in
    series, times 2) and the arithmetic mean of zeta, mu and beta; each table is exactly
    symmetric, so both sides of a pair compute bitwise the same force.
    ``c = 2 zeta sqrt(k)``: the kernels form the dashpot eta = c sqrt(m_eff) (eqs. 14, 17).
    The pore springs (``*_bond``) use the same springs as the element springs (module
    docstring).
    """
    kn = np.array([mt.k_n for mt in materials])
    ks = np.array([mt.k_s for mt in materials])
    z = np.array([mt.damping_ratio for mt in materials])
    mu = np.array([mt.friction for mt in materials])
    beta = np.array([mt.beta for mt in materials])

    def harmonic(k):
        s = k[:, None] + k[None, :]
        with np.errstate(invalid="ignore", divide="ignore"):
            h = np.where(s > 0, 2.0 * (k[:, None] * k[None, :]) / np.where(s > 0, s, 1.0), 0.0)
        return np.ascontiguousarray(h)

    def mean(a):
        return np.ascontiguousarray(0.5 * (a[:, None] + a[None, :]))

    k_n, k_s, zeta = harmonic(kn), harmonic(ks), mean(z)
    c_n, c_s = 2.0 * zeta * np.sqrt(k_n), 2.0 * zeta * np.sqrt(k_s)
    return PairTable(k_n=k_n, k_s=k_s, c_n=c_n, c_s=c_s, mu=mean(mu), beta=mean(beta),
                     k_n_bond=k_n, k_s_bond=k_s, c_n_bond=c_n, c_s_bond=c_s)
