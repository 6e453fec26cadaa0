"""The case scripts run on 1 and 2 ranks, write HDF5 + XDMF, and agree bitwise (slow)."""
import os

import h5py
import numpy as np
import pytest

from cipedem.testing import run_script

pytestmark = [pytest.mark.slow, pytest.mark.mpi]


def final_particles(out, name):
    path = os.path.join(out, f"{name}.h5")
    assert os.path.exists(os.path.splitext(path)[0] + ".xmf")
    with h5py.File(path, "r") as f:
        last = sorted(f["steps"])[-1]
        g = f["steps"][last]["particles"]
        order = np.argsort(g["gid"][...])
        return {k: g[k][...][order] for k in ("x", "v")}


@pytest.mark.parametrize("case", ["cantilever", "granular_collapse", "block_impact"])
def test_case_runs_on_1_and_2_ranks(case, tmp_path):
    out = []
    for n in (1, 2):
        d = str(tmp_path / f"n{n}")
        run_script(n, f"cases/{case}.py", "--output", d, "--quiet")
        out.append(final_particles(d, case))
    for k in ("x", "v"):
        assert out[0][k].tobytes() == out[1][k].tobytes(), f"{case}: {k} differs on 1 and 2 ranks"
