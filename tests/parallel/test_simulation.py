"""The driver (:mod:`cipedem.simulation`): a run restarted from a checkpoint continues bit for
bit (also on another rank count), with its sensors' samples; records land exactly on their
times; a run that goes wrong stops with a clear message and keeps its output readable; bad
run parameters are refused before any work; a case script passes PETSc options through; the
log says which stages run."""
import h5py
import numpy as np
import pytest

from cipedem.stage import BaseStage, Record
from cipedem.testing import run_mpi


def swirl_restart(path, stage, T=1.0, dt=2.0 ** -6):
    """stage "first": run to T/2 and checkpoint; "second": restart from it and run to T;
    "whole": run to T.  dt is a power of two, so t lands on T/2 exactly and the
    uninterrupted run takes the same steps."""
    from cipedem.simulation import Output, Simulation
    from tests.parallel.test_tracers import swirl_tracers
    grid, tr = swirl_tracers(32, T, n=120, with_particles=stage != "second")
    ps = tr.ps
    sim = Simulation(grid, passive=[tr], end_time=0.5 * T if stage == "first" else T, dt=dt, output=Output(progress=False))
    if stage == "second":
        sim.restart(path)
    sim.run()
    if stage == "first":
        sim.write_checkpoint(path)
    g = tr.layer.gather(ps, ["x"])
    return {"x": g["x"], "gid": g["gid"], "t": sim.t, "steps": sim.step_count}


@pytest.mark.mpi
@pytest.mark.slow
def test_restart_continues_bit_for_bit(tmp_path):
    """120 tracers, 64 steps, checkpoint at step 32 on 2 ranks, restarted on 2 and on 1:
    the positions at T are bitwise those of the uninterrupted run on 1 rank (in process; the
    case script's restart on 1, 2 and 2 -> 1 ranks is in tests/cases/test_restart.py)."""
    path = str(tmp_path / "ck.h5")
    whole = run_mpi(1, "tests.parallel.test_simulation:swirl_restart", path=path, stage="whole")
    run_mpi(2, "tests.parallel.test_simulation:swirl_restart", path=path, stage="first")
    for n in (2, 1):
        r = run_mpi(n, "tests.parallel.test_simulation:swirl_restart", path=path, stage="second")
        assert int(r["steps"]) == int(whole["steps"]) == 64 and float(r["t"]) == float(whole["t"]) == 1.0
        np.testing.assert_array_equal(r["gid"], whole["gid"])
        assert np.array_equal(r["x"].view(np.uint8), whole["x"].view(np.uint8)), f"restart on {n} rank(s) differs"


class _Counter(BaseStage):
    """q doubles every step and turns NaN at step ``nan_at``; Δt limited to ``limit``."""

    name = "counter"

    def __init__(self, grid, nan_at=None, limit=np.inf):
        self.grid, self.f, self.k, self.nan_at, self.limit = grid, grid.field("q"), 0, nan_at, limit
        self.f.a[...] = 1.0

    def dt_limit(self, clock):
        return self.limit

    def advance(self, dt, clock):
        self.k += 1
        self.f.a *= 2.0
        if self.k == self.nan_at:
            self.f.a[...] = np.nan

    def check(self):
        from cipedem.errors import SimulationStopped
        if not np.isfinite(self.grid.max(float(np.max(self.f.interior)))):
            raise SimulationStopped("q is not finite")

    def output(self):
        return Record(fields={"q": self.f})

    def state(self):
        from cipedem.stage import State
        return State(fields={"q": self.f}, scalars={"k": self.k})

    def restore(self, scalars):
        self.k = int(scalars["k"])


class _Probe:
    """A sensor of the counter's q (every step) and of the step parity (every 0.25 s)."""

    def __init__(self, stage, name="q", interval=None):
        self.stage, self.name, self.interval, self.columns = stage, name, interval, ("q", "k")

    def sample(self):
        return (float(self.stage.f.interior[0, 0]), float(self.stage.k))


def test_a_run_that_goes_wrong_stops_and_keeps_its_output(tmp_path):
    from cipedem.errors import SimulationStopped
    from cipedem.parallel.grid import Grid
    from cipedem.simulation import Output, Simulation
    grid = Grid(n=(8, 8))
    sim = Simulation(grid, passive=[_Counter(grid, nan_at=6)], end_time=1.0, dt=0.1,
                     output=Output(folder=str(tmp_path), name="run", interval=0.2, progress=False))
    with pytest.raises(SimulationStopped, match="q is not finite"):
        sim.run()
    with h5py.File(tmp_path / "run.h5", "r") as f:  # closed cleanly and readable
        steps = sorted(f["steps"])
        qs = [f["steps"][s]["fields/q"][0, 0] for s in steps]
    assert [int(s) for s in steps] == [0, 2, 4, 6]
    assert qs[:3] == [1.0, 4.0, 16.0] and np.isnan(qs[3])


