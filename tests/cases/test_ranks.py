"""Every case script through its command line on 1 and 2 ranks (docs/validation.md, rank counts): a
brief run (coarse ``--cells``, ``--max-steps 40``) with the pressure solver at
``-pressure_ksp_rtol 1e-12``, and the last HDF5 record compared.

The step count and the record steps must match; each field of the last record agrees to
the case's bound (``ranks_rtol``: the pressure solve's tolerance a step over the run's steps,
4e-11 relative max difference for the fluid cases of 40 steps, since the two rank counts smooth
by blocks of their own (the multigrid's SSOR per rank) and stop at different iterates; the closed
tank's p as a uniform level and its shape, each to that bound (registry.TANK_LEVEL_RTOL); 0,
bitwise, for the tracers), the particles bitwise.  Measured
relative differences (1 vs 2 ranks, 1 x 2 layout; the test prints each with its bound):

    dam_break (THINC)     u 5.3e-12  v 8.3e-12  p 2.1e-12  liquid 1.0e-12   t 1.4e-14
    dam_break (level set) u 2.2e-12  v 5.9e-12  p 1.0e-12  levelset 3.7e-13
    hydrostatic_tank      u, v 7.6e-14 m/s (absolute: the water is still); p's level 1.2e-13
                          (2.6e-11 before the initial solve pinned a closed box's level,
                          registry.TANK_LEVEL_RTOL), its shape 9.2e-14
    hydrostatic_tank open u, v 5.1e-12 m/s  p 1.9e-12
    tracer_swirl          fields and the 701 tracers bitwise (no iterative solve)
    granular_collapse, block_impact   particles bitwise (DEM only)
    (the coupled cases with the free slip, the default exchange, since 2026-12-24)
    concave_body (a)      fields <= 9.6e-12 (liquid); particles 7.0e-12 (omega; x 3.5e-14)
    concave_body (a), --exchange direct   fields <= 1.2e-12; particles 7.4e-12 (omega; x 1.5e-14)
    concave_body (b, slow)  fields <= 3.9e-13; particles 2.8e-13 (theta)
    elastic_plate (slow)  u 3.9e-12  v 5.3e-12  p 5.1e-13  liquid 5.4e-13; particles 5.2e-12
                          (omega; x 9.4e-15)
    cantilever (slow)     the 1272 disks bitwise (DEM only)
    body_and_particles    fields <= 6.5e-12; particles 7.2e-12 (f_fluid), spins 4.4e-12 against
      (slow)              their bound 1.9e-10 (from the velocities': registry.py)
    3.3a / 3.3b (slow)    fields <= 1.2e-11 / 1.2e-12; particles v 6.7e-13 / 1.2e-13, displacement
                          1.5e-14 / 3.2e-15 of the largest
    3.4a / 3.4b (slow)    t 1.3e-10 / 1.1e-11, fields <= 1.7e-7 (v) / 7.2e-8 (liquid); particles
                          1.1e-11 / 3.2e-12 m; tip 9.4e-12 / 9.1e-13 m, tilt 3.5e-8 / 2.7e-9 deg
    3.5a / 3.5b           t 3.0e-10 / 8.6e-10, fields <= 4.8e-8 (v) / 2.4e-5 (v); particles
                          6.6e-12 / 1.1e-9 m; peak strain 1.4e-9 / 1.7e-9 (on another machine,
                          2026-12-24 23:00: 3.5b t 3.15e-7, fields 1.1e-5 (v), particles 5.4e-9 m,
                          peak strain 8.8e-7: another threshold crossed)
                          (3.4, 3.5: threshold events of the liquid bookkeeping, not round-off; each
                          bounded by 10 times the largest change that a pressure solve perturbed
                          to rtol 1e-11, 1e-10, 1e-9 or 1e-8 makes on 1 rank, measured by the test:
                          3 to 7300 times the rank counts' difference; registry.py.  With the direct
                          forcing, before the free slip was the default: 3.4a/b fields 3.2e-6 /
                          2.8e-4, 3.5a/b 6.5e-7 / 4.0e-7)

This is the one 1-vs-2-ranks check of every scene: a scene joins it by an entry in the registry
(with ``particles_atol``, ``results_atol`` and the like where it agrees to a bound, not round-off).
"""
import numpy as np
import pytest

