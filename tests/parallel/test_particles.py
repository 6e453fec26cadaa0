"""Particle migration and ghost layers on 1-3 ranks: no particle lost or duplicated, every
payload byte kept, every rank's ghost set exactly the particles within the width of its block."""
import numpy as np
import pytest

from cipedem.testing import run_mpi

N = 400


def _reference(seed=3):
    """The same particle population on every rank: positions, payload and pair lists by gid."""
    rng = np.random.default_rng(seed)
    x = rng.uniform([-0.05, 0.0], [1.05, 0.8], size=(N, 2))  # some just outside the domain
    gid = rng.permutation(N).astype(np.int64) * 7 + 11          # sparse, unordered ids
    payload = rng.integers(-2**62, 2**62, size=(N, 3)).astype(np.int64)
    flag = rng.integers(0, 2, N).astype(np.int8)
    count = rng.integers(0, 6, N)
    ptr = np.concatenate(([0], np.cumsum(count)))
    pg = rng.integers(0, 10**9, ptr[-1]).astype(np.int64)
    pe = rng.standard_normal((ptr[-1], 2))
    pok = rng.integers(0, 2, ptr[-1]).astype(np.int8)
    return dict(x=x, gid=gid, payload=payload, flag=flag, ptr=ptr, pg=pg, pe=pe, pok=pok)


def _make(comm, ref, start_rank):
    from cipedem.parallel.particles import ParticleSet
    ps = ParticleSet(comm, fields={"payload": (np.int64, (3,)), "flag": np.int8, "v": (np.float64, (2,))},
                     pair_fields={"e": (np.float64, (2,)), "intact": np.int8})
    # Scatter the initial particles to ranks round-robin, far from their owners.
    mine = np.nonzero(np.arange(N) % comm.size == (comm.rank + start_rank) % comm.size)[0]
    ps.append(gid=ref["gid"][mine], x=ref["x"][mine], payload=ref["payload"][mine],
              flag=ref["flag"][mine], v=ref["x"][mine] * 3.0)
    ptr = ref["ptr"]
    rows = np.concatenate([np.arange(ptr[i], ptr[i + 1]) for i in mine]) if len(mine) else np.zeros(0, int)
    cnt = ptr[mine + 1] - ptr[mine]
    ps.set_pairs(np.concatenate(([0], np.cumsum(cnt))), gid=ref["pg"][rows], e=ref["pe"][rows],
                 intact=ref["pok"][rows])
    return ps


