"""Bad input is refused before any work, once, naming the parameter.

Each row runs a case script on 1 rank through its command line with one bad input and checks
the exit status (2 for the option parser, 1 for an error raised while building the run),
that the message names the parameter, and that it is printed once.  The restart rows use a
checkpoint of a 20-cell dam break written by the test (the other scene's, a truncated copy, a
copy with a NaN in u, the same scene on another grid).  More refusals: tests/fluid/
test_stop_and_options.py (case options), tests/parallel/test_abort.py (--output),
tests/edem/test_errors.py (the EDEM solver's settings).  ``API`` lists the refusals of the
library itself (materials, bodies, supports, grid, phases, solver settings), each called as a
script would.  ``python run/bad_inputs.py`` prints both lists with their messages as the
bad-input table of docs/running.md.
"""
import os
import shutil
import subprocess
import sys

import h5py
import numpy as np
import pytest

from cipedem.testing import ROOT, _child_env
from tests.cases.helpers import run_case
from tests.edem.scenes import layer_for

BAD = [
    ("dam_break", ["--dt", "1e-300"], "dt = 1e-300"),
    ("dam_break", ["--end-time", "inf"], "--end-time inf"),
    ("dam_break", ["--end-time", "nan"], "--end-time nan"),
    ("dam_break", ["--max-steps", "-1"], "--max-steps -1"),
    ("dam_break", ["--cells", "50000"], "use fewer cells (--cells)"),
    ("dam_break", ["-pressure_ksp_rtol", "-1"], "-pressure_ksp_rtol -1"),
    ("dam_break", ["-pressure_ksp_rtol", "nan"], "-pressure_ksp_rtol nan"),
    ("dam_break", ["-pressure_ksp_rtol", "2"], "-pressure_ksp_rtol 2"),
    ("dam_break", ["-pressure_ksp_atol", "-1e-9"], "-pressure_ksp_atol -1e-9"),
    ("dam_break", ["-pressure_ksp_max_it", "0"], "-pressure_ksp_max_it 0"),
    ("dam_break", ["--restart", "/nonexistent/ck.h5"], "--restart /nonexistent/ck.h5: no such file"),
    ("dam_break", ["--restart", "README.md"], "not a readable HDF5 file"),
    ("dam_break", ["--output", ""], "--output ''"),
    ("dam_break", ["--interface", "vof"], "--interface"),
    ("concave_body", ["--variant", "c"], "--variant"),
    ("concave_body", ["--cells", "10"], "--cells 10"),
    ("wave_flume", ["--kh", "10"], "--kh 10.0"),
    ("wave_flume", ["--steepness", "0.5"], "--steepness 0.5"),
    ("solitary_wave", ["--amplitude", "0.9"], "--amplitude 0.9"),
    ("wave_breakwater", ["--amplitude", "0.9"], "--amplitude 0.9"),
    # inputs that make a run pointless
    ("dam_break", ["--cells", "16", "--output-interval", "1e-9"], "--output-interval 1e-09: 4e+08 records"),
    ("dam_break", ["--cells", "16", "--checkpoint-interval", "1e-9"], "--checkpoint-interval 1e-09: 4e+08 checkpoints"),
    ("dam_break", ["--cells", "16", "--end-time", "0.05", "--output-interval", "1e-5"],
     "--output-interval 1e-05: below the fluid stage's own time step"),
    ("dam_break", ["--cells", "16", "--end-time", "0.05", "--checkpoint-interval", "1e-5"],
     "--checkpoint-interval 1e-05: below the fluid stage's own time step"),
    ("dam_break", ["--max-steps", "0"], "--max-steps 0: must be >= 1"),
    ("dam_break", ["--overwrite", "--restart", "README.md"], "--overwrite with --restart"),
    # 4e8 cells: refused by the memory estimate before the DMDA allocates
    ("dam_break", ["--cells", "20000"], "n = (20000, 20000): the memory estimate"),
]

