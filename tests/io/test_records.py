"""Output records land on the times asked for, and the gauges in the file give the case's
Martin & Moyce numbers.

The dam break (40², to 0.4 s, 2 ranks) with a record every 0.05 s: the records are at
k · 0.05 s to 1e-12 s and the XDMF index carries those times exactly; the front and column
gauges stored in the HDF5 file (``/sensors``) and in the CSVs give the front and height
errors against Martin & Moyce that the case printed (``dam_break_results.json``), to the
last bit.  Landing on the record times shortens some steps, which moves the solution a
little: against the same run with no record between start and end (output interval 1 s),
measured on 40² (and 80²) the errors moved by
    front with the gate shift   2.529 % vs 2.545 %  (80²: 3.355 % vs 3.327 %)
    front without the shift     8.771 % vs 8.621 %  (80²: 11.174 % vs 11.153 %)
    column height               1.885 % vs 1.888 %  (80²: 1.876 % vs 1.869 %)
so the test bounds the moves at a few times those: 0.05, 0.3 and 0.02 percentage points.
"""
import json
import os

import h5py
import numpy as np
import pytest

from cipedem.testing import run_script
from cipedem.validation import martin_moyce

pytestmark = pytest.mark.mpi

A = 0.146          # the case's column width (m)
INTERVAL = 0.05


def _run(out, interval):
    proc = run_script(2, "cases/dam_break.py", "--cells", "40", "--end-time", "0.4", "--output-interval",
                      str(interval), "--output", out, "--quiet")
    with open(os.path.join(out, "dam_break_results.json")) as fh:
        return proc.stdout + proc.stderr, json.load(fh)


def _errors(front_t, x_front, column_t, eta):
    return {"front_rms_shifted": martin_moyce.front_error(front_t, x_front, A)[0],
            "front_rms_unshifted": martin_moyce.front_error(front_t, x_front, A, shift=0.0)[0],
            "height_rms": martin_moyce.height_error(column_t, eta, A)[0]}


@pytest.fixture(scope="module")
def runs(tmp_path_factory):
    base = tmp_path_factory.mktemp("records")
    return {k: (str(base / k),) + _run(str(base / k), iv) for k, iv in (("every", INTERVAL), ("none", 1.0))}


def test_records_land_on_multiples_of_the_interval(runs):
    out, log, _ = runs["every"]
    with h5py.File(os.path.join(out, "dam_break.h5"), "r", driver=None) as f:
        times = np.array([f["steps"][k].attrs["time"] for k in sorted(f["steps"])])
    k = np.arange(9)
    assert len(times) == 9
    assert np.abs(times - k * INTERVAL).max() <= 1e-12
    # the index holds the same floats (repr), so ParaView's time steps are the file's
    from xml.etree import ElementTree as ET
    root = ET.parse(os.path.join(out, "dam_break.xmf")).getroot()
    xtimes = [float(g.find("Time").get("Value")) for g in root.find("Domain").find("Grid").findall("Grid")]
    assert xtimes == times.tolist()
    # the driver says that it shortened steps to land there
    assert "steps shortened to land on output, sensor or end times" in log


def test_gauges_in_the_file_reproduce_the_printed_martin_moyce_numbers(runs):
    out, _, printed = runs["every"]
    with h5py.File(os.path.join(out, "dam_break.h5"), "r", driver=None) as f:
        fr, co = f["sensors/front"], f["sensors/column"]
        assert list(fr.attrs["columns"]) == ["t", "step", "x_front"] and fr["x_front"].attrs["units"] == "m"
        assert co["eta"].attrs["units"] == "m" and co["t"].attrs["units"] == "s"
        got = _errors(fr["t"][...], fr["x_front"][...], co["t"][...], co["eta"][...])
        steps = fr["step"][...]
    assert got == {k: printed[k] for k in got}          # the same numbers, bit for bit
    assert steps[-1] == printed["steps"] and (np.diff(steps) == 1).all()   # a sample every step
    # the CSVs (12 significant digits) give them to 1e-9
    csv = {n: np.genfromtxt(os.path.join(out, f"{n}.csv"), delimiter=",", names=True) for n in ("front", "column")}
    from_csv = _errors(csv["front"]["t"], csv["front"]["x_front"], csv["column"]["t"], csv["column"]["eta"])
    for k in got:
        assert abs(from_csv[k] - got[k]) < 1e-9, k


def test_landing_on_record_times_moves_the_errors_by_little(runs):
    every, none = runs["every"][2], runs["none"][2]
    print({k: (every[k], none[k]) for k in ("front_rms_shifted", "front_rms_unshifted", "height_rms")})
    assert abs(every["front_rms_shifted"] - none["front_rms_shifted"]) < 5e-4
    assert abs(every["front_rms_unshifted"] - none["front_rms_unshifted"]) < 3e-3
    assert abs(every["height_rms"] - none["height_rms"]) < 2e-4
    # and both are the numbers of docs/validation.md at 40² (2.54 %, 8.62 %, 1.9 %)
    assert 0.02 < every["front_rms_shifted"] < 0.03 and every["height_rms"] < 0.05
