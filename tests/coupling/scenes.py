"""Coupled scenes of the coupling tests, each chosen so that one way a coupling usually goes
wrong fails it (docs/architecture.md, Conventions), and launched by ``run_mpi`` for the rank comparisons.

Every scene function builds the grid, the fluid, the EDEM bodies and the coupling, runs the
driver, and returns the measured numbers (arrays, the same on every rank).  The coupled
scenes take the coupling's ``exchange`` and ``drag_coefficient`` (default: the direct forcing).
"""
import math

import numpy as np

from cipedem.coupling import Coupling as _Coupling
from cipedem.fluid import FluidSolver, Limits, TimeStep
from cipedem.fluid.phases import AIR, Phase
from cipedem.geometry import Below, Disk
from cipedem.parallel import boundary
from cipedem.parallel.grid import Grid
from cipedem.parallel.particles import ParticleLayer
from cipedem.sensors import BodyMotion, FluidForce, ParticleTrack, PointProbe
from cipedem.simulation import Output, Simulation
from cipedem.edem import Body, DEMSolver, Material

G = 9.81
LOG = 0
RHO_WATER = 1000.0


class Volume:
    """The liquid volume's relative drift and the volume lost to clipping, every step."""

    name, columns, interval = "volume", ("drift", "held", "V_liquid"), None

    def __init__(self, fluid):
        self.fluid = fluid

    def sample(self):
        d = self.fluid.last
        return (d.get("drift", 0.0), d.get("V_held", 0.0), d.get("V_liquid", self.fluid.V0 or 0.0))



def Coupling(fluid, edem, exchange="slip", rigid_projection=False, **kw):
    """:class:`cipedem.coupling.Coupling` with one more ``exchange`` name for the tests:
    ``"slip+rigid"``, the free slip with the rigid projection (``rigid_projection=True``,
    :mod:`cipedem.rigid`)."""
    if exchange == "slip+rigid":
        exchange, rigid_projection = "slip", True
    return _Coupling(fluid, edem, exchange=exchange, rigid_projection=rigid_projection, **kw)


def _tank(n, extent, sides=None, level=None, gravity=(0.0, -G), cfl=0.5, drift_limit=0.005, **fluid_options):
    (x0, x1), (y0, y1) = extent
    ny = int(round(n * (y1 - y0) / (x1 - x0)))
    grid = Grid(n=(n, ny), extent=extent, sides=sides or {})
    fluid = FluidSolver(grid, gravity=gravity, time_step=TimeStep(cfl=cfl), limits=Limits(drift_limit=drift_limit),
                        **fluid_options)
    X, Y = grid.cell_centres()
    fluid.set_state(Below(-1.0 if level is None else level).signed_distance(X, Y))
    return grid, fluid


def _mass(edem):
    """The particles' total mass (kg/m), summed over the ranks."""
    return edem.layer.sum(float(edem.ps["m"][: edem.ps.n].sum()))


def _edem(grid, bodies, walls=("left", "right", "bottom", "top"), gravity=(0.0, -G)):
    (x0, x1), (y0, y1) = (grid.x0, grid.x1), (grid.y0, grid.y1)
    return DEMSolver(ParticleLayer.from_grid(grid), ((x0, x1), (y0, y1)), bodies, walls=walls,
                     gravity=gravity, mass="cell")


def free_fall(n=40, end=0.15, exchange="direct", drag_coefficient=1.0, rigid=False):
    """A bonded 0.08 m square (ρ_s = 1000, E = 0.1 MPa) released in air in a 0.4 × 0.6 m box
    open at the top: it must fall at g (1 - ρ_air/ρ_s) less a small drag; a doubled solid
    inertia gives g/2.  ``exchange``, ``drag_coefficient``: the coupling's options; ``rigid``: a
    rigid body instead of the lattice."""
    grid, fluid = _tank(n, ((0.0, 0.4), (0.0, 0.6)), sides={"top": boundary.Open()})
    d = 0.5 * grid.dx
    mat = Material(E=1e5, nu=0.25, density=1000.0, beta=10.0, damping_ratio=0.1)
    body = Body.rectangle(0.16, 0.40, 0.24, 0.48, d, mat, rigid=rigid)
    edem = _edem(grid, [body], walls=("left", "right", "bottom"))
    coupling = Coupling(fluid, edem, exchange=exchange, drag_coefficient=drag_coefficient)
    sim = Simulation(grid, fluid=fluid, solid=edem, coupling=coupling, end_time=end,
                     sensors=[BodyMotion(edem)], output=Output(progress=False))
    sim.run()
    tab = sim.sensor_table("body")
    return {"t": tab["t"], "y": tab["y"], "v": tab["v"], "drift": np.array(fluid.last["drift"])}