#: the cases that offer --cells, with their smallest grid (every case refuses
#: a grid too coarse for its geometry; hydrostatic_tank ran on a 1 x 2 grid)
MIN_CELLS = {"body_and_particles": 40, "concave_body": 40, "dam_break": 8, "dam_break_elastic_wall": 48,
             "elastic_plate": 60, "flow_inclined_plate": 120, "flow_upright_wall": 80, "hydrostatic_tank": 4,
             "tracer_swirl": 8, "wave_flume": 10, "solitary_wave": 4,
             "wave_breakwater": 200}

BOX = ((0.0, 1.0), (0.0, 1.0))


def _waves(zone=(0.0, 0.3), side="left"):
    from cipedem.fluid import FluidSolver
    from cipedem.waves import LinearWave, RelaxationZone, WaveInflow, Waves, WaveTarget
    wave = WaveTarget(LinearWave(0.01, 0.5, period=1.0))
    from cipedem.parallel import boundary as bc
    grid = _grid(n=(20, 20), extent=((0.0, 1.0), (0.0, 1.0)), sides={side: WaveInflow(wave), "top": bc.Open()})
    return FluidSolver(grid, waves=Waves(wave, [RelaxationZone(*zone, target="wave")]))


def _stokes(height):
    from cipedem.waves import StokesSecond
    return StokesSecond(height, 0.5, period=1.0)


def _solitary(amplitude):
    from cipedem.waves import SolitaryWave
    return SolitaryWave(amplitude, 0.1)


def _rigid_projection(exchange="slip", rigid=True):
    """A coupling with ``rigid_projection=True`` of a small tank and one block."""
    from cipedem.coupling import Coupling
    from cipedem.edem import Body, Material
    from tests.coupling import scenes
    grid, fluid = scenes._tank(20, ((0.0, 0.2), (0.0, 0.2)), level=0.1)
    body = Body.rectangle(0.08, 0.08, 0.12, 0.12, 0.5 * grid.dx, Material(E=1e6, nu=0.25, density=500.0),
                          rigid=rigid)
    return Coupling(fluid, scenes._edem(grid, [body]), exchange=exchange, rigid_projection=True)


def _block(name="block", x0=0.2, y0=0.2, x1=0.4, y1=0.3, **kw):
    from cipedem.edem import Body, Material
    return Body.rectangle(x0, y0, x1, y1, 0.02, Material(E=1e5, nu=0.25), name=name, **kw)


def _dem(bodies, **kw):
    from cipedem.edem import DEMSolver
    return DEMSolver(layer_for(BOX), BOX, bodies, **kw)


def _material(**kw):
    from cipedem.edem import Material
    return Material(**kw)


def _grid(**kw):
    from cipedem.parallel.grid import Grid
    return Grid(**kw)


def _inflow_deeper():
    from cipedem.parallel import boundary as bc
    return _grid(n=(16, 8), extent=((0.0, 1.0), (0.0, 0.5)), sides={"left": bc.Inflow(0.1, 0.6)})


def _phase(**kw):
    from cipedem.fluid import Phase
    return Phase(**kw)


def _fluid_setting(kind, **kw):
    import cipedem.fluid as fl
    return getattr(fl, kind)(**kw)


def _dt_above_limit():
    limit = _dem([_block()]).dt_d_limit
    return _dem([_block()], dt_d=1.01 * limit)


def _hinge_on_clamped():
    b = _block()
    b.clamp(lambda x: x[:, 0] < 0.23)
    b.hinge(lambda x: x[:, 0] < 0.25, (0.2, 0.25))


