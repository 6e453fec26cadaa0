"""Rank agreement of the dam break across x (docs/validation.md, rank counts), and the driver's step.

``cases/dam_break.py --cells 40 --max-steps 50 --proc-sizes 2 1`` (two ranks side by side, so
the open top's boundary-face row, an unknown of its own, crosses the rank boundary) against
one rank, with ``-pressure_ksp_rtol 1e-12``: the last record's u, v, p and the interface
field agree to 5e-11 relative (measured in the table; the 1 x 2 cut is in
tests/cases/test_ranks.py).

    interface   u        v        p        liquid / levelset   t
    THINC       1.5e-12  2.4e-12  1.8e-12  1.2e-12             0
    level set   2.3e-12  2.3e-12  1.7e-12  3.4e-13             1.6e-14

The driver's step is Fig. 3's split steps and nothing else: 15 steps through
:class:`~cipedem.simulation.Simulation` and 15 steps of ``dt_limit, advect,
explicit_forces, pressure, finish`` by hand end bitwise equal.
"""
import numpy as np
import pytest

from tests.cases.helpers import field_differences, last_record, run_case
from tests.cases.registry import TIGHT

#: bound on the relative max differences 1 vs 2 ranks (measured at most 2.4e-12)
BOUND = 5e-11


@pytest.mark.mpi
@pytest.mark.parametrize("interface", ["thinc", pytest.param("levelset", marks=pytest.mark.slow)])
def test_dam_break_one_vs_two_ranks_across_x(interface, tmp_path):
    args = ("--cells", 40, "--max-steps", 50, "--interface", interface, *TIGHT)
    run_case(1, "dam_break", tmp_path / "1", *args)
    run_case(2, "dam_break", tmp_path / "2", *args, "--proc-sizes", 2, 1)
    one, two = last_record(tmp_path / "1", "dam_break"), last_record(tmp_path / "2", "dam_break")
    assert one["step"] == two["step"] == 50
    diffs = field_differences(one, two)
    dt = abs(one["time"] - two["time"]) / one["time"]
    print(f"{interface}, 2 x 1 ranks: t {dt:.1e}, " + ", ".join(f"{k} {v:.2e}" for k, v in sorted(diffs.items())))
    assert dt < BOUND
    for k, v in diffs.items():
        assert v < BOUND, f"{k} differs by {v:.3e}"


def _dam_break(n=24):
    from cipedem.fluid import FluidSolver, PressureSettings, TimeStep
    from cipedem.geometry import Rectangle
    from cipedem.parallel import boundary as bc
    from cipedem.parallel.grid import Grid
    a = 0.146
    g = Grid(n=(n, n), extent=((0, 4 * a), (0, 4 * a)), sides={"top": bc.Open()})
    fs = FluidSolver(g, time_step=TimeStep(cfl=0.5), pressure=PressureSettings(rtol=1e-6))
    X, Y = g.cell_centres()
    fs.set_state(Rectangle(-np.inf, -np.inf, a, 2 * a).signed_distance(X, Y))
    return g, fs


def test_driver_step_is_the_split_steps(tmp_path):
    from cipedem.simulation import Output, Simulation
    from cipedem.stage import NO_SOLID
    from cipedem.clock import Clock
    g1, own = _dam_break()
    t, clock = 0.0, Clock()
    for _ in range(15):
        dt = own.dt_limit(clock)
        clock.propose(own.name, dt)
        own.advect(dt)
        own.explicit_forces(dt)
        own.pressure(dt, NO_SOLID, clock)
        own.finish(dt)
        clock.tick(dt)
        t += dt
    g2, fs = _dam_break()
    sim = Simulation(g2, fluid=fs, end_time=1.0, max_steps=15, output=Output(progress=False)).run()
    print(f"t = {t!r} by hand, {sim.t!r} by the driver")
    assert sim.step_count == 15 and sim.t == t
    for a, b in ((own.u.f, fs.u.f), (own.v.f, fs.v.f), (own.p, fs.p), (own.interface.field, fs.interface.field)):
        assert np.array_equal(g1.gather(a), g2.gather(b)), a.name