def cantilever(coupled=True, n=60, end=0.45, V0=0.05, exchange="direct", drag_coefficient=1.0):
    """A bonded beam 0.1 × 0.01 m (E = 1 MPa, ρ_s = 1000, ν = 0.25) clamped at x = 0 in a
    0.15 × 0.1 m box of air open at the top, no gravity, set vibrating with the velocity
    V0 (x/L)²; returns the tip's vertical position.  Run ``coupled=False`` for the EDEM beam
    alone (the same particles)."""
    Lx, Ly = 0.15, 0.1
    grid = Grid(n=(n, int(round(n * Ly / Lx))), extent=((0.0, Lx), (0.0, Ly)), sides={"top": boundary.Open()})
    d = 0.5 * grid.dx
    mat = Material(E=1e6, nu=0.25, density=1000.0, beta=10.0, damping_ratio=0.05)
    L, H = 0.1, 0.01
    body = Body.rectangle(0.0, 0.045, L + 2.5 * d, 0.045 + H, d, mat)
    body.clamp(lambda x: x[:, 0] < 2.5 * d)
    free = body.fixed == 0
    body.v[free, 1] = V0 * ((body.x[free, 0] - 2.5 * d) / L) ** 2
    tip = np.sort(np.argsort(body.x[:, 0])[-4:])
    edem = _edem(grid, [body], walls=(), gravity=None)
    stages = dict(solid=edem)
    if coupled:
        fluid = FluidSolver(grid, gravity=(0.0, 0.0), time_step=TimeStep(cfl=0.5))
        X, Y = grid.cell_centres()
        fluid.set_state(Below(-1.0).signed_distance(X, Y))
        stages.update(fluid=fluid, coupling=Coupling(fluid, edem, exchange=exchange, drag_coefficient=drag_coefficient))
    sim = Simulation(grid, end_time=end, dt=None if coupled else 1e-3, output=Output(progress=False),
                     sensors=[ParticleTrack(edem, tip, name="tip")], **stages)
    sim.run()
    tab = sim.sensor_table("tip")
    return {"t": tab["t"], "y": tab["y"]}


def first_frequency(t, y):
    """Frequency [Hz] from the mean spacing of the up-crossings of y about its mean."""
    ym = y - y.mean()
    z = np.nonzero((ym[:-1] < 0) & (ym[1:] >= 0))[0]
    tz = t[z] - ym[z] * (t[z + 1] - t[z]) / (ym[z + 1] - ym[z])
    return 1.0 / np.diff(tz).mean(), len(tz)


def confined_added_mass(a, half_width):
    """C_a of a circle of radius a in a square box of half-width b, taken as the concentric
    circle of the box's area (R = 2b/√π): C_a = (R² + a²)/(R² - a²) (potential flow; Chen,
    Wambsganss & Jendrzejczyk, J. Appl. Mech. 43 (1976) 325; Brennen, NCEL CR 82.010 (1982))."""
    R = 2.0 * half_width / math.sqrt(math.pi)
    return (R * R + a * a) / (R * R - a * a)


def added_mass(n=160, rho_s=1250.0, end=0.01, L=0.4, a=0.025, exchange="direct", drag_coefficient=1.0,
               rigid=False):
    """A bonded disk of radius a (E = 1 MPa) released from rest at the centre of a closed
    L × L box full of water; returns its velocity history (the initial acceleration is
    g (ρ_s - ρ_l)/(ρ_s + C_a ρ_l)).  ``exchange``, ``drag_coefficient``: the coupling's options;
    ``rigid``: a rigid body instead of the lattice."""
    grid, fluid = _tank(n, ((0.0, L), (0.0, L)), level=10.0)
    d = 0.5 * grid.dx
    mat = Material(E=1e6, nu=0.25, density=rho_s, beta=10.0, damping_ratio=0.1)
    body = Body(Disk((0.5 * L, 0.5 * L), a).polygon(256), d, mat, rigid=rigid)
    edem = _edem(grid, [body])
    coupling = Coupling(fluid, edem, exchange=exchange, drag_coefficient=drag_coefficient)
    sim = Simulation(grid, fluid=fluid, solid=edem, coupling=coupling, end_time=end,
                     sensors=[BodyMotion(edem)], output=Output(progress=False))
    sim.run()
    tab = sim.sensor_table("body")
    return {"t": tab["t"], "v": tab["v"], "drift": np.array(fluid.last["drift"])}


def floating(rho_s=500.0, n=100, end=2.0, width=0.1, height=0.05, depth=0.15, offset=0.0, damping=0.0,
             drift_limit=0.005, submerged=False, tank=0.5, exchange="direct", drag_coefficient=1.0, rigid=False):
    """A bonded rectangle width × height (E = 0.1 MPa) placed ``offset`` (m) above its
    Archimedes draft ρ_s/ρ_l × height in the still water (depth 0.15 m) of a
    tank (``tank`` wide) open at the top (``damping``: the EDEM's background damping rate, 1/s, to settle
    faster; it leaves the equilibrium unchanged); returns the body's centroid and the water
    level far from it; ``rigid``: a rigid body instead of the lattice."""
    grid, fluid = _tank(n, ((0.0, tank), (0.0, 0.3 if tank >= 0.5 else 0.2)), sides={"top": boundary.Open()},
                        level=depth, drift_limit=drift_limit)
    d = 0.5 * grid.dx
    mat = Material(E=1e5, nu=0.25, density=rho_s, beta=10.0, damping_ratio=0.1)
    # the body displaces the liquid it is placed in (φ_l = (1 - φ_s) C): the level stays at depth
    y0 = depth - rho_s / RHO_WATER * height + offset if not submerged else 0.5 * (depth - height)
    body = Body.rectangle(0.5 * (tank - width), y0, 0.5 * (tank + width), y0 + height, d, mat, rigid=rigid)
    h_lattice = body.x[:, 1].max() - body.x[:, 1].min() + d * math.sqrt(3.0) / 2.0   # rows · √3/2 d
    # the water-plane width of the occupied area (particle squares of side √(√3/2) d)
    w_lattice = body.x[:, 0].max() - body.x[:, 0].min() + d * math.sqrt(math.sqrt(3.0) / 2.0)
    area = body.n * body.cell_area
    edem = _edem(grid, [body], walls=("left", "right", "bottom"))
    edem.gamma = float(damping)
    from cipedem.sensors import SurfaceHeight
    coupling = Coupling(fluid, edem, exchange=exchange, drag_coefficient=drag_coefficient)
    sim = Simulation(grid, fluid=fluid, solid=edem, coupling=coupling, end_time=end,
                     sensors=[BodyMotion(edem), SurfaceHeight(fluid, [0.1 * tank, 0.9 * tank], name="level"), Volume(fluid)],
                     output=Output(progress=False))
    sim.run()
    b, lev, vol = sim.sensor_table("body"), sim.sensor_table("level"), sim.sensor_table("volume")
    return {"t": b["t"], "y": b["y"], "v": b["v"], "level": 0.5 * (lev["eta_0"] + lev["eta_1"]),
            "drift_t": vol["drift"], "held": vol["held"], "V_liquid": vol["V_liquid"],
            "height": np.array(h_lattice), "width": np.array(w_lattice), "area": np.array(area),
            "drift": np.array(fluid.last["drift"])}


