"""Tracers in LeVeque's reversing swirl (period T = 1, 32² grid, 200 tracers on a circle),
run by the driver as a passive stage: second-order midpoint rule, the return to the start
at t = T, and the same answer, bit for bit, on 1, 2 and 3 ranks while the tracers migrate
across rank boundaries.  Measured: at t = T/2 the error against a 16 times smaller step is
3.87e-4, 9.80e-5, 2.35e-5 for Δt = 0.02, 0.01, 0.005 (fitted order 2.02); at t = T with
Δt = 0.005 the farthest tracer is 9.24e-7 from its start."""
import numpy as np
import pytest

from cipedem.testing import run_mpi


def swirl_tracers(cells=32, T=1.0, n=200, with_particles=True):
    """Grid and tracers on a circle of radius 0.15 about (0.5, 0.75) in LeVeque's swirl."""
    from cipedem.flows import leveque_swirl
    from cipedem.parallel import boundary as bc
    from cipedem.parallel.grid import Grid
    from cipedem.parallel.particles import ParticleSet
    from cipedem.tracers import Tracers
    grid = Grid(n=(cells, cells), extent=((0.0, 1.0), (0.0, 1.0)), sides={s: bc.FreeSlip() for s in bc.SIDES})
    u, v = grid.field("u", "x", "u"), grid.field("v", "y", "v")
    ps = ParticleSet(grid.comm, fields={"x0": (np.float64, (2,))})
    if grid.comm.rank == 0 and with_particles:
        th = np.linspace(0, 2 * np.pi, n, endpoint=False)
        P = np.column_stack((0.5 + 0.15 * np.cos(th), 0.75 + 0.15 * np.sin(th)))
        ps.append(gid=np.arange(len(P))[::-1], x=P, x0=P)
    return grid, Tracers(grid, u, v, ps, leveque_swirl(grid, u, v, T), cfl=1.0)


def swirl(cells=32, dt=0.02, T=1.0, end=None):
    from cipedem.simulation import Output, Simulation
    grid, tr = swirl_tracers(cells, T)
    ps = tr.ps
    sim = Simulation(grid, passive=[tr], end_time=end or T, dt=dt, output=Output(progress=False))
    sim.run()
    g = tr.layer.gather(ps, ["x", "x0"])
    return {"x": g["x"], "x0": g["x0"], "gid": g["gid"], "steps": sim.step_count}


def test_midpoint_rule_is_second_order_in_dt():
    """At the time of largest stretching (t = T/2) against a run with a 16 times smaller step."""
    ref = swirl(dt=0.02 / 16, end=0.5)["x"]
    dts = (0.02, 0.01, 0.005)
    errs = [np.max(np.linalg.norm(swirl(dt=dt, end=0.5)["x"] - ref, axis=1)) for dt in dts]
    order = np.polyfit(np.log(dts), np.log(errs), 1)[0]
    print(f"errors {errs}, fitted order {order:.3f}")
    assert 1.97 < order < 2.07, f"fitted order {order:.3f} (errors {errs}; measured 2.02)"
    assert errs[-1] < 2.5e-5, f"error at dt = 0.005: {errs[-1]:.3e} (measured 2.35e-5)"


def test_tracers_come_home_at_the_reversal_time():
    """The flow reverses, so every tracer returns; the midpoint rule's error is then tiny."""
    r = swirl(dt=0.005)
    far = np.max(np.linalg.norm(r["x"] - r["x0"], axis=1))
    print(f"farthest tracer from its start at t = T: {far:.3e} m")
    assert far < 1e-6, f"{far:.3e} m (measured 9.24e-7)"


@pytest.mark.mpi
def test_tracers_identical_on_1_2_3_ranks():
    r1 = run_mpi(1, "tests.parallel.test_tracers:swirl")
    for n in (2, 3):
        rn = run_mpi(n, "tests.parallel.test_tracers:swirl")
        assert len(rn["gid"]) == len(r1["gid"]) == 200
        np.testing.assert_array_equal(rn["gid"], r1["gid"])
        assert np.array_equal(rn["x"].view(np.uint8), r1["x"].view(np.uint8)), f"{n} ranks differ from 1"
