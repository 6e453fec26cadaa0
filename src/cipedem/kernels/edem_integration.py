"""EDEM explicit integration (eqs. 22-30), supports, rigid hinge groups, sub-step loops.

Pure numba functions on local arrays (owned particles ``0:n`` first, ghosts after) and
scalars; no MPI, no objects (DESIGN.md §4.1).  Bundles are named tuples of arrays:

:class:`Particles`  what the update reads and writes per particle (owned rows are updated)
:class:`Hinges`     the rigid groups turning about a fixed point (``Body.hinge``): their
                    points, angular velocities and a per-slot buffer of torque and moment
                    of inertia contributions (one slot per hinged particle, slots of a group
                    in increasing gid)

One sub-step (DESIGN.md §2.4) is :func:`substep_forces` (spring forces, eqs. 12-21, and the
hinges' torque contributions), then, once the contributions of every rank are summed (an
exact sum: each slot has one nonzero contribution), :func:`substep_motion` (the hinges' turn,
eqs. 22-30 for everybody else); :func:`substep` is both in one call when there is no hinge
group (no message between the halves).  :func:`run_substeps` loops over sub-steps without
leaving numba when no message is needed between them (one rank).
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
HINGED = 3    # moves with its rigid hinge group about the group's point

Particles = namedtuple("Particles", ("x", "v", "theta", "omega", "dx", "dth", "m", "inertia",
                                     "fixed", "f_ext", "f_fluid", "x_build", "hinge", "hinge_slot"))
#: ``point`` (H, 2) m, ``offsets`` (H+1) slot ranges, ``omega`` (H) rad/s, ``phi`` (H) rad turned
#: since the start, ``dphi`` (H) the turn of the last sub-step, ``contributions`` (slots, 2):
#: torque [N m per m] and moment of inertia [kg m^2 per m] about the point of each hinged particle
Hinges = namedtuple("Hinges", ("point", "offsets", "omega", "phi", "dphi", "contributions"))


def no_hinges() -> Hinges:
    """The bundle of a scene without hinge groups."""
    return Hinges(np.zeros((0, 2)), np.zeros(1, np.int64), np.zeros(0), np.zeros(0), np.zeros(0),
                  np.zeros((0, 2)))


@njit(cache=True)
def hinge_contributions(n, p, F, M, gx, gy, hinges):
    """Torque and moment of inertia about its group's point of each owned hinged particle.

    tau_i = (x_i - x_p) x (F_i + f_ext,i + f_fluid,i + m_i g) + M_i, I_i = m_i |x_i - x_p|^2 + I_i
    (the particle turns with the group, so its own inertia and moment count).  The buffer is
    zeroed first, so slots of particles owned elsewhere stay 0 for the sum over ranks.
    """
    c = hinges.contributions
    c[:, :] = 0.0
    for i in range(n):
        if p.fixed[i] != HINGED:
            continue
        h = p.hinge[i]
        rx = p.x[i, 0] - hinges.point[h, 0]
        ry = p.x[i, 1] - hinges.point[h, 1]
        fx = F[i, 0] + (p.f_ext[i, 0] + p.f_fluid[i, 0]) + p.m[i] * gx
        fy = F[i, 1] + (p.f_ext[i, 1] + p.f_fluid[i, 1]) + p.m[i] * gy
        s = p.hinge_slot[i]
        c[s, 0] = rx * fy - ry * fx + M[i]
        c[s, 1] = p.m[i] * (rx * rx + ry * ry) + p.inertia[i]


@njit(cache=True)
def hinge_turn(hinges, gamma, dt):
    """Angular velocity of each rigid hinge group: omega += tau/I dt (eqs. 24, 27 for the
    group as one rigid body about its fixed point), damped like every particle; the sums run
    over the slots in gid order, so they are the same on any rank count."""
    damp = 1.0 / (1.0 + gamma * dt)
    c = hinges.contributions
    for h in range(hinges.omega.shape[0]):
        tau = 0.0
        inertia = 0.0
        for s in range(hinges.offsets[h], hinges.offsets[h + 1]):
            tau += c[s, 0]
            inertia += c[s, 1]
        w = (hinges.omega[h] + tau / inertia * dt) * damp
        hinges.omega[h] = w
        hinges.dphi[h] = w * dt
        hinges.phi[h] += w * dt


@njit(cache=True)
def integrate(n, p, F, M, gx, gy, gamma, dt, hinges, box, open_sides):
    """Explicit update (eqs. 22-30): velocity first, then the displacement increment.

    a = (F + f_ext + f_fluid)/m + g (22-23), alpha = M/I (24); v += a dt (25-27) with an
    optional mass-proportional background damping gamma [1/s] applied implicitly,
    v <- (v + a dt)/(1 + gamma dt) (stable for any gamma, zero at rest, so it does not
    change a static solution); dx = v dt, dth = omega dt (28-30).
    Supports: clamped and pinned particles translate with their prescribed velocity v (zero
    unless set); clamped ones do not rotate, pinned ones rotate freely; hinged ones turn
    rigidly about their group's point by the group's dphi (:func:`hinge_turn`), exactly
    (x = x_p + R(dphi)(x - x_p)), with v = omega x (x - x_p).
    Returns the largest squared displacement since the last neighbour build, or infinity if
    a centre has left the box through an open side (``open_sides[w]`` != 0: the particle is
    removed at the neighbour rebuild this triggers).
    """
    damp = 1.0 / (1.0 + gamma * dt)
    d2max = 0.0
    x, v, dxp, dth = p.x, p.v, p.dx, p.dth
    for i in range(n):
        f = p.fixed[i]
        if f == HINGED:
            h = p.hinge[i]
            cs = math.cos(hinges.dphi[h])
            sn = math.sin(hinges.dphi[h])
            px = hinges.point[h, 0]
            py = hinges.point[h, 1]
            rx = x[i, 0] - px
            ry = x[i, 1] - py
            nx = px + (cs * rx - sn * ry)
            ny = py + (sn * rx + cs * ry)
            dxp[i, 0] = nx - x[i, 0]
            dxp[i, 1] = ny - x[i, 1]
            x[i, 0] = nx
            x[i, 1] = ny
            w = hinges.omega[h]
            v[i, 0] = -w * (ny - py)
            v[i, 1] = w * (nx - px)
            p.omega[i] = w
            dth[i] = hinges.dphi[h]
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
def substep_forces(n, x, r, mat, p, pairs, table, walls, dt_prev, F, M, gx, gy, hinges):
    """First half of a sub-step: spring forces (eqs. 12-21) and the hinges' contributions.
    Returns the number of bonds broken (counted on each side)."""
    broken = pair_forces(n, x, p.dx, p.dth, r, p.m, mat, pairs, table, walls, dt_prev, F, M)
    if hinges.omega.shape[0] > 0:
        hinge_contributions(n, p, F, M, gx, gy, hinges)
    return broken


@njit(cache=True)
def substep_motion(n, p, F, M, gx, gy, gamma, dt, hinges, box, open_sides):
    """Second half of a sub-step: the hinges' turn, then eqs. 22-30 (:func:`integrate`)."""
    if hinges.omega.shape[0] > 0:
        hinge_turn(hinges, gamma, dt)
    return integrate(n, p, F, M, gx, gy, gamma, dt, hinges, box, open_sides)