def migration_scene(width=0.12, shift=0.0, proc_sizes=None):
    from cipedem.parallel.grid import Grid
    from cipedem.parallel.particles import ParticleLayer
    grid = Grid(n=(20, 16), extent=((0.0, 1.0), (0.0, 0.8)), proc_sizes=tuple(proc_sizes) if proc_sizes else None)
    layer = ParticleLayer.from_grid(grid)
    ref = _reference()
    ps = _make(grid.comm, ref, start_rank=1)
    ps["x"][:, 0] += shift
    layer.migrate(ps)
    comm = grid.comm
    x = ps.owned("x")
    out = {}
    out["misplaced"] = layer.sum(int(np.sum(layer.owner_of(x) != comm.rank)))
    out["sorted"] = layer.min(int(np.all(np.diff(ps.owned("gid")) > 0)))
    # Every particle once, with its payload and pair rows byte for byte.
    g = layer.gather(ps, ["x", "payload", "flag", "v"])
    order = np.argsort(ref["gid"])
    out["gid_equal"] = int(np.array_equal(g["gid"], ref["gid"][order]))
    xr = ref["x"][order].copy()
    xr[:, 0] += shift
    out["payload_equal"] = int(np.array_equal(g["payload"], ref["payload"][order])
                               and np.array_equal(g["flag"], ref["flag"][order])
                               and np.array_equal(g["x"].view(np.uint8), xr.view(np.uint8))
                               and np.array_equal(g["v"], ref["x"][order] * 3.0))
    # pair rows: per particle, compare its CSR segment with the reference segment
    gid_to_ref = {int(v): i for i, v in enumerate(ref["gid"])}
    idx = np.array([gid_to_ref[int(v)] for v in ps.owned("gid")], dtype=np.int64)
    rows_ref = np.concatenate([np.arange(ref["ptr"][i], ref["ptr"][i + 1]) for i in idx]) if len(idx) else np.zeros(0, int)
    ok = (np.array_equal(np.diff(ps.pairs.ptr), ref["ptr"][idx + 1] - ref["ptr"][idx])
          and np.array_equal(ps.pairs["gid"], ref["pg"][rows_ref])
          and np.array_equal(ps.pairs["e"], ref["pe"][rows_ref])
          and np.array_equal(ps.pairs["intact"], ref["pok"][rows_ref]))
    out["pairs_equal"] = layer.min(int(ok))
    out["count"] = ps.global_count()
    # Ghosts: exactly the other ranks' particles within `width` of this block.
    plan = layer.build_ghosts(ps, width, fields=("v", "payload"))
    allx = np.concatenate(comm.allgather(ps.owned("x")))
    allg = np.concatenate(comm.allgather(ps.owned("gid")))
    allrank = np.concatenate(comm.allgather(np.full(ps.n, comm.rank)))
    (xl, xh), (yl, yh) = layer.box
    d2 = np.maximum(np.maximum(xl - allx[:, 0], allx[:, 0] - xh), 0) ** 2 + \
         np.maximum(np.maximum(yl - allx[:, 1], allx[:, 1] - yh), 0) ** 2
    expect = np.sort(allg[(allrank != comm.rank) & (d2 <= width * width)])
    ghosts = ps["gid"][ps.n:]
    out["ghosts_exact"] = layer.min(int(np.array_equal(ghosts, expect)))
    out["ghost_count"] = layer.sum(ps.n_ghost)
    # Ghost payload equals the owner's, and a refresh brings new values.
    gx = dict(zip(allg.tolist(), range(len(allg))))
    j = np.array([gx[int(v)] for v in ghosts], dtype=np.int64)
    allp = np.concatenate(comm.allgather(ps.owned("payload")))
    out["ghost_payload"] = layer.min(int(np.array_equal(ps["payload"][ps.n:], allp[j])
                                         and np.array_equal(ps["x"][ps.n:], allx[j])))
    ps["v"][: ps.n] = ps.owned("x") * -5.0
    ps["payload"][: ps.n] += 1
    layer.refresh_ghosts(ps, plan, ("v", "payload"))  # two dtypes in one message
    out["refresh"] = layer.min(int(np.array_equal(ps["v"][ps.n:], allx[j] * -5.0)
                                   and np.array_equal(ps["payload"][ps.n:], allp[j] + 1)))
    out["nprocs"] = comm.size
    return out


@pytest.mark.mpi
@pytest.mark.parametrize("nprocs,proc_sizes", [(1, None), (2, (2, 1)), (2, (1, 2)), (3, (3, 1))])
def test_migration_and_ghosts(nprocs, proc_sizes):
    r = run_mpi(nprocs, "tests.parallel.test_particles:migration_scene", proc_sizes=proc_sizes)
    assert int(r["nprocs"]) == nprocs
    assert int(r["count"]) == N, "particles lost or duplicated"
    assert int(r["misplaced"]) == 0
    assert int(r["sorted"]) == 1, "owned particles must be in gid order after migration"
    assert int(r["gid_equal"]) == 1 and int(r["payload_equal"]) == 1 and int(r["pairs_equal"]) == 1
    assert int(r["ghosts_exact"]) == 1
    assert int(r["ghost_payload"]) == 1 and int(r["refresh"]) == 1
    if nprocs > 1:
        assert int(r["ghost_count"]) > 0


@pytest.mark.mpi
def test_migration_after_a_large_move():
    """A shift of a third of the domain sends particles past their neighbour ranks."""
    r = run_mpi(3, "tests.parallel.test_particles:migration_scene", shift=0.35, proc_sizes=(3, 1))
    assert int(r["count"]) == N and int(r["misplaced"]) == 0 and int(r["pairs_equal"]) == 1


def test_owner_of_follows_the_blocks():
    from mpi4py import MPI

    from cipedem.parallel.particles import ParticleLayer
    layer = ParticleLayer.__new__(ParticleLayer)
    layer.edges_x, layer.edges_y = np.array([0.0, 0.5, 1.0]), np.array([0.0, 0.3, 1.0])
    layer.px, layer.py = 2, 2
    x = np.array([[0.1, 0.1], [0.6, 0.1], [0.1, 0.5], [0.9, 0.9], [-1.0, 5.0], [0.5, 0.3]])
    np.testing.assert_array_equal(layer.owner_of(x), [0, 1, 2, 3, 2, 3])
    assert MPI.COMM_WORLD.size == 1
