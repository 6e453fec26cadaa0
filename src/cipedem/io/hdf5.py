"""Parallel HDF5 output, the XDMF index ParaView opens, and checkpoints.

One file per run, written collectively through h5py's MPI-IO driver (also on one rank
without ``mpiexec``; run/env.sh sets ``H5PY_ALWAYS_USE_MPI`` so Debian's h5py loads its MPI
build).  Every dataset is created by all ranks (metadata calls are collective) and written
with a collective transfer in which each rank selects its own part: its block of a grid
field (a hyperslab) or its rows of a particle array (offset from an exclusive scan).  A rank
with nothing to write still joins the collective write with an empty selection, so a rank
with zero particles cannot hang the run (Dedalus's lesson; STYLE.md §12).

Layout of an output file::

    /grid            attrs nx, ny, x0, y0, dx, dy
    /steps/000010    attrs time, step
        fields/NAME      (ny, nx) cell-centred values (face fields averaged to centres)
        particles/NAME   (N, ...) owned particles of every rank, ordered by rank then gid

A checkpoint holds the complete state instead: fields at their own staggered positions
(without ghosts, so its layout does not depend on the decomposition), every particle field,
the pair list as per-particle counts plus the concatenated rows, the time and step counter.
It restarts on any rank count (:func:`read_checkpoint`).
"""
from __future__ import annotations

import os
import xml.etree.ElementTree as ET
from typing import Dict, Iterable, Optional

import h5py
import numpy as np
from mpi4py import MPI

from ..parallel.grid import Field, Grid
from ..parallel.particles import ParticleLayer, ParticleSet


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


def _exscan(comm, n: int) -> (int, int):
    """(offset of this rank, total) for ``n`` items per rank."""
    off = comm.exscan(int(n), op=MPI.SUM)
    total = comm.allreduce(int(n), op=MPI.SUM)
    return (off or 0) if comm.rank else 0, total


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