# (what is wrong, the call, the words the message must hold)
API = [
    ("Material nu = 0.4 (above the hexagonal packing's 1/3)", lambda: _material(E=1e5, nu=0.4), "nu"),
    ("Material nu = -1", lambda: _material(E=1e5, nu=-1.0), "nu"),
    ("Material beta = 0.99 (< 1)", lambda: _material(E=1e5, beta=0.99), "beta"),
    ("Material density = -1000", lambda: _material(E=1e5, density=-1000.0), "density"),
    ("Material E = -1e5", lambda: _material(E=-1e5), "E"),
    ("Material k_n = -1", lambda: _material(k_n=-1.0), "k_n"),
    ("Material k_s = -1", lambda: _material(k_n=1e5, k_s=-1.0), "k_s"),
    ("Material friction = -0.1", lambda: _material(E=1e5, friction=-0.1), "friction"),
    ("Material damping_ratio = 0.8", lambda: _material(E=1e5, damping_ratio=0.8), "damping_ratio"),
    ("Material thickness = 0", lambda: _material(E=1e5, thickness=0.0), "thickness"),
    ("bonded body on a square packing", lambda: _block(packing="square"), "packing"),
    ("a body outside the domain", lambda: _dem([_block(x0=0.9, x1=1.2)]), "bodies"),
    ("two bodies overlapping", lambda: _dem([_block("a"), _block("b", 0.3, 0.25, 0.5, 0.35)]),
     "pairs of bodies 'a' and 'b' overlap"),
    ("a body overlapping a wall", lambda: _dem([_block("low", 0.2, -0.005, 0.4, 0.1)]), "overlaps the wall bottom"),
    ("ghost layer thinner than the longest spring", lambda: _dem([_block()], ghost_width=0.02), "ghost_width"),
    ("EDEM dt_d above its stability limit", _dt_above_limit, "dt_d"),
    ("a clamp that holds no particle", lambda: _block().clamp(lambda x: x[:, 0] > 5.0),
     "clamp: the mask holds no particle"),
    ("a hinge that holds no particle", lambda: _block().hinge(np.zeros(_block().n, bool), (0.2, 0.2)),
     "hinge: the mask holds no particle"),
    ("a pin outside the body", lambda: _block().pin((0.9, 0.9)), "pin: point"),
    ("a hinge on clamped particles", _hinge_on_clamped, "already clamped"),
    ("an inflow deeper than the domain", _inflow_deeper, "Inflow depth 0.6 m exceeds the domain height"),
    ("grid of 0 cells", lambda: _grid(n=(0, 8)), "n must be positive"),
    ("grid of 50000² cells", lambda: _grid(n=(50000, 50000)), "exceed the 32-bit indices"),
    ("grid of 40000² cells (more memory than the machine's)", lambda: _grid(n=(40000, 40000)),
     "n = (40000, 40000): the memory estimate 102 GB (64 B a cell for the grid) exceeds the"),
    ("a phase of density -1", lambda: _phase(rho=-1.0, mu=1e-3, c=10.0), "rho and c must be > 0"),
    ("a phase of viscosity -1e-3", lambda: _phase(rho=1000.0, mu=-1e-3, c=10.0), "mu must be >= 0"),
    ("fluid CFL 1.5", lambda: _fluid_setting("TimeStep", cfl=1.5), "cfl must be in (0, 1]"),
    ("volume drift limit 0", lambda: _fluid_setting("Limits", drift_limit=0.0), "drift_limit"),
    ("THINC beta = 0", lambda: _fluid_setting("Thinc", beta=0.0), "Thinc: beta must be > 0"),
    ("pressure rtol = 0", lambda: _fluid_setting("PressureSettings", rtol=0.0), "rtol must be > 0"),
    ("a clamp on a rigid body", lambda: _block(rigid=True).clamp(lambda x: x[:, 0] < 0.23), "clamp: body 'block' is rigid"),
    ("a rigid body guided along an unknown axis", lambda: _block(rigid=True, moves="yz"),
     "body 'block': moves must be a combination of 'x', 'y' and 'θ'"),
    ("a guided body that is not rigid", lambda: _block(moves="y"), "body 'block': moves='y' guides a rigid body"),
    ("the rigid projection with the direct forcing", lambda: _rigid_projection(exchange="direct"),
     "rigid_projection=True needs exchange='slip'"),
    ("the rigid projection without a rigid body", lambda: _rigid_projection(rigid=False),
     "rigid_projection=True: the scene has no rigid body"),
    ("a wave zone outside the domain", lambda: _waves(zone=(0.5, 1.5)), "relaxation zone [0.5, 1.5] m lies outside"),
    ("a wave zone under two cells", lambda: _waves(zone=(0.0, 0.01)), "under two cells"),
    ("a wave maker on the right side", lambda: _waves(side="right"), "WaveInflow is supported on the left side only"),
    ("a Stokes wave beyond its range", lambda: _stokes(height=0.3), "height"),
    ("a solitary wave of A/h = 0.8", lambda: _solitary(0.08), "amplitude"),
]


