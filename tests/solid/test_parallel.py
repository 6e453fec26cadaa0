"""1 vs 2 ranks: bitwise identical particles after 1,000 steps (DESIGN.md §4.2)."""
import numpy as np
import pytest

from cipedem.testing import run_mpi

pytestmark = pytest.mark.mpi


def compare(target, **kw):
    r1 = run_mpi(1, target, **kw)
    r2 = run_mpi(2, target, **kw)
    assert len(r2["n_local"]) == 2 and np.all(r2["n_local"] > 0), "both ranks must own particles"
    for k in ("x", "v", "omega"):
        assert r1[k].tobytes() == r2[k].tobytes(), f"{k} differs between 1 and 2 ranks"
    return r1, r2


def test_granular_collapse_bitwise_1_vs_2_ranks():
    """The rank boundary cuts the column in the middle, so grains migrate and contact across it."""
    compare("tests.solid.scenes:granular_run", steps=1000, split=0.5)


def test_bonded_block_crossing_ranks_bitwise():
    """A bonded block flies across the rank boundary, hits the floor and loses bonds."""
    r1, r2 = compare("tests.solid.scenes:block_run", steps=1000)
    assert np.array_equal(r1["bonds"], r2["bonds"])
    assert r1["n_local"][0] > 0 and r2["n_local"][1] > 0
