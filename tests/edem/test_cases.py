"""The DEM case scripts through their command line: a checkpoint written mid-run restarts
bit for bit (slow; the cantilever here, the other DEM cases in tests/cases/test_restart.py).
1 and 2 ranks bitwise the same: the registry's entries (tests/cases/registry.py;
tests/cases/test_ranks.py)."""
import os

import h5py
import numpy as np
import pytest

from cipedem.testing import run_script

pytestmark = [pytest.mark.slow, pytest.mark.mpi]

#: a checkpoint interval that leaves one checkpoint mid-run, the file, and the longer run
RESTART = {"cantilever": (["--checkpoint-interval", "3.9"], "cantilever_checkpoint.h5", [])}
FIELDS = ("x", "v", "omega", "theta", "n_bonds")


def final_particles(out, name):
    path = os.path.join(out, f"{name}.h5")
    assert os.path.exists(os.path.splitext(path)[0] + ".xmf")
    with h5py.File(path, "r") as f:
        last = sorted(f["steps"])[-1]
        g = f["steps"][last]["particles"]
        order = np.argsort(g["gid"][...])
        out = {k: g[k][...][order] for k in FIELDS}
        out["time"] = f["steps"][last].attrs["time"]
        return out


# granular_collapse and block_impact restart bit for bit in tests/cases/test_restart.py (1 and 2
# ranks, and 2 -> 1), which compares the whole file; their longer runs here (110 s) are not repeated
@pytest.mark.parametrize("case, ranks", [("cantilever", 1)])
def test_case_restarts_bit_for_bit(case, ranks, tmp_path):
    """Run with a checkpoint mid-run; restart from it (same rank count) and run to the end of
    an uninterrupted run: the end states agree bit for bit."""
    first, ck, longer = RESTART[case]
    a, b = str(tmp_path / "whole"), str(tmp_path / "restarted")
    run_script(ranks, f"cases/{case}.py", "--output", a, "--quiet", *first)
    ckpt = os.path.join(a, ck)
    with h5py.File(ckpt, "r") as f:
        t_ck = float(f.attrs["time"])
    run_script(ranks, f"cases/{case}.py", "--output", b, "--quiet", "--restart", ckpt, *longer)
    c = str(tmp_path / "uninterrupted")
    run_script(ranks, f"cases/{case}.py", "--output", c, "--quiet", *longer)
    r, u = final_particles(b, case), final_particles(c, case)
    print(f"{case} on {ranks} ranks: checkpoint at t = {t_ck:.6g} s, both end at t = {u['time']:.6g} s")
    assert r["time"] == u["time"] and t_ck < u["time"]
    for k in FIELDS:
        assert r[k].tobytes() == u[k].tobytes(), f"{case}: {k} differs after the restart"