@pytest.mark.parametrize("what, call, named", API, ids=[w for w, _, _ in API])
def test_bad_library_input_refused_by_name(what, call, named):
    with pytest.raises(ValueError) as err:
        call()
    print(f"{what}: {err.value}")
    assert named in str(err.value)


def _run(script, args, out):
    cmd = [sys.executable, os.path.join(ROOT, "cases", f"{script}.py"), "--output", str(out), *args]
    if "--output" in args:
        cmd = [sys.executable, os.path.join(ROOT, "cases", f"{script}.py"), *args]
    return subprocess.run(cmd, cwd=ROOT, env=_child_env(), capture_output=True, text=True, timeout=120)


def _check(proc, named):
    text = proc.stdout + proc.stderr
    print(f"exit {proc.returncode}: {[l for l in text.splitlines() if named in l][:1]}")
    assert proc.returncode in (1, 2), text[-2000:]
    assert text.count(named) >= 1, text[-2000:]
    lines = [line for line in text.splitlines() if ("Error: " in line or "error: " in line)]
    assert len(lines) == 1 and named in lines[0], lines


@pytest.mark.parametrize("script, args, named", BAD, ids=[" ".join(a) for _, a, _ in BAD])
def test_bad_input_refused_by_name(script, args, named, tmp_path):
    _check(_run(script, args, tmp_path / "out"), named)


@pytest.mark.parametrize("script", sorted(MIN_CELLS))
def test_every_case_refuses_a_grid_below_its_minimum(script, tmp_path):
    out = tmp_path / "out"
    proc = _run(script, ["--cells", str(MIN_CELLS[script] - 1)], out)
    _check(proc, f"--cells {MIN_CELLS[script] - 1}: this scene needs at least {MIN_CELLS[script]} cells")
    assert proc.returncode == 2 and not out.exists()


def test_every_case_with_cells_is_listed():
    """A new case that offers --cells must say its minimum (and be listed above)."""
    import glob
    texts = {os.path.basename(p)[:-3]: open(p).read() for p in glob.glob(os.path.join(ROOT, "cases", "*.py"))}
    with_min = sorted(k for k, t in texts.items() if "min_cells=" in t)
    assert with_min == sorted(MIN_CELLS), with_min
    for k in set(texts) - set(MIN_CELLS):             # the others do not offer --cells
        assert "use=(" in texts[k] and '"cells"' not in texts[k], k


@pytest.fixture(scope="module")
def checkpoint(tmp_path_factory):
    out = tmp_path_factory.mktemp("ck")
    run_case(1, "dam_break", out, "--cells", "20", "--max-steps", "5", "--checkpoint")
    return out / "dam_break_checkpoint.h5"


@pytest.fixture(scope="module")
def edem_checkpoint(tmp_path_factory):
    """A checkpoint of the block impact (EDEM sub-steps) after 2 steps."""
    out = tmp_path_factory.mktemp("ckp")
    run_case(1, "block_impact", out, "--max-steps", "2", "--checkpoint")
    return out / "block_impact_checkpoint.h5"


@pytest.fixture(scope="module")
def particle_checkpoint(edem_checkpoint):
    """The block impact's checkpoint with one particle moved 1 m left of the domain."""
    path = edem_checkpoint.with_name("moved_checkpoint.h5")
    shutil.copy(edem_checkpoint, path)
    with h5py.File(path, "r+") as f:
        x = f["particles"]["x"][...]
        x[7, 0] -= 1.0
        f["particles"]["x"][...] = x
    return path


