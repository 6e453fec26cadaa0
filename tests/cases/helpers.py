"""Run a case script through its command line and read what it wrote (results JSON, the
last HDF5 record, the sensors), for the tests of tests/cases and tests/fluid.

Tests never import a case: they run ``cases/NAME.py`` under ``mpiexec -n N``
(:func:`cipedem.testing.run_script`) into a fresh output directory and read its files.
"""
from __future__ import annotations

import json
import os
import re

import h5py
import numpy as np

from cipedem.testing import run_script


def run_case(nprocs, name, out, *args, quiet=True):
    """``cases/NAME.py --output OUT [--quiet] ARGS`` on ``nprocs`` ranks; returns the finished
    process (stdout, stderr) and raises with its output if it failed."""
    extra = ("--quiet",) if quiet else ()
    return run_script(nprocs, f"cases/{name}.py", "--output", str(out), *extra, *map(str, args))


def results(out, name):
    """``OUT/NAME_results.json`` as a dict."""
    with open(os.path.join(str(out), f"{name}_results.json")) as fh:
        return json.load(fh)


def last_record(out, name):
    """The last output record of ``OUT/NAME.h5``: ``{'time', 'step', 'fields': {...},
    'particles': {...}}`` (particles as written: sorted by global id)."""
    with h5py.File(os.path.join(str(out), f"{name}.h5"), "r") as f:
        steps = f["steps"]
        rec = steps[sorted(steps)[-1]]
        fields = {k: rec["fields"][k][...] for k in rec["fields"]} if "fields" in rec else {}
        parts = {k: rec["particles"][k][...] for k in rec["particles"]} if "particles" in rec else {}
        return {"time": float(rec.attrs["time"]), "step": int(rec.attrs["step"]), "fields": fields,
                "particles": parts, "steps": [int(s) for s in steps]}


def sensors(out, name):
    """``/sensors/NAME/COLUMN`` of ``OUT/NAME.h5`` (full precision, unlike the CSVs)."""
    with h5py.File(os.path.join(str(out), f"{name}.h5"), "r") as f:
        return {s: {c: f["sensors"][s][c][...] for c in f["sensors"][s]} for s in f.get("sensors", {})}


def relative_difference(a, b, floor=0.0):
    """max |a - b| / max(max |a|, floor) (the plain max difference if both are zero)."""
    a, b = np.asarray(a, dtype=float), np.asarray(b, dtype=float)
    assert a.shape == b.shape, (a.shape, b.shape)
    scale = max(float(np.abs(a).max()), floor)
    d = float(np.abs(a - b).max())
    return d / scale if scale > 0 else d


def field_differences(rec_a, rec_b, scales=None):
    """``{field: relative max difference}`` of two records' fields (same names required);
    ``scales``: denominator floors by field (a vector field takes its components')."""
    assert sorted(rec_a["fields"]) == sorted(rec_b["fields"]), (sorted(rec_a["fields"]), sorted(rec_b["fields"]))
    scales = dict(scales or {})
    if "u" in scales:
        scales.setdefault("velocity", scales["u"])
    return {k: relative_difference(rec_a["fields"][k], rec_b["fields"][k], scales.get(k, 0.0)) for k in rec_a["fields"]}


def particle_differences(rec_a, rec_b):
    """``{field: relative max difference}`` of two records' real-valued particle fields (the
    integer ones, ids and bond counts, must be equal: listed with difference inf if not)."""
    pa, pb = rec_a["particles"], rec_b["particles"]
    assert sorted(pa) == sorted(pb), (sorted(pa), sorted(pb))
    out = {}
    for k in pa:
        a, b = np.asarray(pa[k]), np.asarray(pb[k])
        if a.dtype.kind in "iub":
            out[k] = 0.0 if a.shape == b.shape and np.array_equal(a, b) else float("inf")
        else:
            out[k] = relative_difference(a, b) if a.size else 0.0
    return out


def check_particles_within(rec_a, rec_b, rtol, label, own=None):
    """Assert each real-valued particle field of two records agrees within ``rtol`` (relative
    max difference; ``own``: a field's own bound instead) and the integer ones exactly; prints
    the differences."""
    pd, own = particle_differences(rec_a, rec_b), dict(own or {})
    print(f"{label}: particles " + ", ".join(f"{k} {v:.2e}" for k, v in sorted(pd.items()))
          + "".join(f"; {k} bound {b:.2e} (bound / measured {b / pd[k]:.0f})" for k, b in own.items() if pd.get(k)))
    over = {k: v for k, v in pd.items() if v > own.get(k, rtol)}
    assert not over, f"{label}: particle fields differ by more than {rtol:.0e} ({own}): {over}"


def first_particles(out, name):
    """The particles' positions in the first output record of ``OUT/NAME.h5``, by global id."""
    with h5py.File(os.path.join(str(out), f"{name}.h5"), "r") as f:
        steps = f["steps"]
        p = steps[sorted(steps)[0]]["particles"]
        return p["x"][...][np.argsort(p["gid"][...])]


def bitwise_equal(a, b):
    a, b = np.ascontiguousarray(a), np.ascontiguousarray(b)
    return a.shape == b.shape and a.dtype == b.dtype and np.array_equal(a.view(np.uint8), b.view(np.uint8))


def bitwise_differences(rec_a, rec_b):
    """Names of the fields and particle fields that differ bitwise (empty: identical)."""
    bad = [f"fields/{k}" for k in set(rec_a["fields"]) | set(rec_b["fields"])
           if not bitwise_equal(rec_a["fields"].get(k, np.zeros(0)), rec_b["fields"].get(k, np.zeros(0)))]
    bad += [f"particles/{k}" for k in set(rec_a["particles"]) | set(rec_b["particles"])
            if not bitwise_equal(rec_a["particles"].get(k, np.zeros(0)), rec_b["particles"].get(k, np.zeros(0)))]
    return bad


_PAIR = re.compile(r"(\w+)=(\S+)")


def diagnostics_lines(text):
    """The driver's diagnostics lines (``step=... t=... key=value ...``) of a log, parsed:
    a list of ``{key: str}`` in order (values as printed, so a test may compare them exactly)."""
    rows = []
    for line in text.splitlines():
        line = line.strip()
        if line.startswith("step="):
            rows.append(dict(_PAIR.findall(line)))
    return rows
