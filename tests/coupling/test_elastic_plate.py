"""The dam break onto an elastic plate: ``cases/elastic_plate.py`` at
110² on 1 rank (d = 2.7 mm, 5 rows of disks, 143 particles) to t = 0.5 s.

The four published curves (``validation/elastic_plate_damb_*``, numerical) peak at 45–48 mm
between 0.22 and 0.26 s; their mean peaks at 46.52 mm and they spread 3.4 mm RMS about their
mean.  Measured (run/elastic_plate_work_error.py): peak 47.74 mm at 0.231 s, RMS distance to
the references' mean 1.79 mm over 0.1–0.4 s (at 146²: 46.53 mm, 1.71 mm; at 73²: 50.16 mm,
2.49 mm).  Asserted: the acceptance window (peak 45–48 mm within 10 %, at 0.20–0.28 s); the
peak between the smallest and the largest published peak (45.03–48.34 mm); the curve inside
the references' spread, and nearer their mean than any of the four references is (their
distances 3.00–4.11 mm) and than 2 mm (the measured 1.79 mm with a margin).
"""
import numpy as np
import pytest

from cipedem.validation import elastic_plate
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
    published = [1e3 * p for p, _ in elastic_plate.peaks().values()]
    tc = np.linspace(0.1, 0.4, 301)
    ref = elastic_plate.curves(tc)
    nearest = 1e3 * min(float(np.sqrt(np.mean((c - ref.mean(axis=0)) ** 2))) for c in ref)
    print(f"published peaks {min(published):.2f}-{max(published):.2f} mm; the nearest reference is "
          f"{nearest:.2f} mm RMS from the references' mean")
    assert rms < spread
    assert min(published) <= peak <= max(published)
    assert rms < nearest and rms < 2.0
    assert abs(r["drift"]) < 5e-3
