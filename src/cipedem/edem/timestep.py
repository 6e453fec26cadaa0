"""EDEM sub-step Δt_d: limits chosen for what is in the scene, per body (docs/method.md §4).

The explicit update with the dashpot on the previous sub-step's displacement (eqs. 14, 25-30)
is, in a mode of frequency omega and damping ratio xi, the recursion
x^{n+1} - 2x^n + x^{n-1} = -W^2 x^n - 2 xi W (x^n - x^{n-1}), W = omega Δt, which is stable for
W < 2 (sqrt(1 + xi^2) - xi) (Jury's test).  The dashpots eta = 2 zeta sqrt(m_eff k) are
stiffness-proportional, so a mode of frequency omega has xi = zeta omega / omega_pair with
omega_pair = sqrt(2 k_n / m) (two equal disks, m_eff = m/2).  The highest frequency of z
springs on a particle of mass m is bounded by Gershgorin's theorem,
omega_max^2 <= 2 z k / m, with z = 6, the most neighbours an equal disk can have in 2D.

Bonded body (pore springs: a lattice that pulls and shears in every mode)
    Δt_lattice: the largest stable sub-step of the body's own lattice with its dashpots,
    found on its stiffness, damping and mass matrices at rest
    (:mod:`cipedem.kernels.edem_stability`: the smallest h at which h² K + 2 h C - 4 M stops
    being negative definite, by power iteration; shear and normal dashpots are not
    proportional to their springs unless k_s = k_n, so no single damping ratio gives it).
    It holds after any breakage (a broken bond lowers K and C) and for a clamped, pinned or
    hinged body (constraints only raise it); it takes the domain's walls as contacts on
    every disk of the body's outline.  It is sharp: a free lattice is stable at 0.95 of it
    and runs away at 1.08 of it (tests/edem/test_timestep.py).  Default sub-step:
    ``safety`` x Δt_lattice with safety 0.7, the margin for what the lattice at rest does not
    hold (the §3.4a wall, 46 % strain at its foot, ran away at 0.9 of the bound without the
    walls' contacts and ran through at 0.9 of it with them, 1.8 % lower; the tension's
    geometric stiffness moves the bound by 1.7 % at 100 % strain, so more likely contacts
    between disks squeezed past their neighbours, not measured).  In a box with walls the
    sub-step is also at most the wall contact's t_c/10 = π/10 sqrt(m_min/k_n), so the disks'
    contacts with a wall are resolved as the loose grains' contacts are.  Gershgorin's
    theorem, ω_max² <= 2 z (k_n + 2 k_s)/m_min with z = 6 and the damping ratio
    ξ = ζ ω_max/ω_pair of a pair, gives the first guess (0.55-0.65 of the bound).
Loose body (element springs only: contacts that cannot pull, shear bounded by friction)
    default sub-step: a tenth of the undamped binary contact duration,
    t_c/10 = π/10 sqrt(m_eff/k_n), m_eff = m_min/2, the usual choice (the restitution error is
    first order in Δt: e = 0.46 for a target 0.5 at t_c/10).  Largest accepted sub-step: the
    stability bound of the normal springs of a dense packing, Δt_normal = 2/omega_N
    (sqrt(1 + xi_N^2) - xi_N) with omega_N^2 = 2 z k_n/m_min, xi_N = zeta sqrt(z):
    omega_N t_c/10 = 0.77 stays below it for zeta <= 0.4 (restitution >= 0.25), so t_c/10 is
    stable there.  The tangential springs are not in that bound: a sticking contact's shear
    force is capped at mu f_n, so a shear mode cannot run away (on the peer's scene, k_t = k_n,
    Δt = 2.4e-5 s = 1.03 t_c/10, the pile comes to rest like LIGGGHTS's: run/bench_dem.py).
Contacts between two bodies
    the same two numbers for the pair's stiffness (harmonic mean, ``materials.pair_table``)
    and m_eff = m_a m_b/(m_a + m_b) of the two bodies' lightest disks.
Rigid body (``Body(rigid=True)``: no lattice)
    the body is three degrees of freedom (x, y, θ) of mass M and moment of inertia I about
    its centre; N_c contact springs (normal k_n and shear k_s, at a lever arm at most R, the
    farthest disk's distance plus its radius) give it a stiffness whose largest frequency
    is bounded by the trace of M⁻¹K, ω_max² ≤ N_c (k_n + k_s) (1/M + R²/I).  Only disks on
    its outline can touch a wall or another body: N_c = 1.2 × perimeter/d + 4 (the disks
    along the outline of a hexagonal packing), at most its number of disks.  Limit
    2/ω_max (√(1 + ζ²) - ζ) (the dashpots' damping ratio on the body's modes is below the
    disks' ζ), sub-step ``RIGID_SAFETY`` × that (the contact count is an estimate from the
    outline, so the margin is wider than a lattice's), applied only while a contact may act in the fluid
    step (``contact_only``, :meth:`cipedem.edem.solver.DEMSolver.substep_for`); its contacts
    with another body keep the pair's rule below (the other body's disks move on their own).

The sub-step of a fluid step is the smallest default over the bodies and pairs present
(eq. 40: N_d = ceil(Δt/Δt_d)); a sub-step above the smallest limit is refused.
"""
from __future__ import annotations