def wall(n=80, end=1.0, h=0.1, E=1e7, exchange="direct", drag_coefficient=1.0):
    """A bonded wall 0.02 m thick and 0.15 m high, its lowest 0.015 m clamped on the floor at
    x = 0.1 m of a 0.3 × 0.2 m tank open at the top, holding still water of depth h on its
    left with air on its right; returns the liquid volume right of the wall and the pressure
    at the cells either side of it over the water depth."""
    grid, fluid = _tank(n, ((0.0, 0.3), (0.0, 0.2)), sides={"top": boundary.Open()}, level=None)
    X, Y = grid.cell_centres()
    x_w, t_w = 0.1, 0.02
    fluid.set_state(np.minimum(h - Y, x_w - X))
    d = 0.5 * grid.dx
    mat = Material(E=E, nu=0.25, density=1000.0, beta=10.0, damping_ratio=0.2)
    body = Body.rectangle(x_w, 0.0, x_w + t_w, 0.15, d, mat)
    body.clamp(lambda x: x[:, 1] < 0.015)
    edem = _edem(grid, [body], walls=("left", "right", "bottom"))
    ys = grid.y0 + (np.arange(int(round(h / grid.dy))) + 0.5) * grid.dy
    probes = PointProbe(fluid, [(x_w - 1.5 * grid.dx, y) for y in ys] + [(x_w + t_w + 1.5 * grid.dx, y) for y in ys],
                        name="p")

    class LeeVolume:
        name, columns, interval = "lee", ("V_lee",), None

        def sample(self):
            G_ = grid.G
            right = grid.xc[G_:G_ + grid.nxl] > x_w + t_w + grid.dx
            phi_l = fluid.mixture.phi_l[G_:G_ + grid.nyl, G_:G_ + grid.nxl]
            return (grid.sum(float(phi_l[:, right].sum()) * grid.dx * grid.dy),)

    coupling = Coupling(fluid, edem, exchange=exchange, drag_coefficient=drag_coefficient)
    sim = Simulation(grid, fluid=fluid, solid=edem, coupling=coupling, end_time=end,
                     sensors=[LeeVolume(), probes, FluidForce(edem)], output=Output(progress=False, log_every=LOG))
    sim.run()
    lee, p = sim.sensor_table("lee"), sim.sensor_table("p")
    k = len(ys)
    p_left = np.array([p[f"p_{j}"] for j in range(k)])
    p_right = np.array([p[f"p_{k + j}"] for j in range(k)])
    return {"t": lee["t"], "V_lee": lee["V_lee"], "force": (p_left - p_right).sum(axis=0) * grid.dy,
            "F_particles": sim.sensor_table("force")["F_x"], "V_held": np.array(h * x_w),
            "drift": np.array(fluid.last["drift"])}


class Momentum:
    """x-momentum of the fluid part, of the particles, and the walls' x-force, every step.

    Fluid part: Σ over the owned u faces of (ρ_face ΔV - M_s) u, ρ_face the mean of the two
    cells' mixture density (as the pressure matrix has it) and M_s the face's deposited solid
    mass; particles: Σ m v_x.  Walls (free slip: pressure only): ∫ p dy on the left wall minus
    on the right, p of the cells next to them (∂p/∂x = 0 there)."""

    name, columns, interval = "momentum", ("P_fluid", "P_particles", "F_wall"), None

    def __init__(self, fluid, edem, coupling):
        self.fluid, self.edem, self.coupling = fluid, edem, coupling

    def sample(self):
        fl, g = self.fluid, self.fluid.grid
        j0, j1, i0, i1 = fl.u_box
        rho = fl.mixture.rho
        rho_face = 0.5 * (rho[j0:j1, i0 - 1:i1 - 1] + rho[j0:j1, i0:i1])
        M = self.coupling.faces[0].mass.a[j0:j1, i0:i1]
        p_fluid = float(((rho_face * g.dx * g.dy - M) * fl.u.f.a[j0:j1, i0:i1]).sum())
        ps = self.edem.ps
        p_part = float((ps["m"][: ps.n] * ps["v"][: ps.n, 0]).sum())
        G = g.G
        f_wall = 0.0
        if g.touches("left"):
            f_wall += float(fl.p.a[G:G + g.nyl, G].sum()) * g.dy
        if g.touches("right"):
            f_wall -= float(fl.p.a[G:G + g.nyl, G + g.nxl - 1].sum()) * g.dy
        return tuple(g.sum(np.array([p_fluid, p_part, f_wall])))


