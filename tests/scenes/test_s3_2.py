"""Paper §3.2, the concave body and a group of grains falling into its hollow:
``cases/body_and_particles.py`` at its default resolution (60 × 44 cells, 312 bonded disks,
30 grains of d = 0.6 mm) to 1.5 s on 2 ranks, through its command line.  About 90 s on a
quiet 2-core machine.

Measured (2 ranks, with THINC's liquid volume conserved around the solid): 48 pore springs
broken, the body in 3 pieces (of >= 3 disks): one afloat, one suspended, one on the floor;
25 of the 30 grains on the floor at the end, the grains' splash 4.5 mm above the initial
surface, peak strain 0.21 (β = 1.15 breaks at 0.15: the strain of the springs still intact),
drift +0.007 %, N_d 33 mean, 42 s.  (Before the fix the liquid volume fell by 0.46 % and the
three pieces ended suspended; the pieces' fate is sensitive, as in any breakage.)

The paper's "of what is scattered some floats and some sinks": the grains (ρ_p = 1500) sink to
the floor; the body's pieces have the water's density (ρ_s = 1000, the paper's), so where
each ends is a matter of the impact; the test asserts that not all of them sink.  The water
surface goes on sloshing after the impact (the tank's symmetric mode, period about 0.2 s,
amplitude 2 mm, lightly damped at this size).
"""
import math

import pytest

from tests.cases.helpers import results, run_case


@pytest.mark.slow
@pytest.mark.mpi
def test_s3_2_body_breaks_grains_splash_and_sink(tmp_path):
    run_case(2, "body_and_particles", tmp_path)
    r = results(tmp_path, "body_and_particles")
    print("s3_2: " + ", ".join(f"{k} {r[k]}" for k in (
        "bonds_broken", "body_pieces", "pieces_afloat", "pieces_suspended", "pieces_on_bottom", "grains",
        "grains_on_floor", "grains_splash_above_surface", "peak_strain", "drift_max", "substeps_mean")))
    for k, v in r.items():
        if isinstance(v, float):
            assert math.isfinite(v), f"{k} = {v}"
    assert abs(r["drift_max"]) < 0.005, f"drift {r['drift_max']:.3e}"
    assert r["stages"] == "fluid + edem + coupling"
    assert r["bonds_broken"] >= 45                        # the grains' impact breaks it
    assert r["body_pieces"] >= 2                          # several pieces
    assert r["grains_splash_above_surface"] > 0.003       # the grains splash above the surface
    assert r["grains_on_floor"] >= 24            # the heavy grains sink to the floor
    assert r["pieces_suspended"] + r["pieces_afloat"] >= 1  # and the body's pieces do not
