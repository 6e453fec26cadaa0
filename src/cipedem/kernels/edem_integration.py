"""EDEM explicit integration (eqs. 22-30), supports, rigid groups, sub-step loops.

Pure numba functions on local arrays (owned particles ``0:n`` first, ghosts after) and
scalars; no MPI, no objects (docs/architecture.md, Layers).  Bundles are named tuples of arrays:

:class:`Particles`  what the update reads and writes per particle (owned rows are updated)
:class:`Groups`     the rigid groups: hinge groups turning about a fixed point
                    (``Body.hinge``) and free rigid bodies (``Body(rigid=True)``, moving in
                    x, y and θ); their points, velocities and a per-slot buffer of the
                    contributions to their sums (one slot per particle of a group, slots of a
                    group in increasing gid)

One sub-step (docs/method.md §4) is the spring forces (eqs. 12-21) and the groups'
contributions (:func:`group_contributions`), then, once the contributions of every rank are
summed (an exact sum: each slot has one nonzero contribution), the groups' motion
(:func:`group_motion`) and eqs. 22-30 for everybody else (:func:`integrate`).
:func:`run_substeps` runs sub-steps without leaving numba up to the next message that is not
a no-op: on one rank every sub-step until a neighbour rebuild, on several ranks one sub-step
(and with rigid groups half of one, up to their sums over ranks).

A rigid group is one body of mass M = Σ m_i and moment of inertia I = Σ (m_i |x_i - x_p|² + I_i)
about its point x_p (a hinge's fixed point, or a free body's centre of mass): eqs. 22-27 for
the group, M dV/dt = Σ (F_i + f_ext,i + f_fluid,i + m_i g), I dω/dt = Σ ((x_i - x_p) × (...) + M_i),
and its particles follow exactly, x_i ← x_p + ΔX + R(ω Δt)(x_i - x_p), v_i = V + ω × (x_i - x_p):
the distances inside the group never change, so it has no lattice and no lattice sub-step.
"""
import math
from collections import namedtuple

import numpy as np
from numba import njit

from . import bundles as _bundles
from .edem_forces import pair_forces

#: support flags (``fixed``)
FREE = 0
CLAMPED = 1   # no translation, no rotation (a supported base)
PINNED = 2    # no translation, free rotation
HINGED = 3    # moves with its rigid hinge group about the group's fixed point
RIGID = 4     # moves with its free rigid body (translation and rotation)
#: bits of ``Groups.free`` beyond 1 (a free rigid body): a guided degree of freedom keeps its
#: velocity 0 (Body(rigid=True, moves=...))
LOCK_X, LOCK_Y, LOCK_THETA = 2, 4, 8

Particles = namedtuple("Particles", ("x", "v", "theta", "omega", "dx", "dth", "m", "inertia",
                                     "fixed", "f_ext", "f_fluid", "x_build", "group", "group_slot"))
#: ``point`` (H, 2) m: a hinge's fixed point or a free body's centre of mass; ``velocity`` (H, 2)
#: m/s of the point (zero for a hinge); ``shift`` (H, 2) m the point's move in the last
#: sub-step; ``free`` (H) 1 for a free rigid body, 0 for a hinge; ``offsets`` (H+1) slot ranges;
#: ``omega`` (H) rad/s, ``phi`` (H) rad turned since the start, ``dphi`` (H) the turn of the
#: last sub-step; ``contributions`` (slots, 5) per particle: torque [N m per m] and moment of
#: inertia [kg m² per m] about the point, force x, y [N per m], mass [kg per m]; ``drift_first``
#: (1,) int8: 1 while no contact can act on a free body in this fluid step (``group_motion``)
Groups = namedtuple("Groups", ("point", "velocity", "shift", "free", "offsets", "omega", "phi", "dphi",
                               "contributions", "drift_first"))
#: columns of ``Groups.contributions``
TORQUE, INERTIA, FORCE_X, FORCE_Y, MASS = 0, 1, 2, 3, 4


def no_groups() -> Groups:
    """The bundle of a scene without rigid groups."""
    return Groups(np.zeros((0, 2)), np.zeros((0, 2)), np.zeros((0, 2)), np.zeros(0, np.int8),
                  np.zeros(1, np.int64), np.zeros(0), np.zeros(0), np.zeros(0), np.zeros((0, 5)),
                  np.zeros(1, np.int8))