import math
from dataclasses import dataclass
from typing import List, Sequence

import numpy as np

from ..kernels.edem_neighbours import create_bonds
from ..kernels.edem_stability import bond_list, critical_substep
from .bodies import rigid_mass
from .materials import Material

#: partners of a disk in the densest 2D packing (hexagonal): Gershgorin's row length
Z_MAX = 6
#: fraction of a rigid body's contact bound taken as its sub-step
RIGID_SAFETY = 0.5
#: power-iteration sweeps of the lattice bound (at least, at most) and its tolerance on h
LATTICE_SWEEPS, LATTICE_MAX_SWEEPS, LATTICE_RTOL = 400, 20000, 1e-6


@dataclass
class StepLimit:
    """The sub-step rule of one body or pair of bodies: ``limit`` the largest sub-step
    accepted (s), ``default`` the one used unless a sub-step is given (s), ``rule`` which."""
    name: str
    kind: str
    limit: float
    default: float
    rule: str
    #: the rule of a rigid body's contacts: it applies only while a contact may act
    contact_only: bool = False

    def describe(self) -> str:
        return f"{self.name} ({self.kind}): {self.rule}" + (", while in contact" if self.contact_only else "")


def damped_bound(omega: float, xi: float) -> float:
    """Largest stable Δt of the explicit update in a mode omega with damping ratio xi."""
    return 2.0 / omega * (math.sqrt(1.0 + xi * xi) - xi)


def gershgorin_bound(material: Material, m_min: float) -> float:
    """A lower estimate of Δt_lattice from Gershgorin's theorem (module docstring): the
    stiffest spring on the smallest mass with z = 6 partners."""
    k_eff = material.k_n + 2.0 * material.k_s
    omega_max = math.sqrt(2.0 * Z_MAX * k_eff / m_min)
    omega_pair = math.sqrt(2.0 * material.k_n / m_min)
    xi = material.damping_ratio * omega_max / omega_pair
    return damped_bound(omega_max, xi)


def lattice_bound(body, m: np.ndarray, table, a: int, bond_tolerance: float, wall_normals=()):
    """(Δt_lattice, power-iteration sweeps) of a bonded body (module docstring): its pore
    springs as the solver creates them (touching partners within ``bond_tolerance``), its
    disks' masses ``m`` and moments m r²/2, the pair table's springs and dashpots of its
    material ``a``; and on every disk of its outline (fewer than six pore springs) a contact
    with each wall of ``wall_normals`` (unit normals from the disk to the wall), the element
    spring and dashpot of the wall law (m_eff = m_i), whether it touches the wall yet or not."""
    n = body.n
    ptr, partner, _ = create_bonds(n, n, body.x, body.r, np.arange(n, dtype=np.int64), np.zeros(n, np.int32),
                                   np.ones(n, np.int8), bond_tolerance)
    if partner.size == 0:
        return math.inf, 0
    bi, bj, geo = bond_list(ptr, partner, body.x, body.r, m, float(table.c_n_bond[a, a]),
                            float(table.c_s_bond[a, a]))
    mass3 = np.column_stack((m, m, 0.5 * m * body.r ** 2))
    edge = np.nonzero(np.diff(ptr) < Z_MAX)[0]
    if len(wall_normals) and edge.size:
        # the walls as one immovable node (its 1/sqrt(mass) is 1e-150: it takes no part in the modes)
        walls = np.asarray(wall_normals, dtype=float)
        i = np.repeat(edge, len(walls))
        nrm = np.tile(walls, (edge.size, 1))
        sq = np.sqrt(m[i])
        wall_geo = np.column_stack((nrm, body.r[i], np.zeros(i.size), table.c_n[a, a] * sq, table.c_s[a, a] * sq))
        bi = np.concatenate((bi, i))
        bj = np.concatenate((bj, np.full(i.size, n, np.int64)))
        geo = np.ascontiguousarray(np.vstack((geo, wall_geo)))
        mass3 = np.vstack((mass3, np.full((1, 3), 1e300)))
    h0 = gershgorin_bound(body.material, float(m.min()))
    h, sweeps, _ = critical_substep(bi, bj, geo, float(table.k_n_bond[a, a]), float(table.k_s_bond[a, a]),
                                    mass3, h0, LATTICE_SWEEPS, LATTICE_MAX_SWEEPS, LATTICE_RTOL)
    return float(h), int(sweeps)


