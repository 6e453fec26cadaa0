"""The ``cipedem`` command: ``cases``, ``--help``, ``run`` from a
shell that has not sourced run/env.sh, ``plot`` of an output folder, and the console entry
point in the built wheel."""
import ast
import glob
import os
import shutil
import subprocess
import sys
import zipfile

import h5py
import pytest

from cipedem import cli, plot
from cipedem.testing import ROOT, run_mpi

CASES = sorted(glob.glob(os.path.join(ROOT, "cases", "*.py")))


def _first_doc_line(path):
    with open(path) as fh:
        return ast.get_docstring(ast.parse(fh.read())).strip().splitlines()[0]


def _cli(*args, env=None, timeout=300):
    proc = subprocess.run([sys.executable, "-m", "cipedem.cli", *args], capture_output=True, text=True,
                          env=env, cwd=ROOT, timeout=timeout)
    return proc


def test_cases_and_help_list_every_case_with_its_description():
    assert len(CASES) >= 5
    for args in (("cases",), ("--help",)):
        proc = _cli(*args)
        assert proc.returncode == 0, proc.stderr
        for path in CASES:
            name = os.path.splitext(os.path.basename(path))[0]
            line = next(ln for ln in proc.stdout.splitlines() if ln.split()[:1] == [name])
            assert line.split(None, 1)[1] == _first_doc_line(path), (args, name)


def test_case_environment_is_run_env_sh():
    env = cli.case_environment(ROOT, base={"PATH": "/usr/bin:/bin", "HOME": os.environ.get("HOME", "/")})
    assert env["PETSC_DIR"] == "/usr/lib/petscdir/petsc3.18/x86_64-linux-gnu-real"
    assert env["H5PY_ALWAYS_USE_MPI"] == "1"
    assert env["OMPI_ALLOW_RUN_AS_ROOT"] == env["OMPI_ALLOW_RUN_AS_ROOT_CONFIRM"] == "1"
    assert env["PATH"].split(":")[0] == os.path.join(ROOT, ".venv", "bin")


@pytest.mark.mpi
def test_run_sets_the_environment_and_passes_options(tmp_path):
    """From an environment with none of run/env.sh's variables (PETSC_DIR aside: importing
    cipedem needs it, see the notes) `cipedem run` starts the case on 2 ranks as root, with
    the case's options and a PETSc option reaching their readers."""
    out = str(tmp_path / "db")
    bare = {"HOME": os.environ.get("HOME", "/"), "PATH": "/usr/bin:/bin", "PYTHONPATH": os.path.join(ROOT, "src"),
            "PETSC_DIR": "/usr/lib/petscdir/petsc3.18/x86_64-linux-gnu-real"}
    proc = _cli("run", "dam_break", "-n", "2", "--cells", "8", "--end-time", "0.02", "--output", out, "--quiet",
                "-pressure_ksp_rtol", "1e-9", "-options_view", env=bare)
    assert proc.returncode == 0, proc.stdout[-2000:] + proc.stderr[-2000:]
    assert "-pressure_ksp_rtol 1e-9" in proc.stdout + proc.stderr
    with h5py.File(os.path.join(out, "dam_break.h5"), "r", driver=None) as f:
        assert f.attrs["ranks"] == 2 and f["parameters"].attrs["cells"] == 8
    assert _cli("run", "no_such_case").returncode == 2


