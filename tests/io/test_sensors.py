"""Probes and wave gauges run through the driver, into the CSVs and the HDF5 file.

Still water in an open tank (0.5 m x 1 m, 20 x 40 cells, water to h = 0.6 m under air, 0.5 s,
samples every 0.05 s), THINC and level set, 1 and 2 ranks (on 2 the ranks split at y = 0.5 m,
where one probe sits):

* :class:`~cipedem.sensors.PointProbe` at four points, on and off cell centres, 0.0375 to
  0.5 m high: p = ρ_w g (h - y) + ρ_a g (H - h) (the open top at p = 0; bilinear
  interpolation is exact on a linear profile), u = v = 0, c = 1.  Measured worst: p to 2.3e-8
  relative, |u|, |v| 1.3e-8 m/s, c - 1 7e-16.
* :class:`~cipedem.sensors.SurfaceHeight` at a cell centre, a cell face and next to each
  wall: η = h.  Measured worst 2.0e-10 m (1e-8 of a cell).

The samples land on k · 0.05 s; the HDF5 ``/sensors/NAME`` datasets hold exactly the driver's
numbers with their units, the CSVs the same to 12 digits.
"""
import os

import h5py
import numpy as np
import pytest

from cipedem.testing import run_mpi
from tests.io import scenes as S

pytestmark = pytest.mark.mpi


@pytest.fixture(scope="module", params=[(1, "thinc"), (2, "thinc"), (2, "levelset")],
                ids=lambda p: f"{p[0]}rank-{p[1]}")
def tank(request, tmp_path_factory):
    nprocs, interface = request.param
    out = str(tmp_path_factory.mktemp("tank"))
    return out, run_mpi(nprocs, "tests.io.scenes:still_tank", out=out, interface=interface)


def test_probe_reads_hydrostatic_pressure(tank):
    _, r = tank
    rho_w, rho_a = float(r["rho_water"]), float(r["rho_air"])
    for k, (x, y) in enumerate(S.PROBES):
        exact = rho_w * S.G * (S.DEPTH - y) + rho_a * S.G * (S.TANK_H - S.DEPTH)
        assert np.abs(r[f"probes_p_{k}"] / exact - 1).max() < 1e-7, (x, y)
        assert np.abs(r[f"probes_u_{k}"]).max() < 1e-7 and np.abs(r[f"probes_v_{k}"]).max() < 1e-7
        assert np.abs(r[f"probes_c_{k}"] - 1).max() < 1e-12


def test_gauge_reads_the_still_water_depth(tank):
    _, r = tank
    for k, x in enumerate(S.GAUGES):
        assert np.abs(r[f"gauges_eta_{k}"] - S.DEPTH).max() < 1e-9, x


def test_samples_land_on_their_times_and_reach_the_files(tank):
    out, r = tank
    t = r["probes_t"]
    assert len(t) == 11 and np.abs(t - 0.05 * np.arange(11)).max() <= 1e-12
    with h5py.File(os.path.join(out, "tank.h5"), "r", driver=None) as f:
        for name, ncols in (("probes", 4 * len(S.PROBES)), ("gauges", len(S.GAUGES))):
            g = f["sensors"][name]
            cols = list(g.attrs["columns"])
            assert len(cols) == 2 + ncols and cols[:2] == ["t", "step"]
            assert g.attrs["interval"] == 0.05
            csv = np.genfromtxt(os.path.join(out, f"{name}.csv"), delimiter=",", names=True)
            assert list(csv.dtype.names) == cols
            for c in cols:
                np.testing.assert_array_equal(g[c][...], r[f"{name}_{c}"])
                np.testing.assert_allclose(csv[c], r[f"{name}_{c}"], rtol=1e-11, atol=1e-12)
        p = f["sensors/probes"]
        assert [p[f"{q}_0"].attrs["units"] for q in "puvc"] == ["Pa", "m/s", "m/s", "1"]
        assert "(point 0)" in p["p_0"].attrs["long_name"]
        assert f["sensors/gauges/eta_1"].attrs["units"] == "m"
        assert '"points"' in p.attrs["where"] and '"xs"' in f["sensors/gauges"].attrs["where"]


def test_every_sensor_states_its_columns_units():
    """Each sensor class names the units and meaning of each column it can return
    (the HDF5 file's attributes and the plots' labels come from them), and a column that can
    lack a reading says what its NaN means."""
    import inspect
    from cipedem import sensors
    from cipedem.io import meta
    classes = [c for _, c in inspect.getmembers(sensors, inspect.isclass) if c.__module__ == sensors.__name__
               and hasattr(c, "sample")]
    assert len(classes) >= 14
    for cls in classes:
        q = getattr(cls, "quantities", None)
        assert q, cls.__name__
        cols = set(getattr(cls, "columns", ())) | set(q)
        for c in cols:
            units, long_name = q[c][:2]
            assert units and units != meta.UNKNOWN and long_name, (cls.__name__, c)
    for cls, col in ((sensors.LiquidTop, "y_top"), (sensors.LiquidTopIn, "y_top"), (sensors.SurgeFront, "x_front"),
                     (sensors.SurfaceHeight, "eta"), (sensors.BodyMotion, "y_top")):
        assert "NaN" in cls.quantities[col][1], (cls.__name__, col)
