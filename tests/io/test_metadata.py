"""Output files describe themselves (STYLE.md §15).

``h5dump -H`` (Debian's hdf5-tools, the tool a user without Python has) of a dam-break run
and of a particle scene shows a ``units`` attribute (with ``long_name``, ``location`` and
``axes``) on every dataset, and at the root the case's name, its parameters, the code
version, the rank count and the creation time; ``h5dump -a /parameters`` prints the options
as JSON, equal to the ones the case ran with.  The units are the registry's
(:mod:`cipedem.io.meta`), an unregistered name gets ``unknown`` instead of failing.
"""
import datetime
import glob
import json
import os
import re
import shutil
import subprocess

import h5py
import pytest

from cipedem.io import meta
from cipedem.testing import ROOT, run_mpi, run_script

pytestmark = pytest.mark.mpi

PER_DATASET = ("units", "long_name", "location", "axes")
AT_ROOT = ("case", "parameters", "driver", "stages", "code_version", "cipedem_version", "ranks", "created",
           "layout", "README")


def _h5dump(*args):
    exe = shutil.which("h5dump")
    if exe is None:
        msg = "h5dump not found: run/setup.sh installs Debian's hdf5-tools"
        if os.environ.get("CI"):
            pytest.fail(msg)
        pytest.skip(msg)
    proc = subprocess.run([exe, "-w", "0", *args], capture_output=True, text=True, timeout=120)
    assert proc.returncode == 0, proc.stderr
    return proc.stdout


def _blocks(text, kind):
    """``{name: body}`` of every ``KIND "name" {...}`` block of h5dump's output (nested
    blocks stay inside their parent's body)."""
    out = {}
    for m in re.finditer(rf'^(\s*){kind} "([^"]*)" {{$', text, re.M):
        depth, i = 1, m.end()
        while depth:
            nxt = re.search(r"[{}]", text[i:])
            depth += 1 if nxt.group() == "{" else -1
            i += nxt.end()
        out.setdefault(m.group(2), []).append(text[m.end():i])
    return out


def _own_attributes(body):
    """Names of the attributes directly in a DATASET or GROUP body (not in its children)."""
    depth, names = 0, []
    for line in body.splitlines():
        m = re.match(r'\s*ATTRIBUTE "([^"]*)" {', line)
        if m and depth == 0:
            names.append(m.group(1))
        depth += line.count("{") - line.count("}")
    return names


def check_self_description(h5, options):
    header = _h5dump("-H", h5)
    datasets = _blocks(header, "DATASET")
    with h5py.File(h5, "r", driver=None) as f:
        n = []
        f.visititems(lambda name, obj: n.append(name) if isinstance(obj, h5py.Dataset) else None)
        units = {}
        f.visititems(lambda name, obj: units.__setitem__(name, obj.attrs.get("units"))
                     if isinstance(obj, h5py.Dataset) else None)
        root = dict(f.attrs)
    assert sum(len(v) for v in datasets.values()) == len(n) > 0
    for name, bodies in datasets.items():
        for body in bodies:
            assert set(PER_DATASET) <= set(_own_attributes(body)), name
    top = header.split("\n", 2)[2]          # the root group's body
    assert set(AT_ROOT) <= set(_own_attributes(top))
    assert set(options) <= set(_own_attributes(_blocks(header, "GROUP")["parameters"][0]))
    # the values: the parameters as JSON, the version, the time
    dumped = _h5dump("-a", "/parameters", h5)
    text = re.search(r'\(0\): "(.*)"\s*$', dumped, re.M).group(1)
    params = json.loads(text)
    for k, v in options.items():
        assert params[k] == v, k
    assert re.fullmatch(r"[0-9a-f]{40}(-dirty)?|unknown", root["code_version"])
    head = subprocess.run(["git", "rev-parse", "HEAD"], cwd=ROOT, capture_output=True, text=True)
    if head.returncode == 0:
        assert root["code_version"].split("-")[0] == head.stdout.strip()
    created = datetime.datetime.fromisoformat(root["created"])
    assert abs((datetime.datetime.now(datetime.timezone.utc) - created).total_seconds()) < 3600
    assert "index 0 is y" in root["README"]
    return units, root


def test_dam_break_output_describes_itself(tmp_path):
    out = str(tmp_path / "db")
    run_script(2, "cases/dam_break.py", "--cells", "16", "--end-time", "0.05", "--output", out, "--quiet")
    units, root = check_self_description(os.path.join(out, "dam_break.h5"),
                                         {"cells": 16, "end_time": 0.05, "interface": "thinc", "walls": "noslip"})
    assert root["case"] == "dam_break" and root["ranks"] == 2
    assert "unknown" not in units.values(), units          # every name the fluid writes is registered
    last = sorted(k for k in units if k.startswith("steps/"))[-1].rsplit("/", 2)[0]
    assert {k.rsplit("/", 1)[1]: units[k] for k in units if k.startswith(last + "/fields/")} == {
        "u": "m/s", "v": "m/s", "velocity": "m/s", "p": "Pa", "phi_s": "1", "liquid": "1"}
    assert units["sensors/front/x_front"] == "m" and units["sensors/column/eta"] == "m"
    assert units["sensors/front/t"] == "s"
    with h5py.File(os.path.join(out, "dam_break.h5"), "r", driver=None) as f:
        rec = f["steps"][sorted(f["steps"])[-1]]["fields"]
        assert rec["u"].attrs["location"] == "face values averaged to cell centres (x faces, MAC)"
        assert rec["p"].attrs["location"] == "cell centre" and rec["p"].attrs["axes"] == "y x"
        assert rec["velocity"].attrs["axes"] == "y x component" and rec["velocity"].attrs["components"] == "x y z"
        assert json.loads(f.attrs["driver"])["output_interval"] == 0.05