def _thrown_scene(n, end, speed, rho_s, exchange, drag_coefficient, rigid=False, output=Output(progress=False)):
    free = boundary.FreeSlip()
    grid, fluid = _tank(n, ((0.0, 0.3), (0.0, 0.15)), sides={s: free for s in ("left", "right", "bottom", "top")},
                        level=10.0, gravity=(0.0, 0.0))
    d = 0.5 * grid.dx
    mat = Material(E=1e6, nu=0.25, density=rho_s, beta=10.0, damping_ratio=0.1)
    body = Body(Disk((0.1, 0.075), 0.02).polygon(256), d, mat, velocity=(speed, 0.0), rigid=rigid)
    edem = _edem(grid, [body], gravity=(0.0, 0.0))
    coupling = Coupling(fluid, edem, exchange=exchange, drag_coefficient=drag_coefficient)
    sim = Simulation(grid, fluid=fluid, solid=edem, coupling=coupling, end_time=end,
                     sensors=[Momentum(fluid, edem, coupling)], output=output)
    return sim, fluid, edem, coupling


def thrown(n=60, end=0.1, speed=0.5, rho_s=1250.0, exchange="direct", drag_coefficient=1.0, rigid=False):
    """A bonded disk (radius 20 mm, E = 1 MPa) thrown at ``speed`` along x through a closed
    0.3 × 0.15 m box full of water with free-slip walls, no gravity; returns the momentum
    balance (:class:`Momentum`) every step.  ``exchange``, ``drag_coefficient``: the coupling's
    options; ``rigid``: a rigid disk instead of the lattice."""
    sim, fluid, edem, coupling = _thrown_scene(n, end, speed, rho_s, exchange, drag_coefficient, rigid)
    sim.run()
    tab = sim.sensor_table("momentum")
    return {k: tab[k] for k in ("t", "P_fluid", "P_particles", "F_wall")}


def thrown_exchange(n=60, end=0.05, speed=0.5, rho_s=1250.0, exchange="drag", drag_coefficient=1.0, rigid=False):
    """The thrown disk of :func:`thrown`, with the momentum balance of the coupling's exchange
    alone, every step: the total x-momentum (fluid part + particles, as :class:`Momentum`)
    entering :meth:`Coupling.correct_momentum` (the particles at their velocity without the
    previous pressure, the one the exchange starts from) and leaving :meth:`Coupling.exchange`,
    and the walls' impulse F Δt of the step's pressure in between (the projection's only
    external force: its interior pressure forces cancel face by face).  Also the body's
    velocity (the particles' mean) at the end of every step."""
    sim, fluid, edem, coupling = _thrown_scene(n, end, speed, rho_s, exchange, drag_coefficient, rigid)
    grid, ps = fluid.grid, edem.ps
    momentum = Momentum(fluid, edem, coupling)
    rec = {"before": [], "after": [], "impulse": [], "v": [], "t": []}

    def fluid_part():
        j0, j1, i0, i1 = fluid.u_box
        rho = fluid.mixture.rho
        rho_face = 0.5 * (rho[j0:j1, i0 - 1:i1 - 1] + rho[j0:j1, i0:i1])
        M = coupling.faces[0].mass.a[j0:j1, i0:i1]
        return float(((rho_face * grid.dx * grid.dy - M) * fluid.u.f.a[j0:j1, i0:i1]).sum())

    def before_correct_momentum(sim, dt):
        n = ps.n
        rec["before"].append(grid.sum(fluid_part() + float((ps["m"][:n] * coupling._vel_wo[:n, 0]).sum())))

    def after_exchange(sim, dt):
        P_fluid, P_particles, F_wall = momentum.sample()
        n = ps.n
        rec["after"].append(P_fluid + P_particles)
        rec["impulse"].append(F_wall * dt)
        rec["v"].append(grid.sum(float((ps["m"][:n] * ps["v"][:n, 0]).sum())) / grid.sum(float(ps["m"][:n].sum())))
        rec["t"].append(sim.t + dt)

    sim.hooks.add("before_correct_momentum", before_correct_momentum)
    sim.hooks.add("after_exchange", after_exchange)
    P0 = grid.sum(float((ps["m"][:ps.n] * ps["v"][:ps.n, 0]).sum()))
    sim.run()
    out = {k: np.array(v) for k, v in rec.items()}
    out["P0"] = np.array(P0)
    return out


def thrown_restart(n=60, end=0.1, checkpoint_interval=0.035, exchange="drag", drag_coefficient=1.0, rigid=False):
    """The thrown disk of :func:`thrown` run to ``end`` with a checkpoint mid-run, then again from
    that checkpoint in a fresh set-up; returns both ends' velocity, pressure and particle
    velocity and position (sorted by global id), and the checkpoint's step."""
    import tempfile

    import h5py
    ends = {}
    with tempfile.TemporaryDirectory() as tmp:
        for run in ("whole", "again"):
            sim, fluid, edem, coupling = _thrown_scene(n, end, 0.5, 1250.0, exchange, drag_coefficient, rigid,
                                                       output=Output(folder=f"{tmp}/{run}", name="thrown",
                                                                     checkpoint_interval=checkpoint_interval,
                                                                     progress=False))
            if run == "again":
                path = f"{tmp}/whole/thrown_checkpoint.h5"
                with h5py.File(path, "r") as f:
                    ends["checkpoint_step"] = np.array(int(f.attrs["step"]))
                sim.restart(path)
            sim.run()
            g = fluid.grid
            parts = edem.layer.gather(edem.ps, ("x", "v"))
            ends.update({f"{run}_u": g.gather(fluid.u.f), f"{run}_v": g.gather(fluid.v.f), f"{run}_p": g.gather(fluid.p),
                         f"{run}_px": parts["x"], f"{run}_pv": parts["v"], f"{run}_step": np.array(sim.step_count)})
            fluid.grid.comm.Barrier()
    return ends