@njit(cache=True)
def group_contributions(n, p, F, M, gx, gy, groups):
    """Each owned grouped particle's share of its group's sums about the group's point.

    F_i + f_ext,i + f_fluid,i + m_i g, τ_i = (x_i - x_p) × (that force) + M_i,
    I_i = m_i |x_i - x_p|² + I_i (the particle turns with the group, so its own inertia and
    moment count), m_i.  The buffer is zeroed first, so slots of particles owned elsewhere
    stay 0 for the sum over ranks.
    """
    c = groups.contributions
    c[:, :] = 0.0
    for i in range(n):
        if p.fixed[i] != HINGED and p.fixed[i] != RIGID:
            continue
        h = p.group[i]
        rx = p.x[i, 0] - groups.point[h, 0]
        ry = p.x[i, 1] - groups.point[h, 1]
        fx = F[i, 0] + (p.f_ext[i, 0] + p.f_fluid[i, 0]) + p.m[i] * gx
        fy = F[i, 1] + (p.f_ext[i, 1] + p.f_fluid[i, 1]) + p.m[i] * gy
        s = p.group_slot[i]
        c[s, TORQUE] = rx * fy - ry * fx + M[i]
        c[s, INERTIA] = p.m[i] * (rx * rx + ry * ry) + p.inertia[i]
        c[s, FORCE_X] = fx
        c[s, FORCE_Y] = fy
        c[s, MASS] = p.m[i]


@njit(cache=True)
def _group_sums(groups, h):
    """Group h's sums of its slots' columns (TORQUE, INERTIA, FORCE_X, FORCE_Y, MASS), in slot
    (gid) order: the same on any rank count."""
    c = groups.contributions
    tau = 0.0
    inertia = 0.0
    fx = 0.0
    fy = 0.0
    mass = 0.0
    for s in range(groups.offsets[h], groups.offsets[h + 1]):
        tau += c[s, TORQUE]
        inertia += c[s, INERTIA]
        fx += c[s, FORCE_X]
        fy += c[s, FORCE_Y]
        mass += c[s, MASS]
    return tau, inertia, fx, fy, mass


@njit(cache=True)
def group_motion(groups, gamma, dt):
    """Each rigid group's motion over a sub-step (eqs. 22-30 for the group as one body):
    ω += τ/I Δt, and for a free body V += F/M Δt and x_p += V Δt (its point is its centre of
    mass), damped like every particle; the sums run over the slots in gid order, so they are
    the same on any rank count.

    Kick then drift (the velocity first, as every particle: the symplectic Euler step of the
    contact springs) unless ``drift_first``: while no contact can act on a free body in the
    fluid step (``DEMSolver.substep_for``) its forces do not depend on its position within
    the step, and it drifts first.  With one sub-step per fluid step its position then takes
    none of the lagged fluid force, and the velocity the coupling's projection gives at the
    new position completes a symplectic Euler step (x += Δt v, v += Δt a(x)): the heave of a
    floating body keeps its energy.  Kick-then-drift, x += Δt (v + Δt a(x_old)), loses a
    fraction (ωΔt)² of it per step (a log decrement π ω Δt per period: +71 % of linear
    theory's at 50 steps per period, tests/coupling/test_floating.py)."""
    damp = 1.0 / (1.0 + gamma * dt)
    for h in range(groups.omega.shape[0]):
        tau, inertia, fx, fy, mass = _group_sums(groups, h)
        drift_first = groups.free[h] and groups.drift_first[0]
        if drift_first:
            _drift(groups, h, dt)
        code = groups.free[h]
        if not code & LOCK_THETA:
            groups.omega[h] = (groups.omega[h] + tau / inertia * dt) * damp
        if code:
            if not code & LOCK_X:
                groups.velocity[h, 0] = (groups.velocity[h, 0] + fx / mass * dt) * damp
            if not code & LOCK_Y:
                groups.velocity[h, 1] = (groups.velocity[h, 1] + fy / mass * dt) * damp
        if not drift_first:
            _drift(groups, h, dt)


@njit(cache=True, inline='always')
def _drift(groups, h, dt):
    """Group h turns by ω Δt and (a free body) its point moves by V Δt, at its current ω, V."""
    groups.dphi[h] = groups.omega[h] * dt
    groups.phi[h] += groups.dphi[h]
    if groups.free[h]:
        groups.shift[h, 0] = groups.velocity[h, 0] * dt
        groups.shift[h, 1] = groups.velocity[h, 1] * dt
        groups.point[h, 0] += groups.shift[h, 0]
        groups.point[h, 1] += groups.shift[h, 1]


