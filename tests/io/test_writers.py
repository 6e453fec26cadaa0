"""The driver's clock, the writers' schedules and the step's hook points.

A stage's proposal of Δt is a function of its state and the clock: asked twice it answers the
same and changes nothing.  A schedule is due on its times (computed from k, to round-off),
every N steps, after a wall-clock interval, and says whether it writes at the end.  The hook
points run in the order of the step, each with the step's Δt.
"""
import numpy as np
import pytest

from cipedem.clock import Clock, landing
from cipedem.io.writers import Schedule


def test_clock_ticks_and_keeps_the_proposals_of_the_last_step():
    clock = Clock(t=1.0)
    clock.propose("fluid", 0.2)
    assert clock.proposal("fluid") is None          # a proposal for the coming step is not the last one's
    clock.propose("fluid", 0.1)                     # asked again before the step: the newer counts
    clock.tick(0.05)
    assert (clock.t, clock.step, clock.last_dt, clock.proposal("fluid")) == (1.05, 1, 0.05, 0.1)
    again = Clock()
    again.restore(clock.t, clock.step, clock.scalars())
    assert (again.t, again.step, again.last_dt, again.proposals) == (clock.t, clock.step, clock.last_dt, clock.proposals)


def test_the_fluid_proposal_is_a_function_of_its_state_and_the_clock():
    from cipedem.fluid import FluidSolver
    from cipedem.geometry import Below
    from cipedem.parallel.grid import Grid
    grid = Grid(n=(16, 16), extent=((0, 1), (0, 1)))
    fluid = FluidSolver(grid)
    X, Y = grid.cell_centres()
    fluid.set_state(Below(0.5).signed_distance(X, Y))
    clock = Clock()
    first = fluid.dt_limit(clock)
    assert fluid.dt_limit(clock) == first           # nothing kept between the calls
    clock.propose(fluid.name, first)
    clock.tick(first)
    assert fluid.dt_limit(clock) <= 1.2 * first     # the growth cap on its own last proposal
    assert fluid.dt_limit(Clock()) == first         # a fresh clock: the start again


def test_schedules_by_time_steps_wall_clock_and_end():
    clock = Clock()
    every = Schedule(0.05, at_end=True)
    every.begin(0.0, 0.0)
    hits = []
    for _ in range(30):
        clock.tick(0.01)
        if every.due(clock):
            hits.append(clock.t)
            every.done(clock)
    assert np.allclose(hits, [0.05, 0.1, 0.15, 0.2, 0.25, 0.3], rtol=0, atol=1e-12) and every.at_end
    assert every.next() == 0.35 or abs(every.next() - 0.35) < 1e-15
    steps = Schedule(steps=3)
    assert [steps.due(Clock(step=k)) for k in range(1, 7)] == [False, False, True, False, False, True]
    wall = Schedule(wall=2.0)
    assert wall.due(clock, now=10.0)
    wall.done(clock, now=10.0)
    assert not wall.due(clock, now=11.0) and wall.due(clock, now=12.5)
    assert not Schedule().due(clock, now=1e9) and Schedule().next() == np.inf


@pytest.mark.parametrize("t, dt, target, expect", [
    (0.0, 0.3, 1.0, (0.3, False)),     # far from the target: the limit
    (0.0, 0.6, 1.0, (0.5, True)),      # would leave a sliver: two even steps
    (0.0, 1.2, 1.0, (1.0, True)),      # would pass it: lands on it
])
def test_a_step_lands_on_the_next_time(t, dt, target, expect):
    assert landing(t, dt, target, end_time=2.0) == expect


def test_hook_points_run_in_the_order_of_the_step():
    from cipedem.fluid import FluidSolver
    from cipedem.geometry import Below
    from cipedem.hooks import POINTS
    from cipedem.parallel.grid import Grid
    from cipedem.simulation import Output, Simulation
    grid = Grid(n=(16, 16), extent=((0, 1), (0, 1)))
    fluid = FluidSolver(grid)
    X, Y = grid.cell_centres()
    fluid.set_state(Below(0.5).signed_distance(X, Y))
    sim = Simulation(grid, fluid=fluid, end_time=1.0, max_steps=2, output=Output(progress=False))
    seen = []
    for point in ("before_step", "after_advect", "before_correct_momentum", "after_exchange", "after_step"):
        sim.hooks.add(point, lambda s, dt, point=point: seen.append((point, s.step_count, dt)))
    with pytest.raises(ValueError, match="no hook point"):
        sim.hooks.add("after_everything", print)
    sim.run()
    assert [p for p, _, _ in seen] == ["before_step", "after_advect", "before_correct_momentum", "after_exchange",
                                       "after_step"] * 2
    assert [k for _, k, _ in seen] == [0] * 5 + [1] * 5          # the clock ticks after the step
    assert len({dt for _, k, dt in seen if k == 0}) == 1 and "after_exchange" in POINTS