def cylinder_near_wall_added_mass(R, gap, terms=200000):
    """C_a = a/(ρ π R²) of a circle of radius R whose lowest point is ``gap`` above a plane wall,
    moving normal to the wall, in otherwise unbounded potential flow: the method of images
    (the doublet's images in the plane and the circle, Milne-Thomson, Theoretical
    Hydrodynamics), C_a = 2 Σ_{n≥1} sinh²α / sinh²(nα) - 1, cosh α = (R + gap)/R, which tends
    to π²/3 - 1 = 2.29 at contact (the value Yamamoto, Nath & Slotta, J. Waterw. Harb. Coast.
    Ocean Div. ASCE 100 (1974) 345, give for a cylinder on a plane boundary).  Far from the wall it tends to
    1 + 2 (R / 2h)², h the centre's height; a panel solution of the same problem (constant
    sources on the circle and its mirror image, 800 panels) agrees to 0.3 % at gap = R and
    0.1 % at gap = R/10."""
    if gap <= 0.0:
        return math.pi ** 2 / 3.0 - 1.0
    alpha = math.acosh((R + gap) / R)
    # the terms fall as e^{-2nα}: past nα = 350 they are below 1e-300 (and sinh² overflows)
    n = np.arange(1, min(terms, int(350.0 / alpha)) + 1, dtype=float)
    return float(2.0 * np.sum((math.sinh(alpha) / np.sinh(n * alpha)) ** 2) - 1.0)


def _rectangle_in_box(n, L, y0, beam, height, rho_s, end, exchange, rigid):
    """A rectangle beam × height (E = 1 MPa) centred across a closed L × L box full of water,
    its bottom at ``y0``, released from rest: its velocity history, its mass as the particles
    have it, the cell."""
    grid, fluid = _tank(n, ((0.0, L), (0.0, L)), level=10.0)
    d = 0.5 * grid.dx
    mat = Material(E=1e6, nu=0.25, density=rho_s, beta=10.0, damping_ratio=0.1)
    body = Body.rectangle(0.5 * (L - beam), y0, 0.5 * (L + beam), y0 + height, d, mat, rigid=rigid)
    edem = _edem(grid, [body])
    coupling = Coupling(fluid, edem, exchange=exchange)
    sim = Simulation(grid, fluid=fluid, solid=edem, coupling=coupling, end_time=end,
                     sensors=[BodyMotion(edem)], output=Output(progress=False))
    sim.run()
    tab = sim.sensor_table("body")
    return {"t": tab["t"], "v": tab["v"], "mass": np.array(float(body.n * body.cell_area * rho_s)),
            "dx": np.array(grid.dx)}


def submerged_rectangle(n=160, rho_s=1250.0, end=0.012, L=0.4, beam=0.05, height=0.025, exchange="direct"):
    """A bonded rectangle beam × height (E = 1 MPa, ρ_s = 1250) released from rest at the centre
    of a closed L × L box full of water, its beam horizontal; returns its velocity history and
    the rectangle's mass as the particles have it.  ``exchange``: the coupling's."""
    return _rectangle_in_box(n, L, 0.5 * (L - height), beam, height, rho_s, end, exchange, rigid=False)


def block_near_floor(n=160, gap=0.0025, rho_s=800.0, end=0.012, L=0.4, beam=0.05, height=0.025, exchange="direct"):
    """A rigid rectangle beam × height (ρ_s = 800: it rises) released from rest ``gap`` (m)
    above the floor of a closed L × L box full of water, its beam on the floor; returns its
    velocity history and its mass as the particles have it.  ``exchange``: the coupling's."""
    return _rectangle_in_box(n, L, gap, beam, height, rho_s, end, exchange, rigid=True)


def disk_on_floor(n=160, rho_s=500.0, end=0.008, L=0.4, R=0.025, rigid=False, exchange="direct"):
    """A bonded disk of radius R (E = 1 MPa) resting on the floor of a closed L × L box full of
    water, its lowest particle touching the floor, released from rest (a light one rises, a
    heavy one stays); returns the body's centroid height and velocity, its lowest particle, the
    fluid force on it, and its area and mass as the particles have them (the deposit's);
    ``rigid``: a rigid disk instead of the lattice; ``exchange``: the coupling's."""
    grid, fluid = _tank(n, ((0.0, L), (0.0, L)), level=10.0, drift_limit=0.05)
    d = 0.5 * grid.dx
    mat = Material(E=1e6, nu=0.25, density=rho_s, beta=10.0, damping_ratio=0.1)
    body = Body(Disk((0.5 * L, R), R).polygon(256), d, mat, rigid=rigid)
    body.x[:, 1] += 0.5 * d - body.x[:, 1].min()     # the lowest particles touch the floor
    edem = _edem(grid, [body])
    coupling = Coupling(fluid, edem, exchange=exchange)
    sim = Simulation(grid, fluid=fluid, solid=edem, coupling=coupling, end_time=end,
                     sensors=[BodyMotion(edem), FluidForce(edem)], output=Output(progress=False))
    sim.run()
    b, f = sim.sensor_table("body"), sim.sensor_table("force")
    ps = edem.ps
    m = edem.layer.sum(float(ps["m"][: ps.n].sum()))
    area = edem.layer.sum(float((ps["m"][: ps.n] / ps["rho"][: ps.n]).sum()))
    return {"t": b["t"], "y": b["y"], "v": b["v"], "y_bottom": b["y_bottom"], "F_y": f["F_y"],
            "m": np.array(m), "area": np.array(area), "r": np.array(0.5 * d), "dx": np.array(grid.dx)}