@njit(cache=True)
def impulse_contributions(n, p, dv, groups):
    """Each owned particle's share of the momentum change ``dv`` (n, 2) m/s would give its
    free rigid body: m_i Δv_i and (x_i - x_p) × m_i Δv_i, with m_i and I_i as in
    :func:`group_contributions` (the buffer is zeroed first)."""
    c = groups.contributions
    c[:, :] = 0.0
    for i in range(n):
        if p.fixed[i] != RIGID:
            continue
        h = p.group[i]
        rx = p.x[i, 0] - groups.point[h, 0]
        ry = p.x[i, 1] - groups.point[h, 1]
        px = p.m[i] * dv[i, 0]
        py = p.m[i] * dv[i, 1]
        s = p.group_slot[i]
        c[s, TORQUE] = rx * py - ry * px
        c[s, INERTIA] = p.m[i] * (rx * rx + ry * ry) + p.inertia[i]
        c[s, FORCE_X] = px
        c[s, FORCE_Y] = py
        c[s, MASS] = p.m[i]


@njit(cache=True)
def apply_impulses(n, p, groups):
    """The free rigid bodies take the summed momentum change (:func:`impulse_contributions`,
    summed over ranks): V += ΣΔP/M, ω += ΣΔL/I, exactly the change of linear and angular
    momentum the particles' Δv carry (their non-rigid part is dropped); then their particles'
    velocities v_i = V + ω × (x_i - x_p)."""
    for h in range(groups.omega.shape[0]):
        if not groups.free[h]:
            continue
        dl, inertia, px, py, mass = _group_sums(groups, h)
        code = groups.free[h]
        if not code & LOCK_THETA:
            groups.omega[h] += dl / inertia
        if not code & LOCK_X:
            groups.velocity[h, 0] += px / mass
        if not code & LOCK_Y:
            groups.velocity[h, 1] += py / mass
    rigid_velocities(n, p, groups)


@njit(cache=True)
def rigid_velocities(n, p, groups):
    """v_i = V + ω × (x_i - x_p) and ω_i = ω of the owned particles of free rigid bodies."""
    for i in range(n):
        if p.fixed[i] != RIGID:
            continue
        h = p.group[i]
        w = groups.omega[h]
        p.v[i, 0] = groups.velocity[h, 0] - w * (p.x[i, 1] - groups.point[h, 1])
        p.v[i, 1] = groups.velocity[h, 1] + w * (p.x[i, 0] - groups.point[h, 0])
        p.omega[i] = w


