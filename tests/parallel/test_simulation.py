"""The driver: a run restarted from a checkpoint continues bit for bit (also on another rank
count), a run that goes wrong stops with a clear message and keeps its output readable, and
bad run parameters are refused before any work."""
import h5py
import numpy as np
import pytest

from cipedem.testing import run_mpi


def swirl_restart(path, stage, T=1.0, dt=2.0 ** -6):
    """stage "first": run to T/2 and checkpoint; "second": restart from it and run to T.

    dt is a power of two, so t lands on T/2 exactly and the uninterrupted run takes the same steps.
    """
    from cipedem.simulation import Simulation
    from tests.parallel.test_tracers import swirl_tracers
    grid, tr = swirl_tracers(32, T, n=120, with_particles=stage != "second")
    ps = tr.ps
    if stage == "first":
        sim = Simulation(grid, [tr], end_time=0.5 * T, dt=dt, progress=False, checkpoint=path)
    else:
        sim = Simulation(grid, [tr], end_time=T, dt=dt, progress=False)
        if stage == "second":
            sim.restart(path)
    sim.run()
    g = tr.layer.gather(ps, ["x"])
    return {"x": g["x"], "gid": g["gid"], "t": sim.t, "steps": sim.step_count}


@pytest.mark.mpi
def test_restart_continues_bit_for_bit(tmp_path):
    path = str(tmp_path / "ck.h5")
    whole = run_mpi(1, "tests.parallel.test_simulation:swirl_restart", path=path, stage="whole")
    run_mpi(2, "tests.parallel.test_simulation:swirl_restart", path=path, stage="first")
    for n in (2, 1):
        r = run_mpi(n, "tests.parallel.test_simulation:swirl_restart", path=path, stage="second")
        assert int(r["steps"]) == int(whole["steps"]) == 64
        np.testing.assert_array_equal(r["gid"], whole["gid"])
        assert np.array_equal(r["x"].view(np.uint8), whole["x"].view(np.uint8)), f"restart on {n} rank(s) differs"


class _Blowup:
    """A stage whose value doubles each step and turns NaN at step 6."""

    def __init__(self, grid):
        self.grid, self.f, self.k = grid, grid.field("q"), 0
        self.f.a[...] = 1.0

    def advance(self, dt):
        self.k += 1
        self.f.a *= 2.0
        if self.k == 6:
            self.f.a[...] = np.nan

    def check(self):
        from cipedem.errors import SimulationStopped
        if not np.isfinite(self.grid.max(float(np.max(self.f.interior)))):
            raise SimulationStopped("q is not finite")

    def output(self):
        return {"q": self.f}, None


def test_a_run_that_goes_wrong_stops_and_keeps_its_output(tmp_path):
    from cipedem.errors import SimulationStopped
    from cipedem.parallel.grid import Grid
    from cipedem.simulation import Simulation
    grid = Grid(n=(8, 8))
    path = str(tmp_path / "run.h5")
    sim = Simulation(grid, [_Blowup(grid)], end_time=1.0, dt=0.1, output=path, output_interval=0.2, progress=False)
    with pytest.raises(SimulationStopped, match="q is not finite"):
        sim.run()
    with h5py.File(path, "r") as f:  # closed cleanly and readable
        steps = sorted(f["steps"])
        qs = [f["steps"][s]["fields/q"][0, 0] for s in steps]
    assert [int(s) for s in steps] == [0, 2, 4, 6]
    assert qs[:3] == [1.0, 4.0, 16.0] and np.isnan(qs[3])


def test_bad_run_parameters_are_refused():
    from cipedem.parallel.grid import Grid
    from cipedem.simulation import Simulation
    grid = Grid(n=(8, 8))

    class Stiff:
        def dt_limit(self):
            return 1e-3

        def advance(self, dt):
            pass

    with pytest.raises(ValueError, match="end_time"):
        Simulation(grid, [Stiff()], end_time=-1.0)
    with pytest.raises(ValueError, match="dt = 0.01 s is above the stability limit"):
        Simulation(grid, [Stiff()], end_time=1.0, dt=0.01)
    with pytest.raises(ValueError, match="output_interval"):
        Simulation(grid, [Stiff()], end_time=1.0, output_interval=0.0)


@pytest.mark.mpi
def test_case_script_passes_petsc_options_and_writes_its_output(tmp_path):
    """A case under mpiexec -n 2: PETSc sees single-dash options; the tracers all come home."""
    from cipedem.testing import run_script
    out = str(tmp_path / "swirl")
    proc = run_script(2, "cases/tracer_swirl.py", "--end-time", "0.5", "--cells", "32", "--output", out,
                      "--quiet", "-cipedem_probe", "7", "-options_view")
    assert "-cipedem_probe 7" in proc.stdout + proc.stderr
    last = [ln for ln in proc.stderr.splitlines() if "tracers after" in ln][0]
    assert last.startswith("701 tracers")
    assert float(last.rsplit(":", 1)[1].split()[0]) < 1e-3  # distance from start at t = T (m)
    with h5py.File(out + "/tracer_swirl.h5", "r") as f:
        assert len(f["steps"]) == 6 and f["steps"][sorted(f["steps"])[-1]]["particles/x"].shape == (701, 2)