def test_plot_turns_an_output_folder_into_frames_sensor_plots_and_an_animation(tmp_path):
    """``cipedem plot DIR`` writes into DIR/plots/, so the frames a case wrote into DIR stay,
    with a strip of the records (``tank_strip.png``); ``--overwrite`` writes into DIR itself."""
    from PIL import Image
    out = str(tmp_path / "tank")
    run_mpi(1, "tests.io.scenes:still_tank", out=out, t_end=0.3)
    times = plot.record_times(os.path.join(out, "tank.h5"))
    assert times == [0.0, 0.25, 0.3]
    own = os.path.join(out, "tank_t0.250.png")          # stands for the case's own frame
    with open(own, "wb") as fh:
        fh.write(b"the case's frame")
    proc = _cli("plot", out, "--vectors", "--animate")
    assert proc.returncode == 0, proc.stderr
    written = proc.stdout.split()
    into = os.path.join(out, "plots")
    frames = sorted(glob.glob(os.path.join(into, "tank_t*.png")))
    assert [os.path.basename(p) for p in frames] == [f"tank_t{t:.3f}.png" for t in times]
    assert sorted(glob.glob(os.path.join(into, "*_series.png"))) == [os.path.join(into, f"{s}_series.png")
                                                                    for s in ("gauges", "probes")]
    with Image.open(os.path.join(into, "tank.gif")) as gif:
        assert gif.n_frames == len(times)
    assert set(written) == set(frames) | set(glob.glob(os.path.join(into, "*_series.png"))) | {
        os.path.join(into, "tank.gif"), os.path.join(into, "tank_strip.png")}
    for p in frames:
        with Image.open(p) as im:
            assert im.size[0] > 300 and im.size[1] > 300
    with open(own, "rb") as fh:
        assert fh.read() == b"the case's frame"         # untouched
    assert glob.glob(os.path.join(out, "*.png")) == [own]
    # chosen times, pressure frames, no sensor plots
    proc = _cli("plot", out, "--times", "0.25", "--pressure", "--no-sensors")
    assert proc.returncode == 0, proc.stderr
    assert sorted(os.path.relpath(p, out) for p in proc.stdout.split()) == ["plots/tank_p_t0.250.png",
                                                                           "plots/tank_t0.250.png"]
    with open(own, "rb") as fh:
        assert fh.read() == b"the case's frame"
    # asked to: replaces the case's frame in DIR
    proc = _cli("plot", out, "--times", "0.25", "--no-sensors", "--overwrite")
    assert proc.returncode == 0, proc.stderr
    assert proc.stdout.split() == [own]
    with Image.open(own) as im:
        assert im.size[0] > 300
    assert _cli("plot", str(tmp_path / "nothing")).returncode == 1


def _one_line(proc):
    lines = proc.stderr.strip().splitlines()
    assert proc.returncode == 2 and len(lines) == 1, proc.stderr
    return lines[0]


def test_a_misspelt_case_command_or_option_gets_one_line_with_the_closest_match():
    assert _one_line(_cli("run", "dambreak")) == \
        "cipedem run: no case 'dambreak'; did you mean dam_break? (cipedem cases lists them)"
    assert "did you mean plot?" in _one_line(_cli("plto", "out"))
    assert "--tim 0.1; did you mean --times?" in _one_line(_cli("plot", "out", "--tim", "0.1"))
    assert "did you mean" not in _one_line(_cli("run", "zzzzzz"))
    proc = subprocess.run(["bash", os.path.join(ROOT, "run", "case"), "dambreak"], capture_output=True, text=True,
                          timeout=60)
    assert _one_line(proc) == "run/case: no case cases/dambreak.py; did you mean dam_break? (ls cases/ lists them)"


@pytest.mark.parametrize("option", ["--cell", "--cels", "--cell=60", "--end-tim"])
def test_a_case_refuses_an_abbreviated_or_misspelt_option_in_one_line(option):
    """argparse's abbreviations are off (``--cell 60`` is not taken as ``--cells``): the case
    stops before any work with one line naming the closest option."""
    args = [option] if "=" in option else [option, "60"]
    proc = subprocess.run([sys.executable, os.path.join(ROOT, "cases", "dam_break.py"), *args, "--output", ""],
                          capture_output=True, text=True, cwd=ROOT, timeout=120)
    line = _one_line(proc)
    want = "--end-time" if option.startswith("--end") else "--cells"
    assert line.startswith(f"dam_break.py: error: unknown option {option} (did you mean {want}?)"), line


def test_no_parser_takes_abbreviations():
    """Every argument parser in the package and the run/ scripts is built with
    allow_abbrev=False (a prefix of an option is refused, not silently expanded)."""
    offenders = []
    for path in glob.glob(os.path.join(ROOT, "src", "cipedem", "**", "*.py"), recursive=True) + \
            glob.glob(os.path.join(ROOT, "run", "*.py")) + glob.glob(os.path.join(ROOT, "cases", "*.py")):
        with open(path) as fh:
            tree = ast.parse(fh.read())
        for node in ast.walk(tree):
            if isinstance(node, ast.Call) and getattr(node.func, "attr", getattr(node.func, "id", "")) in (
                    "ArgumentParser", "_Parser", "add_parser"):
                kw = {k.arg: k.value for k in node.keywords}
                if not (isinstance(kw.get("allow_abbrev"), ast.Constant) and kw["allow_abbrev"].value is False) \
                        and "parser_class" not in kw:
                    offenders.append(f"{os.path.relpath(path, ROOT)}:{node.lineno}")
    assert not offenders, offenders