from tests.cases.helpers import (bitwise_differences, check_particles_within, field_differences, first_particles,
                                 last_record, relative_difference, results)
from tests.cases.registry import SENSITIVITY_FACTOR, TIGHT, params

#: the rank counts' per-step difference at TIGHT: the pressure solve's relative tolerance
ROUNDOFF = float(TIGHT[TIGHT.index("-pressure_ksp_rtol") + 1])


def _by_gid(rec, key):
    p = rec["particles"]
    return p[key][np.argsort(p["gid"])]


def _differences(case, one, two, res_one, res_two):
    """What a sensitive entry compares: the end time and every field (relative), the named
    particle fields (absolute, by id) and results (absolute)."""
    d = {"t": abs(one["time"] - two["time"]) / one["time"]}
    d.update({f"fields/{k}": v for k, v in field_differences(one, two, case.scales).items()})
    d.update({f"particles/{k}": float(np.abs(_by_gid(one, k) - _by_gid(two, k)).max())
              for k in case.sensitive_particles})
    d.update({f"results/{k}": abs(res_one[k] - res_two[k]) for k in case.sensitive_results})
    return d


def _scales(case, rec, res):
    """Each compared quantity's magnitude, for the round-off floor of its bound."""
    s = {"t": 1.0, **{f"fields/{k}": 1.0 for k in rec["fields"]}}
    s.update({f"particles/{k}": float(np.abs(rec["particles"][k]).max()) for k in case.sensitive_particles})
    s.update({f"results/{k}": abs(res[k]) for k in case.sensitive_results})
    return s


def _check_by_sensitivity(case, case_runs, outs, one, two):
    """The bounds of a scene whose rank counts part by threshold events (registry.py): each
    quantity within SENSITIVITY_FACTOR times the largest change a perturbed pressure solve on
    1 rank makes (floored by the round-off of the run, rtol 1e-12 a step over its steps)."""
    res = {n: results(outs[n], case.name) for n in (1, 2)}
    assert np.array_equal(np.sort(one["particles"]["gid"]), np.sort(two["particles"]["gid"]))
    ranks = _differences(case, one, two, res[1], res[2])
    response = {k: 0.0 for k in ranks}
    for rtol in case.sensitivity:
        out = case_runs.perturbed(case, rtol)
        rec, r = last_record(out, case.name), results(out, case.name)
        assert rec["steps"] == one["steps"], f"{case.id}: rtol {rtol} wrote other steps"
        for k, v in _differences(case, one, rec, res[1], r).items():
            response[k] = max(response[k], v)
    floor = {k: one["step"] * ROUNDOFF * v for k, v in _scales(case, one, res[1]).items()}
    bad = []
    for k, v in ranks.items():
        bound = SENSITIVITY_FACTOR * max(response[k], floor[k])
        print(f"{case.id}: {k} differs by {v:.2e} on 1 and 2 ranks; perturbed solves on 1 rank "
              f"(rtol {', '.join(case.sensitivity)}) by up to {response[k]:.2e}; bound {bound:.2e}"
              + (f" (bound / measured {bound / v:.0f})" if v > 0 else ""))
        if not v <= bound:
            bad.append(f"{k} {v:.3e} > {bound:.2e}")
    assert not bad, f"{case.id}: " + "; ".join(bad)