class Writer:
    """Time-series output of grid fields and particles, with an XDMF index beside it.

    ``path`` ends in ``.h5``; the index is the same path with ``.xmf``.  ``vectors`` names
    pairs of fields written also as one 2-component vector, e.g. ``{'velocity': ('u', 'v')}``.
    """

    def __init__(self, path: str, grid: Grid, vectors: Optional[Dict[str, tuple]] = None):
        self.grid, self.comm = grid, grid.comm
        self.path = os.path.abspath(path)
        self.xmf = os.path.splitext(self.path)[0] + ".xmf"
        if self.comm.rank == 0:
            os.makedirs(os.path.dirname(self.path), exist_ok=True)
        self.comm.Barrier()
        self.vectors = dict(vectors or {})
        self.f = _open(self.path, "w", self.comm)
        g = self.f.create_group("grid")
        for k in ("nx", "ny", "x0", "y0", "dx", "dy"):
            g.attrs[k] = getattr(grid, k)
        self.f.create_group("steps")
        self.records = []  # (step, time, {field: shape}, {particle field: shape}, n_particles)

    def write(self, step: int, time: float, fields: Optional[Dict[str, Field]] = None,
              particles: Optional[ParticleSet] = None, particle_fields: Optional[Iterable[str]] = None):
        """Write one output time: ``fields`` (name -> Field) and the owned ``particles``."""
        grp = self.f["steps"].create_group(f"{step:08d}")
        grp.attrs["time"], grp.attrs["step"] = float(time), int(step)
        fmeta, pmeta, npart = {}, {}, 0  # name -> (trailing shape, dtype)
        if fields:
            fg = grp.create_group("fields")
            blocks = {name: centred(f) for name, f in fields.items()}
            for vname, (a, b) in self.vectors.items():
                if a in blocks and b in blocks:
                    blocks[vname] = np.stack((blocks[a], blocks[b]), axis=-1)
            for name, blk in blocks.items():
                _write_block(fg, name, self.grid, blk)
                fmeta[name] = (blk.shape[2:], blk.dtype)
        if particles is not None:
            pg = grp.create_group("particles")
            names = list(particle_fields) if particle_fields is not None else particles.names
            names = list(dict.fromkeys(["gid", "x", *names]))
            off, npart = _exscan(self.comm, particles.n)
            for name in names:
                rows = particles.owned(name)
                _write_rows(pg, name, self.comm, rows, off, npart)
                pmeta[name] = (rows.shape[1:], rows.dtype)
        self.f.flush()
        self.records.append((step, float(time), fmeta, pmeta, npart))
        self._write_xdmf()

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
        """Rewrite the XDMF 3 index: one temporal collection for the grid, one for particles."""
        if self.comm.rank != 0:
            return
        g, h5 = self.grid, os.path.basename(self.path)
        root = ET.Element("Xdmf", Version="3.0")
        dom = ET.SubElement(root, "Domain")
        fluid = ET.SubElement(dom, "Grid", Name="grid", GridType="Collection", CollectionType="Temporal")
        parts = ET.SubElement(dom, "Grid", Name="particles", GridType="Collection", CollectionType="Temporal")
        for step, time, fmeta, pmeta, npart in self.records:
            base = f"/steps/{step:08d}"
            if fmeta:
                gr = ET.SubElement(fluid, "Grid", Name=f"grid_{step}", GridType="Uniform")
                ET.SubElement(gr, "Time", Value=repr(time))
                ET.SubElement(gr, "Topology", TopologyType="2DCoRectMesh", Dimensions=f"{g.ny + 1} {g.nx + 1}")
                geo = ET.SubElement(gr, "Geometry", GeometryType="ORIGIN_DXDY")
                _item(geo, f"{g.y0!r} {g.x0!r}", "2", fmt="XML")
                _item(geo, f"{g.dy!r} {g.dx!r}", "2", fmt="XML")
                for name, (tail, dt) in fmeta.items():
                    at = ET.SubElement(gr, "Attribute", Name=name, Center="Cell",
                                       AttributeType="Vector" if tail else "Scalar")
                    _item(at, f"{h5}:{base}/fields/{name}", " ".join(str(d) for d in (g.ny, g.nx) + tail),
                          dtype=_xdmf_type(dt))
            if pmeta:
                gr = ET.SubElement(parts, "Grid", Name=f"particles_{step}", GridType="Uniform")
                ET.SubElement(gr, "Time", Value=repr(time))
                ET.SubElement(gr, "Topology", TopologyType="Polyvertex", NumberOfElements=str(npart),
                              NodesPerElement="1")
                geo = ET.SubElement(gr, "Geometry", GeometryType="XY")
                _item(geo, f"{h5}:{base}/particles/x", f"{npart} 2")
                for name, (tail, dt) in pmeta.items():
                    if name == "x" or len(tail) > 1 or (tail and tail[0] != 2):
                        continue
                    at = ET.SubElement(gr, "Attribute", Name=name, Center="Node",
                                       AttributeType="Vector" if tail else "Scalar")
                    _item(at, f"{h5}:{base}/particles/{name}", " ".join(str(d) for d in (npart,) + tail),
                          dtype=_xdmf_type(dt))
        for coll in (fluid, parts):
            if len(coll) == 0:
                dom.remove(coll)
        ET.indent(root)
        tmp = self.xmf + ".tmp"
        with open(tmp, "w") as fh:
            fh.write('<?xml version="1.0" ?>\n<!DOCTYPE Xdmf SYSTEM "Xdmf.dtd" []>\n')
            fh.write(ET.tostring(root, encoding="unicode"))
        os.replace(tmp, self.xmf)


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
        f.attrs["time"], f.attrs["step"] = float(time), int(step)
        for k, v in (extra or {}).items():
            f.attrs[k] = v
        fg = f.create_group("fields")
        for name, fld in fields.items():
            ds = _write_block(fg, name, grid, np.ascontiguousarray(fld.a[grid.interior]))
            ds.attrs["loc"], ds.attrs["kind"] = fld.loc, fld.kind
        if particles is not None:
            pg = f.create_group("particles")
            off, total = _exscan(comm, particles.n)
            for name in particles.names:
                _write_rows(pg, name, comm, particles.owned(name), off, total)
            counts = particles.pairs.counts()
            _write_rows(pg, "pair_count", comm, counts, off, total)
            qg = f.create_group("pairs")
            poff, ptotal = _exscan(comm, particles.pairs.m)
            for name, col in particles.pairs.cols.items():
                _write_rows(qg, name, comm, col, poff, ptotal)
    finally:
        f.close()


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
            plo, _ = _exscan(comm, m)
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