def test_records_and_samples_land_on_their_times(tmp_path):
    """Δt = 0.03 s against records every 0.1 s and samples every 0.25 s to t = 1: the steps
    that would pass a record or sample time are shortened onto it, or split into two even
    steps instead of leaving a sliver (measured: 40 steps, 23 shortened), and every record
    time is k · 0.1 computed, not accumulated (bitwise: 0.30000000000000004 = 3 · 0.1)."""
    from cipedem.parallel.grid import Grid
    from cipedem.simulation import Output, Simulation
    grid = Grid(n=(8, 8))
    stage = _Counter(grid, limit=0.03)
    sim = Simulation(grid, passive=[stage], end_time=1.0, sensors=[_Probe(stage, "slow", interval=0.25)],
                     output=Output(folder=str(tmp_path), name="run", interval=0.1, progress=False)).run()
    with h5py.File(tmp_path / "run.h5", "r") as f:
        times = [float(f["steps"][s].attrs["time"]) for s in sorted(f["steps"])]
    samples = sim.sensor_table("slow")["t"]
    print(f"{sim.step_count} steps, {sim.shortened} shortened; record times {times}; sample times {list(samples)}")
    assert times == [0.0] + [k * 0.1 for k in range(1, 11)]
    assert list(samples) == [0.0, 0.25, 0.5, 0.75, 1.0]
    assert sim.t == 1.0 and sim.step_count == 40 and sim.shortened == 23


def test_restart_keeps_the_sensors_samples(tmp_path):
    """A run checkpointed at step 5 and restarted ends with the uninterrupted run's samples
    (13 every step, 5 every 0.25 s), not those of its second half only, and none twice."""
    from cipedem.parallel.grid import Grid
    from cipedem.simulation import Output, Simulation

    def run(max_steps=None, restart=None):
        grid = Grid(n=(8, 8))
        stage = _Counter(grid)
        sim = Simulation(grid, passive=[stage], end_time=1.0, dt=0.1, max_steps=max_steps,
                         sensors=[_Probe(stage), _Probe(stage, "slow", interval=0.25)], output=Output(progress=False))
        if restart:
            sim.restart(restart)
        return sim.run()

    whole = run()
    run(max_steps=5).write_checkpoint(str(tmp_path / "ck.h5"))
    again = run(restart=str(tmp_path / "ck.h5"))
    for name in ("q", "slow"):
        a, b = whole.sensor_table(name), again.sensor_table(name)
        print(name, {k: list(v) for k, v in b.items()})
        for col in a:
            assert np.array_equal(a[col], b[col]), f"{name}/{col}: {a[col]} != {b[col]}"
    assert len(whole.sensor_table("q")["t"]) == 13 and len(whole.sensor_table("slow")["t"]) == 5


def test_bad_run_parameters_are_refused():
    from cipedem.parallel.grid import Grid
    from cipedem.simulation import Output, Simulation
    grid = Grid(n=(8, 8))
    stiff = _Counter(grid, limit=1e-3)
    with pytest.raises(ValueError, match="end_time"):
        Simulation(grid, passive=[stiff], end_time=-1.0)
    with pytest.raises(ValueError, match="dt = 0.01 s is above the stability limit 0.001 s of the counter stage"):
        Simulation(grid, passive=[stiff], end_time=1.0, dt=0.01)
    with pytest.raises(ValueError, match="interval must be > 0"):
        Simulation(grid, passive=[stiff], end_time=1.0, output=Output(interval=0.0))
    with pytest.raises(ValueError, match="no stage limits the time step"):
        Simulation(grid, passive=[_Counter(grid)], end_time=1.0, output=Output(progress=False)).run()


def test_the_log_says_which_stages_run():
    """docs/architecture.md, "Skip what a scene does not need": a scene without solids runs no EDEM and no coupling, and says so."""
    from cipedem.fluid import FluidSolver
    from cipedem.parallel.grid import Grid
    from cipedem.simulation import Simulation
    grid = Grid(n=(8, 8))
    fs = FluidSolver(grid)
    fs.set_state(np.full(grid.shape_local, -1.0))
    text = Simulation(grid, fluid=fs, end_time=1.0).describe()
    print(text)
    assert "stage fluid: CIP-CUP" in text and "not run (absent from the scene): EDEM, coupling" in text


@pytest.mark.mpi
def test_case_script_passes_petsc_options_and_writes_its_output(tmp_path):
    """A case under mpiexec -n 2: PETSc sees single-dash options; the 701 tracers are back
    at their start at t = T = 0.5 s to 3.9e-4 m (measured 3.71e-4 m in 24 steps, 32², Δt at
    CFL 0.5).  The swirl's speed is at most |cos(πt/T)| ≤ 1 m/s, so no step is shorter than
    CFL Δx / (1 m/s) but where it ends on one of the 5 records (two steps each at most), and
    none is longer than a record interval: 5 to 32 + 10 steps."""
    from cipedem.testing import run_script
    out = str(tmp_path / "swirl")
    proc = run_script(2, "cases/tracer_swirl.py", "--end-time", "0.5", "--period", "0.5", "--cells", "32",
                      "--output", out, "--quiet", "-cipedem_probe", "7", "-options_view")
    assert "-cipedem_probe 7" in proc.stdout + proc.stderr
    # "result NAME = VALUE UNIT   (definition)": the value is the first word after " = "
    res = {k: v.split()[0] for k, v in (ln.split(" = ", 1) for ln in proc.stderr.splitlines()
                                        if ln.startswith("result "))}
    print(res)
    assert res["result tracers"] == "701"
    steps, records, shortest = int(res["result steps"]), 5, 0.5 * (1.0 / 32) / 1.0
    print(f"{steps} steps: the swirl's speed bound allows {records} to {int(np.ceil(0.5 / shortest)) + 2 * records}")
    assert records <= steps <= np.ceil(0.5 / shortest) + 2 * records
    assert float(res["result distance_from_start"]) < 3.9e-4
    with h5py.File(out + "/tracer_swirl.h5", "r") as f:
        assert len(f["steps"]) == 6 and f["steps"][sorted(f["steps"])[-1]]["particles/x"].shape == (701, 2)