def test_particle_output_describes_itself(tmp_path):
    path = str(tmp_path / "p" / "particles.h5")
    run_mpi(1, "tests.io.scenes:particle_run", path=path)
    units, root = check_self_description(path, {"n": 61, "note": "io test"})
    last = sorted(k for k in units if k.startswith("steps/"))[-1].rsplit("/", 2)[0]
    assert {k.rsplit("/", 1)[1]: units[k] for k in units if k.startswith(last + "/particles/")} == {
        "gid": "1", "x": "m", "v": "m/s", "omega": "rad/s", "theta": "rad", "r": "m", "n_bonds": "count"}
    with h5py.File(path, "r", driver=None) as f:
        assert f[last]["particles/x"].attrs["location"] == "particle"
    # the check itself: one dataset without units is caught
    bad = str(tmp_path / "bad.h5")
    shutil.copy(path, bad)
    with h5py.File(bad, "a", driver=None) as f:
        del f["grid/x"].attrs["units"]
    with pytest.raises(AssertionError):
        check_self_description(bad, {"n": 61})


def test_registry_names_and_unknowns():
    assert meta.field_attrs("p", "c")["units"] == "Pa"
    assert meta.field_attrs("levelset", "c")["units"] == "m"
    assert meta.particle_attrs("f_fluid", 3) == {"units": "N/m", "long_name": meta.PARTICLES["f_fluid"].long_name,
                                                 "location": "particle", "axes": "particle component",
                                                 "components": "x y z"}
    q = meta.field_attrs("q_new", "y")
    assert q["units"] == "unknown" and q["long_name"] == "q_new" and "y faces" in q["location"]
    assert meta.particle_attrs("spin_rate")["units"] == "unknown"
    assert meta.sensor_column_attrs("p_3")["units"] == "Pa" and "(point 3)" in meta.sensor_column_attrs("p_3")["long_name"]
    assert meta.sensor_column_attrs("eta_1")["units"] == "m"
    assert meta.sensor_column_attrs("flux")["units"] == "unknown"


def test_coupled_scene_describes_every_dataset_sensor_and_result_with_units(tmp_path):
    """A coupled scene (3.3b at its smallest size, a few steps, before the water
    reaches the wall) writes no dataset or sensor column with units ``unknown`` (the solid
    velocity on the grid, the particles' body index, the monitor's drift / N_d / strain, a
    tracked particle's x, y included), a ``velocity`` vector field, no infinity in any CSV
    (the run-up before the water arrives is NaN, and its long name says so), and prints its
    results with their units and the definitions of its outcome words."""
    out = str(tmp_path / "wall")
    proc = run_script(1, "cases/dam_break_elastic_wall.py", "--variant", "b", "--cells", "48", "--max-steps", "4",
                      "--output", out, "--quiet", "--no-frames")
    units, _ = check_self_description(os.path.join(out, "dam_break_elastic_wall_b.h5"),
                                      {"cells": 48, "variant": "b"})
    assert "unknown" not in units.values(), sorted(k for k, u in units.items() if u == "unknown")
    last = sorted(k for k in units if k.startswith("steps/"))[-1].rsplit("/", 2)[0]
    fields = {k.rsplit("/", 1)[1]: units[k] for k in units if k.startswith(last + "/fields/")}
    assert fields["velocity"] == fields["solid_u"] == fields["solid_v"] == "m/s"
    assert units[last + "/particles/body"] == "1"
    assert {c: units[f"sensors/monitor/{c}"] for c in ("drift", "N_d", "strain", "removed")} == {
        "drift": "1", "N_d": "count", "strain": "1", "removed": "count"}
    assert units["sensors/tip/x"] == units["sensors/tip/y"] == units["sensors/runup/y_top"] == "m"
    assert units["sensors/lee/V_liquid"] == "m2"
    for csv in glob.glob(os.path.join(out, "*.csv")):
        with open(csv) as fh:
            assert "inf" not in fh.read(), csv
    with open(os.path.join(out, "runup.csv")) as fh:
        rows = [line.strip().split(",") for line in fh][1:]
    assert rows and all(r[2] == "nan" for r in rows)           # no water on the wall yet
    with h5py.File(os.path.join(out, "dam_break_elastic_wall_b.h5"), "r", driver=None) as f:
        assert "NaN: no liquid in it yet" in f["sensors/runup/y_top"].attrs["long_name"]
    said = {ln.split(" = ")[0][len("result "):]: ln.split(" = ", 1)[1] for ln in (proc.stdout + proc.stderr).splitlines()
            if ln.startswith("result ")}
    assert said["overtopping_volume"].startswith("0 m²")
    assert said["bow_peak"].endswith(" m") and said["bow_peak_time"].endswith(" s")
    assert said["drift_max"].endswith("(dimensionless)") and said["particles"].endswith(" count")
    assert said["overtopped"].startswith("False") and "1e-2 of a cell's area" in said["overtopped"]
    with open(os.path.join(out, "dam_break_elastic_wall_b_results.json")) as fh:
        res = json.load(fh)
    assert res["units"]["overtopping_volume"] == "m²" and "lee side" in res["definitions"]["overtopping_time"]
