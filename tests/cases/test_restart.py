"""Checkpoint and restart of every case script.

Each case of :data:`tests.cases.registry.CASES` runs briefly with ``--checkpoint-interval``;
the driver rewrites ``OUTPUT/NAME_checkpoint.h5`` at the first step on or past each multiple
of the interval, so after the run it holds the last one, written mid-run.  A run restarted
from it with ``--restart`` (same options, a fresh ``--output``) must end as the uninterrupted
run did:

* on the same rank count (1 and 2), bit for bit: every field and particle of the last
  output record, the results JSON, and the sensors' samples (HDF5 ``/sensors``);
* from a checkpoint written on 2 ranks, restarted on 1: to round-off where no iterative
  solve enters (the tracers: bitwise) and to the pressure solver's tolerance where it does
  (``-pressure_ksp_rtol 1e-12``; bound 5e-11 relative max difference).

Measured: on 1 and on 2 ranks every case restarts bit for bit (fields, particles, results
JSON, sensors).  2 -> 1 ranks (checkpoint at step 33-36 of 40), relative max differences:

    dam_break (THINC)     t 5.5e-15  u 5.0e-12  v 8.4e-12  p 2.1e-12  liquid 3.4e-13
    dam_break (level set) t 1.0e-15  u 2.1e-12  v 5.9e-12  p 9.9e-13  levelset 6.0e-14
    hydrostatic_tank      0 (bitwise, as it happens: 7 steps of still water)
    hydrostatic_tank open u, v 8.5e-13 m/s  p 4.9e-13  liquid 1.0e-13
    tracer_swirl          bitwise (fields and the 701 tracers)
    granular_collapse, block_impact   bitwise (DEM only)
    concave_body (a)      u 1.5e-13  v 4.7e-14  p 2.0e-14; particles 1.3e-12 (omega)
    elastic_plate (slow)  u 1.5e-12  v 1.7e-12  p 1.7e-13; particles 2.4e-12 (omega)

Two fixes made these pass: the fluid's checkpoint lacked the open sides' boundary faces
(restart 1 -> 1 was off by 1e-8 in t and 3e-3 in u after 6 steps), and the driver's lacked
the sensors' samples (a restarted tank reported u_max_run and surface_error of the
restarted part only).
"""
import h5py
import numpy as np
import pytest

from tests.cases.helpers import (bitwise_differences, field_differences, last_record, check_particles_within,
                                 results, run_case, sensors)
from tests.cases.registry import params

def _checkpoint(out, case):
    path = out / f"{case.name}_checkpoint.h5"
    with h5py.File(path, "r") as f:
        return path, int(f.attrs["step"]), float(f.attrs["time"])


def _restart(case, case_runs, nprocs_from, nprocs_to, out):
    first, _ = case_runs.uninterrupted(case, nprocs_from)
    path, step, t = _checkpoint(first, case)
    whole = last_record(first, case.name)
    assert 0 < step < whole["step"], f"{case.id}: checkpoint at step {step}, run ends at {whole['step']}"
    run_case(nprocs_to, case.script, out, *case.args, *case_runs.solver(case),
             "--checkpoint-interval", case.checkpoint_interval, "--restart", path)
    again = last_record(out, case.name)
    print(f"{case.id}: checkpoint at step {step} (t = {t:.6g} s) of {whole['step']}, "
          f"{nprocs_from} -> {nprocs_to} rank(s)")
    assert again["step"] == whole["step"]
    assert len(whole["particles"].get("gid", ())) == len(again["particles"].get("gid", ())) == case.particles
    return first, whole, again


def _sensor_differences(a, b):
    bad = []
    for s in sorted(set(a) | set(b)):
        for c in sorted(set(a.get(s, {})) | set(b.get(s, {}))):
            x, y = a.get(s, {}).get(c), b.get(s, {}).get(c)
            if x is None or y is None or x.shape != y.shape or not np.array_equal(x.view(np.uint8), y.view(np.uint8)):
                bad.append(f"{s}/{c}")
    return bad


@pytest.mark.mpi
@pytest.mark.parametrize("nprocs", [1, 2])
@pytest.mark.parametrize("case", params(restart=True))
def test_restart_is_bit_identical(case, nprocs, case_runs, tmp_path):
    first, whole, again = _restart(case, case_runs, nprocs, nprocs, tmp_path)
    assert abs(whole["time"] - again["time"]) == 0.0, (whole["time"], again["time"])
    assert not bitwise_differences(whole, again), f"{case.id}: differ: {bitwise_differences(whole, again)}"
    assert results(first, case.name) == results(tmp_path, case.name)
    bad = _sensor_differences(sensors(first, case.name), sensors(tmp_path, case.name))
    assert not bad, f"{case.id}: sensors differ: {bad}"


@pytest.mark.mpi
@pytest.mark.parametrize("case", params(restart=True))
def test_restart_on_another_rank_count(case, case_runs, tmp_path):
    _, whole, again = _restart(case, case_runs, 2, 1, tmp_path)
    diffs = field_differences(whole, again, case.scales)
    dt = abs(whole["time"] - again["time"]) / whole["time"]
    print(f"{case.id}: 2 -> 1 ranks: t {dt:.1e}, " + ", ".join(f"{k} {v:.2e}" for k, v in sorted(diffs.items())))
    assert dt <= case.restart_rtol
    for k, v in diffs.items():
        assert v <= case.restart_rtol, f"{case.id}: field {k} differs by {v:.3e} > {case.restart_rtol:.1e}"
    if case.particles_rtol:
        check_particles_within(whole, again, case.particles_rtol, f"{case.id}: 2 -> 1 ranks")
    bad = [k for k in bitwise_differences(whole, again)
           if (k.startswith("particles/") and not case.particles_rtol) or case.restart_rtol == 0.0]
    assert not bad, f"{case.id}: differ bitwise: {bad}"