class MovedLiquid:
    """The liquid volume the redefinition has moved to (> 0) or from (< 0) the free surface since
    the start (m², :meth:`cipedem.fluid.thinc.ThincInterface.rescale`), every step."""

    name, columns, interval = "moved", ("moved",), None

    def __init__(self, fluid):
        self.fluid = fluid

    def sample(self):
        return (self.fluid.interface.moved,)


def floating_rectangle(beam, draft, cells_per_beam, offset, width, depth, air, E, damping_ratio, lift, cfl, rigid,
                       fluid_options, rho_s, moves="xyθ"):
    """The tank, its fluid, the body and its EDEM of :func:`free_heave` (its arguments), before
    the coupling: (grid, fluid, body, edem)."""
    n = int(round(cells_per_beam * width / beam))
    grid, fluid = _tank(n, ((0.0, width), (0.0, depth + air)), sides={"top": boundary.Open()}, level=depth, cfl=cfl,
                        **(fluid_options or {}))
    mat = Material(E=E, nu=0.25, density=rho_s, beta=10.0, damping_ratio=damping_ratio)
    y0 = depth - draft - offset * draft
    body = Body.rectangle(0.5 * (width - beam), y0, 0.5 * (width + beam), y0 + 2.0 * draft, 0.5 * grid.dx, mat,
                          rigid=rigid, moves=moves)
    body.f_ext[:, 1] = lift / body.n + (rho_s - 500.0) * G * body.cell_area
    return grid, fluid, body, _edem(grid, [body], walls=("left", "right", "bottom"))


def free_heave(beam=0.05, draft=0.025, cells_per_beam=20, offset=0.2, end=1.2, width=1.0, depth=0.2,
               air=0.1, E=1e5, damping_ratio=0.1, exchange="direct", drag_coefficient=1.0, gauges=(), lift=0.0,
               cfl=0.5, profile_at=None, rigid=False, fluid_options=None, rho_s=500.0, moves="xyθ",
               rigid_projection=False):
    """A floating rectangle beam × 2 draft (ρ_s = 500, E = 0.1 MPa: its own modes far above the
    heave's) in still water of ``depth`` in a tank ``width`` wide open at the top, released
    ``offset`` × draft below its Archimedes position (the water level is undisturbed: the
    body displaces the liquid it is placed in), with a steady upward force ``lift`` (N/m)
    shared by its particles; returns its centroid's height and velocity, the water level at the
    walls and at the ``gauges`` (x from the tank's centre, m), the liquid moved from the free
    surface (:class:`MovedLiquid`) and, on one rank, the liquid height of every column at the
    end of the first step past ``profile_at`` (s; default the end) and that step's time
    (``x``, ``column``, ``t_profile``).  ``cfl``: the fluid's CFL number; ``rigid``: the body
    rigid (``Body(rigid=True)``) instead of a bonded lattice; ``fluid_options``: more keywords
    of the FluidSolver (``gas=``, ``interface=``, ``viscous=``: run/heave_study.py); ``rho_s``:
    the body's density, the weight above the floating one's (ρ_s = 500) carried by a steady
    lift on its particles, so that it floats at the same draft (run/heave_study.py); ``moves``:
    the rigid body's degrees of freedom (``"y"``: on vertical guides, heave only);
    ``rigid_projection``: the coupling's (:mod:`cipedem.rigid`: the rigid body's velocity an
    unknown of the pressure equation; False, the default: it moves by the mean of its
    particles' increments)."""
    grid, fluid, body, edem = floating_rectangle(beam, draft, cells_per_beam, offset, width, depth, air, E,
                                                 damping_ratio, lift, cfl, rigid, fluid_options, rho_s, moves)
    height = 2.0 * draft
    from cipedem.sensors import SurfaceHeight
    coupling = Coupling(fluid, edem, exchange=exchange, drag_coefficient=drag_coefficient,
                        rigid_projection=rigid_projection)
    sensors = [BodyMotion(edem), SurfaceHeight(fluid, [0.02 * width, 0.98 * width], name="level"), MovedLiquid(fluid)]
    if gauges:
        sensors.append(SurfaceHeight(fluid, [0.5 * width + g for g in gauges], name="gauges"))
    sim = Simulation(grid, fluid=fluid, solid=edem, coupling=coupling, end_time=end, sensors=sensors,
                     output=Output(progress=False))
    profile = {}

    def take_profile(sim, dt):   # after the step, before the clock moves on: the step ends at t + Δt
        t = sim.clock.t + dt
        if "column" not in profile and t >= (end if profile_at is None else profile_at) - 1e-12:
            profile["t_profile"] = np.array(t)
            profile["column"] = fluid.interface.L.interior.sum(axis=0) * grid.dy

    if grid.comm.size == 1:
        sim.hooks.add("after_step", take_profile)
    sim.run()
    b, lev = sim.sensor_table("body"), sim.sensor_table("level")
    out = {"t": b["t"], "y": b["y"], "v": b["v"], "level": 0.5 * (lev["eta_0"] + lev["eta_1"]),
           "y_rest": np.array(depth - draft + 0.5 * height), "dx": np.array(grid.dx),
           "moved": sim.sensor_table("moved")["moved"]}
    if grid.comm.size == 1:
        out["x"] = np.asarray(grid.xc[grid.G:grid.G + grid.nxl])
        out.update(profile)
    if gauges:
        gau = sim.sensor_table("gauges")
        for k, column in enumerate(sensors[-1].columns):
            out[f"eta_{k}"] = gau[column]
    return out