@njit(cache=True)
def substep(n, x, r, mat, p, pairs, table, walls, dt, dt_prev, F, M, gx, gy, gamma, hinges, open_sides):
    """One whole sub-step of a scene without hinge groups (:func:`substep_forces` then
    :func:`integrate`, no message needed between them), in one call: several ranks call it
    once per sub-step.  Returns (bonds broken (counted on each side), the largest squared
    displacement since the last neighbour build or infinity, :func:`integrate`)."""
    broken = pair_forces(n, x, p.dx, p.dth, r, p.m, mat, pairs, table, walls, dt_prev, F, M)
    d2 = integrate(n, p, F, M, gx, gy, gamma, dt, hinges, walls.box, open_sides)
    return broken, d2


@njit(cache=True)
def run_substeps(n_steps, n, x, r, mat, p, pairs, table, walls, dt, dt_prev, F, M, gx, gy,
                 gamma, hinges, open_sides, reach2):
    """Up to ``n_steps`` sub-steps of length dt without leaving numba (no message is needed
    between them: one rank).  Stops after the sub-step in which some particle moved farther
    than sqrt(reach2) (half the skin) since the last neighbour build, or left the box through
    an open side, or went NaN: the caller rebuilds the neighbour lists and goes on.

    Returns (sub-steps done, bonds broken (counted on each side), rebuild due).
    """
    broken = 0
    done = 0
    due = False
    for _ in range(n_steps):
        broken += substep_forces(n, x, r, mat, p, pairs, table, walls, dt_prev, F, M, gx, gy,
                                 hinges)
        if hinges.omega.shape[0] > 0:
            hinge_turn(hinges, gamma, dt)
        d2 = integrate(n, p, F, M, gx, gy, gamma, dt, hinges, walls.box, open_sides)
        dt_prev = dt
        done += 1
        if not d2 <= reach2:
            due = True
            break
    return done, broken, due


@njit(cache=True)
def kinetic_energy(n, v, omega, m, inertia):
    """Translational plus rotational kinetic energy of the owned particles (per unit depth)."""
    e = 0.0
    for i in range(n):
        e += 0.5 * m[i] * (v[i, 0] * v[i, 0] + v[i, 1] * v[i, 1]) \
            + 0.5 * inertia[i] * omega[i] * omega[i]
    return e


@njit(cache=True)
def worst_motion(n, x, v, dx, r):
    """The owned particle that moved most in its last sub-step, relative to its radius:
    (local index, |dx|/r); a particle with a non-finite x, v or dx counts as infinitely far
    (index -1 if n = 0)."""
    worst = -1.0
    k = -1
    for i in range(n):
        s = math.sqrt(dx[i, 0] * dx[i, 0] + dx[i, 1] * dx[i, 1]) / r[i]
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
_bundles.register(Particles, Hinges)