@pytest.mark.mpi
@pytest.mark.parametrize("case", params())
def test_case_on_one_and_two_ranks(case, case_runs):
    outs = {n: case_runs.uninterrupted(case, n)[0] for n in (1, 2)}
    one, two = (last_record(outs[n], case.name) for n in (1, 2))
    assert one["steps"] == two["steps"], (one["steps"], two["steps"])
    for rec in (one, two):
        assert len(rec["particles"].get("gid", ())) == case.particles
    if case.sensitivity:
        _check_by_sensitivity(case, case_runs, outs, one, two)
        return
    dt = abs(one["time"] - two["time"]) / one["time"]
    diffs = field_differences(one, two, case.scales)
    levels = {}
    for k, bound in case.level_rtol.items():   # a uniform level (bounded apart) plus the shape
        a, b = one["fields"][k], two["fields"][k]
        scale = float(np.abs(a).max())
        levels[k] = (abs(float(np.mean(a - b))) / scale, bound)
        diffs[k] = relative_difference(a - np.mean(a - b), b)
    print(f"{case.id}: step {one['step']}, t {one['time']:.6g} s (relative difference {dt:.1e}); "
          + ", ".join(f"{k} {v:.2e}" for k, v in sorted(diffs.items())))
    time_rtol = case.ranks_rtol if case.time_rtol is None else case.time_rtol
    assert dt <= time_rtol, f"{case.id}: end times differ by {dt:.2e}"
    for k, (v, bound) in levels.items():
        print(f"{case.id}: field {k}'s level differs by {v:.2e} of its max (bound {bound:.1e}, bound / measured "
              f"{bound / v:.0f}); the rest, its shape, by {diffs[k]:.2e} (bound {case.ranks_bound(k):.1e})")
        assert v <= bound, f"{case.id}: field {k}'s level differs by {v:.3e} > {bound:.1e}"
    for k, v in diffs.items():
        bound = case.ranks_bound(k)
        assert v <= bound, f"{case.id}: field {k} differs by {v:.3e} > {bound:.1e}"
    if case.particles_rtol:
        own = {}
        if case.spin_from_velocity:   # registry.Case: r δω <= 2 δv at a contact
            p = one["particles"]
            ratio = float(np.abs(p["v"]).max() / (p["r"].min() * np.abs(p["omega"]).max()))
            own["omega"] = 2.0 * case.particles_rtol * ratio
            print(f"{case.id}: spins' bound 2 x {case.particles_rtol:.1e} x max|v| / (r_min max|omega|) "
                  f"= 2 x {case.particles_rtol:.1e} x {ratio:.2f} = {own['omega']:.2e}")
        check_particles_within(one, two, case.particles_rtol, case.id, own=own)
    if case.particles_rtol_fields or case.particles_atol:
        assert np.array_equal(np.sort(one["particles"]["gid"]), np.sort(two["particles"]["gid"]))
    part = {k: (relative_difference(_by_gid(one, k), _by_gid(two, k)), b) for k, b in case.particles_rtol_fields.items()}
    part.update({k: (float(np.abs(_by_gid(one, k) - _by_gid(two, k)).max()), b)
                 for k, b in case.particles_atol.items()})
    if case.displacement_rtol:   # positions as displacements from the first record, relative to the largest
        start = first_particles(outs[1], case.name)
        disp = float(np.linalg.norm(_by_gid(one, "x") - start, axis=1).max())
        part["x (displacement)"] = (float(np.abs(_by_gid(one, "x") - _by_gid(two, "x")).max()) / disp,
                                    case.displacement_rtol)
        print(f"{case.id}: the largest displacement on 1 rank {disp:.3e} m")
    res = {n: results(outs[n], case.name) for n in (1, 2)} if case.results_atol or case.results_rtol else {}
    got = {k: (abs(res[1][k] - res[2][k]), b) for k, b in case.results_atol.items()}
    got.update({k: (abs(res[1][k] - res[2][k]) / abs(res[1][k]), b) for k, b in case.results_rtol.items()})
    if part or got:
        print(f"{case.id}: particles " + ", ".join(f"{k} {v:.2e} (bound {b:.1e})" for k, (v, b) in part.items())
              + "; results " + ", ".join(f"{k} {v:.2e} (bound {b:.1e})" for k, (v, b) in got.items()))
    for k, (v, b) in {**part, **got}.items():
        print(f"{case.id}: {k} bound / measured {b / v:.0f}" if v > 0 else f"{case.id}: {k} equal")
        assert v < b, f"{case.id}: {k} differs by {v:.3e} > {b:.1e}"
    bad = [k for k in bitwise_differences(one, two)
           if (k.startswith("particles/") and case.particles_bitwise)
           or (k.startswith("fields/") and case.ranks_bound(k.split("/", 1)[1]) == 0.0)]
    assert not bad, f"{case.id}: differ bitwise: {bad}"