def settled_wall(n=48, end=0.03, settle=True, E=1e3):
    """The 3.3a wall alone: a bonded wall 6 × 8 mm (ρ_s = 1000, ν = 0.25, ζ = 0.3), its lowest
    row clamped on the floor of a dry 60 × 25 mm tank open at the top, built unstressed;
    ``settle``: :meth:`Coupling.settle` first.  Returns the top row's mean height against time
    (from the start of the run, after the settling) and the height it was built at."""
    grid, fluid = _tank(n, ((0.0, 0.06), (0.0, 0.025)), sides={"top": boundary.Open()}, level=-1.0)
    d = 0.5 * grid.dx
    mat = Material(E=E, nu=0.25, density=1000.0, beta=2.0, damping_ratio=0.3)
    wall = Body.rectangle(0.025, 0.0, 0.031, 0.008, d, mat, name="wall")
    wall.clamp(lambda x: x[:, 1] < 0.6 * d)
    built = wall.x[:, 1].max()
    top = np.nonzero(wall.x[:, 1] > built - 0.5 * d)[0]
    edem = _edem(grid, [wall], walls=("left", "right", "bottom"))
    coupling = Coupling(fluid, edem, bodies=[wall])
    relax = coupling.settle() if settle else (0.0, 0.0)
    sim = Simulation(grid, fluid=fluid, solid=edem, coupling=coupling, end_time=end,
                     sensors=[ParticleTrack(edem, top, name="tip")], output=Output(progress=False))
    sim.run()
    tab = sim.sensor_table("tip")
    return {"t": tab["t"], "y": tab["y"], "built": np.array(built), "relax": np.array(relax)}


def odd_grid_disk(nx=409, ny=245, steps=3):
    """A bonded disk (ρ_s = 1200, R = 25 mm) in still water 0.15 m deep under air, on a grid odd
    in both directions (a user's 409 × 245): returns the pressure multigrid's levels and the
    Krylov iterations of the last step's solve."""
    L = 0.4
    grid = Grid(n=(nx, ny), extent=((0.0, L), (0.0, L * ny / nx)), sides={"top": boundary.Open()})
    fluid = FluidSolver(grid, gravity=(0.0, -G), time_step=TimeStep(cfl=0.5))
    X, Y = grid.cell_centres()
    fluid.set_state(Below(0.15).signed_distance(X, Y))
    mat = Material(E=1e6, nu=0.25, density=1200.0, beta=10.0, damping_ratio=0.1)
    body = Body(Disk((0.2, 0.1), 0.025).polygon(128), 0.5 * grid.dx, mat)
    edem = _edem(grid, [body], walls=("left", "right", "bottom"))
    coupling = Coupling(fluid, edem)
    sim = Simulation(grid, fluid=fluid, solid=edem, coupling=coupling, end_time=1.0, max_steps=steps,
                     output=Output(progress=False))
    sim.run()
    return {"levels": np.array(fluid.pressure_solver.levels), "its": np.array(fluid.last["ksp_its"])}


#: Greenhow & Lin's (1983) water-entry cylinder: its diameter (m) and its speed when it
#: reaches the still water (m/s), the free fall's from its drop height.
ENTRY_D, ENTRY_V = 0.11, 2.955


