"""Parallel HDF5 output, the XDMF index ParaView opens, and checkpoints.

One file per run, written collectively through h5py's MPI-IO driver (also on one rank
without ``mpiexec``; run/env.sh sets ``H5PY_ALWAYS_USE_MPI`` so Debian's h5py loads its MPI
build).  Every dataset is created by all ranks (metadata calls are collective) and written
with a collective transfer in which each rank selects its own part: its block of a grid
field (a hyperslab) or a block of particle rows.  A rank with nothing to write still joins
the collective write with an empty selection, so a rank with zero particles cannot hang the
run (Dedalus's lesson; STYLE.md §12).  Particles are written sorted by global id (each rank
sends its rows to the rank that writes their block), so an output file holds the same
bytes whatever the rank count; only the root attribute ``ranks`` says how many wrote it.

The layout of an output file, and what each dataset's attributes say, is
:data:`cipedem.io.meta.README` (stored in the file as the root attribute ``README``).  The
XDMF index beside it (``.xmf``) is read right by ParaView 5.11's three XDMF readers
(``XDMFReader``, ``Xdmf3ReaderS``, ``Xdmf3ReaderT``; tests/io/test_paraview.py): the grid is a
3D co-rectilinear mesh one cell thick ("2 ny+1 nx+1", ORIGIN_DXDYDZ, z from -min(dx, dy) to
0), so every reader places it in the x-y plane and reads its cell data (a 2DCoRectMesh lands
in the y-z plane; one point thick, XDMFReader drops every cell array); vectors have three
components;
particles are Polyvertex cells with an explicit connectivity (the Xdmf3 readers make no
cells from a Polyvertex topology without one) taken from ``/xdmf/vertex``.

A checkpoint holds the complete state instead: fields at their own staggered positions
(without ghosts, so its layout does not depend on the decomposition), every particle field,
the pair list as per-particle counts plus the concatenated rows, the time and step counter.
It restarts on any rank count (:func:`read_checkpoint`).
"""
from __future__ import annotations

import datetime
import json
import os
import xml.etree.ElementTree as ET
from typing import Dict, Iterable, Optional

import h5py
import numpy as np

from ..parallel.collectives import (exchange_rows, exchanged_counts, from_root, gathered, gathered_rows,
                                    offset_and_total)
from ..parallel.grid import Field, Grid
from ..parallel.particles import ParticleLayer, ParticleSet
from . import meta


#: files whose write failed (a full disk): never closed again, for HDF5 crashes when it closes
#: a file whose flush failed (a segfault, in the write's clean-up or at exit); the driver
#: ends the process without Python's exit handlers then
_ABANDONED = []


def abandon(f) -> None:
    """Keep ``f`` (an h5py File whose write failed) open and referenced for good."""
    if f is not None:
        _ABANDONED.append(f)


def abandoned() -> bool:
    """Whether a file was abandoned (then the process must end by ``os._exit``)."""
    return bool(_ABANDONED)


def _open(path: str, mode: str, comm) -> h5py.File:
    if not h5py.get_config().mpi:
        raise RuntimeError("h5py was loaded without MPI: source run/env.sh (H5PY_ALWAYS_USE_MPI=1)")
    return h5py.File(path, mode, driver="mpio", comm=comm)


def _selection(ds, start, buf: np.ndarray):
    """File and memory spaces and a collective transfer list for ``buf`` at ``start``.

    An empty ``buf`` selects nothing (and gets a one-row dummy buffer), so the rank still
    takes part in the collective call."""
    fs = ds.id.get_space()
    if buf.size:
        fs.select_hyperslab(tuple(int(s) for s in start), tuple(buf.shape))
        ms = h5py.h5s.create_simple(tuple(buf.shape))
    else:
        fs.select_none()
        buf = np.zeros((1,) + tuple(ds.shape[1:]), dtype=ds.dtype)
        ms = h5py.h5s.create_simple(buf.shape)
        ms.select_none()
    dxpl = h5py.h5p.create(h5py.h5p.DATASET_XFER)
    dxpl.set_dxpl_mpio(h5py.h5fd.MPIO_COLLECTIVE)
    return fs, ms, dxpl, buf


