"""The one reduction API (:mod:`cipedem.parallel.collectives`): sums, maxima and minima of
numbers and arrays against hand values on 1, 2 and 3 ranks, a NaN on any one rank winning a
maximum or minimum, and the grid's and the particle layer's methods being the same functions.

Rank r contributes x_r = (2, -1, 5)[r] and the array (x_r, 10 x_r, NaN on rank ``nan_rank``
only in the last entry), so on R ranks Σ x = (2, 1, 6)[R-1], max = (2, 2, 5), min = (2, -1, -1).
"""
import math

import numpy as np
import pytest

from cipedem.testing import run_mpi

X = (2.0, -1.0, 5.0)


def reduce_scene(nan_rank=0):
    from cipedem.parallel import collectives as co
    from cipedem.parallel.grid import Grid
    from cipedem.parallel.particles import ParticleLayer
    grid = Grid(n=(12, 12))
    layer = ParticleLayer.from_grid(grid)
    comm, r = grid.comm, grid.comm.rank
    x = X[r]
    a = np.array([x, 10 * x, math.nan if r == nan_rank else x])
    before = co.reductions()
    out = {"sum": co.allsum(comm, x), "max": co.allmax(comm, x), "min": co.allmin(comm, x),
           "isum": co.allsum(comm, int(x)), "imax": co.allmax(comm, int(x)),
           "bmin": co.allmin(comm, r != 1), "bsum": co.allsum(comm, True),
           "asum": co.allsum(comm, a), "amax": co.allmax(comm, a), "amin": co.allmin(comm, a),
           "nan_max": co.allmax(comm, math.nan if r == nan_rank else x),
           "nan_min": co.allmin(comm, math.nan if r == nan_rank else x)}
    inplace = a[:2].copy()
    same = co.allsum(comm, inplace, out=inplace) is inplace
    out["inplace"], out["same_object"] = inplace, np.array([same])
    out["count"] = np.array([co.reductions() - before])
    types = [type(out[k]).__name__ for k in ("sum", "isum", "imax", "bmin", "bsum")]
    out["types"] = np.array(types)
    methods = [grid.sum(a), grid.max(a), grid.min(a), layer.sum(a), layer.max(a), layer.min(a)]
    out["methods_equal"] = np.array([all(np.array_equal(m, f, equal_nan=True) for m, f in
                                         zip(methods, [out["asum"], out["amax"], out["amin"]] * 2))])
    return {k: np.asarray(v) for k, v in out.items()}


@pytest.mark.mpi
@pytest.mark.parametrize("nprocs, nan_rank", [(1, 0), (2, 0), (2, 1), (3, 2)])
def test_reductions_against_hand_values(nprocs, nan_rank):
    r = run_mpi(nprocs, "tests.parallel.test_collectives:reduce_scene", nan_rank=nan_rank)
    xs = X[:nprocs]
    print(nprocs, "ranks, NaN on rank", nan_rank, {k: r[k].tolist() for k in ("sum", "max", "min", "amax")})
    assert float(r["sum"]) == sum(xs) and float(r["max"]) == max(xs) and float(r["min"]) == min(xs)
    assert int(r["isum"]) == sum(int(x) for x in xs) and int(r["imax"]) == int(max(xs))
    assert bool(r["bmin"]) == (nprocs == 1) and int(r["bsum"]) == nprocs
    assert list(r["types"]) == ["float", "int", "int", "bool", "int"]
    np.testing.assert_array_equal(r["asum"][:2], [sum(xs), 10 * sum(xs)])
    np.testing.assert_array_equal(r["amax"][:2], [max(xs), 10 * max(xs)])
    np.testing.assert_array_equal(r["amin"][:2], [min(xs), 10 * min(xs)])
    # a NaN on one rank is the answer on all, whichever rank holds it
    assert np.isnan(r["asum"][2]) and np.isnan(r["amax"][2]) and np.isnan(r["amin"][2])
    assert np.isnan(r["nan_max"]) and np.isnan(r["nan_min"])
    np.testing.assert_array_equal(r["inplace"], [sum(xs), 10 * sum(xs)])
    assert bool(r["same_object"]) and bool(r["methods_equal"])
    assert int(r["count"]) == 13
