"""The rigid projection: a rigid body's velocity as an unknown of the pressure equation (6).

Why.  The coupling's projection accelerates the grid's solid share of each face as a fluid of
the body's density (the mixture's ρ_f, or each part's own in the free slip).  A heavy body's
share then stays rigid to 1 %, a light floating body's does not: at its waterline, where the
free surface's p = 0 meets the body, the solid faces of a rectangle of ρ_s = 500 moved 1.38
times the body's speed and the water beside it 49 % faster than potential flow, its
impulsive added mass 10.7 % too high (B/T = 4, 20 cells across the beam; docs/validation.md,
known limits).  The exchange (36) then hands the body the mean of that deformed motion.

What.  With ``Coupling(..., rigid_projection=True)``, for each ``Body(rigid=True)`` under the
free slip (:class:`cipedem.exchange.FreeSlip`) the solid part of every face the body alone
covers moves with the body, u_s = J_f V (:mod:`cipedem.kernels.rigid`: V = (V_x, V_y, ω), J_f
its rigid velocity field on the face); the fluid part's share r moves on its own under
-∂p/∂n/ρ_l in both directions, and the rest of it (the smear of the body's edge, faces more
than half solid, and air) is tied to the body.  The body's generalised mass M_3 = diag(M, M, I) plus the
tied fluid's Σ m_t J_fᵀ J_f, and its momentum with the tied fluid's give V*** = M_3⁻¹ P**
before the projection; the projection then gives

    M_3 V^{n+1} = M_3 V*** + Δt ΔV Eᵀ p,      E = D (a J)  (cells × 3),

the pressure's force and torque on the body (Eᵀ p is -Σ_f a_f ΔV ∂p/∂n J_f by parts), and the
divergence constraint of (6) on the face fluxes a_f J_f V + r (1 - φ) u_l becomes

    (A_l + U Uᵀ) p = b,      U = ΔV E L,  L Lᵀ = M_3⁻¹,

A_l today's matrix with the rigid faces' coefficients of the free share alone: a rank-3
symmetric positive correction per body (Robinson-Mosher, Shinar & Fedkiw, ACM Trans. Graph.
27 (2008) 46; Gibou & Min, J. Comput. Phys. 231 (2012) 3246).  It is solved as PETSc's
``MATLRC`` operator with the preconditioner built on A_l (:meth:`PressureSolver.set_low_rank`).
The body takes V^{n+1} itself (not the mean of the particles' increments); its particles'
pressure force for the next step's sub-steps is the rigid acceleration (V^{n+1} - V**)/Δt.

The body's own velocity V** before the projection is its rigid group's less the previous
step's pressure force (which the projection applies again in full, as for every particle).
A face that other particles share with the body keeps the free slip's treatment (two bodies
in contact, a body among grains); the pressure inside a rigid body has no equation (its cells
keep their previous pressure: only the faces at its edge carry the body's force).  A domain
wall's face carries no flux, so water must run into a gap that opens under a body (a gap of
half a cell or more is resolved); where the body's lattice shares cells with the wall the
volume it leaves is filled as it leaves (a disk touching the floor lifts off within 2.5 % of
potential flow; a flat block lying on it is still held: docs/validation.md, the rigid
projection).  A body on guides (``Body(moves=...)``) keeps its other velocities 0: the
projection's unknowns are the free ones.
"""
from __future__ import annotations

import numpy as np
from petsc4py import PETSc

from .kernels import rigid as kernels
from .kernels.edem_integration import LOCK_THETA, LOCK_X, LOCK_Y, RIGID, rigid_velocities


