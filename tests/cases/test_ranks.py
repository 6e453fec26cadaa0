"""Every case script through its command line on 1 and 2 ranks (issue 8 item 8; DESIGN.md §5
Parallel): a brief run (coarse ``--cells``, ``--max-steps 40``) with the pressure solver at
``-pressure_ksp_rtol 1e-12``, and the last HDF5 record compared.

The step count and the record steps must match; each field of the last record agrees to
the case's bound (``ranks_rtol``: 5e-11 relative max difference for the fluid cases, 2e-9 for
the closed tank's p; the pressure solve's round-off, since the two rank counts build
different AMG hierarchies; 0, bitwise, for the tracers), the particles bitwise.  Measured
relative differences (1 vs 2 ranks, 1 x 2 layout):

    dam_break (THINC)     u 5.3e-12  v 8.3e-12  p 2.1e-12  liquid 1.0e-12   t 1.4e-14
    dam_break (level set) u 2.2e-12  v 5.9e-12  p 1.0e-12  levelset 3.7e-13
    hydrostatic_tank      u, v 1.1e-11 m/s (absolute: the water is still)  p 7.6e-10
                          (the closed box's pressure level, pinned only by compressibility)
    hydrostatic_tank open u, v 5.1e-12 m/s  p 1.9e-12
    tracer_swirl          fields and the 701 tracers bitwise (no iterative solve)
    granular_collapse, block_impact   particles bitwise (DEM only)
    concave_body (a)      particles 3.6e-12 (omega; x 1.2e-14); fields within 5e-11
    elastic_plate (slow)  u 6.1e-12  v 5.1e-12  p 2.7e-13  liquid 2.2e-12; particles 4.6e-12
                          (omega; x 6.8e-15)
"""
import pytest

from tests.cases.helpers import bitwise_differences, field_differences, last_record, check_particles_within
from tests.cases.registry import params


@pytest.mark.mpi
@pytest.mark.parametrize("case", params())
def test_case_on_one_and_two_ranks(case, case_runs):
    recs = {n: last_record(case_runs.uninterrupted(case, n)[0], case.name) for n in (1, 2)}
    one, two = recs[1], recs[2]
    assert one["steps"] == two["steps"], (one["steps"], two["steps"])
    for rec in (one, two):
        assert len(rec["particles"].get("gid", ())) == case.particles
    dt = abs(one["time"] - two["time"]) / one["time"]
    diffs = field_differences(one, two, case.scales)
    print(f"{case.id}: step {one['step']}, t {one['time']:.6g} s (relative difference {dt:.1e}); "
          + ", ".join(f"{k} {v:.2e}" for k, v in sorted(diffs.items())))
    assert dt <= case.ranks_rtol, f"{case.id}: end times differ by {dt:.2e}"
    for k, v in diffs.items():
        bound = case.ranks_bound(k)
        assert v <= bound, f"{case.id}: field {k} differs by {v:.3e} > {bound:.1e}"
    if case.particles_rtol:
        check_particles_within(one, two, case.particles_rtol, case.id)
    bad = [k for k in bitwise_differences(one, two)
           if (k.startswith("particles/") and not case.particles_rtol)
           or (k.startswith("fields/") and case.ranks_bound(k.split("/", 1)[1]) == 0.0)]
    assert not bad, f"{case.id}: differ bitwise: {bad}"
