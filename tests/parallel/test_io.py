"""Parallel HDF5: write-then-read exactness, the XDMF index resolved by a real reader, and
checkpoints written on 2 ranks restarting on 2 and on 1 rank with identical state."""
import os
import xml.etree.ElementTree as ET

import h5py
import numpy as np
import pytest

from cipedem.testing import run_mpi

FIELDS = {"u": ("x", "u"), "v": ("y", "v"), "p": ("c", "p"), "phi": ("c", "levelset")}


def _state(grid, comm, empty_rank=1):
    """Fields with distinct values and particles that all live on rank 0's block (rank 1 has none)."""
    from cipedem.parallel.particles import ParticleLayer, ParticleSet
    fields = {k: grid.field(k, loc, kind) for k, (loc, kind) in FIELDS.items()}
    X, Y = grid.cell_centres()
    for m, f in enumerate(fields.values()):
        f.a[...] = np.sin(3 * X + m) * np.cos(2 * Y) + m
    grid.halo(*fields.values())
    ps = ParticleSet(comm, fields={"v": (np.float64, (2,)), "omega": np.float64, "mat": np.int32},
                     pair_fields={"e": (np.float64, (2,)), "intact": np.int8})
    layer = ParticleLayer.from_grid(grid)
    if comm.rank == 0:
        k = 37
        rng = np.random.default_rng(5)
        (xl, xh), (yl, yh) = layer._boxes[0]
        x = np.column_stack((rng.uniform(xl, xh, k), rng.uniform(yl, yh, k)))
        ps.append(gid=np.arange(k) * 3, x=x, v=rng.standard_normal((k, 2)), omega=rng.standard_normal(k),
                  mat=np.arange(k) % 4)
        c = np.arange(k) % 5
        m = int(c.sum())
        ps.set_pairs(np.concatenate(([0], np.cumsum(c))), gid=rng.integers(0, 99, m),
                     e=rng.standard_normal((m, 2)), intact=rng.integers(0, 2, m))
    layer.migrate(ps)
    return fields, ps, layer


def io_scene(path):
    from cipedem.io import Writer
    from cipedem.parallel.grid import Grid
    grid = Grid(n=(14, 10), extent=((0.0, 1.4), (-0.5, 0.5)))
    fields, ps, layer = _state(grid, grid.comm)
    with Writer(path, grid, vectors={"velocity": ("u", "v")}) as w:
        w.write(0, 0.0, fields, ps)
        ps["x"][: ps.n] += 0.01
        w.write(5, 0.25, fields, ps, particle_fields=["v", "omega"])
    out = {"nparticles_rank": np.array(grid.comm.allgather(ps.n))}
    for k, f in fields.items():
        out["field_" + k] = _gather_centred(grid, f)
    g = layer.gather(ps, ["x", "v", "omega"])
    out.update({"p_" + k: v for k, v in g.items()})
    return out


def _gather_centred(grid, f):
    from cipedem.io.hdf5 import centred
    return grid.gather_owned(centred(f))


@pytest.mark.mpi
@pytest.mark.parametrize("nprocs", [1, 2])
def test_write_then_read_is_exact(tmp_path, nprocs):
    path = str(tmp_path / "out" / "run.h5")
    r = run_mpi(nprocs, "tests.parallel.test_io:io_scene", path=path)
    if nprocs == 2:
        assert 0 in r["nparticles_rank"], "the test needs a rank that owns zero particles"
    with h5py.File(path, "r") as f:
        s0 = f["steps/00000000"]
        for k in FIELDS:
            np.testing.assert_array_equal(s0["fields"][k][...], r["field_" + k])
        vel = s0["fields/velocity"][...]
        assert vel.shape == (10, 14, 3)   # (u, v, 0): ParaView takes 3-component vectors
        np.testing.assert_array_equal(vel[..., 0], r["field_u"])
        np.testing.assert_array_equal(vel[..., 1], r["field_v"])
        assert not vel[..., 2].any()
        # particles are written sorted by gid, whatever the rank count
        np.testing.assert_array_equal(s0["particles/gid"][...], r["p_gid"])
        v = s0["particles/v"][...]
        assert v.shape == (37, 3) and not v[:, 2].any()
        np.testing.assert_array_equal(v[:, :2], r["p_v"])
        s5 = f["steps/00000005"]
        assert s5.attrs["time"] == 0.25
        np.testing.assert_array_equal(s5["particles/gid"][...], r["p_gid"])
        np.testing.assert_array_equal(s5["particles/x"][...], r["p_x"])
        assert set(s5["particles"].keys()) == {"gid", "x", "v", "omega"}
        assert f["xdmf/vertex"][...].tolist() == list(range(37))
    _check_xdmf(path.replace(".h5", ".xmf"), nsteps=2)


