"""The CIP-EDEM coupling (docs/method.md §3–4, eqs. 33–37): solids and fluid on one grid.

The grid solves the whole domain, solid included, with the mixture density (so the pressure
sees the solid's inertia and the added mass of a body comes out of the pressure equation);
the EDEM particles carry the solid's own dynamics (springs, contacts, supports).  The solid's
inertia is counted once: the grid's solid share of the velocity is *replaced* by the
particles' (never integrated on its own), and the particles receive the fluid's force from
the grid, never a second gravity.  One step (``Simulation.step``, Fig. 3):

1. EDEM, N_d sub-steps (eq. 40) with the fluid force of the previous step, f = m a_f (36),
   a_f = the pressure and viscous acceleration the grid applied at the particle; gravity m g
   is the particles' own;
2. the fluid's advection (the liquid volume moves with the fluid part only,
   :meth:`cipedem.fluid.thinc.ThincInterface.couple`);
3. :meth:`Coupling.redefine` (33): from the particles' new positions, the area-weighting
   deposit of the occupied (lattice) area, mass and momentum: φ_s = min(1, Σ w V_d / ΔV),
   the solid density ρ_s = Σ w m / (φ_s ΔV) per cell (several densities in one scene), and on
   the faces the solid mass M_s and the mean particle velocity ū_d; the liquid fraction C is
   recovered from the transported liquid volume on the new fluid part;
4. the fluid's explicit forces (viscous stress, gravity) give u**;
5. :meth:`Coupling.correct_momentum` (34–35): the solid's mass share χ = M_s/(ρ_f ΔV) of u**
   takes the particles' velocity (without the previous pressure, which the projection
   applies again in full): u** ← u** + χ (ū'_d - u**).  This is the limit C_D → ∞ of the
   paper's drag (34) between the face's fluid part and the particles (``exchange="drag"``
   below).  The default law, ``exchange="slip"`` (:class:`cipedem.exchange.FreeSlip`), keeps
   the fluid part's slip along the body's outline and each part of a face under its own
   density in step 6; ``exchange="direct"`` is this step alone;
6. the pressure equation (6) on the mixture density; in cells with bonded solid the
   projection leaves the solid's own divergence, φ_s ∇·ū_d (the particles' deposited
   velocity), so the grid does not make an elastic body incompressible (measured: the dry
   frequency of a clamped beam in air 5.5 % low without it) and adds none (a divergence
   taken from the particles' own least-squares strain rates instead, larger than the
   grid's view of it, fed back through the exchange and made a soft body in air run away);
   beside a domain wall that divergence takes the solid's own velocity, not the wall's zero
   (else the bottom row of a body leaving the floor is a volume source and the space under it
   fills from nothing: a disk released from the floor rose 35-44 % too fast,
   tests/coupling/test_near_walls.py);
   faces covered by clamped particles are closed (a wall glued to the floor is a wall);
7. :meth:`Coupling.exchange` (36): each free particle takes the grid's change of the solid's
   velocity over the non-advection phase, v ← v + Σ W (ũ - ū_d), interpolated with the same
   weights as the deposit (the transpose), so the exchange is equal and opposite; and the
   fluid force for the next step's sub-steps.

Option ``exchange="drag"``: the paper's finite drag (34) with ``drag_coefficient`` C_D, read so
that the solid's inertia is still counted once.  On each face with solid the two momenta are
the face's *fluid part* (mass ρ_f ΔV - M_s at the grid's u**) and the particles (M_s at ū'_d);
the grid's solid share is not a third one (it moves with the particles: the face's momentum is
the sum of the two).  Step 5 relaxes their slip w = u** - ū'_d under the drag
½ ρ_l C_D L |w| w and its reaction, exactly over Δt: w → r w, r = 1/(1 + a |w| Δt),
a = ½ ρ_l C_D L (1/(ρ_f ΔV - M_s) + 1/M_s), L = Σ W d_p the particles' projected length per
unit depth (the paper's π d²/4 of a sphere, eq. 34, in 2D; ρ_l the fluid part's density,
which the paper's (34) leaves out; |w| of the face's own component), keeping the face's
momentum exactly (:func:`~cipedem.kernels.coupling.face_drag`): u** ← u** - χ (1 - r) w (35).
Step 6 leaves ∇·u = S + ∇·(φ_s s), s = r w the slip left, so that the mixture's volume flux
u - φ_s s keeps the solid's divergence S (the fluid part makes room for a solid slipping
into a cell; :func:`~cipedem.kernels.coupling.slip_divergence`), and gives both the same
pressure acceleration (the face's pressure force shared by mass); step 7 gives the particles
the grid's change less the slip, v ← v + Σ W (ũ - s - ū_d) (36).  Equal and opposite,
unconditionally stable (0 < r ≤ 1 for any C_D Δt), no state of its own (the slip is the
grid's and the particles' velocities).  A face full of solid has no fluid part, a → ∞: the
direct forcing there; C_D acts on the body's edge faces only, where it lets the fluid slip
through the outermost particles.  The particles keep their own gravity and the lagged fluid
force, as in the direct option: the paper's (ρ_c V_d - m) g ≈ 0 of (37) belongs to its literal
reading, in which the grid's solid cells keep their own momentum and only the drag ties them
to the particles; that pair has the solid's inertia twice and its weight once and falls at
g/2 in air for every C_D, C_D → ∞ included, so it is not the direct forcing's limit (not
built; the argument is docs/method.md §3's, not a measurement).

Measured on the tests of tests/coupling, C_D = 1 (a cylinder's drag coefficient), the direct
option's value in the same run in brackets (``python -m pytest -s tests/coupling``): free fall in air 0.99491 g (0.99422 g); the clamped beam's dry
frequency -0.77 % (-0.92 %); the heavy disk's initial acceleration against the added-mass theory
-1.21 % at 16 cells across the radius (-2.54 %: the slip at the edge offsets part of the
diffuse interface's excess added mass); the floating
bodies' draft +0.09 % (ρ_s = 500) and -0.04 % (750) of the height (-0.00 %, -0.05 %), liquid
drift -6.5e-6 (-6.8e-6; without the slip's divergence: -0.51 % by 1.06 s); the neutral body
4.4e-10 cells in 1 s (2.0e-10); the clamped wall's force -1.97 % of ½ρgh² (-1.42 %), its leak
6.5e-10 /s (1.2e-13); the thrown disk's whole-step momentum imbalance 3.23e-3 at most, summed
+7.4e-3 over 35 steps (1.90e-3, -1.62e-2: the CIP advection of u through the body's edge),
while the exchange alone conserves it to 1.2e-13 of the disk's per step on 1 and 2 ranks (the
direct forcing 1.3e-13).  C_D → ∞ converges to the direct option as 1/C_D: the disk's initial
acceleration differs by 1.875e-3, 2.087e-4, 2.057e-5 m/s² at C_D = 1e4, 1e5, 1e6 (fitted order
0.98); with C_D = 1e15 (C_D Δt up to 1e13 s) the thrown disk's velocity matches the direct
forcing's to 2.3e-6 m/s (the pressure solver's tolerance).  The direct option stays the default:
it is the limit, needs no coefficient, and is the one the scenes were validated with.

Parallel: each rank deposits its own particles on its local grid, the reverse halo adds the
ghost-cell parts to their owners; interpolation reads the halo'd grid.  The deposit's
footprint (two cells from a particle, plus the distance an owned particle may stray from
its block between migrations) is checked against the ghost width at start-up.
"""
from __future__ import annotations

