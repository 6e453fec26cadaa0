"""1 vs 2 (and 3) ranks: bitwise identical particles after 1,000 steps (docs/architecture.md, Parallel design)."""
import numpy as np
import pytest

from cipedem.testing import run_mpi

pytestmark = pytest.mark.mpi


def compare(target, nprocs=2, **kw):
    r1 = run_mpi(1, target, **kw)
    r2 = run_mpi(nprocs, target, **kw)
    assert len(r2["n_local"]) == nprocs and np.all(r2["n_local"] > 0), "every rank must own particles"
    for k in ("x", "v", "omega"):
        assert r1[k].tobytes() == r2[k].tobytes(), f"{k} differs between 1 and {nprocs} ranks"
    return r1, r2


@pytest.mark.parametrize("nprocs", [2, 3])
def test_granular_collapse_bitwise_1_vs_n_ranks(nprocs):
    """A rank boundary cuts the column in the middle (with 3 ranks, a second one 2 d further,
    so a block is narrower than two ghost layers), so grains migrate and touch across it."""
    compare("tests.edem.scenes:granular_run", nprocs=nprocs, steps=1000, split=0.5)


@pytest.mark.parametrize("nprocs", [2, 3])
def test_balanced_blocks_bitwise(nprocs):
    """The rank blocks start at the column's right edge (rank 0 owns nearly all) and follow
    the particles at the rebuilds (balance=True): the same bits as on one rank, the counts
    evened out; on two ranks the rebuild decision travels with the ghost refresh."""
    r1, r2 = compare("tests.edem.scenes:granular_run", nprocs=nprocs, steps=1500, split=0.9, balance=True)
    assert r2["n_balanced"][0] >= 1
    n = r2["n_local"]
    assert n.max() <= 1.3 * n.sum() / nprocs, n
    if nprocs == 2:
        assert r2["complete"][0]


@pytest.mark.parametrize("nprocs,margin", [(2, 0.002), (3, 0.0005)])
def test_migration_margin_bitwise(nprocs, margin):
    """Particles may stay up to ``migrate_margin`` outside their rank's block (the ghost
    layer that much wider): the same bits as on one rank, with owned particles outside their
    block at rebuilds, never farther than the margin (on 3 ranks the middle block is 2 d =
    4 mm wide and the ghost layer 3.02 mm, which leaves room for 0.98 mm)."""
    r1, r2 = compare("tests.edem.scenes:granular_run", nprocs=nprocs, steps=1500, split=0.5, margin=margin)
    outside, used = float(r2["outside"][0]), float(r2["margin"][0])
    print(f"{nprocs} ranks, margin {used:.4g} m: an owned centre lay up to {outside:.4g} m outside its block")
    assert used == margin
    assert 0.0 < outside <= margin


def test_migration_margin_wider_than_the_block_is_refused():
    """3 ranks, a 4 mm block: a 2 mm margin plus the 3.02 mm ghost layer would reach past
    the neighbour block; the error names the parameter before any step."""
    with pytest.raises(RuntimeError, match="ghost_width \\+ migrate_margin = 0.00502 m exceeds the narrowest rank block 0.004 m"):
        run_mpi(3, "tests.edem.scenes:granular_run", steps=1, split=0.5, margin=0.002)


@pytest.mark.parametrize("nprocs", [2, 3])
def test_bonded_block_crossing_ranks_bitwise(nprocs):
    """A bonded block flies across the rank boundary, hits the floor and loses bonds."""
    r1, r2 = compare("tests.edem.scenes:block_run", nprocs=nprocs, steps=1000)
    assert np.array_equal(r1["bonds"], r2["bonds"])
    assert r1["bonds"][0] < 500          # bonds broke (the block starts with 537)


def test_rank_without_particles():
    """The column lies in rank 0's half: rank 1 owns nothing and still joins every step."""
    r1 = run_mpi(1, "tests.edem.scenes:granular_run", steps=300)
    r2 = run_mpi(2, "tests.edem.scenes:granular_run", steps=300)
    assert list(r2["n_local"]) == [450, 0]
    for k in ("x", "v", "omega"):
        assert r1[k].tobytes() == r2[k].tobytes()