def _check_xdmf(xmf, nsteps):
    """Parse the XDMF index and resolve every DataItem it points at with h5py."""
    root = ET.parse(xmf).getroot()
    assert root.tag == "Xdmf"
    dom = root.find("Domain")
    colls = {g.get("Name"): g for g in dom.findall("Grid")}
    assert set(colls) == {"grid", "particles"}
    resolved = 0
    for name, coll in colls.items():
        assert coll.get("CollectionType") == "Temporal"
        times = [float(g.find("Time").get("Value")) for g in coll.findall("Grid")]
        assert len(times) == nsteps and times == sorted(times)
        for g in coll.findall("Grid"):
            topo = g.find("Topology")
            for item in g.iter("DataItem"):
                dims = tuple(int(d) for d in item.get("Dimensions").split())
                if item.get("ItemType") == "HyperSlab":
                    continue
                if item.get("Format") == "HDF":
                    fname, dset = item.text.strip().split(":")
                    with h5py.File(os.path.join(os.path.dirname(xmf), fname), "r") as f:
                        shape = f[dset].shape
                        # a cell attribute is declared one layer thick: (1, ny, nx, ...)
                        assert shape == dims or (1,) + shape == dims, (dset, shape, dims)
                        dt = f[dset].dtype
                    # the reader takes the bytes by NumberType and Precision: they must match
                    kind = {"f": "Float", "i": "Char" if dt.itemsize == 1 else "Int", "u": "UChar"}[dt.kind]
                    assert (item.get("NumberType"), item.get("Precision")) == (kind, str(dt.itemsize)), dset
                    resolved += 1
                else:
                    assert len(item.text.split()) == int(np.prod(dims))
            if name == "grid":
                nz1, ny1, nx1 = (int(d) for d in topo.get("Dimensions").split())
                assert topo.get("TopologyType") == "3DCoRectMesh" and nz1 == 2
                for at in g.findall("Attribute"):
                    d = tuple(int(v) for v in at.find("DataItem").get("Dimensions").split())
                    assert d[:3] == (1, ny1 - 1, nx1 - 1)
            else:
                n = int(topo.get("NumberOfElements"))
                assert tuple(int(v) for v in g.find("Geometry/DataItem").get("Dimensions").split()) == (n, 2)
    assert resolved >= 2 * (len(FIELDS) + 1) + 4
    ints = [it for it in root.iter("DataItem") if it.get("NumberType") == "Int" and it.get("Precision") == "4"]
    assert ints, "the int32 particle field must be declared Int 4"


def checkpoint_write(path):
    from cipedem.io import write_checkpoint
    from cipedem.parallel.grid import Grid
    grid = Grid(n=(14, 10), extent=((0.0, 1.4), (-0.5, 0.5)))
    fields, ps, layer = _state(grid, grid.comm)
    write_checkpoint(path, grid, fields, ps, time=1.25, step=42)
    return _full_state(grid, fields, ps, layer, 1.25, 42)


def checkpoint_read(path):
    from cipedem.io import read_checkpoint
    from cipedem.parallel.grid import Grid
    from cipedem.parallel.particles import ParticleLayer, ParticleSet
    grid = Grid(n=(14, 10), extent=((0.0, 1.4), (-0.5, 0.5)))
    fields = {k: grid.field(k, loc, kind) for k, (loc, kind) in FIELDS.items()}
    ps = ParticleSet(grid.comm, fields={"v": (np.float64, (2,)), "omega": np.float64, "mat": np.int32},
                     pair_fields={"e": (np.float64, (2,)), "intact": np.int8})
    layer = ParticleLayer.from_grid(grid)
    t, step = read_checkpoint(path, grid, fields, ps, layer)
    return _full_state(grid, fields, ps, layer, t, step)


def _full_state(grid, fields, ps, layer, t, step):
    out = {"time": t, "step": step}
    for k, f in fields.items():
        out["f_" + k] = grid.gather(f)
    g = layer.gather(ps, ["x", "v", "omega", "mat"])
    out.update({"p_" + k: v for k, v in g.items()})
    # pair lists, ordered by owner gid
    gid = np.concatenate(grid.comm.allgather(ps.owned("gid")))
    cnt = np.concatenate(grid.comm.allgather(ps.pairs.counts()))
    cols = {k: np.concatenate(grid.comm.allgather(v)) for k, v in ps.pairs.cols.items()}
    order = np.argsort(gid)
    ptr = np.concatenate(([0], np.cumsum(cnt)))
    rows = np.concatenate([np.arange(ptr[i], ptr[i + 1]) for i in order]) if len(order) else np.zeros(0, int)
    out["pair_count"] = cnt[order]
    out.update({"pair_" + k: v[rows] for k, v in cols.items()})
    return out


@pytest.mark.mpi
def test_checkpoint_restarts_on_two_and_one_ranks(tmp_path):
    path = str(tmp_path / "ck.h5")
    w = run_mpi(2, "tests.parallel.test_io:checkpoint_write", path=path)
    for nprocs in (2, 1):
        r = run_mpi(nprocs, "tests.parallel.test_io:checkpoint_read", path=path)
        assert set(r) == set(w)
        for k in w:
            np.testing.assert_array_equal(r[k], w[k], err_msg=f"{k} differs after restart on {nprocs} rank(s)")
    assert len(w["p_gid"]) == 37 and int(w["pair_count"].sum()) > 0