def _truncated(path, dst):
    data = open(path, "rb").read()
    dst.write_bytes(data[: len(data) // 2])
    return dst


def _format_1(path, dst):
    """``path`` as a checkpoint written before the clock kept the last EDEM sub-step."""
    shutil.copy(path, dst)
    with h5py.File(dst, "r+") as f:
        del f.attrs["checkpoint_format"], f.attrs["clock/last_substep"]
    return dst


def _with_nan(path, dst):
    shutil.copy(path, dst)
    with h5py.File(dst, "r+") as f:
        u = f["fields"]["fluid/u"][...]
        u[3, 4] = np.nan
        f["fields"]["fluid/u"][...] = u
    return dst


@pytest.mark.parametrize("kind, script, extra, named", [
    ("another scene", "hydrostatic_tank", [], "a checkpoint of the scene 'dam_break'"),
    ("another grid", "dam_break", ["--cells", "24"], "this grid 24 x 24"),
    ("truncated", "dam_break", ["--cells", "20"], "not a readable HDF5 file"),
    ("NaN in a field", "dam_break", ["--cells", "20"], "field 'fluid/u' holds NaN"),
    ("end time before it", "dam_break", ["--cells", "20", "--end-time", "1e-5"], "--end-time 1e-05"),
    ("a particle outside", "block_impact", [], "1 particle(s) outside the domain"),
    ("format 1", "block_impact", [], "a checkpoint of format 1, with no clock/last_substep"),
])
def test_bad_restart_file_refused(kind, script, extra, named, checkpoint, particle_checkpoint, edem_checkpoint,
                                  tmp_path):
    path = {"truncated": lambda: _truncated(checkpoint, tmp_path / "half.h5"),
            "NaN in a field": lambda: _with_nan(checkpoint, tmp_path / "nan.h5"),
            "a particle outside": lambda: particle_checkpoint,
            "format 1": lambda: _format_1(edem_checkpoint, tmp_path / "format1.h5")}.get(kind, lambda: checkpoint)()
    proc = _run(script, [*extra, "--restart", str(path)], tmp_path / "out")
    _check(proc, named)
    assert "--restart" in proc.stderr


def test_good_restart_still_runs(checkpoint, tmp_path):
    run_case(1, "dam_break", tmp_path, "--cells", "20", "--max-steps", "8", "--restart", str(checkpoint))


@pytest.mark.parametrize("script, option, reported", [
    ("dam_break", "-pressure_ksp_rtoll", True),       # a typo of -pressure_ksp_rtol
    ("dam_break", "-pressure_ksp_rtol", False),       # used: not reported
    ("granular_collapse", "-pressure_ksp_rtol", True),  # no pressure solver in a dry DEM scene
])
def test_unused_petsc_option_reported(script, option, reported, tmp_path):
    """PETSc options under the project's prefix that nothing used are named at the end of the
    run (PETSc's own check, PetscOptionsUsed); the run itself goes on (exit 0)."""
    proc = subprocess.run([sys.executable, os.path.join(ROOT, "cases", f"{script}.py"), "--output", str(tmp_path),
                           "--quiet", "--max-steps", "2", option, "1e-6"], cwd=ROOT, env=_child_env(),
                          capture_output=True, text=True, timeout=120)
    warned = [line for line in proc.stderr.splitlines() if line.startswith("warning: PETSc option")]
    print(f"{script} {option}: exit {proc.returncode}; {warned}")
    assert proc.returncode == 0, proc.stderr[-2000:]
    assert bool(warned) == reported and (not reported or option in warned[0])


def test_run_case_refuses_zero_ranks():
    proc = subprocess.run(["bash", os.path.join(ROOT, "run", "case"), "dam_break", "-n", "0"], cwd=ROOT,
                          capture_output=True, text=True, timeout=30)
    print(f"exit {proc.returncode}: {proc.stdout.strip()}")
    assert proc.returncode == 2 and "-n 0: the number of ranks" in proc.stdout