@njit(cache=True)
def integrate(n, p, F, M, gx, gy, gamma, dt, groups, box, open_sides):
    """Explicit update (eqs. 22-30): velocity first, then the displacement increment.

    a = (F + f_ext + f_fluid)/m + g (22-23), alpha = M/I (24); v += a dt (25-27) with an
    optional mass-proportional background damping gamma [1/s] applied implicitly,
    v <- (v + a dt)/(1 + gamma dt) (stable for any gamma, zero at rest, so it does not
    change a static solution); dx = v dt, dth = omega dt (28-30).
    Supports: clamped and pinned particles translate with their prescribed velocity v (zero
    unless set); clamped ones do not rotate, pinned ones rotate freely; hinged and rigid ones
    move with their group (:func:`group_motion`), exactly: x = x_p + R(dphi)(x - x_p^old)
    with x_p^old = x_p - shift the group's point before its move, v = V + omega x (x - x_p).
    Returns the largest squared displacement since the last neighbour build, or infinity if
    a centre has left the box through an open side (``open_sides[w]`` != 0: the particle is
    removed at the neighbour rebuild this triggers).
    """
    damp = 1.0 / (1.0 + gamma * dt)
    d2max = 0.0
    x, v, dxp, dth = p.x, p.v, p.dx, p.dth
    # each group's rotation once, not once per particle (the same math.cos, so the same bits)
    ng = groups.dphi.shape[0]
    cos_g = np.empty(ng)
    sin_g = np.empty(ng)
    for h in range(ng):
        cos_g[h] = math.cos(groups.dphi[h])
        sin_g[h] = math.sin(groups.dphi[h])
    for i in range(n):
        f = p.fixed[i]
        if f == HINGED or f == RIGID:
            h = p.group[i]
            cs = cos_g[h]
            sn = sin_g[h]
            px = groups.point[h, 0]
            py = groups.point[h, 1]
            rx = x[i, 0] - (px - groups.shift[h, 0])
            ry = x[i, 1] - (py - groups.shift[h, 1])
            nx = px + (cs * rx - sn * ry)
            ny = py + (sn * rx + cs * ry)
            dxp[i, 0] = nx - x[i, 0]
            dxp[i, 1] = ny - x[i, 1]
            x[i, 0] = nx
            x[i, 1] = ny
            w = groups.omega[h]
            v[i, 0] = groups.velocity[h, 0] - w * (ny - py)
            v[i, 1] = groups.velocity[h, 1] + w * (nx - px)
            p.omega[i] = w
            dth[i] = groups.dphi[h]
            p.theta[i] += dth[i]
        else:
            if f == FREE:
                ax = (F[i, 0] + (p.f_ext[i, 0] + p.f_fluid[i, 0])) / p.m[i] + gx
                ay = (F[i, 1] + (p.f_ext[i, 1] + p.f_fluid[i, 1])) / p.m[i] + gy
                vx = (v[i, 0] + ax * dt) * damp
                vy = (v[i, 1] + ay * dt) * damp
                v[i, 0] = vx
                v[i, 1] = vy
            else:
                # supports move with their prescribed velocity (zero unless set)
                vx = v[i, 0]
                vy = v[i, 1]
            dxp[i, 0] = vx * dt
            dxp[i, 1] = vy * dt
            x[i, 0] += dxp[i, 0]
            x[i, 1] += dxp[i, 1]
            if f == CLAMPED:
                p.omega[i] = 0.0
                dth[i] = 0.0
            else:
                w = (p.omega[i] + M[i] / p.inertia[i] * dt) * damp
                p.omega[i] = w
                dth[i] = w * dt
                p.theta[i] += dth[i]
        ex = x[i, 0] - p.x_build[i, 0]
        ey = x[i, 1] - p.x_build[i, 1]
        d2max = max(d2max, ex * ex + ey * ey)
        if (open_sides[0] and x[i, 0] < box[0]) or (open_sides[1] and x[i, 0] > box[1]) or \
                (open_sides[2] and x[i, 1] < box[2]) or (open_sides[3] and x[i, 1] > box[3]):
            d2max = np.inf
    return d2max


@njit(cache=True)
def run_substeps(n_steps, n, x, r, mat, p, pairs, table, walls, dt, dt_dx, F, M, gx, gy, gamma, groups,
                 open_sides, reach2, resume, sums_between):
    """Sub-steps of length dt without leaving numba, up to the next message that is not a no-op.

    A sub-step is the spring forces (eqs. 12-21, :func:`~cipedem.kernels.edem_forces.pair_forces`;
    its dashpots divide the last increment dx by the length of the sub-step that made it:
    ``dt_dx`` for the first, dt for the ones after) and the groups' contributions, then the
    groups' motion and eqs. 22-30 (:func:`integrate`).  The call stops

    * after ``n_steps`` sub-steps: the caller refreshes the ghosts (pass 1 where there are
      ghosts to refresh, any number on one rank);
    * after the sub-step in which some particle moved farther than sqrt(reach2) (half the
      skin) since the last neighbour build, left the box through an open side or went NaN:
      the caller rebuilds;
    * with ``sums_between`` (rigid groups with particles on several ranks), after a
      sub-step's forces and before its motion: the caller sums the groups' contributions
      over ranks (exact, one nonzero per slot) and calls again with ``resume``, which starts
      with the motion of that sub-step.  On one rank the sum is the buffer itself, so the
      groups move without stopping.

    Returns (sub-steps completed, bonds broken (counted on each side), the largest squared
    displacement since the last neighbour build after the last completed sub-step, infinity
    once it exceeds reach2 or is NaN, whether the call stopped before a motion).
    """
    grouped = groups.omega.shape[0] > 0
    broken = 0
    done = 0
    d2 = 0.0
    for _ in range(n_steps):
        if not resume:
            broken += pair_forces(n, x, p.dx, p.dth, r, p.m, mat, pairs, table, walls, dt_dx, F, M)
            if grouped:
                group_contributions(n, p, F, M, gx, gy, groups)
            if sums_between:
                return done, broken, d2, True
        resume = False
        if grouped:
            group_motion(groups, gamma, dt)
        d2 = integrate(n, p, F, M, gx, gy, gamma, dt, groups, walls.box, open_sides)
        dt_dx = dt
        done += 1
        if not d2 <= reach2:
            return done, broken, np.inf, False
    return done, broken, d2, False