def water_entry(cells_per_d=15, gas_rho=1.2, exchange="slip", rho_s=500.0, gap0=0.25, after=0.3, gas_c=AIR.c,
                fields_at_gap=None, **fluid_options):
    """A rigid cylinder of diameter ENTRY_D falling onto still water (3 D deep, 6 D wide, 1.5 D
    of gas above, open at the top), its lowest point started ``gap0`` D above the surface at
    the speed that brings it there at ENTRY_V in free fall; run until the free fall would have
    it ``after`` D deep.  ``gas_rho``: the gas phase's density (kg/m³; the air's 1.2, or
    lighter to take the air's cushion away), ``gas_c``: its sound speed (m/s), ``exchange``: the
    coupling's law; ``fields_at_gap``: instead, stop when the ballistic gap is that many cells
    and return the fields there too (``fields``: the cells from two below the water's surface
    row to four above it and from six left of the centre column to it: solid and liquid
    fractions, p, and u, v on each cell's left and bottom face); ``fluid_options``: more of
    FluidSolver's arguments (``interface``, ``viscous``).

    Returns the speed when the ballistic path reaches the surface (``v_contact``, m/s) and
    its loss against ENTRY_V, the fluid force then and its largest value before it (in units
    of the body's weight W), the ballistic path's gap (m, and in cells) from which on the force
    stays above 0.1 W and above 1 W until contact (``gap_F01``, ``gap_F1``: the brake's reach;
    the first step's start-up force, ``F_start/W``, is left out so), and the time series
    (``t``, ``v`` downwards, ``F/W``, ``ballistic_gap``)."""
    width, depth, gas_h = 6 * ENTRY_D, 3 * ENTRY_D, 1.5 * ENTRY_D
    n = int(round(cells_per_d * width / ENTRY_D))
    grid, fluid = _tank(n, ((0.0, width), (0.0, depth + gas_h)), sides={"top": boundary.Open()}, level=depth,
                        gas=Phase(gas_rho, AIR.mu, gas_c, "gas"), **fluid_options)
    R, gap = 0.5 * ENTRY_D, gap0 * ENTRY_D
    v0 = math.sqrt(ENTRY_V ** 2 - 2.0 * G * gap)            # free fall brings it to the surface at ENTRY_V
    t_contact = (ENTRY_V - v0) / G
    mat = Material(E=1e6, nu=0.25, density=rho_s, beta=10.0, damping_ratio=0.1)
    body = Body(Disk((0.5 * width, depth + gap + R), R).polygon(256), 0.5 * grid.dx, mat,
                velocity=(0.0, -v0), rigid=True)
    body.x[:, 1] += depth + gap - float((body.x[:, 1] - body.r).min())   # its lowest disk's edge at the gap
    edem = _edem(grid, [body], walls=("left", "right", "bottom"))
    coupling = Coupling(fluid, edem, exchange=exchange)
    end = t_contact + after * ENTRY_D / ENTRY_V
    if fields_at_gap is not None:             # the free fall's time to the gap of that many cells
        end = (-v0 + math.sqrt(v0 ** 2 + 2.0 * G * (gap - fields_at_gap * grid.dx))) / G
    sim = Simulation(grid, fluid=fluid, solid=edem, coupling=coupling, end_time=end,
                     sensors=[BodyMotion(edem), FluidForce(edem)], output=Output(progress=False))
    sim.run()
    fields = None                             # (run_mpi's results hold arrays only: no None)
    if fields_at_gap is not None:
        j_surface, i_centre = int(depth / grid.dy), n // 2
        rows, cols = slice(j_surface - 2, j_surface + 5), slice(i_centre - 6, i_centre + 1)
        fields = {name: grid.gather(f)[rows, cols] for name, f in
                  (("solid", fluid.phi_s), ("liquid", fluid.mixture.phi_l), ("p", fluid.p), ("u", fluid.u.f),
                   ("v", fluid.v.f))}
    b, f = sim.sensor_table("body"), sim.sensor_table("force")
    t, v, Fy = b["t"], -b["v"], f["F_y"]
    weight = G * _mass(edem)
    v_contact = float(np.interp(t_contact, t, v))
    h = gap - (v0 * t + 0.5 * G * t ** 2)                     # the ballistic path's gap

    def reach(level):
        """The gap from which on the force stays above ``level`` W until contact."""
        below = np.nonzero((Fy < level * weight) & (h > 0.0))[0]
        return float(h[below[-1] + 1]) if len(below) and below[-1] + 1 < len(h) else math.nan

    return {"v_contact": v_contact, "loss": 1.0 - v_contact / ENTRY_V, "weight": weight, "dx": grid.dx,
            "F_contact/W": float(np.interp(t_contact, t, Fy)) / weight,
            "Fmax_before/W": float(Fy[t <= t_contact].max()) / weight, "F_start/W": float(Fy[1]) / weight,
            "gap_F01": reach(0.1), "gap_F1": reach(1.0),
            "steps": len(t), "t": t, "v": v, "F/W": Fy / weight, "ballistic_gap": h,
            **({"fields": fields} if fields is not None else {})}


def block_entry(cells_per_b=20, rho_s=2120.0, b=0.02, depth=0.131, width=0.2, end=0.02, exchange="slip",
                rigid=True):
    """A square block b × b (ρ_s = 2120: the issue's heavy block) released from rest with its
    centre at the free surface of ``depth`` of water in a tank ``width`` wide (0.2 m: ten
    blocks), open at the top, ``cells_per_b`` cells across the block.  Returns its motion (``t``,
    ``y`` of the centroid, ``v``), the fluid force ``F_y``, its mass as the particles have it
    and the cell."""
    grid, fluid = _tank(int(round(cells_per_b * width / b)), ((0.0, width), (0.0, depth + 0.07)),
                        sides={"top": boundary.Open()}, level=depth)
    mat = Material(E=1e6, nu=0.25, density=rho_s, beta=10.0, damping_ratio=0.1)
    body = Body.rectangle(0.5 * (width - b), depth - 0.5 * b, 0.5 * (width + b), depth + 0.5 * b, 0.5 * grid.dx,
                          mat, rigid=rigid)
    edem = _edem(grid, [body], walls=("left", "right", "bottom"))
    coupling = Coupling(fluid, edem, exchange=exchange)
    sim = Simulation(grid, fluid=fluid, solid=edem, coupling=coupling, end_time=end,
                     sensors=[BodyMotion(edem), FluidForce(edem)], output=Output(progress=False))
    sim.run()
    tab, f = sim.sensor_table("body"), sim.sensor_table("force")
    return {"t": tab["t"], "y": tab["y"], "v": tab["v"], "F_y": f["F_y"],
            "mass": np.array(_mass(edem)), "dx": np.array(grid.dx)}