import math
from typing import NamedTuple

import numpy as np

from .errors import SimulationStopped
from .exchange import FreeSlip, exchange_law
from .fluid.obstacle import ClosedFaces
from .kernels import coupling as coupling_kernels
from .kernels import forces as force_kernels
from .kernels import pressure as pressure_kernels
from .kernels.edem_integration import CLAMPED
from .parallel.grid import Field
from .rigid import RigidProjection
from .stage import BaseStage, Record, State

class Faces(NamedTuple):
    """The coupling's grid fields on the faces normal to one axis, by name (the grid names them
    ``<grid name>_x`` / ``_y``, :data:`FACE_FIELDS`)."""

    mass: Field          # M_s, the deposited solid mass
    momentum: Field      # P_s = Σ W m v, the particles' momentum
    momentum_wo: Field   # Q_s, the same without the previous step's pressure (ū'_d = Q_s/M_s)
    increment: Field     # the grid's change handed to the particles (36)
    pressure_acc: Field  # the pressure acceleration at the faces
    viscous_acc: Field   # the viscous acceleration at the faces


#: each face field's name on the grid (checkpoints and output name them), in creation order
FACE_FIELDS = dict(zip(Faces._fields, ("solid_face_mass", "solid_momentum", "solid_momentum_wo",
                                       "solid_increment", "fluid_pressure_acc", "fluid_viscous_acc")))