def _collective_write(ds, start, arr: np.ndarray) -> None:
    """Write ``arr`` at offset ``start`` of ``ds`` collectively; an empty ``arr`` selects nothing."""
    fs, ms, dxpl, buf = _selection(ds, start, np.ascontiguousarray(arr, dtype=ds.dtype))
    ds.id.write(ms, fs, buf, dxpl=dxpl)


def _collective_read(ds, start, shape) -> np.ndarray:
    out = np.empty(shape, dtype=ds.dtype)
    if ds.size == 0:  # known to every rank: nobody reads
        return out
    fs, ms, dxpl, buf = _selection(ds, start, out)
    ds.id.read(ms, fs, buf, dxpl=dxpl)
    return out


def _write_block(group, name, grid: Grid, block: np.ndarray):
    ds = group.create_dataset(name, (grid.ny, grid.nx) + block.shape[2:], dtype=block.dtype)
    (i0, _), (j0, _) = grid.own
    _collective_write(ds, (j0, i0) + (0,) * (block.ndim - 2), block)
    return ds


def _write_rows(group, name, comm, rows: np.ndarray, offset: int, total: int):
    ds = group.create_dataset(name, (total,) + rows.shape[1:], dtype=rows.dtype)
    if total:  # every rank knows total, so all skip an empty dataset together
        _collective_write(ds, (offset,) + (0,) * (rows.ndim - 1), rows)
    return ds


def centred(f: Field) -> np.ndarray:
    """Owned values of a field at the cell centres (face fields averaged; halos must be filled)."""
    g = f.grid
    G, ym, xm = g.G, g.nyl, g.nxl
    a = f.a
    if f.loc == "x":
        return 0.5 * (a[G:G + ym, G:G + xm] + a[G:G + ym, G + 1:G + xm + 1])
    if f.loc == "y":
        return 0.5 * (a[G:G + ym, G:G + xm] + a[G + 1:G + ym + 1, G:G + xm])
    return a[G:G + ym, G:G + xm].copy()


def _with_z(a: np.ndarray) -> np.ndarray:
    """A 2-vector array (..., 2) as (..., 3) with z = 0 (ParaView's filters want 3 components)."""
    out = np.zeros(a.shape[:-1] + (3,), dtype=a.dtype)
    out[..., :2] = a
    return out