class RigidProjection:
    """The rigid projection of the free rigid bodies of ``coupling``'s EDEM (module docstring);
    :attr:`active` is False (and nothing is done) in a scene without them."""

    def __init__(self, coupling):
        self.coupling = c = coupling
        g, edem = c.grid, c.edem
        groups = edem.integrator.groups
        self.group_index = np.nonzero(groups.free)[0]
        self.K = K = len(self.group_index)
        self.active = K > 0
        if not self.active:
            return
        self.groups_of = np.full(len(groups.free), -1, dtype=np.int64)
        self.groups_of[self.group_index] = np.arange(K)
        # each body's degrees of freedom that move (x, y, θ; Body(moves=...): the others guided)
        codes = groups.free[self.group_index]
        self.dofs = [np.nonzero([not code & bit for bit in (LOCK_X, LOCK_Y, LOCK_THETA)])[0] for code in codes]
        ps = edem.ps
        n = ps.n
        sums = np.zeros((K, 6))
        kernels.rigid_particle_sums(n, ps["x"][:n], ps["m"][:n], ps["inertia"][:n], ps["fixed"][:n],
                                    ps["group"][:n], np.zeros((n, 2)), groups.point, self.groups_of, sums)
        sums = g.sum(sums)
        #: per body: mass M [kg/m], moment of inertia I about its centre [kg m], Σ m |x - c|²
        self.mass, self.inertia, self.arm2 = sums[:, 0].copy(), sums[:, 1].copy(), sums[:, 2].copy()
        for name in ("face_mass", "face_moment", "weight", "weight_lever"):
            setattr(self, name, [tuple(g.field(f"rigid{k}_{name}_{loc}", loc=loc, kind="scalar") for loc in ("x", "y"))
                                 for k in range(K)])
        self.owner = (np.full(g.shape_local, -1, np.int64), np.full(g.shape_local, -1, np.int64))
        self._u_pre = (np.zeros(g.shape_local), np.zeros(g.shape_local))
        nloc = g.nxl * g.nyl
        self.E = np.zeros((K, nloc, 3))
        self.U = PETSc.Mat().createDense(size=((nloc, g.nx * g.ny), (None, 3 * K)), comm=g.petsc_comm)
        self.U.setUp()
        self.U.assemble()
        self.M3 = np.zeros((K, 3, 3))
        self.V_own = np.zeros((K, 3))      # V**: the body's velocity without the previous pressure
        self.V_tied = np.zeros((K, 3))     # V***: with the tied fluid's momentum
        self.V_new = np.zeros((K, 3))
        self.dt = 0.0

    def _velocity(self, h):
        """(V_x, V_y, ω) of rigid group h now."""
        groups = self.coupling.edem.integrator.groups
        return np.array([groups.velocity[h, 0], groups.velocity[h, 1], groups.omega[h]])

    # ------------------------------------------------------------ (33) deposit
    def deposit(self):
        """Each body's mass and lever moment on the faces (after the coupling's own deposit)."""
        c, g = self.coupling, self.coupling.grid
        ps, n = c._particles()
        points = c.edem.integrator.groups.point
        i_off, j_off = g.own[0][0] - g.G, g.own[1][0] - g.G
        x, size, m = ps["x"][:n], c._size(), ps["m"][:n]
        for k, h in enumerate(self.group_index):
            for axis in (0, 1):
                Mk, Lk = self.face_mass[k][axis], self.face_moment[k][axis]
                Mk.a[...] = 0.0
                Lk.a[...] = 0.0
                kernels.deposit_rigid_faces(axis, n, x, size, m, ps["fixed"][:n], ps["group"][:n], h,
                                            points[h, 0], points[h, 1], g.x0, g.y0, g.dx, g.dy, g.nx, g.ny,
                                            i_off, j_off, c.active[axis], Mk.a, Lk.a)
            g.accumulate(*self.face_mass[k], *self.face_moment[k], fold=False)
            g.halo(*self.face_mass[k], *self.face_moment[k])

    def keep_fluid_velocity(self, fluid):
        """u** before the exchange law touches it (the tied fluid's momentum)."""
        self._u_pre[0][...] = fluid.u.f.a
        self._u_pre[1][...] = fluid.v.f.a

    # ------------------------------------------------------------ (34)-(35) and (6)
    def relax(self, fluid, law, dt):
        """After the free slip's relaxation: V** and V*** of each body, its faces set (the tied
        part at J V***, the free share at u**, their coefficients), E and U for (6)."""
        c, g = self.coupling, self.coupling.grid
        self.dt = dt
        ps, n = c._particles()
        groups = c.edem.integrator.groups
        sums = np.zeros((self.K, 6))
        kernels.rigid_particle_sums(n, ps["x"][:n], ps["m"][:n], ps["inertia"][:n], ps["fixed"][:n],
                                    ps["group"][:n], ps["f_pressure"][:n], groups.point, self.groups_of, sums)
        mix = fluid.mixture
        dV = g.dx * g.dy
        tied = np.zeros((self.K, 8))
        for k in range(self.K):
            for axis, box in ((0, fluid.u_box), (1, fluid.v_box)):
                kernels.rigid_face_sums(axis, c.faces[axis].mass.a, self.face_mass[k][axis].a, self.face_moment[k][axis].a,
                                        mix.rho, fluid.phi_s.a, mix.rho_s, mix.phi_l, self._u_pre[axis],
                                        (c.wx, c.wy)[axis], dV, *box, tied[k])
        both = g.sum(np.concatenate((sums, tied), axis=1))
        sums, tied = both[:, :6], both[:, 6:]
        for k, h in enumerate(self.group_index):
            M, inertia = self.mass[k], self.inertia[k]
            # the previous step's pressure force out of the group's velocity (the sub-steps applied it)
            self.V_own[k] = self._velocity(h) - dt * np.array([sums[k, 3] / M, sums[k, 4] / M, sums[k, 5] / inertia])
            M3 = np.diag([M, M, inertia])
            M3[0, 0] += tied[k, 0]
            M3[1, 1] += tied[k, 1]
            M3[2, 2] += tied[k, 2]
            M3[0, 2] = M3[2, 0] = tied[k, 3]
            M3[1, 2] = M3[2, 1] = tied[k, 4]
            self.M3[k] = M3
            f = self.dofs[k]
            self.V_own[k][np.setdiff1d(np.arange(3), f)] = 0.0      # a guide holds the others
            momentum = np.diag([M, M, inertia]) @ self.V_own[k] + tied[k, 5:8]
            self.V_tied[k] = 0.0
            self.V_tied[k][f] = np.linalg.solve(M3[np.ix_(f, f)], momentum[f])
        for axis in (0, 1):
            self.owner[axis][...] = -1
        for k in range(self.K):
            for axis, vel, box in ((0, fluid.u, fluid.u_box), (1, fluid.v, fluid.v_box)):
                a, al = self.weight[k][axis], self.weight_lever[k][axis]
                a.a[...] = 0.0
                al.a[...] = 0.0
                kernels.rigid_face_set(axis, k, c.faces[axis].mass.a, self.face_mass[k][axis].a, self.face_moment[k][axis].a,
                                       mix.rho, fluid.phi_s.a, mix.rho_s, mix.phi_l, self._u_pre[axis],
                                       (c.wx, c.wy)[axis], self.V_tied[k], *box, vel.f.a, law.slip[axis].a,
                                       law.beta[axis].a, law.gamma_l[axis].a, law.gamma_s[axis].a,
                                       law.share[axis].a, a.a, al.a, self.owner[axis])
            g.halo(*self.weight[k], *self.weight_lever[k])
        g.halo(law.share[0], law.share[1])   # the wall fill reads a cell's faces beyond its rank's block
        self._low_rank(dV)

    def _low_rank(self, dV):
        """E of each body and U = ΔV E L (L Lᵀ = M_3⁻¹) into the dense matrix's columns."""
        c, g = self.coupling, self.coupling.grid
        Ua = self.U.getDenseArray()
        for k in range(self.K):
            kernels.rigid_rows(self.weight[k][0].a, self.weight_lever[k][0].a, self.weight[k][1].a,
                               self.weight_lever[k][1].a, c.wall_faces[0], c.wall_faces[1], g.dx, g.dy, g.G,
                               g.nyl, g.nxl, self.E[k])
            f = self.dofs[k]
            L = np.linalg.cholesky(np.linalg.inv(self.M3[k][np.ix_(f, f)]))
            Ua[:, 3 * k:3 * k + 3] = 0.0
            Ua[:, 3 * k + f] = dV * self.E[k][:, f] @ L
        self.U.assemble()

    def clear_source(self, source):
        """No divergence source of the solid's own in the cells of a rigid body's faces: its
        rigid motion is divergence-free, and the constraint of (6) there is on V itself.  At a
        domain wall (whose flux is 0, ``rigid_rows``) the volume a body leaving the wall
        leaves behind where no water can reach it, in the cells its lattice shares with the
        wall (:func:`~cipedem.kernels.rigid.rigid_wall_fill`, at the body's velocity now):
        without it a light disk touching the floor was held there (a0 -83 % at 10 cells per
        radius, -0.9 % with it); that volume taken in every cell beside the wall, the body's
        share φ_s of it, whatever the water around could do (what the bonded body's source
        does), lifted the disk 21-82 % faster than potential flow and a block half a cell
        above the floor 76 % faster."""
        ox, oy = self.owner
        touched = ((ox[:-1, :-1] >= 0) | (ox[:-1, 1:] >= 0) | (oy[:-1, :-1] >= 0) | (oy[1:, :-1] >= 0))
        source[:-1, :-1][touched] = 0.0
        c, g = self.coupling, self.coupling.grid
        law = c.law
        for k, h in enumerate(self.group_index):
            kernels.rigid_wall_fill(self.weight[k][0].a, self.weight_lever[k][0].a, self.weight[k][1].a,
                                    self.weight_lever[k][1].a, law.share[0].a, law.share[1].a, c.wall_faces[0],
                                    c.wall_faces[1], c.fluid.phi_s.a, self._velocity(h), g.dx, g.dy, g.G, g.nyl,
                                    g.nxl, source)

    @property
    def low_rank(self):
        """U of (A_l + U Uᵀ) p = b (a dense PETSc matrix) while the coupling projects rigidly."""
        return self.U

    # ------------------------------------------------------------ after (6)
    def project(self, fluid, change):
        """V^{n+1} = V*** + Δt ΔV M_3⁻¹ Eᵀ p per body; the tied fluid and the slip follow it
        (``change``: the slip's change per axis, the free slip's fields)."""
        c, g = self.coupling, self.coupling.grid
        G = g.G
        dV = g.dx * g.dy
        p = fluid.p.a[G:G + g.nyl, G:G + g.nxl].ravel()
        Etp = g.sum(np.stack([p @ self.E[k] for k in range(self.K)]))
        law = c.law
        for k in range(self.K):
            f = self.dofs[k]
            self.V_new[k] = self.V_tied[k]
            self.V_new[k][f] += self.dt * dV * np.linalg.solve(self.M3[k][np.ix_(f, f)], Etp[k][f])
            dVb = self.V_new[k] - self.V_tied[k]
            for axis, vel, box in ((0, fluid.u, fluid.u_box), (1, fluid.v, fluid.v_box)):
                kernels.rigid_face_change(axis, k, self.owner[axis], law.share[axis].a, self.face_mass[k][axis].a,
                                          self.face_moment[k][axis].a, dVb, *box, vel.f.a, change[axis].a)
        g.halo(fluid.u.f, fluid.v.f)

    # ------------------------------------------------------------ (36)
    def exchange(self, increment, a_p):
        """Before the particles take the increment: the rigid bodies' rows of ``increment`` are
        0 (each body takes V^{n+1} in :meth:`set_velocity`), their pressure acceleration the
        rigid (V^{n+1} - V**)/Δt (the angular part scaled so that the group's torque over its
        I gives it)."""
        c = self.coupling
        ps, n = c._particles()
        rigid = ps["fixed"][:n] == RIGID
        increment[rigid] = 0.0
        acc = (self.V_new - self.V_own) / self.dt
        acc[:, 2] *= self.inertia / self.arm2
        groups = c.edem.integrator.groups
        kernels.rigid_particle_acceleration(n, ps["x"][:n], ps["fixed"][:n], ps["group"][:n], groups.point,
                                            self.groups_of, acc, a_p)

    def set_velocity(self):
        """Each body at V^{n+1}, its particles in its rigid motion."""
        edem = self.coupling.edem
        groups = edem.integrator.groups
        for k, h in enumerate(self.group_index):
            groups.velocity[h, 0], groups.velocity[h, 1] = self.V_new[k, 0], self.V_new[k, 1]
            groups.omega[h] = self.V_new[k, 2]
        rigid_velocities(edem.ps.n, edem._particles, groups)