def test_console_entry_point_is_in_the_wheel(tmp_path):
    """pyproject's [project.scripts] makes `cipedem` a console script (run/setup.sh's
    editable install creates .venv/bin/cipedem from it); built from a copy of the tree."""
    src = tmp_path / "src_copy"
    src.mkdir()
    for name in ("pyproject.toml", "README.md"):
        shutil.copy(os.path.join(ROOT, name), src / name)
    shutil.copytree(os.path.join(ROOT, "src"), src / "src", ignore=shutil.ignore_patterns("__pycache__", "*.egg-info"))
    proc = subprocess.run([sys.executable, "-m", "pip", "wheel", "-q", "--no-deps", "--no-build-isolation",
                           "-w", str(tmp_path / "whl"), str(src)], capture_output=True, text=True, timeout=300)
    assert proc.returncode == 0, proc.stderr
    (whl,) = glob.glob(str(tmp_path / "whl" / "cipedem-*.whl"))
    with zipfile.ZipFile(whl) as z:
        ep = z.read(next(n for n in z.namelist() if n.endswith("entry_points.txt"))).decode()
        assert "cipedem/cli.py" in z.namelist()
    assert "[console_scripts]" in ep and "cipedem = cipedem.cli:main" in ep


def test_setup_links_cipedem_onto_a_bare_path(tmp_path):
    """run/setup.sh links the console script into a folder on the PATH (/usr/local/bin as
    root, ~/.local/bin otherwise; CIPEDEM_BIN_DIR here, so the test leaves the machine's link
    alone), and the link works from an environment with nothing of run/env.sh: `cipedem
    cases` in a login-like shell whose PATH is that folder and the system's."""
    bin_dir = tmp_path / "bin"
    env = {"HOME": str(tmp_path), "PATH": "/usr/bin:/bin", "CIPEDEM_BIN_DIR": str(bin_dir)}
    proc = subprocess.run(["bash", os.path.join(ROOT, "run", "setup.sh")], capture_output=True, text=True,
                          env=env, timeout=900)
    assert proc.returncode == 0, proc.stdout + proc.stderr
    assert "is ignored: it is neither a file nor a directory" not in proc.stdout + proc.stderr
    link = bin_dir / "cipedem"
    assert os.path.realpath(link) == os.path.realpath(os.path.join(ROOT, ".venv", "bin", "cipedem"))
    bare = {"HOME": str(tmp_path), "PATH": f"{bin_dir}:/usr/bin:/bin"}
    got = subprocess.run(["bash", "-c", "cipedem cases"], capture_output=True, text=True, env=bare, timeout=120)
    assert got.returncode == 0, got.stderr
    assert "dam_break_elastic_wall" in got.stdout


def _main_sh(tmp_path, extra_env, *args):
    env = {k: v for k, v in os.environ.items() if k != "RANKS"}
    env.update(CIPEDEM_BIN_DIR=str(tmp_path / "bin"), **extra_env)   # the machine's link left alone
    return subprocess.run(["bash", os.path.join(ROOT, "run", "main.sh"), *args], capture_output=True, text=True,
                          env=env, cwd=ROOT, timeout=300)


@pytest.mark.parametrize("ranks", ["0", "00", "two", "-1", "1.5"])
def test_main_sh_refuses_a_bad_rank_count_naming_it(tmp_path, ranks):
    proc = _main_sh(tmp_path, {"RANKS": ranks})
    assert proc.returncode == 2
    assert _one_line(proc) == f"run/main.sh: RANKS={ranks}: the number of ranks must be a whole number >= 1"


@pytest.mark.mpi
@pytest.mark.parametrize("ranks", [None, "2"])
def test_main_sh_says_its_rank_count_and_why(tmp_path, ranks):
    """Without RANKS, 2 ranks only where nproc minus the load average leaves 2 idle cores, else 1
    (the line it prints gives the cores and the load it read); RANKS=2 is taken as given.  A
    misspelt option then stops the case before any work, so nothing runs."""
    proc = _main_sh(tmp_path, {"RANKS": ranks} if ranks else {}, "--cels", "60")
    line = next(ln for ln in proc.stdout.splitlines() if ln.startswith("[main]"))
    print(f"main.sh: {line}")
    if ranks:
        assert line == "[main] the main scene (§3.3a) on 2 rank(s) (RANKS=2)"
    else:
        cores, load = line.split("(")[-1].split(" cores, load average ")
        load = float(load.split(";")[0])
        assert f"on {2 if int(cores) - load >= 2 else 1} rank(s)" in line
    assert proc.returncode != 0 and "did you mean --cells?" in proc.stdout + proc.stderr