class Coupling(BaseStage):
    """Two-way coupling of a :class:`~cipedem.fluid.solver.FluidSolver` and a DEM stage.

    ``exchange``: ``"slip"`` (default: the direct forcing, with the fluid free to slip along
    the bodies' outlines and each part of a face under its own density,
    :class:`cipedem.exchange.FreeSlip`; better for bodies near walls and floating bodies,
    docs/validation.md), ``"direct"`` (the consistent C_D → ∞ reading of the paper's drag,
    module docstring), or ``"drag"`` (the paper's finite drag (34)-(36) between the faces'
    fluid part and the particles, with ``drag_coefficient`` C_D, finite and > 0; what each
    gives on the tests: the module docstring), or an exchange object
    (:class:`cipedem.exchange.DirectForcing`, :class:`cipedem.exchange.Drag`,
    :class:`cipedem.exchange.FreeSlip`).  ``particle_cfl``:
    a particle moves at most that fraction of a cell in a fluid step (the Δt limit of this
    stage, eq. 40).  ``bodies``: the DEM's body list, to orient each body's lattice bricks
    (a lattice turned by 90°, e.g. rows along an upright plate, has its bricks turned too;
    another angle gets a square of the brick's area).  ``close_clamped``: faces covered by
    clamped particles are walls for the pressure equation (default; a wall glued to the floor);
    False leaves them open, the clamped particles then hold the grid's solid share still by the
    direct forcing alone (a support inside an inclined plate: its closed staircase of faces gave
    a spurious fluid force of 5 % of the plate's weight in still water, cases/flow_inclined_plate.py).
    ``rigid_projection``: with the free slip, each rigid body (``Body(rigid=True)``) moves
    rigidly in the projection, its velocity an unknown of the pressure equation
    (:mod:`cipedem.rigid`; off by default: docs/validation.md, the rigid projection, says where
    it is better and where not yet).

    It is the fluid's solid phase (:class:`cipedem.stage.SolidPhase`).  Build it after
    ``fluid.set_state`` and the DEM: it attaches itself (``fluid.attach``), so the fluid
    redefines φ_s from the particles, recomputes the reference liquid volume, starts the
    pressure from that of the fluid the bodies displace (:attr:`closed_faces`), and the grid's
    velocity in the solid takes the particles' (:meth:`start`).
    """

    name = "coupling"

    def __init__(self, fluid, edem, exchange="slip", drag_coefficient: float = 1.0,
                 particle_cfl: float = 0.5, bodies=None, close_clamped: bool = True,
                 rigid_projection: bool = False):
        law = exchange_law(exchange, drag_coefficient)
        if not 0 < particle_cfl <= 1:
            raise ValueError(f"particle_cfl must be in (0, 1], got {particle_cfl}")
        if not hasattr(fluid.interface, "couple"):
            raise ValueError(f"the coupling carries the liquid as a volume fraction: build the fluid with "
                             f"interface=Thinc(), not {fluid.interface.name!r}")
        g = self.grid = fluid.grid
        self.fluid, self.edem = fluid, edem
        self.law = law
        self.particle_cfl = float(particle_cfl)
        self.S_net = 0.0
        self.close_clamped = bool(close_clamped)
        self._angles = np.array([getattr(b, "angle", 0.0) for b in bodies]) if bodies else np.zeros(1)
        self._sizes = None   # the particles' occupied rectangles of this step (_size)
        self._check_footprint()
        shp = g.shape_local
        self.A, self.M = (g.field(n, loc="c", kind="scalar") for n in ("solid_area", "solid_mass"))
        self.faces = tuple(Faces(*[g.field(f"{n}_{loc}", loc=loc, kind="scalar") for n in FACE_FIELDS.values()])
                           for loc in ("x", "y"))
        law.bind(self)
        self.solid_u = g.field("solid_u", loc="x", kind="scalar")
        self.solid_v = g.field("solid_v", loc="y", kind="scalar")
        # the solid's divergence (6): the next step's THINC sweeps use it before it is
        # recomputed, so it is state (a grid field, for the checkpoint)
        self._source_field = g.field("solid_divergence_source", loc="c", kind="scalar")
        self.source = self._source_field.a
        self.chi = (np.zeros(shp), np.zeros(shp))
        self._bonded = bool(g.max(int(np.any(edem.ps["bonded"][: edem.ps.n]))))
        # the divergence source (6): the bonded solid's own, and the exchange law's (the drag's slip)
        self._has_source = self._bonded or law.has_source
        self._closed_faces()
        # rigid bodies under the free slip move rigidly in the projection (cipedem.rigid)
        self.rigid = None
        if rigid_projection:
            if not isinstance(law, FreeSlip):
                raise ValueError(f"rigid_projection=True needs exchange='slip' (the rigid projection sets the free "
                                 f"slip's face coefficients), got the exchange {law.describe()!r}")
            self.rigid = RigidProjection(self)
            if not self.rigid.active:
                raise ValueError("rigid_projection=True: the scene has no rigid body (Body(rigid=True)) to project")
        # particle work arrays (rebuilt when the particle count changes)
        self._work_n = -1
        if "f_pressure" not in edem.ps.names:
            edem.add_particle_field("f_pressure", np.float64, (2,))
        self.F_total = np.zeros(2)
        self.settled = None   # (relaxation time, speed left) once settle() ran
        fluid.attach(self)

    # ------------------------------------------------------------ set-up
    #: the particles move through the liquid (cipedem.stage.SolidPhase)
    moves = True

    def start(self, fluid):
        """The last step of ``fluid.attach``: the grid's velocity in the solid = the particles',
        and the fluid force on the particles."""
        self._start_velocity()
        self._fluid_force(fluid)

    def refresh(self):
        """Nothing before the fluid's restore: :meth:`restore` rebuilds the deposit after it."""

    def _check_footprint(self):
        """An owned particle lies at most half the DEM skin outside its rank's block (the DEM
        migrates beyond that); its occupied rectangle (at most 1.1 d wide) reaches
        ceil((skin/2 + 0.55 d)/h) cells further, and a face kernel one node more: all of it
        must fall in the ghost layers, or the reverse halo would miss part of a deposit."""
        g, edem = self.grid, self.edem
        h = min(g.dx, g.dy)
        r_max = float(getattr(edem, "r_max", 0.0))
        cells = math.ceil((0.5 * edem.skin + 1.1 * r_max) / h) + 1
        if cells > g.G:
            raise ValueError(f"the coupling's deposit reaches {cells} cells beyond a rank's block (DEM skin "
                             f"{edem.skin:.4g} m, particle radius {r_max:.4g} m, cells {h:.4g} m), more than the "
                             f"grid's {g.G} ghost layers: use a smaller skin or more ghost layers")
        if 2.2 * r_max > h * (1 + 1e-9):
            raise ValueError(f"particles of diameter {2 * r_max:.4g} m are larger than the cells ({h:.4g} m): the "
                             f"coupling's area weighting needs d <= Δx (the paper fills a cell with 4-6 particles)")

    def _closed_faces(self):
        """Faces covered by clamped particles (a support) are walls for the pressure equation;
        the faces that carry no unknown (wall, inflow and high boundary nodes, closed faces)
        are inactive for the exchange."""
        g, ps, fl = self.grid, self.edem.ps, self.fluid
        n = ps.n
        clamped = (ps["fixed"][:n] == CLAMPED)
        area = self._area()
        A = g.field("clamped_area", loc="c", kind="scalar")
        scratch = np.zeros(g.shape_local)
        i_off, j_off = g.own[0][0] - g.G, g.own[1][0] - g.G
        coupling_kernels.deposit_centres(n, ps["x"][:n], self._size(), np.where(clamped, area, 0.0), np.zeros(n),
                                         g.x0, g.y0, g.dx, g.dy, g.nx, g.ny, i_off, j_off, A.a, scratch)
        g.accumulate(A, fold=False)
        g.halo(A)
        phi_clamp = np.minimum(A.a / (g.dx * g.dy), 1.0) if self.close_clamped else np.zeros(g.shape_local)
        self.wx, self.wy = np.ones(g.shape_local), np.ones(g.shape_local)
        pressure_kernels.closed_faces(phi_clamp, 0.5, self.wx, self.wy)
        self.n_closed = int(g.sum(float((self.wx[g.interior] == 0).sum() + (self.wy[g.interior] == 0).sum())))
        self.active, self.wall_faces = [], []
        for axis, (vel, w) in enumerate(((fl.u.f, self.wx), (fl.v.f, self.wy))):
            act = w.copy()
            G = g.G
            low, high = ("left", "right") if axis == 0 else ("bottom", "top")
            # the faces on a domain wall (the normal velocity held by the wall): the solid's
            # divergence beside them takes the solid's own velocity (solid_divergence)
            wall = np.zeros(g.shape_local, np.int8)
            for side, index in ((low, G), (high, G + (g.nxl if axis == 0 else g.nyl))):
                if g.touches(side) and vel.rules[side].kind in ("odd", "value"):
                    if axis == 0:
                        wall[:, index] = 1
                    else:
                        wall[index, :] = 1
            self.wall_faces.append(wall)
            if g.touches(low) and vel.rules[low].kind in ("odd", "value"):
                if axis == 0:
                    act[:, G] = 0.0
                else:
                    act[G, :] = 0.0
            if g.touches(high):   # the high boundary node is outside the DMDA's ownership
                if axis == 0:
                    act[:, G + g.nxl] = 0.0
                else:
                    act[G + g.nyl, :] = 0.0
            # outside the domain: never a face of the exchange
            if g.touches("left"):
                act[:, :G] = 0.0
            if g.touches("bottom"):
                act[:G, :] = 0.0
            if g.touches("right"):
                act[:, G + g.nxl + (1 if axis == 0 else 0):] = 0.0
            if g.touches("top"):
                act[G + g.nyl + (1 if axis == 1 else 0):, :] = 0.0
            self.active.append(act)

    def _area(self):
        """Occupied (lattice) area of each owned particle: m / ρ (the DEM's ``mass='cell'``)."""
        ps = self.edem.ps
        n = ps.n
        if "area" in ps:
            return ps["area"][:n]
        return ps["m"][:n] / ps["rho"][:n]

    def _size(self):
        """The occupied rectangle of each owned particle (n, 2): its lattice cell, told apart
        by the area per d² (√3/2 hexagonal: d × √3/2 d; 1 square: d × d; else a square).
        Computed once a step (:meth:`redefine` forgets it: the EDEM's sub-steps may have
        reordered, migrated or removed particles) and used by every transfer of the step."""
        ps = self.edem.ps
        n = ps.n
        if self._sizes is not None and len(self._sizes) == n:
            return self._sizes
        area, d = self._area(), 2.0 * ps["r"][:n]
        ratio = area / (d * d)
        hexagonal = np.abs(ratio - math.sqrt(3.0) / 2.0) < 1e-6
        body = np.minimum(ps["body"][:n], len(self._angles) - 1)
        turn = np.mod(self._angles[body], math.pi)
        upright = np.abs(turn - 0.5 * math.pi) < 1e-9
        aligned = (turn < 1e-9) | (np.abs(turn - math.pi) < 1e-9)
        size = np.empty((n, 2))
        size[:, 0] = np.where(hexagonal & aligned, d, np.where(hexagonal & upright, area / d, np.sqrt(area)))
        size[:, 1] = np.where(hexagonal & aligned, area / d, np.where(hexagonal & upright, d, np.sqrt(area)))
        self._sizes = size
        return size

    def _start_velocity(self):
        """The grid's velocity in the solid = the particles' (the same mixing as eq. 35)."""
        fl, g = self.fluid, self.grid
        for axis, vel, box in ((0, fl.u, fl.u_box), (1, fl.v, fl.v_box)):
            M, P = self.faces[axis].mass, self.faces[axis].momentum
            rho = fl.mixture.rho
            dV = g.dx * g.dy
            j0, j1, i0, i1 = box
            visc = np.zeros(g.shape_local)
            coupling_kernels.face_mixing(axis, vel.f.a, rho, M.a, P.a, dV, j0, j1, i0, i1, visc,
                                         vel.f.a.copy(), 0.0, 1.0, self.chi[axis])
        g.halo(fl.u.f, fl.v.f)
        for cf in (fl.u, fl.v):
            cf.init_gradients()
        g.halo(fl.u.fx, fl.u.fy, fl.v.fx, fl.v.fy)

    @property
    def closed_faces(self):
        """What the start-up pressure p^0 (``fluid.attach``) sees of the solid: the faces closed
        by clamped particles (:class:`~cipedem.fluid.obstacle.ClosedFaces`), no body, no
        divergence source.  p^0 is then the pressure of the fluid the bodies displace, in
        balance with gravity (the fluid's start-up solve on the mixture without the solid, the
        liquid fraction inside a body as the initial state left it), then the deposit again.

        Why not the mixture's own balance: that solve lets every body fall freely for the
        start-up step, so a body resting on the floor or against a wall has its weight carried
        by the pressure under it (the floor's reaction is not the grid's to see), and the
        pressure inside a body in contact is not restored by the water later (any pressure is
        a steady state of a body held still: (6) with u** = v - Δt f_p/m returns the previous
        p there).  Measured, a disk of ρ_s = 2000 resting on the floor under water: a fluid
        force of 1.50 of its buoyancy at the start, still 1.03 after 0.3 s.  The displaced
        fluid's pressure gives a body at rest its buoyancy exactly, and a body free to move
        takes its acceleration from the first step's projection whatever p^0 was (its
        velocity is the grid's after the exchange).  It runs on the scene's initial velocity
        field as given (a current passing through the bodies' cells), before the solid's cells
        take the particles' velocity (:meth:`_start_velocity`), which without the body would
        not be divergence-free.  The faces closed by clamped particles stay closed (a wall glued
        to the floor holds its water back from the start)."""
        return ClosedFaces(self.wx, self.wy)

    def settle(self, speed=1e-6, max_time=1.0, damping=None):
        """Bring the bodies to rest on their supports before the fluid acts.

        A bonded body is built unstressed, so under its own weight (less the buoyancy the
        start-up pressure gives it, the particles' ``f_fluid``) it sags and rings on its
        clamp, hinge or the floor: the 3.3a wall (E = 10³ Pa) dropped its top 0.56 mm and rang
        at about 30 Hz before the water reached it.  Here the EDEM alone relaxes that
        (dynamic relaxation: mass-proportional damping ``damping`` [1/s], by default
        1/(50 Δt_d), far above the bodies' first frequencies, so every mode creeps to its
        static state without overshoot) until no particle moves faster than ``speed`` [m/s]
        or ``max_time`` [s] of relaxation has passed; then the velocities are zeroed and the
        grid takes the settled bodies (deposit, solid velocity, fluid force; the start-up
        pressure is kept: a sag of a fraction of a cell does not change it).  The fluid's
        clock does not move.  For bodies that rest on something: a body meant to fall must
        not be settled.  Returns (relaxation time [s], the largest speed left [m/s])."""
        edem = self.edem
        ps = edem.ps
        gamma0 = edem.gamma
        edem.gamma = damping if damping is not None else 1.0 / (50.0 * edem.dt_d)
        chunk = max(1, int(math.ceil(0.002 / edem.dt_d)))
        elapsed, vmax = 0.0, math.inf
        try:
            while elapsed < max_time:
                edem.substeps(chunk)
                elapsed += chunk * edem.dt_d
                n = ps.n
                vmax = self.grid.max(float(np.abs(ps["v"][:n]).max()) if n else 0.0)
                if vmax < speed:
                    break
        finally:
            edem.gamma = gamma0
        edem.stop_motion()
        self.fluid.attach(self, initial_pressure=False)   # the start-up pressure stays: the bodies barely moved
        self.settled = (elapsed, vmax)
        return self.settled

    # ---------------------------------------------------- per-step particle data
    def _particles(self):
        ps = self.edem.ps
        n = ps.n
        if n != self._work_n:
            self._vel_wo = np.zeros((n, 2))
            self._gather = np.zeros((n, 2))
            self._gather_p = np.zeros((n, 2))
            self._gather_v = np.zeros((n, 2))
            self._work_n = n
        # every particle deposits its mass and velocity (a clamped one its zero velocity: the
        # solid's share of a face it covers is held still); only free ones take the exchange
        return ps, n

    # ------------------------------------------------ (33) solid -> grid
    def redefine(self, fluid, dt):
        """φ_s, ρ_s and the face masses and momenta from the particles; the divergence source is
        cleared (:meth:`correct_momentum` computes this step's)."""
        g = self.grid
        self._sizes = None
        ps, n = self._particles()
        i_off, j_off = g.own[0][0] - g.G, g.own[1][0] - g.G
        x = ps["x"][:n]
        area, mass = self._area(), ps["m"][:n]
        for f in (self.A, self.M):
            f.a[...] = 0.0
        coupling_kernels.deposit_centres(n, x, self._size(), area, mass, g.x0, g.y0, g.dx, g.dy, g.nx, g.ny,
                                         i_off, j_off, self.A.a, self.M.a)
        g.accumulate(self.A, self.M, fold=False)
        g.halo(self.A, self.M)
        mix = fluid.mixture
        coupling_kernels.solid_density(self.A.a, self.M.a, g.dx * g.dy, mix.solid.rho, fluid.phi_s.a, mix.rho_s)
        self.source[...] = 0.0
        mix.K_s[...] = mix.rho_s * mix.solid.c ** 2
        fluid.update_weight()
        if dt > 0:   # after an advection: C from the transported liquid volume on the new fluid part
            fluid.interface.rescale(fluid.phi_s.a)
        # the particles' velocity without the previous step's pressure, which (6) applies in full
        # (both options: the projection gives the particles the new pressure's acceleration)
        self._vel_wo[...] = ps["v"][:n]
        if dt > 0:
            self._vel_wo -= dt * ps["f_pressure"][:n] / mass[:, None]
        self._deposit_faces()

    def _deposit_faces(self):
        g = self.grid
        ps, n = self._particles()
        i_off, j_off = g.own[0][0] - g.G, g.own[1][0] - g.G
        x, v, mass = ps["x"][:n], ps["v"][:n], ps["m"][:n]
        for axis in (0, 1):
            fa = self.faces[axis]
            Mf, Pf, Qf = fa.mass, fa.momentum, fa.momentum_wo
            for f in (Mf, Pf, Qf):
                f.a[...] = 0.0
            coupling_kernels.deposit_faces(axis, n, x, self._size(), mass, v, self._vel_wo, g.x0, g.y0, g.dx, g.dy,
                                           g.nx, g.ny, i_off, j_off, self.active[axis], Mf.a, Pf.a, Qf.a)
            g.accumulate(Mf, Pf, Qf, fold=False)
            g.halo(Mf, Pf, Qf)
            self.law.deposit(self, axis, n, x, self._size(), ps["r"][:n], i_off, j_off)
        if self.rigid is not None:
            self.rigid.deposit()

    # ------------------------------------------------ (34)-(35) the solid's share of u**
    def correct_momentum(self, fluid, dt):
        """(34)-(35) on the owned faces: the direct forcing (the solid's share χ of u** takes the
        particles' velocity) or the finite drag (the slip between the fluid part and the particles
        relaxed exactly over Δt, the slip left kept for :meth:`exchange`); then the closed faces
        and the solid's divergence source."""
        g = self.grid
        dV = g.dx * g.dy
        gx, gy = fluid.gravity
        if self.rigid is not None:
            self.rigid.keep_fluid_velocity(fluid)
        for axis, vel, box, gravity in ((0, fluid.u, fluid.u_box, gx), (1, fluid.v, fluid.v_box, gy)):
            fa = self.faces[axis]
            self.law.relax(axis, vel, fluid, fa.mass, fa.momentum_wo, dV, box, fa.viscous_acc, gravity, dt,
                           self.chi[axis])
        if self.rigid is not None:
            self.rigid.relax(fluid, self.law, dt)
        force_kernels.hold_solid(fluid.u.f.a, fluid.v.f.a, self.wx, self.wy, fluid.u_box, fluid.v_box)
        G = g.G
        if self._bonded:
            # the solid's strain rate from the particles' own velocity, not from the velocity
            # without the previous pressure (ū'_d): the pressure's acceleration differs from
            # particle to particle (a body's buoyancy acts on its edge rows), so ∇·ū'_d is not
            # a deformation; taken as the source it gave a rigid body a divergent velocity
            # increment that its springs then dissipated (the free heave's decrement +70 % of
            # linear theory at B/T = 4, CFL 0.5, 20 cells; +37 % with the particles' velocity)
            fx, fy = self.faces
            coupling_kernels.solid_divergence(fluid.u.f.a, fluid.v.f.a, fx.mass.a, fx.momentum.a,
                                              fy.mass.a, fy.momentum.a, self.wall_faces[0],
                                              self.wall_faces[1], fluid.phi_s.a, g.dx, g.dy,
                                              G, G + g.nyl, G, G + g.nxl, self.source)
            if self.rigid is not None:
                self.rigid.clear_source(self.source)
        elif self._has_source:
            self.source[...] = 0.0
        self.law.add_source(self, fluid)
        if self._has_source:
            self._net_source(fluid)

    def _net_source(self, fluid):
        """The source's net volume rate S_net = Σ S ΔV (m²/s, a diagnostic).  The deposited
        solid area Σ φ_s ΔV is the particles' fixed lattice area, so a net source is the edge
        cells' error (where a face carries no solid the kernel takes the fluid's u**):
        measured in scene 3.2, -1.4e-4 to +2e-4 m²/s (the liquid is 6e-4 m²).  Removing it
        (its φ_s-weighted mean subtracted, tried) changed neither the drift nor
        the surface, so it is only reported."""
        g, G = self.grid, self.grid.G
        S = self.source[G:G + g.nyl, G:G + g.nxl]
        self.S_net = g.sum(float(S.sum())) * g.dx * g.dy

    @property
    def face_weights(self):
        return self.wx, self.wy

    @property
    def face_coefficients(self):
        return self.law.face_coefficients

    @property
    def low_rank(self):
        """U of the rigid projection's (A_l + U Uᵀ) p = b (cipedem.rigid), None without rigid bodies."""
        return None if self.rigid is None else self.rigid.low_rank

    @property
    def divergence_source(self):
        return self.source if self._has_source else None

    # ------------------------------------------------ (36) grid -> particles
    def exchange(self, fluid, dt):
        """(36) Each free particle takes the grid's change of the solid's velocity (direct
        forcing), less the slip the finite drag left (``"drag"``), with the deposit's weights
        (a rigid body the linear and angular momentum of its particles' changes,
        :meth:`DEMSolver.add_velocity`); and the fluid force for the next step's sub-steps."""
        self.law.project(self, fluid)
        self._face_quantity(fluid, "increment", self.law.increment)
        self._pressure_acceleration(fluid)
        g = self.grid
        g.halo(*(fa.viscous_acc for fa in self.faces))
        # the three face fields at the particles in one pass (one set of weights per particle
        # and axis): the increment (36), and the pressure and viscous accelerations of the
        # fluid force for the next step's sub-steps
        ps, n = self._particles()
        increment, a_p, a_v = self._gather, self._gather_p, self._gather_v
        i_off, j_off = g.own[0][0] - g.G, g.own[1][0] - g.G
        for axis in (0, 1):
            fa = self.faces[axis]
            coupling_kernels.gather_faces3(axis, n, ps["x"][:n], self._size(), g.x0, g.y0, g.dx, g.dy, g.nx, g.ny,
                                           i_off, j_off, self.active[axis], fa.increment.a, fa.pressure_acc.a,
                                           fa.viscous_acc.a, increment, a_p, a_v)
        if self.rigid is not None:
            self.rigid.exchange(increment, a_p)
        self.edem.add_velocity(increment)
        if self.rigid is not None:
            self.rigid.set_velocity()
        self._set_fluid_force(a_p, a_v)

    def _face_quantity(self, fluid, name, fill):
        """The face field ``name`` (a :class:`Faces` attribute) on both axes from
        ``fill(axis, vel, M, P, box, out)``, then its halo."""
        g = self.grid
        for axis, vel, box in ((0, fluid.u, fluid.u_box), (1, fluid.v, fluid.v_box)):
            fa = self.faces[axis]
            out = getattr(fa, name)
            out.a[...] = 0.0
            fill(axis, vel, fa.mass, fa.momentum, box, out.a)
        g.halo(*(getattr(fa, name) for fa in self.faces))

    def _interpolate(self, name):
        """The face field ``name`` (a :class:`Faces` attribute) at the particles, with the
        deposit's weights."""
        g = self.grid
        ps, n = self._particles()
        i_off, j_off = g.own[0][0] - g.G, g.own[1][0] - g.G
        for axis in (0, 1):
            coupling_kernels.gather_faces(axis, n, ps["x"][:n], self._size(), g.x0, g.y0, g.dx, g.dy, g.nx, g.ny,
                                          i_off, j_off, self.active[axis], getattr(self.faces[axis], name).a,
                                          self._gather)
        return self._gather

    def _fluid_force(self, fluid):
        """f_pressure = m a_p and f_fluid = m a_p at the start (no viscous stress yet), for the
        first step's EDEM sub-steps (eq. 36); a step's exchange gathers them with the increment
        (:meth:`exchange`)."""
        self._pressure_acceleration(fluid)
        a_p = self._interpolate("pressure_acc")
        self._set_fluid_force(a_p, np.zeros_like(a_p))

    def _pressure_acceleration(self, fluid):
        """The face field ``pressure_acc``: the exchange law's pressure acceleration of the
        solid, halo'd."""
        spacing = (self.grid.dx, self.grid.dy)

        def pressure_acc(axis, vel, M, P, box, out):
            self.law.pressure_acceleration(axis, fluid, spacing[axis], box, out)

        self._face_quantity(fluid, "pressure_acc", pressure_acc)

    def _set_fluid_force(self, a_p, a_v):
        """f_pressure = m a_p and f_fluid = m (a_p + a_v) at the owned particles; the total is
        a diagnostic."""
        ps, n = self._particles()
        mass = ps["m"][:n]
        ps["f_pressure"][:n] = mass[:, None] * a_p
        ps["f_fluid"][:n] = mass[:, None] * (a_p + a_v)
        self.F_total = self.grid.sum(ps["f_fluid"][:n].sum(axis=0))

    # ------------------------------------------------------------ stage protocol
    def state(self):
        """The lagged divergence source; everything else derives from the particles and the
        fluid's fields (rebuilt by :meth:`restore`)."""
        return State(fields={"solid_divergence_source": self._source_field})

    def restore(self, scalars):
        """After the fluid and the EDEM were restored: the deposit of the checkpoint's
        particles (φ_s as checkpointed, the per-cell solid density and the face masses), the
        mixture on it, and the checkpoint's divergence source back (the deposit resets it)."""
        source = self.source.copy()
        self.redefine(self.fluid, 0.0)
        self.source[...] = source
        self.fluid.update_mixture()

    def dt_limit(self, clock=None):
        """A particle moves at most ``particle_cfl`` cells per fluid step (eq. 40's CFL): a
        function of the particles' velocities alone (the clock is not read)."""
        ps = self.edem.ps
        n = ps.n
        vmax = float(np.abs(ps["v"][:n]).max()) if n else 0.0
        # a NaN would be dropped by MPI's max where it meets a number: send it as +inf
        vmax = self.grid.max(vmax if math.isfinite(vmax) else math.inf)
        if not math.isfinite(vmax):
            self.edem.check()   # names the particle, its place and |v| (SimulationStopped)
            raise SimulationStopped("NaN/Inf in the particle velocities")
        return math.inf if vmax == 0 else self.particle_cfl * min(self.grid.dx, self.grid.dy) / vmax

    def output(self):
        g = self.grid
        for f, axis in ((self.solid_u, 0), (self.solid_v, 1)):
            M, P = self.faces[axis].mass.a, self.faces[axis].momentum.a
            f.a[...] = np.where(M > 0, P / np.where(M > 0, M, 1.0), 0.0)
        g.halo(self.solid_u, self.solid_v)
        return Record(fields={"solid_u": self.solid_u, "solid_v": self.solid_v})

    def diagnostics(self):
        # S_net: the solid's net volume source (m²/s)
        return {"F_fluid_x": float(self.F_total[0]), "F_fluid_y": float(self.F_total[1]),
                "N_d": int(getattr(self.edem, "last_n_d", 0)), "S_net": float(self.S_net)}

    def describe(self):
        return (f"CIP-EDEM coupling: exchange {self.law.describe()}; {self.n_closed} faces closed by clamped particles; "
                f"dilatation source {'on' if self._bonded else 'off (no bonded body)'}; "
                f"particle CFL {self.particle_cfl}"
                + (f"; bodies settled on their supports ({self.settled[0]:.3g} s of relaxation, "
                   f"largest speed left {self.settled[1]:.2g} m/s)" if self.settled else ""))
