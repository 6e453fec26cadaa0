"""Small scenes whose output the io tests read back: run on any rank count by
:func:`cipedem.testing.run_mpi` (every rank calls them)."""
import numpy as np

#: three record times; 0.1 * 3 is not 0.3, so an XDMF that rounds its times would show
TIMES = (0.0, 0.1, 0.1 * 3)


def particle_run(path, n=61, added=0):
    """A grid with fields and ``n`` particles spread over the whole domain (so on 2 ranks both
    own some) with non-contiguous, shuffled gids; three records, the particles moving across
    the rank boundary between them (``added`` more particles appear before the last one).
    Returns the particle counts per rank at each record."""
    from cipedem.io import Writer
    from cipedem.parallel.grid import Grid
    from cipedem.parallel.particles import ParticleLayer, ParticleSet

    grid = Grid(n=(24, 16), extent=((0.0, 1.2), (0.0, 0.8)))
    comm = grid.comm
    X, Y = grid.cell_centres()
    u, v, p = grid.field("u", "x", "u"), grid.field("v", "y", "v"), grid.field("p", "c", "p")
    phi_s = grid.field("phi_s", "c", "scalar")
    ps = ParticleSet(comm, fields={"v": (np.float64, (2,)), "omega": np.float64, "theta": np.float64,
                                   "r": np.float64, "n_bonds": np.float64})
    layer = ParticleLayer.from_grid(grid)
    if comm.rank == 0:
        rng = np.random.default_rng(13)
        x = np.column_stack((rng.uniform(0.05, 1.15, n), rng.uniform(0.05, 0.75, n)))
        ps.append(gid=7 + 3 * rng.permutation(n), x=x, v=np.column_stack((np.full(n, 0.9), rng.normal(0, 0.1, n))),
                  omega=rng.normal(0, 1, n), theta=np.zeros(n), r=rng.uniform(0.005, 0.02, n),
                  n_bonds=rng.integers(0, 5, n).astype(float))
    layer.migrate(ps)
    counts = []
    with Writer(path, grid, vectors={"velocity": ("u", "v")}, name="particles",
                parameters={"n": n, "note": "io test"}) as w:
        for k, t in enumerate(TIMES):
            for m, f in enumerate((u, v, p, phi_s)):
                f.a[...] = np.sin(3 * X + m + t) * np.cos(2 * Y) + m
            grid.halo(u, v, p, phi_s)
            counts.append(comm.allgather(ps.n))
            w.write(10 * k, t, {"u": u, "v": v, "p": p, "phi_s": phi_s}, ps)
            x = ps["x"][: ps.n]
            x[:, 0] = np.mod(x[:, 0] + 0.35, 1.1) + 0.05    # across the middle, staying inside
            ps["theta"][: ps.n] += 0.1
            if added and k == 1 and comm.rank == 0:
                m = added
                ps.drop_ghosts()
                ps.append(gid=1000 + np.arange(m), x=np.column_stack((np.linspace(0.1, 1.1, m), np.full(m, 0.4))),
                          v=np.zeros((m, 2)), omega=np.zeros(m), theta=np.zeros(m), r=np.full(m, 0.01),
                          n_bonds=np.zeros(m))
            layer.migrate(ps)
    return {"counts": np.array(counts)}


#: the still-water tank: W x H, water to DEPTH under air, open to the atmosphere at the top
TANK_W, TANK_H, DEPTH, G = 0.5, 1.0, 0.6, 9.81
#: probe points (x, y) in the water, away from the surface, on and off cell centres
PROBES = ((0.2625, 0.0375), (0.1, 0.2), (0.37, 0.4555), (0.05, 0.5))
#: wave-gauge positions (x): a cell centre, a cell face, near each wall
GAUGES = (0.2625, 0.25, 0.01, 0.49)


def still_tank(out, n=20, t_end=0.5, interval=0.05, interface="thinc"):
    """Still water in an open tank run by the driver with a PointProbe and a SurfaceHeight
    sampled every ``interval`` s; returns the sensor tables and the last pressure field."""
    from cipedem.fluid import AIR, WATER, FluidSolver, LevelSet, Thinc
    from cipedem.parallel import boundary
    from cipedem.parallel.grid import Grid
    from cipedem.sensors import PointProbe, SurfaceHeight
    from cipedem.simulation import Output, Simulation

    grid = Grid(n=(n, 2 * n), extent=((0.0, TANK_W), (0.0, TANK_H)), sides={"top": boundary.Open()})
    fluid = FluidSolver(grid, liquid=WATER, gas=AIR, gravity=(0.0, -G),
                        interface=Thinc() if interface == "thinc" else LevelSet())
    X, Y = grid.cell_centres()
    fluid.set_state(DEPTH - Y)
    sensors = [PointProbe(fluid, PROBES, name="probes", interval=interval),
               SurfaceHeight(fluid, GAUGES, name="gauges", interval=interval)]
    sim = Simulation(grid, fluid=fluid, end_time=t_end, sensors=sensors,
                     output=Output(folder=out, name="tank", interval=0.25, progress=False),
                     parameters={"n": n, "interface": interface})
    sim.run()
    res = {f"probes_{k}": v for k, v in sim.sensor_table("probes").items()}
    res.update({f"gauges_{k}": v for k, v in sim.sensor_table("gauges").items()})
    res["p"] = grid.gather(fluid.p)
    res["rho_water"], res["rho_air"] = WATER.rho, AIR.rho
    return res