class _GidBlocks:
    """Where the owned particles go in a file sorted by gid: rank r writes rows
    [total·r/size, total·(r+1)/size), receiving them from their owners.

    The ranks exchange all gids (O(N) integers per record, once per output record, not per
    step); ties (a repeated gid) keep rank order, so no two rows collide."""

    def __init__(self, comm, gid: np.ndarray):
        self.comm, size = comm, comm.size
        n = len(gid)
        counts = np.array(gathered(comm, n), dtype=np.int64)
        self.total = int(counts.sum())
        self.offset = int(self.total * comm.rank // size)
        if size == 1:
            self.order = np.argsort(gid, kind="stable")
            return
        all_gid = gathered_rows(comm, gid, counts)
        rank_of = np.empty(self.total, dtype=np.int64)
        rank_of[np.argsort(all_gid, kind="stable")] = np.arange(self.total)
        start = int(counts[: comm.rank].sum())
        row = rank_of[start:start + n]
        bounds = self.total * np.arange(size + 1, dtype=np.int64) // size
        dest = np.searchsorted(bounds, row, side="right") - 1
        self.send_order = np.argsort(dest, kind="stable")
        self.scounts = np.bincount(dest, minlength=size).astype(np.int64)
        self.rcounts = exchanged_counts(comm, self.scounts)
        got = exchange_rows(comm, row[self.send_order], self.scounts, self.rcounts)
        self.recv_order = np.argsort(got, kind="stable")

    def rows(self, a: np.ndarray) -> np.ndarray:
        """This rank's block of the sorted file rows of the owned array ``a``."""
        if self.comm.size == 1:
            return a[self.order]
        return exchange_rows(self.comm, a[self.send_order], self.scounts, self.rcounts)[self.recv_order]


def code_version() -> str:
    """Git commit of the cipedem source ('-dirty' with local changes), or 'unknown'."""
    import subprocess
    src = os.path.dirname(os.path.abspath(__file__))
    try:
        run = dict(cwd=src, capture_output=True, text=True, timeout=10)
        head = subprocess.run(["git", "rev-parse", "HEAD"], **run)
        if head.returncode != 0:
            return "unknown"
        top = subprocess.run(["git", "rev-parse", "--show-toplevel"], **run).stdout.strip()
        dirty = subprocess.run(["git", "status", "--porcelain", "--untracked-files=no", "--",
                                os.path.join(top, "src")], **run).stdout.strip()
        return head.stdout.strip() + ("-dirty" if dirty else "")
    except (OSError, subprocess.SubprocessError):
        return "unknown"


def _json(obj) -> str:
    return json.dumps(obj, sort_keys=True, default=lambda o: o.item() if hasattr(o, "item") else str(o))


class Writer:
    """Time-series output of grid fields, particles and sensors, with an XDMF index beside it.

    ``path`` ends in ``.h5``; the index is the same path with ``.xmf``.  ``vectors`` names
    pairs of fields written also as one vector (with z = 0), e.g. ``{'velocity': ('u', 'v')}``.
    ``name``, ``parameters`` (the case's options), ``driver`` (the run controls) and
    ``stages`` (a description of what runs) go into the root attributes with the code
    version, the rank count and the creation time (:data:`cipedem.io.meta.README`).
    """

    def __init__(self, path: str, grid: Grid, vectors: Optional[Dict[str, tuple]] = None, *,
                 name: Optional[str] = None, parameters: Optional[dict] = None,
                 driver: Optional[dict] = None, stages: Optional[str] = None,
                 resume: Optional[tuple] = None, run_id: Optional[str] = None,
                 resumed: Optional[dict] = None):
        self.grid, self.comm = grid, grid.comm
        self.path = os.path.abspath(path)
        self.xmf = os.path.splitext(self.path)[0] + ".xmf"
        self.vectors = dict(vectors or {})
        self._sensor_rows = {}   # sensor name -> samples already in /sensors
        #: an OSError of rank 0's XDMF write, kept for the driver to raise on every rank at once
        self._deferred = None
        #: a resumed run whose output file was missing: a new file started at the checkpoint
        self.rebuilt = False
        if resume is not None and _resumable(self.path, name, grid, run_id):
            self._resume(*resume, resumed)
            return
        version, created = None, None
        if self.comm.rank == 0:
            os.makedirs(os.path.dirname(self.path), exist_ok=True)
            version = code_version()
            created = datetime.datetime.now(datetime.timezone.utc).isoformat(timespec="seconds")
        # attribute values must be the same on every rank (metadata writes are collective)
        version, created = from_root(self.comm, (version, created))
        self.f = _open(self.path, "w", self.comm)
        root = self.f.attrs
        root["case"] = name or os.path.splitext(os.path.basename(self.path))[0]
        root["parameters"] = _json(parameters or {})
        root["driver"] = _json(driver or {})
        root["stages"] = stages or ""
        root["code_version"] = version
        root["cipedem_version"] = _package_version()
        root["ranks"] = int(self.comm.size)
        root["created"] = created
        root["layout"] = "cipedem output 1"
        root["README"] = meta.README
        # the run's identity: its checkpoints carry the same id, and a --restart refuses an
        # output file of another run
        root["run_id"] = run_id or ""
        if resume is not None:
            # resumed, but the run's output file was missing: a new one from the checkpoint's
            # state on, said so in `resumed` (the records before it are not in it; the sensors,
            # kept in the checkpoint, are complete)
            self.rebuilt = True
            entry = {"step": int(resume[0]), "time": float(resume[1]), "at": created,
                     "rebuilt": "the run's output file was missing: this file starts at the checkpoint's "
                                "record (the records before it are lost; the sensors are complete)"}
            entry.update(resumed or {})
            root["resumed"] = _json([entry])
        # the options again, one attribute each, so `h5dump -H` and HDFView list them by name
        pg = self.f.create_group("parameters")
        pg.attrs["long_name"] = "the case's options (as the root attribute 'parameters', one attribute each)"
        for k, v in sorted((parameters or {}).items()):
            pg.attrs[k] = "none" if v is None else (v if isinstance(v, (bool, int, float, str)) else _json(v))
        g = self.f.create_group("grid")
        for k in ("nx", "ny", "x0", "y0", "dx", "dy"):
            g.attrs[k] = getattr(grid, k)
        g.attrs["units"] = "m (x0, y0, dx, dy)"
        g.attrs["long_name"] = "uniform Cartesian grid: nx x ny cells of dx x dy from (x0, y0)"
        for axis, n0, d, n in (("x", grid.x0, grid.dx, grid.nx), ("y", grid.y0, grid.dy, grid.ny)):
            rows = n0 + d * (np.arange(n) + 0.5) if self.comm.rank == 0 else np.zeros(0)
            ds = _write_rows(g, axis, self.comm, rows, 0, n)
            ds.attrs.update({"units": "m", "long_name": f"{axis} of the cell centres", "location": "cell centre",
                             "axes": axis})
        self.f.create_group("steps")
        self._vertex = None   # /xdmf/vertex, grown to the largest particle count
        self.records = []  # (step, time, {field: shape}, {particle field: shape}, n_particles)
        self._xdmf_text = {}  # (step, time, vertex count) -> the record's serialised XDMF grids

    def _resume(self, step: int, time: float, resumed: Optional[dict] = None) -> None:
        """Reopen the output of the run a checkpoint came from, to append to it:
        the records after the checkpoint's ``step`` (written before a crash or a kill, and
        about to be computed again) are removed, the others kept and indexed again, and the
        root attribute ``resumed`` lists each restart (step, time, when)."""
        when = datetime.datetime.now(datetime.timezone.utc).isoformat(timespec="seconds")
        when = from_root(self.comm, when)
        self.f = _open(self.path, "a", self.comm)
        steps = self.f.require_group("steps")
        self.records = []
        self._xdmf_text = {}
        for key in sorted(steps.keys()):
            grp = steps[key]
            if int(grp.attrs["step"]) > step:
                del steps[key]   # collective (metadata): every rank sees the same file
                continue
            fmeta = {n: (ds.shape[2:], ds.dtype) for n, ds in grp["fields"].items()} if "fields" in grp else {}
            pmeta, npart = {}, 0
            if "particles" in grp:
                pg = grp["particles"]
                pmeta = {n: (ds.shape[1:], ds.dtype) for n, ds in pg.items()}
                npart = int(pg["gid"].shape[0])
            self.records.append((int(grp.attrs["step"]), float(grp.attrs["time"]), fmeta, pmeta, npart))
        self._vertex = self.f["xdmf"]["vertex"] if "xdmf" in self.f and "vertex" in self.f["xdmf"] else None
        history = json.loads(self.f.attrs.get("resumed", "[]"))
        entry = {"step": int(step), "time": float(time), "at": when}
        entry.update(resumed or {})
        history.append(entry)
        self.f.attrs["resumed"] = _json(history)
        self.f.flush()
        self._write_xdmf()

    def write(self, step: int, time: float, fields: Optional[Dict[str, Field]] = None,
              particles: Optional[ParticleSet] = None, particle_fields: Optional[Iterable[str]] = None):
        """Write one output time: ``fields`` (name -> Field) and the owned ``particles``."""
        grp = self.f["steps"].create_group(f"{step:08d}")
        grp.attrs["time"], grp.attrs["step"] = float(time), int(step)
        grp.attrs["time_units"] = "s"
        fmeta, pmeta, npart = {}, {}, 0  # name -> (trailing shape, dtype)
        if fields:
            fg = grp.create_group("fields")
            blocks = {name: centred(f) for name, f in fields.items()}
            locs = {name: f.loc for name, f in fields.items()}
            for vname, (a, b) in self.vectors.items():
                if a in blocks and b in blocks:
                    blocks[vname] = _with_z(np.stack((blocks[a], blocks[b]), axis=-1))
                    locs[vname] = None if (locs[a], locs[b]) != ("c", "c") else "c"
            for name, blk in blocks.items():
                ds = _write_block(fg, name, self.grid, blk)
                ds.attrs.update(meta.field_attrs(name, locs[name], blk.shape[2] if blk.ndim > 2 else 0))
                fmeta[name] = (blk.shape[2:], blk.dtype)
        if particles is not None:
            pg = grp.create_group("particles")
            names = list(particle_fields) if particle_fields is not None else particles.names
            names = list(dict.fromkeys(["gid", "x", *names]))
            blocks_ = _GidBlocks(self.comm, particles.owned("gid"))
            npart = blocks_.total
            for name in names:
                rows = blocks_.rows(particles.owned(name))
                if name != "x" and rows.shape[1:] == (2,):
                    rows = _with_z(rows)
                ds = _write_rows(pg, name, self.comm, rows, blocks_.offset, npart)
                ds.attrs.update(meta.particle_attrs(name, rows.shape[1] if rows.ndim > 1 else 0))
                pmeta[name] = (rows.shape[1:], rows.dtype)
            self._grow_vertex(npart)
        self.f.flush()
        self.records.append((step, float(time), fmeta, pmeta, npart))
        self._write_xdmf()

    def _grow_vertex(self, n: int) -> None:
        """``/xdmf/vertex`` = 0 .. n-1 (at least): the particles' connectivity for the readers."""
        have = 0 if self._vertex is None else self._vertex.shape[0]
        if n <= have:
            return
        if self._vertex is None:
            xg = self.f.create_group("xdmf")
            self._vertex = xg.create_dataset("vertex", (n,), maxshape=(None,), dtype=np.int64,
                                             chunks=(min(max(n, 1), 1 << 16),))
            self._vertex.attrs.update({"units": "1", "long_name": "vertex index 0..N-1: the particles' "
                                       "Polyvertex connectivity for XDMF readers", "location": "particle",
                                       "axes": "particle"})
        else:
            self._vertex.resize((n,))
        lo = have + (n - have) * self.comm.rank // self.comm.size
        hi = have + (n - have) * (self.comm.rank + 1) // self.comm.size
        _collective_write(self._vertex, (lo,), np.arange(lo, hi, dtype=np.int64))

    def start_sensors(self, sensors, series: Dict[str, list]) -> None:
        """``/sensors/NAME/COLUMN`` for each sensor, one growable dataset per column with its
        units, holding the samples ``series[NAME]`` so far (rows of t, step, values; a resumed
        run's, from its checkpoint: samples past it, written before a kill, are cut).  Then
        :meth:`append_sensors` adds the new samples at each record, so that a run that ends
        any way (kill -9, a full disk) leaves its gauges up to its last record.
        Collective: every rank holds the same series; rank 0 writes it."""
        top = self.f.require_group("sensors")
        for s in sensors:
            cols = ("t", "step") + tuple(s.columns)
            if s.name in top:
                old = top[s.name]
                if list(old.attrs.get("columns", [])) != list(cols) or any(
                        c not in old or old[c].maxshape[0] is not None for c in cols):
                    del top[s.name]   # written whole at the end by an older cipedem: start again
            if s.name not in top:
                units = [None, None] + meta.sensor_units(s, tuple(s.columns))
                grp = top.create_group(s.name)
                grp.attrs["kind"] = type(s).__name__
                grp.attrs["columns"] = list(cols)
                grp.attrs["interval"] = "every step" if getattr(s, "interval", None) is None else float(s.interval)
                where = {k: np.asarray(getattr(s, k)).tolist() for k in ("xs", "points") if hasattr(s, k)}
                grp.attrs["where"] = _json(where)
                for c, u in zip(cols, units):
                    ds = grp.create_dataset(c, (0,), maxshape=(None,), chunks=(1024,),
                                            dtype=np.int64 if c == "step" else np.float64)
                    ds.attrs.update(meta.sensor_column_attrs(c, u))
            self._sensor_rows[s.name] = 0
        self.append_sensors(sensors, series, rewrite=True)

    def append_sensors(self, sensors, series: Dict[str, list], rewrite: bool = False) -> None:
        """Append the samples of ``series`` not yet in ``/sensors`` (``rewrite``: set each
        dataset to exactly the series, cutting what is past it); flushed.  Collective."""
        top = self.f["sensors"] if "sensors" in self.f else None
        if top is None:
            return
        for s in sensors:
            cols = ("t", "step") + tuple(s.columns)
            rows = series[s.name]
            have = 0 if rewrite else self._sensor_rows.get(s.name, 0)
            if len(rows) == have and not rewrite:
                continue
            new = np.array(rows[have:], dtype=float).reshape(-1, len(cols))
            mine = new if self.comm.rank == 0 else new[:0]
            grp = top[s.name]
            for k, c in enumerate(cols):
                ds = grp[c]
                ds.resize((len(rows),))
                if len(new):
                    data = mine[:, k].astype(np.int64) if c == "step" else mine[:, k]
                    _collective_write(ds, (have,), data)
            self._sensor_rows[s.name] = len(rows)
        self.f.flush()

    def close(self):
        if self.f is not None:
            self.f.close()
            self.f = None

    def __enter__(self):
        return self

    def __exit__(self, *exc):
        self.close()

    # ------------------------------------------------------------------ XDMF
    def _write_xdmf(self):
        """Rewrite the XDMF 3 index: one temporal collection for the grid, one for particles.

        Each record's two grid elements are serialised once and kept (the particles' one
        again only when the vertex count it names grows): rebuilding the whole tree every
        record made the output cost grow with the square of the records (10 ms a record
        after 16 records of the dam break on an elastic wall)."""
        if self.comm.rank != 0:
            return
        nvertex = max([r[4] for r in self.records] + [0 if self._vertex is None else self._vertex.shape[0]])
        cache = self._xdmf_text
        fluid, parts = [], []
        for rec in self.records:
            key = (rec[0], rec[1], nvertex)
            if key not in cache:
                cache[key] = self._xdmf_record(rec, nvertex)
            f, p = cache[key]
            if f:
                fluid.append(f)
            if p:
                parts.append(p)
        out = ['<?xml version="1.0" ?>\n<!DOCTYPE Xdmf SYSTEM "Xdmf.dtd" []>\n<Xdmf Version="3.0">\n  <Domain>\n']
        for name, items in (("grid", fluid), ("particles", parts)):
            if items:
                out.append(f'    <Grid Name="{name}" GridType="Collection" CollectionType="Temporal">\n')
                out.extend(f"      {t}\n" for t in items)
                out.append("    </Grid>\n")
        out.append("  </Domain>\n</Xdmf>")
        tmp = self.xmf + ".tmp"
        try:
            with open(tmp, "w") as fh:
                fh.write("".join(out))
            os.replace(tmp, self.xmf)
        except OSError as err:      # rank 0 only: raised collectively by the driver
            self._deferred = self._deferred or err

    def _xdmf_record(self, record, nvertex):
        """The serialised grid element of one record and its particles' element ('' if none)."""
        g, h5 = self.grid, os.path.basename(self.path)
        step, time, fmeta, pmeta, npart = record
        dz = min(g.dx, g.dy)   # the thickness of the one-cell slab the readers see
        base = f"/steps/{step:08d}"
        grid_el = part_el = None
        if fmeta:
            gr = ET.Element("Grid", Name=f"grid_{step}", GridType="Uniform")
            ET.SubElement(gr, "Time", Value=repr(time))
            # One cell thick in z, top face at z = 0 (where the particles are): every
            # reader puts it in the x-y plane and reads its cell data.  One point thick
            # ("1 ny+1 nx+1") XDMFReader reads no cell array at all (vtkXdmfHeavyData
            # selects nz - 1 = 0 layers of it); "ny+1 nx+1" (2DCoRectMesh) lands in y-z.
            ET.SubElement(gr, "Topology", TopologyType="3DCoRectMesh", Dimensions=f"2 {g.ny + 1} {g.nx + 1}")
            geo = ET.SubElement(gr, "Geometry", GeometryType="ORIGIN_DXDYDZ")
            _item(geo, f"{-dz!r} {g.y0!r} {g.x0!r}", "3", fmt="XML")
            _item(geo, f"{dz!r} {g.dy!r} {g.dx!r}", "3", fmt="XML")
            for name, (tail, dt) in fmeta.items():
                at = ET.SubElement(gr, "Attribute", Name=name, Center="Cell",
                                   AttributeType="Vector" if tail else "Scalar")
                _item(at, f"{h5}:{base}/fields/{name}", " ".join(str(d) for d in (1, g.ny, g.nx) + tail),
                      dtype=_xdmf_type(dt))
            grid_el = gr
        if pmeta and npart:
            gr = ET.Element("Grid", Name=f"particles_{step}", GridType="Uniform")
            ET.SubElement(gr, "Time", Value=repr(time))
            topo = ET.SubElement(gr, "Topology", TopologyType="Polyvertex", NumberOfElements=str(npart),
                                 NodesPerElement="1")
            slab = ET.SubElement(topo, "DataItem", ItemType="HyperSlab", Dimensions=str(npart), Type="HyperSlab")
            _item(slab, f"0 1 {npart}", "3 1", fmt="XML", dtype=("Int", "8"))
            _item(slab, f"{h5}:/xdmf/vertex", str(nvertex), dtype=("Int", "8"))
            geo = ET.SubElement(gr, "Geometry", GeometryType="XY")
            _item(geo, f"{h5}:{base}/particles/x", f"{npart} 2")
            for name, (tail, dt) in pmeta.items():
                if name == "x" or len(tail) > 1 or (tail and tail[0] != 3):
                    continue
                at = ET.SubElement(gr, "Attribute", Name=name, Center="Node",
                                   AttributeType="Vector" if tail else "Scalar")
                _item(at, f"{h5}:{base}/particles/{name}", " ".join(str(d) for d in (npart,) + tail),
                      dtype=_xdmf_type(dt))
            part_el = gr
        return _serialised(grid_el), _serialised(part_el)


def _serialised(element) -> str:
    """An XDMF grid element as text, indented as inside Xdmf/Domain/Grid ('' for None)."""
    if element is None:
        return ""
    ET.indent(element, level=3)
    return ET.tostring(element, encoding="unicode")


def output_problem(path: str, name: Optional[str], grid: Grid, run_id: Optional[str] = None):
    """``(problem, found)``: why the output file ``path`` cannot be appended to by a resumed
    run (None if it can) and whether it exists.  Another case's, another grid's or (when the
    checkpoint names its run, ``run_id``) another run's output is refused rather than mixed
    with this one (a newer run's records followed by the resumed one's).  Rank 0
    reads, every rank gets the answer."""
    problem, found = None, False
    if grid.comm.rank == 0 and os.path.exists(path):
        try:
            with h5py.File(path, "r", driver=None) as f:
                found = True
                case, g = f.attrs.get("case"), f["grid"].attrs
                theirs = str(f.attrs.get("run_id", ""))
                if name is not None and case != name:
                    problem = f"it is the output of the case {case!r}, not {name!r}"
                elif (int(g["nx"]), int(g["ny"])) != (grid.nx, grid.ny):
                    problem = f"it was written on a {g['nx']} x {g['ny']} grid, not {grid.nx} x {grid.ny}"
                elif run_id and theirs != run_id:
                    problem = (f"it is the output of another run (run id {theirs or 'none'}, created "
                               f"{f.attrs.get('created', '?')}), the checkpoint is of run {run_id}")
        except (OSError, KeyError) as e:
            problem = f"it is not a readable cipedem output ({e})"
    return from_root(grid.comm, (problem, found))


def _resumable(path: str, name: Optional[str], grid: Grid, run_id: Optional[str] = None) -> bool:
    """Whether ``path`` is this run's output, to be appended to by a resumed run (False if
    there is no such file: the resumed run starts a new one from the checkpoint's record)."""
    problem, found = output_problem(path, name, grid, run_id)
    if problem:
        raise ValueError(f"--output: the resumed run would append to {path}, but {problem}; "
                         f"give another --output folder")
    return found


def _package_version() -> str:
    from .. import __version__
    return __version__


def _xdmf_type(dtype):
    """XDMF NumberType and Precision of a NumPy dtype (ParaView reads the bytes by these)."""
    dt = np.dtype(dtype)
    kind = {"f": "Float", "i": "Int", "u": "UInt", "b": "UChar"}[dt.kind]
    if dt.kind == "i" and dt.itemsize == 1:
        kind = "Char"
    if dt.kind == "u" and dt.itemsize == 1:
        kind = "UChar"
    return kind, str(dt.itemsize)


def _item(parent, text, dims, fmt="HDF", dtype=("Float", "8")):
    it = ET.SubElement(parent, "DataItem", Dimensions=dims, NumberType=dtype[0], Precision=dtype[1], Format=fmt)
    it.text = text
    return it


# --------------------------------------------------------------- checkpoints
def write_checkpoint(path: str, grid: Grid, fields: Dict[str, Field], particles: Optional[ParticleSet],
                     time: float, step: int, extra: Optional[dict] = None) -> None:
    """Write the complete state: fields (owned values at their own positions), particles with
    their pair lists, the time and the step counter.  Collective over the grid's ranks."""
    comm = grid.comm
    f = _open(path, "w", comm)
    try:
        _write_state(f, comm, grid, fields, particles, time, step, extra)
        f.close()
    except BaseException:
        abandon(f)   # closing it again would crash HDF5 (see _ABANDONED)
        raise


def _write_state(f, comm, grid, fields, particles, time, step, extra) -> None:
    """The checkpoint's content into the open file ``f`` (collective)."""
    f.attrs["time"], f.attrs["step"] = float(time), int(step)
    for k, v in (extra or {}).items():
        f.attrs[k] = v
    fg = f.create_group("fields")
    for name, fld in fields.items():
        ds = _write_block(fg, name, grid, np.ascontiguousarray(fld.a[grid.interior]))
        ds.attrs["loc"], ds.attrs["kind"] = fld.loc, fld.kind
    if particles is not None:
        pg = f.create_group("particles")
        off, total = offset_and_total(comm, particles.n)
        for name in particles.names:
            _write_rows(pg, name, comm, particles.owned(name), off, total)
        counts = particles.pairs.counts()
        _write_rows(pg, "pair_count", comm, counts, off, total)
        qg = f.create_group("pairs")
        poff, ptotal = offset_and_total(comm, particles.pairs.m)
        for name, col in particles.pairs.cols.items():
            _write_rows(qg, name, comm, col, poff, ptotal)


def read_checkpoint(path: str, grid: Grid, fields: Dict[str, Field],
                    particles: Optional[ParticleSet] = None, layer: Optional[ParticleLayer] = None,
                    with_attrs: bool = False):
    """Restore a checkpoint written on any rank count into ``fields`` and ``particles``.

    Each rank reads its grid block by hyperslab and an even share of the particle rows, then
    the particles migrate to their owners.  Halos are filled.  Returns ``(time, step)``, and
    with ``with_attrs`` also the file's other root attributes (the stages' scalar state).
    """
    comm = grid.comm
    f = _open(path, "r", comm)
    try:
        time, step = float(f.attrs["time"]), int(f.attrs["step"])
        attrs = {k: (v.item() if hasattr(v, "item") else v) for k, v in f.attrs.items() if k not in ("time", "step")}
        (i0, i1), (j0, j1) = grid.own
        for name, fld in fields.items():
            if name not in f["fields"]:
                raise ValueError(f"checkpoint {path} has no field {name!r}")
            ds = f["fields"][name]
            if ds.shape[:2] != (grid.ny, grid.nx):
                raise ValueError(f"checkpoint field {name!r} has shape {ds.shape}, grid is {(grid.ny, grid.nx)}")
            fld.a[grid.interior] = _collective_read(ds, (j0, i0), (j1 - j0, i1 - i0))
        if particles is not None:
            pg, qg = f["particles"], f["pairs"]
            total = pg["gid"].shape[0]
            lo = total * comm.rank // comm.size
            hi = total * (comm.rank + 1) // comm.size
            data = {name: _collective_read(pg[name], (lo,) + (0,) * (pg[name].ndim - 1),
                                           (hi - lo,) + pg[name].shape[1:])
                    for name in particles.names}
            counts = _collective_read(pg["pair_count"], (lo,), (hi - lo,))
            # Pair rows of particles [lo, hi): the ranks' shares are contiguous and in rank
            # order, so the start is the exclusive scan of the row counts.
            m = int(counts.sum())
            plo, _ = offset_and_total(comm, m)
            cols = {name: _collective_read(qg[name], (plo,) + (0,) * (qg[name].ndim - 1), (m,) + qg[name].shape[1:])
                    for name in particles.pairs.cols}
            particles.reorder(np.zeros(0, np.int64))   # empty it, ghosts and pair rows too
            particles.append(**data)
            particles.set_pairs(np.concatenate(([0], np.cumsum(counts))), **cols)
    finally:
        f.close()
    if particles is not None:
        (layer or ParticleLayer.from_grid(grid)).migrate(particles)
    if fields:
        grid.halo(*fields.values())
    return (time, step, attrs) if with_attrs else (time, step)
