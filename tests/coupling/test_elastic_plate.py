"""The dam break onto an elastic plate (issue 9's acceptance): ``cases/elastic_plate.py`` at
110² on 1 rank (d = 2.7 mm, 5 rows of disks, 143 particles) to t = 0.5 s.

The four published curves (``validation/elastic_plate_damb_*``, numerical) peak at 45–48 mm
between 0.22 and 0.26 s; their mean peaks at 46.52 mm and they spread 3.4 mm RMS about their
mean.  Measured (run/elastic_plate_work_error.py, 2026-12-17): peak 47.74 mm at 0.231 s, RMS
distance to the references' mean 1.79 mm over 0.1–0.4 s (at 146²: 46.53 mm, 1.71 mm; at 73²:
50.16 mm, 2.49 mm).  Asserted: the issue's window (peak 45–48 mm within 10 %, at 0.20–0.28
s), the curve inside the references' spread, and bounds near the measured values.
"""
import pytest

from tests.cases.helpers import results, run_case


@pytest.mark.slow
@pytest.mark.mpi
def test_elastic_plate_tip_follows_the_published_curves(tmp_path):
    run_case(1, "elastic_plate", tmp_path, "--cells", "110", "--end-time", "0.5", "--log-every", "0")
    r = results(tmp_path, "elastic_plate")
    peak, t_peak, rms = 1e3 * r["peak_displacement"], r["peak_time"], 1e3 * r["rms_to_reference_mean"]
    spread = 1e3 * r["reference_spread"]
    print(f"elastic plate 110²: peak {peak:.2f} mm at {t_peak:.3f} s, RMS to the references' mean {rms:.2f} mm "
          f"(their spread {spread:.2f} mm), drift {r['drift']:.2e}")
    assert 0.9 * 45.0 <= peak <= 1.1 * 48.0 and 0.20 <= t_peak <= 0.28
    assert rms < spread
    assert abs(peak - 47.74) < 0.5 and rms < 2.0
    assert abs(r["drift"]) < 5e-3