@njit(cache=True)
def rigid_approach(n, p, F, r, body, ptr, partner, active, box, gx, gy):
    """What the sub-step of a fluid step with rigid bodies needs (``DEMSolver.substep_for``),
    over the owned particles: (the largest speed |v| [m/s], the largest acceleration
    |(F + f_ext + f_fluid)/m + g| [m/s²] of free and rigid particles, the smallest gap [m]
    between a disk of a rigid body and an active wall, |x - wall| - r, or a listed partner of
    another body, |x_i - x_j| - r_i - r_j (+inf without rigid disks), the largest distance [m]
    a particle has moved since the last neighbour build)."""
    v_max = 0.0
    a_max = 0.0
    gap = np.inf
    moved2 = 0.0
    for i in range(n):
        v_max = max(v_max, math.sqrt(p.v[i, 0] * p.v[i, 0] + p.v[i, 1] * p.v[i, 1]))
        bx = p.x[i, 0] - p.x_build[i, 0]
        by = p.x[i, 1] - p.x_build[i, 1]
        moved2 = max(moved2, bx * bx + by * by)
        f = p.fixed[i]
        if f != FREE and f != RIGID:
            continue
        ax = (F[i, 0] + (p.f_ext[i, 0] + p.f_fluid[i, 0])) / p.m[i] + gx
        ay = (F[i, 1] + (p.f_ext[i, 1] + p.f_fluid[i, 1])) / p.m[i] + gy
        a_max = max(a_max, math.sqrt(ax * ax + ay * ay))
        if f != RIGID:
            continue
        xi = p.x[i, 0]
        yi = p.x[i, 1]
        if active[0]:
            gap = min(gap, xi - box[0] - r[i])
        if active[1]:
            gap = min(gap, box[1] - xi - r[i])
        if active[2]:
            gap = min(gap, yi - box[2] - r[i])
        if active[3]:
            gap = min(gap, box[3] - yi - r[i])
        for q in range(ptr[i], ptr[i + 1]):
            j = partner[q]
            if body[j] == body[i]:
                continue
            ex = p.x[j, 0] - xi
            ey = p.x[j, 1] - yi
            gap = min(gap, math.sqrt(ex * ex + ey * ey) - r[i] - r[j])
    return v_max, a_max, gap, math.sqrt(moved2)


@njit(cache=True)
def kinetic_energy(n, v, omega, m, inertia):
    """Translational plus rotational kinetic energy of the owned particles (per unit depth)."""
    e = 0.0
    for i in range(n):
        e += 0.5 * m[i] * (v[i, 0] * v[i, 0] + v[i, 1] * v[i, 1]) \
            + 0.5 * inertia[i] * omega[i] * omega[i]
    return e


@njit(cache=True)
def worst_motion(n, x, v, dx, r, fixed):
    """The owned particle that moved most in its last sub-step, relative to its radius:
    (local index, |dx|/r); a particle with a non-finite x, v or dx counts as infinitely far
    (index -1 if n = 0).  A disk of a rigid body counts only if non-finite: its sub-step is
    the fluid step's when no contact can act in it (``DEMSolver.substep_for``), and the
    coupling's particle CFL bounds its move."""
    worst = -1.0
    k = -1
    for i in range(n):
        s = math.sqrt(dx[i, 0] * dx[i, 0] + dx[i, 1] * dx[i, 1]) / r[i]
        if fixed[i] == RIGID:
            s = 0.0
        if not (math.isfinite(s) and math.isfinite(x[i, 0]) and math.isfinite(x[i, 1])
                and math.isfinite(v[i, 0]) and math.isfinite(v[i, 1])):
            s = np.inf
        if s > worst:
            worst = s
            k = i
    return k, worst


@njit(cache=True)
def outside_open_sides(n, x, box, open_sides, keep):
    """keep[i] = False for owned particles whose centre left the box through an open side;
    returns how many left."""
    gone = 0
    for i in range(n):
        out = (open_sides[0] and x[i, 0] < box[0]) or (open_sides[1] and x[i, 0] > box[1]) or \
              (open_sides[2] and x[i, 1] < box[2]) or (open_sides[3] and x[i, 1] > box[3])
        keep[i] = not out
        if out:
            gone += 1
    return gone


# numba types these bundles in Python at every call unless told how (kernels/bundles.py)
_bundles.register(Particles, Groups)
