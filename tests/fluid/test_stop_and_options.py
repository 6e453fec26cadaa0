"""Run control: clear stops on NaN, runaway velocity and liquid-volume drift (docs/method.md §1)
with the output so far kept readable by the driver; the pressure solver obeys its own PETSc
options prefix; the case scripts refuse bad input by the option's name before any work.

The stops are asserted at the step where they must happen (measured: a NaN in u stops
before step 1; a 1 m/s limit is passed at step 8 of the collapse on 16², t = 0.0596 s, by
|u| = 1.157 m/s; a 1e-9 drift limit at step 4 of the dam break on 20², t = 0.01464 s).
"""
import os
import subprocess
import sys

import h5py
import numpy as np
import pytest
from petsc4py import PETSc

from cipedem.fluid import FluidSolver, Limits
from cipedem.fluid.diagnostics import FluidStop
from cipedem.geometry import Rectangle
from cipedem.parallel import boundary as bc
from cipedem.parallel.grid import Grid
from cipedem.simulation import Output, Simulation
from cipedem.testing import ROOT


def _collapse(n=16, **kw):
    """A water quarter (0.5 x 0.5) collapsing in the unit box with an open top."""
    g = Grid(n=(n, n), extent=((0, 1), (0, 1)), sides={"top": bc.Open()})
    fs = FluidSolver(g, **kw)
    X, Y = g.cell_centres()
    fs.set_state(Rectangle(-np.inf, -np.inf, 0.5, 0.5).signed_distance(X, Y))
    return g, fs


def _stopped(fs, out=None, match=""):
    sim = Simulation(fs.grid, fluid=fs, end_time=1.0, output=Output(folder=out, name="stop", progress=False))
    with pytest.raises(FluidStop, match=match) as err:
        sim.run()
    sim.stop_message = str(err.value)
    print(f"stopped at step {sim.step_count}, t = {sim.t:.4g} s: {err.value}")
    return sim


def test_stop_on_nan():
    g, fs = _collapse()
    fs.u.f.a[g.interior][5, 5] = np.nan
    sim = _stopped(fs, match="NaN")
    assert sim.step_count == 0


def test_stop_on_runaway_velocity():
    _, fs = _collapse(limits=Limits(u_limit=1.0))
    sim = _stopped(fs, match="runaway velocity")
    assert sim.step_count == 8 and abs(sim.t - 0.05963) < 1e-5 and abs(fs.last["umax"] - 1.1569) < 1e-3


def test_stop_on_volume_drift_keeps_output(tmp_path):
    """The driver writes a last record at the stop and closes the HDF5 and XDMF files."""
    A = 0.146
    g = Grid(n=(20, 20), extent=((0, 4 * A), (0, 4 * A)), sides={"top": bc.Open()})
    fs = FluidSolver(g, limits=Limits(drift_limit=1e-9))
    X, Y = g.cell_centres()
    fs.set_state(Rectangle(-np.inf, -np.inf, A, 2 * A).signed_distance(X, Y))
    sim = _stopped(fs, out=str(tmp_path), match="drift")
    assert sim.step_count == 4 and abs(fs.last["drift"]) > 1e-9
    assert sim.stop_message.endswith(f"liquid volume drift {100 * fs.last['drift']:.3g} % exceeds "
                                     f"drift_limit = {100 * 1e-9:.3g} %"), sim.stop_message
    with h5py.File(tmp_path / "stop.h5", "r") as f:
        steps = [int(s) for s in f["steps"]]
        liquid = f["steps"][f"{sim.step_count:08d}"]["fields/liquid"][...]
    assert steps == [0, sim.step_count] and liquid.shape == (20, 20)
    assert os.path.getsize(tmp_path / "stop.xmf") > 0


def test_pressure_options_prefix():
    opts = PETSc.Options()
    opts["pressure_ksp_type"] = "gmres"
    opts["pressure_pc_type"] = "jacobi"
    try:
        _, fs = _collapse()
        ksp = fs.pressure_solver.ksp
        assert ksp.getType() == "gmres" and ksp.getPC().getType() == "jacobi"
        Simulation(fs.grid, fluid=fs, end_time=1.0, max_steps=2, output=Output(progress=False)).run()
        assert fs.pressure_solver.nsolves == 3   # the initial pressure and two steps
    finally:
        opts.delValue("pressure_ksp_type")
        opts.delValue("pressure_pc_type")
    _, fs = _collapse()
    assert fs.pressure_solver.ksp.getType() == "cg" and fs.pressure_solver.ksp.getPC().getType() == "mg"   # the default: geometric multigrid


@pytest.mark.parametrize("case, argv, named", [
    ("dam_break", ["--cells", "4"], "--cells"),                     # column narrower than two cells
    ("dam_break", ["--end-time", "-1"], "--end-time"),
    ("dam_break", ["--no-mass-correction"], "--no-mass-correction"),  # level-set option under THINC
    ("dam_break", ["--cfl", "2"], "--cfl"),                         # not an option of this scene
    ("hydrostatic_tank", ["--output-interval", "0"], "--output-interval"),
    ("hydrostatic_tank", ["--log-every", "-2"], "--log-every"),
    ("tracer_swirl", ["--period", "-1"], "--period"),
    ("tracer_swirl", ["--checkpoint-interval", "nan"], "--checkpoint-interval"),
])
def test_case_rejects_bad_input_by_name(case, argv, named, tmp_path):
    """A case that makes no sense stops before any work (no output directory is made) with
    the offending option's name."""
    out = tmp_path / "out"
    proc = subprocess.run([sys.executable, os.path.join(ROOT, "cases", f"{case}.py"), "--output", str(out), *argv],
                          cwd=ROOT, capture_output=True, text=True, timeout=120)
    print(proc.stderr.strip().splitlines()[-1])
    assert proc.returncode in (1, 2)   # argparse's error, or the scene's SystemExit(message)
    assert named in proc.stderr
    assert not out.exists()