def contact_duration_tenth(k_n: float, m_eff: float) -> float:
    """t_c/10 = π/10 sqrt(m_eff/k_n), the undamped binary contact duration over ten."""
    return 0.1 * math.pi * math.sqrt(m_eff / k_n)


def normal_network_bound(k_n: float, zeta: float, m_min: float) -> float:
    """Δt_normal of loose contacts (module docstring)."""
    omega_n = math.sqrt(2.0 * Z_MAX * k_n / m_min)
    return damped_bound(omega_n, zeta * math.sqrt(Z_MAX))


def rigid_contact_bound(body, m: np.ndarray):
    """(the largest stable sub-step of a rigid body's contacts, N_c): the module docstring's
    trace bound, from its disks' masses ``m`` and positions and its outline."""
    mt = body.material
    M, c, inertia = rigid_mass(body, m)
    R = math.sqrt(float(((body.x - c) ** 2).sum(axis=1).max())) + float(body.r.max())
    poly = body.polygon
    perimeter = float(np.sqrt((np.diff(np.vstack((poly, poly[:1])), axis=0) ** 2).sum(axis=1)).sum())
    n_c = int(min(body.n, math.ceil(1.2 * perimeter / body.d) + 4))
    omega = math.sqrt(n_c * (mt.k_n + mt.k_s) * (1.0 / M + R * R / inertia))
    return damped_bound(omega, mt.damping_ratio), n_c


def body_limits(bodies: Sequence, masses: Sequence[np.ndarray], table, material_index,
                safety: float, bond_tolerance: float, wall_normals=()) -> List[StepLimit]:
    """The rule of every body, then of every pair of bodies that may touch (their contacts).

    ``masses[k]``: the particle masses of body k; ``table``: the kernels' pair table;
    ``material_index[k]``: the table index of body k's material; ``safety`` the fraction
    of a lattice bound taken, ``bond_tolerance`` the solver's rule for pore springs,
    ``wall_normals`` the unit normals of the domain's contact walls (outward).
    """
    out = []
    m_min = [float(np.min(m)) for m in masses]
    for k, (b, m, a) in enumerate(zip(bodies, m_min, material_index)):
        mt = b.material
        if b.rigid:
            lim, n_c = rigid_contact_bound(b, masses[k])
            out.append(StepLimit(b.name, "rigid", lim, RIGID_SAFETY * lim,
                                 f"no lattice; {n_c} contact springs on the body's three degrees of freedom, "
                                 f"bound {lim:.4g} s, sub-step {RIGID_SAFETY:g} x that = {RIGID_SAFETY * lim:.4g} s",
                                 contact_only=True))
        elif b.bonded:
            lim, sweeps = lattice_bound(b, masses[k], table, a, bond_tolerance, wall_normals)
            rule = (f"lattice bound {lim:.4g} s (its stiffest mode with the dashpots, zeta {mt.damping_ratio:.3g}, "
                    f"{sweeps} sweeps; Gershgorin's estimate {gershgorin_bound(mt, m):.4g} s), sub-step "
                    f"{safety:g} x that = {safety * lim:.4g} s")
            default = safety * lim
            if len(wall_normals):
                # a disk's contact with a wall (m_eff = m) resolved as the loose grains' contacts
                tc = contact_duration_tenth(mt.k_n, m)
                if tc < default:
                    default = tc
                    rule += f"; its wall contacts' t_c/10 = {tc:.4g} s is smaller"
            out.append(StepLimit(b.name, "bonded", lim, default, rule))
        else:
            lim = normal_network_bound(mt.k_n, mt.damping_ratio, m)
            tc = contact_duration_tenth(mt.k_n, 0.5 * m)
            out.append(StepLimit(b.name, "loose", lim, min(tc, lim),
                                 f"contact t_c/10 = {tc:.4g} s, accepted up to the normal-spring "
                                 f"bound {lim:.4g} s"))
    for i in range(len(bodies)):
        for j in range(i + 1, len(bodies)):
            a, b = material_index[i], material_index[j]
            k_n = float(table.k_n[a, b])
            zeta = 0.5 * (bodies[i].material.damping_ratio + bodies[j].material.damping_ratio)
            m_eff = m_min[i] * m_min[j] / (m_min[i] + m_min[j])
            lim = normal_network_bound(k_n, zeta, min(m_min[i], m_min[j]))
            tc = contact_duration_tenth(k_n, m_eff)
            out.append(StepLimit(f"{bodies[i].name}-{bodies[j].name}", "contacts", lim, min(tc, lim),
                                 f"contact t_c/10 = {tc:.4g} s, accepted up to {lim:.4g} s",
                                 contact_only=bodies[i].rigid or bodies[j].rigid))
    return out
