"""Pictures of a run from its output folder, without re-running it.

:func:`frame` draws one record of an HDF5 output file (:func:`frame_figure` returns its
Figure): the fluid part's liquid fraction c (white gas to blue liquid, with its colour
bar), the grid's solid (brown, as opaque as φ_s), the free surface (the c = ½ contour, drawn
only where φ_s ≤ ½: :func:`surface_field`) and the particles as disks at their true radius
(data units) coloured by their strain, the largest |L/L0 - 1| of their intact pore springs
(its own colour bar; the bond count for records without ``strain``; loose particles light),
with a legend; the axes are in mm for a scene under a metre (:func:`length_unit`) with round
tick spacing.  Optionally velocity arrows in the liquid (``vectors``) or the pressure as a
colour map (``pressure``).  :func:`frames` draws several times on one colour scale,
:func:`strip` puts 4 to 6 moments of a scene into one PNG (``NAME_strip.png``),
:func:`series` plots the sensors' time series (the ``NAME.csv`` files, with the units the
HDF5 file gives them), :func:`animate` makes a GIF (Pillow) or an MP4 (ffmpeg) of the
records' frames, and :func:`plot_run` does all of it for a folder: it is ``cipedem plot
DIR``, and the cases call the same functions at the end of a run (:func:`cipedem.case.pictures`).
Everything reads the files serially on one process (no MPI).

A frame asked at a time without a record gets the nearest record; its title gives the
record's own time.
"""
from __future__ import annotations

import csv
import glob
import os
import shutil
from typing import Dict, Iterable, List, Optional, Sequence

import numpy as np

#: the liquid's colour (c = 1; gas c = 0 is white) and the grid's solid (opacity φ_s)
WATER = np.array([0.25, 0.5, 0.9])
SOLID = np.array([0.6, 0.4, 0.2])
#: the grid's solid is drawn this much fainter where the particles are drawn too (so that
#: the disks' strain colours, not the brown between them, make the body's colour)
SOLID_UNDER_DISKS = 0.4
#: a particle without an intact pore spring (a loose grain, a broken-off disk)
LOOSE = "#d9a441"
#: the particles' strain colours (black: unstrained; kept off inferno's pale top end)
STRAIN_CMAP = ("inferno", 0.0, 0.85)
#: a strip's panels span about this many inches together (its colour bars come beside)
STRIP_WIDTH = 10.0
#: inches of figure per colour bar, and of the legend row
COLORBAR_WIDTH, LEGEND_HEIGHT = 1.0, 0.55


def _pyplot():
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    return plt


def _open(h5path):
    import h5py
    return h5py.File(h5path, "r", driver=None)


def record_times(h5path: str) -> List[float]:
    """The times of the records of an output file, in order."""
    with _open(h5path) as f:
        return [t for t, _ in _records(f)]


def _records(f):
    return sorted((float(f["steps"][s].attrs["time"]), s) for s in f["steps"])


#: the particle datasets the pictures read
PARTICLE_FIELDS = ("x", "r", "n_bonds", "strain", "body")


def _read(h5path: str, time: float) -> dict:
    """The record nearest to ``time``: grid, fields and particles as arrays."""
    with _open(h5path) as f:
        g = f["grid"].attrs
        d = {k: g[k] for k in ("nx", "ny", "x0", "y0", "dx", "dy")}
        recs = _records(f)
        if not recs:
            raise ValueError(f"{h5path} has no output record")
        d["time"], key = min(recs, key=lambda r: abs(r[0] - time))
        rec = f["steps"][key]
        d["fields"] = {k: v[...] for k, v in rec["fields"].items()} if "fields" in rec else {}
        d["particles"] = ({k: rec["particles"][k][...] for k in PARTICLE_FIELDS if k in rec["particles"]}
                          if "particles" in rec else None)
        d["case"] = str(f.attrs.get("case", ""))
    return d


def length_unit(width: float, height: float):
    """The length unit of a scene's axes, from its size: ``("mm", 1e3)`` for a domain under
    a metre each way (the paper's scenes are centimetres: metre ticks would read 0.005),
    else ``("m", 1.0)``.  Returns (name, metres → unit factor)."""
    return ("mm", 1e3) if max(width, height) < 1.0 else ("m", 1.0)


def tick_step(span: float, most: int = 7) -> float:
    """A round tick spacing (1, 2 or 5 × 10^k) giving at most ``most`` intervals over ``span``."""
    if not span > 0:
        return 1.0
    k = np.floor(np.log10(span / most))
    for m in (1.0, 2.0, 5.0, 10.0):
        if span / (m * 10 ** k) <= most:
            return float(m * 10 ** k)
    return float(10 ** (k + 1))


def surface_field(c, phi_s):
    """The free surface's field for the contour c = ½, masked where the cell is mostly solid
    (φ_s > ½): there the fluid part is a sliver whose c (the fluid part's liquid fraction,
    which reaches 1 in solid cells) says nothing of the water, and the line would draw
    blotches inside the bodies."""
    return np.ma.masked_where(phi_s > 0.5, c)


def _cmaps():
    from matplotlib import colormaps
    from matplotlib.colors import LinearSegmentedColormap, ListedColormap
    liquid = LinearSegmentedColormap.from_list("liquid", [(1.0, 1.0, 1.0), tuple(WATER)])
    name, lo, hi = STRAIN_CMAP
    strain = ListedColormap(colormaps[name](np.linspace(lo, hi, 256)), name="strain")
    return liquid, strain


def _liquid(fields):
    """The fluid part's liquid fraction c of a record (None for a single-fluid scene)."""
    if "liquid" in fields:
        return fields["liquid"]
    if "levelset" in fields:
        return (fields["levelset"] > 0).astype(float)
    return None


def scales(records) -> dict:
    """Colour scales shared by several records (the panels of a strip, an animation's frames):
    the particles' largest strain (at least 1e-3) or bond count, and the pressure's range."""
    out = {}
    strains = [d["particles"]["strain"] for d in records if d["particles"] is not None and "strain" in d["particles"]
               and len(d["particles"]["strain"])]
    bonds = [d["particles"]["n_bonds"] for d in records if d["particles"] is not None
             and "n_bonds" in d["particles"] and len(d["particles"]["n_bonds"])]
    if strains:
        out["strain"] = (0.0, max(1e-3, max(float(np.max(e)) for e in strains)))
    if bonds:
        out["n_bonds"] = (0.0, max(1.0, max(float(np.max(b)) for b in bonds)))
    ps = [d["fields"]["p"] for d in records if "p" in d["fields"]]
    if ps:
        out["p"] = (min(float(p.min()) for p in ps), max(float(p.max()) for p in ps))
    return out


def _draw(ax, d, scale=None, vectors=False, pressure=False, labels=(True, True), window=None):
    """Draw record ``d`` (from :func:`_read`) into ``ax`` in the scene's length unit
    (:func:`length_unit`).  ``scale``: shared colour scales (:func:`scales`; default this
    record's).  ``window``: (x0, x1, y0, y1) [m], the part of the scene shown (default all of
    it: a structure in a long flume is a few pixels wide otherwise).  Returns ``(mappables, handles)``: the images and collections a colour bar
    explains (``liquid`` or ``p``, ``particles``), and the legend's entries.  The free
    surface's ContourSet is ``ax.surface_line``."""
    from matplotlib.collections import EllipseCollection
    from matplotlib.lines import Line2D
    from matplotlib.patches import Patch
    from matplotlib.ticker import MultipleLocator
    scale = scales([d]) if scale is None else scale
    nx, ny, x0, y0, dx, dy = (d[k] for k in ("nx", "ny", "x0", "y0", "dx", "dy"))
    unit, f = length_unit(nx * dx, ny * dy)
    fields = d["fields"]
    xe, ye = f * (x0 + dx * np.arange(nx + 1)), f * (y0 + dy * np.arange(ny + 1))
    xc, yc = 0.5 * (xe[1:] + xe[:-1]), 0.5 * (ye[1:] + ye[:-1])
    extent = (xe[0], xe[-1], ye[0], ye[-1])
    phi_s = fields.get("phi_s", np.zeros((ny, nx)))
    c = _liquid(fields)
    liquid_map, strain_map = _cmaps()
    mappables, handles = {}, []
    if pressure and "p" in fields:
        mappables["p"] = ax.imshow(fields["p"], origin="lower", extent=extent, interpolation="nearest",
                                   cmap="viridis", clim=scale.get("p"))
    elif c is not None:
        mappables["liquid"] = ax.imshow(c, origin="lower", extent=extent, interpolation="nearest",
                                        cmap=liquid_map, vmin=0.0, vmax=1.0)
    parts = d["particles"]
    drawn = parts is not None and "x" in parts and len(parts["x"]) > 0
    if phi_s.max() > 0:   # the grid's solid over it, as opaque as the cell is solid (less under disks)
        rgba = np.zeros((ny, nx, 4))
        rgba[..., :3] = SOLID
        rgba[..., 3] = np.clip(phi_s, 0, 1) * (SOLID_UNDER_DISKS if drawn else 1.0)
        ax.imshow(rgba, origin="lower", extent=extent, interpolation="nearest")
        handles.append(Patch(facecolor=tuple(SOLID), label="solid on the grid (opacity φ_s)"))
    if c is not None and c.min() < 0.5 < c.max():
        ax.surface_line = ax.contour(xc, yc, surface_field(c, phi_s), levels=[0.5], colors="k", linewidths=0.8)
        handles.append(Line2D([], [], color="k", lw=0.8, label="free surface c = ½ (fluid part, φ_s ≤ ½)"))
    if vectors:
        _arrows(ax, fields, xc, yc, c, phi_s, nx, ny)
    if drawn:
        x = f * parts["x"]
        r = f * parts.get("r", np.full(len(x), 0.5 * dx))
        nb = parts.get("n_bonds")
        loose = (nb == 0) if nb is not None else np.zeros(len(x), bool)   # grains, broken-off disks
        if loose.any():
            ax.add_collection(EllipseCollection(2 * r[loose], 2 * r[loose], np.zeros(loose.sum()), units="xy",
                                                offsets=x[loose], offset_transform=ax.transData,
                                                facecolors=LOOSE, linewidths=0))
            handles.append(Line2D([], [], ls="", marker="o", mfc=LOOSE, mec="none",
                                  label="particle without an intact pore spring"))
        bonded = ~loose
        if bonded.any():
            key = "strain" if "strain" in parts else "n_bonds" if nb is not None else None
            coll = EllipseCollection(2 * r[bonded], 2 * r[bonded], np.zeros(bonded.sum()), units="xy",
                                     offsets=x[bonded], offset_transform=ax.transData, linewidths=0)
            what = {"strain": ": colour = strain", "n_bonds": ": colour = bonds"}.get(key, "")
            if key is not None:
                coll.set_array(parts[key][bonded])
                coll.set_cmap(strain_map if key == "strain" else "viridis")
                coll.set_clim(*scale.get(key, (0.0, 1.0)))
                coll.key = key
                mappables["particles"] = coll
            else:
                coll.set_facecolor("#5a3a1a")
            ax.add_collection(coll)
            handles.append(Line2D([], [], ls="", marker="o", mfc=strain_map(0.55), mec="none",
                                  label=f"particle, disk at its radius{what}"))
    lim = (xe[0], xe[-1], ye[0], ye[-1]) if window is None else tuple(f * np.asarray(window, dtype=float))
    step = tick_step(max(lim[1] - lim[0], lim[3] - lim[2]))
    ax.xaxis.set_major_locator(MultipleLocator(step))
    ax.yaxis.set_major_locator(MultipleLocator(step))
    ax.set_xlim(lim[0], lim[1])
    ax.set_ylim(lim[2], lim[3])
    ax.set_aspect("equal")
    if labels[0]:
        ax.set_xlabel(f"x ({unit})")
    if labels[1]:
        ax.set_ylabel(f"y ({unit})")
    return mappables, handles


def _arrows(ax, fields, xc, yc, c, phi_s, nx, ny):
    """Velocity arrows in the liquid (the cell over half liquid; everywhere in a scene without
    a free surface), at most 24 across, with a key of a round speed."""
    if "velocity" in fields:
        uu, vv = fields["velocity"][..., 0], fields["velocity"][..., 1]
    else:
        uu, vv = fields.get("u"), fields.get("v")
    if uu is None or vv is None:
        return
    wet = ((1 - phi_s) * c > 0.5) if c is not None else (phi_s < 0.5)
    step = int(np.ceil(max(nx, ny) / 24))
    sl = (slice(None, None, step), slice(None, None, step))
    X, Y = np.meshgrid(xc[::step], yc[::step])
    keep = wet[sl]
    speed = np.hypot(uu, vv)[sl][keep]
    if not keep.any() or not speed.max() > 0:
        return
    q = ax.quiver(X[keep], Y[keep], uu[sl][keep], vv[sl][keep], color="0.15", width=0.003, angles="xy")
    u_key = tick_step(speed.max(), most=2)
    ax.quiverkey(q, 0.88, 1.03, u_key, f"{u_key:g} m/s (liquid)", labelpos="W", fontproperties={"size": "small"})


def _colorbars(fig, axes, mappables):
    """The colour bars of ``mappables`` beside ``axes`` (one of each kind)."""
    labels = {"liquid": "liquid fraction of the fluid part\nc = φ_l / (1 − φ_s): 0 gas, 1 liquid",
              "p": "p (Pa, gauge)",
              "strain": "particle strain: largest |L/L0 − 1|\nof its intact pore springs",
              "n_bonds": "intact pore springs of the particle"}
    out = []
    for k in ("liquid", "p", "particles"):
        if k in mappables:
            m = mappables[k]
            out.append(fig.colorbar(m, ax=axes, shrink=0.9, pad=0.02, fraction=0.06, aspect=25,
                                    label=labels[getattr(m, "key", k)]))
    return out


def _legend(lax, handles):
    seen, uniq = set(), []
    for h in handles:
        if h.get_label() not in seen:
            seen.add(h.get_label())
            uniq.append(h)
    lax.axis("off")
    if uniq:
        lax.legend(handles=uniq, loc="center", ncol=min(len(uniq), 2), frameon=False, fontsize="small")


def _n_colorbars(recs):
    """How many colour bars the records need: the liquid's (or the pressure's) when there are
    fields, the particles' when some have pore springs."""
    fields = any(_liquid(d["fields"]) is not None or "p" in d["fields"] for d in recs)
    bonded = any(d["particles"] is not None and "x" in d["particles"] and len(d["particles"]["x"])
                 and not ("n_bonds" in d["particles"] and not d["particles"]["n_bonds"].max() > 0) for d in recs)
    return int(fields) + int(bonded)


def _shown_size(d, window=None):
    """Width and height [m] of what a panel shows: the record's scene, or the ``window``."""
    if window is None:
        return d["nx"] * d["dx"], d["ny"] * d["dy"]
    return window[1] - window[0], window[3] - window[2]


def _panel_height(d, width, window=None):
    """Inches of figure height for a panel ``width`` inches wide: the scene's (or the
    ``window``'s) aspect over the axes' width (less the y labels), plus the title and the x
    labels."""
    w, h = _shown_size(d, window)
    return max(1.2, (width - 1.2) * h / w) + 0.6


def frame_figure(h5path: str, time: float, title: Optional[str] = None, vectors: bool = False,
                 pressure: bool = False, scale: Optional[dict] = None, window=None):
    """The matplotlib Figure of the record of ``h5path`` nearest to ``time``: the liquid
    fraction (colour bar), the grid's solid, the free surface, the particles as disks at
    their radius coloured by their strain (colour bar), a legend; axes in mm for a scene
    under a metre.  The caller closes it."""
    d = _read(h5path, time)
    plt = _pyplot()
    n_bars = _n_colorbars([d])
    # a flat scene (a flume, over 3 times wider than high: its axes are as wide as the panel
    # at any height) still needs the height of its colour bars' two-line labels
    w, h = _shown_size(d, window)
    ph = max(_panel_height(d, 6.0, window), 2.8 if n_bars and w > 3.0 * h else 0.0)
    fig = plt.figure(figsize=(6.0 + COLORBAR_WIDTH * n_bars, ph + LEGEND_HEIGHT + 0.3), layout="constrained")
    gs = fig.add_gridspec(2, 1, height_ratios=(ph, LEGEND_HEIGHT))
    ax = fig.add_subplot(gs[0])
    mappables, handles = _draw(ax, d, scale, vectors=vectors, pressure=pressure, window=window)
    ax.set_title(f"{title + ': ' if title else ''}t = {d['time']:.3f} s")
    _colorbars(fig, [ax], mappables)
    _legend(fig.add_subplot(gs[1]), handles)
    return fig


def frame(h5path: str, time: float, png: str, title: Optional[str] = None, dpi: int = 110,
          vectors: bool = False, pressure: bool = False, scale: Optional[dict] = None, window=None) -> str:
    """Draw the record of ``h5path`` nearest to ``time`` into ``png`` (:func:`frame_figure`);
    returns the path."""
    fig = frame_figure(h5path, time, title=title, vectors=vectors, pressure=pressure, scale=scale, window=window)
    fig.savefig(png, dpi=dpi)
    _pyplot().close(fig)
    return png


def frames(output_dir: str, name: str, times: Optional[Iterable[float]] = None, title: Optional[str] = None,
           vectors: bool = False, pressure: bool = False, dpi: int = 110, into: Optional[str] = None,
           window=None) -> List[str]:
    """PNG frames ``NAME_t0.100.png`` ... of ``output_dir/NAME.h5`` at ``times`` (nearest
    records; default every record), on one colour scale; ``_p`` is added to the name for
    pressure frames.  They are written into ``into`` (created; default ``output_dir``)."""
    h5 = os.path.join(output_dir, f"{name}.h5")
    into = _folder(into, output_dir)
    times = record_times(h5) if times is None else list(times)
    scale = scales([_read(h5, t) for t in times])
    tag = "_p" if pressure else ""
    return [frame(h5, t, os.path.join(into, f"{name}{tag}_t{t:.3f}.png"), title=title, vectors=vectors,
                  pressure=pressure, dpi=dpi, scale=scale, window=window) for t in times]


def strip_layout(n: int, width: float, height: float):
    """(rows, columns) of a strip of ``n`` panels of a ``width`` × ``height`` scene: one row
    up to 3, else 3 columns (2 for a scene over 1.8 times wider than high)."""
    if n <= 3:
        return 1, n
    cols = 2 if width > 1.8 * height else 3
    return int(np.ceil(n / cols)), cols


def strip_figure(h5path: str, times: Sequence[float], title: Optional[str] = None, vectors: bool = False,
                 window=None):
    """The Figure of a strip: the records nearest to ``times`` side by side in rows
    (:func:`strip_layout`), on shared colour scales, with one set of colour bars and one
    legend.  Its panels are ``fig.panels``.  The caller closes it."""
    times = list(times)
    if not times:
        raise ValueError("strip: no times")
    recs = [_read(h5path, t) for t in times]
    d0 = recs[0]
    w, h = _shown_size(d0, window)
    rows, cols = strip_layout(len(recs), w, h)
    pw = STRIP_WIDTH / cols
    ph = _panel_height(d0, pw, window)
    n_bars = _n_colorbars(recs)
    plt = _pyplot()
    fig = plt.figure(figsize=(STRIP_WIDTH + COLORBAR_WIDTH * n_bars, rows * ph + LEGEND_HEIGHT + 0.45),
                     layout="constrained")
    gs = fig.add_gridspec(rows + 1, cols, height_ratios=(ph,) * rows + (LEGEND_HEIGHT,))
    scale = scales(recs)
    panels, mappables, handles = [], {}, []
    for k, d in enumerate(recs):
        i, j = divmod(k, cols)
        ax = fig.add_subplot(gs[i, j])
        m, h = _draw(ax, d, scale, vectors=vectors, labels=(i == rows - 1 or k + cols >= len(recs), j == 0),
                     window=window)
        ax.set_title(f"t = {d['time']:.3f} s", fontsize="medium")
        mappables.update({key: v for key, v in m.items() if key not in mappables})
        handles += h
        panels.append(ax)
    _colorbars(fig, panels, mappables)
    _legend(fig.add_subplot(gs[rows, :]), handles)
    if title:
        fig.suptitle(title)
    fig.panels = panels
    return fig


def strip(h5path: str, times: Sequence[float], png: str, title: Optional[str] = None, dpi: int = 110,
          window=None) -> str:
    """A strip of frames (:func:`strip_figure`) of ``h5path`` at ``times`` (the nearest
    records: 4 to 6 moments of the scene) into ``png``; returns the path."""
    fig = strip_figure(h5path, times, title=title, window=window)
    fig.savefig(png, dpi=dpi)
    _pyplot().close(fig)
    return png


def _sensor_units(h5path: Optional[str], sensor: str) -> Dict[str, str]:
    if not h5path or not os.path.exists(h5path):
        return {}
    with _open(h5path) as f:
        if "sensors" not in f or sensor not in f["sensors"]:
            return {}
        g = f["sensors"][sensor]
        return {c: str(g[c].attrs.get("units", "")) for c in g}


def _folder(into: Optional[str], output_dir: str) -> str:
    """The folder pictures go to (``into``, created, or the output folder)."""
    if into is None:
        return output_dir
    os.makedirs(into, exist_ok=True)
    return into


def read_csv(path: str) -> Dict[str, np.ndarray]:
    """A sensor CSV (header ``t,step,...``) as ``{column: array}``."""
    with open(path) as fh:
        rows = list(csv.reader(fh))
    head, body = rows[0], np.array(rows[1:], dtype=float).reshape(-1, len(rows[0]))
    return {c: body[:, k] for k, c in enumerate(head)}


def sensor_csvs(output_dir: str) -> List[str]:
    """The sensor CSVs of an output folder (files whose header starts with ``t,step``)."""
    out = []
    for p in sorted(glob.glob(os.path.join(output_dir, "*.csv"))):
        with open(p) as fh:
            if fh.readline().startswith("t,step"):
                out.append(p)
    return out


def series(output_dir: str, h5path: Optional[str] = None, dpi: int = 110, into: Optional[str] = None) -> List[str]:
    """One PNG ``SENSOR_series.png`` per sensor CSV of ``output_dir`` (written into ``into``,
    default ``output_dir``): every column against t, labelled with the units the HDF5 file
    gives (``h5path``; default the folder's file)."""
    plt = _pyplot()
    into = _folder(into, output_dir)
    if h5path is None:
        found = output_files(output_dir)
        h5path = found[0] if found else None
    out = []
    for p in sensor_csvs(output_dir):
        name = os.path.splitext(os.path.basename(p))[0]
        data = read_csv(p)
        units = _sensor_units(h5path, name)
        cols = [c for c in data if c not in ("t", "step")]
        groups: Dict[str, List[str]] = {}   # columns of one quantity share a panel: p_0, p_1 ...
        for c in cols:
            groups.setdefault(c.rsplit("_", 1)[0] if c.rsplit("_", 1)[-1].isdigit() else c, []).append(c)
        fig, axes = plt.subplots(len(groups), 1, figsize=(6.0, 1.0 + 1.8 * len(groups)), sharex=True,
                                 squeeze=False)
        for ax, (q, cs) in zip(axes[:, 0], groups.items()):
            for c in cs:
                ax.plot(data["t"], data[c], lw=1.2, label=c if len(cs) > 1 else None)
            u = units.get(cs[0], "")
            ax.set_ylabel(f"{q} [{u}]" if u else q)
            ax.grid(alpha=0.3)
            if len(cs) > 1:
                ax.legend(fontsize="small", ncol=min(4, len(cs)))
        axes[-1, 0].set_xlabel("t [s]")
        axes[0, 0].set_title(f"sensor {name}")
        fig.tight_layout()
        png = os.path.join(into, f"{name}_series.png")
        fig.savefig(png, dpi=dpi)
        plt.close(fig)
        out.append(png)
    return out


def animation_format() -> Optional[str]:
    """'gif' when Pillow is there, else 'mp4' when ffmpeg is, else None."""
    try:
        import PIL  # noqa: F401
        return "gif"
    except ImportError:
        return "mp4" if shutil.which("ffmpeg") else None


def animate(output_dir: str, name: str, times: Optional[Iterable[float]] = None, fps: float = 5.0,
            fmt: Optional[str] = None, title: Optional[str] = None, vectors: bool = False,
            pressure: bool = False, dpi: int = 90, into: Optional[str] = None, window=None) -> str:
    """An animation ``NAME.gif`` (or ``.mp4``) of the records of ``output_dir/NAME.h5``
    (written into ``into``, default ``output_dir``): the frames of :func:`frame_figure`, with
    their colour bars and legend, on one colour scale over the whole animation."""
    import tempfile
    fmt = fmt or animation_format()
    if fmt not in ("gif", "mp4"):
        raise RuntimeError("no animation writer: install Pillow (Debian python3-pil) or ffmpeg")
    h5 = os.path.join(output_dir, f"{name}.h5")
    times = record_times(h5) if times is None else list(times)
    scale = scales([_read(h5, t) for t in times])
    path = os.path.join(_folder(into, output_dir), f"{name}{'_p' if pressure else ''}.{fmt}")
    with tempfile.TemporaryDirectory(prefix="cipedem-anim-") as tmp:
        pngs = [frame(h5, t, os.path.join(tmp, f"{k:05d}.png"), title=title, dpi=dpi, vectors=vectors,
                      pressure=pressure, scale=scale, window=window) for k, t in enumerate(times)]
        if fmt == "gif":
            from PIL import Image
            images = [Image.open(p).convert("RGB") for p in pngs]
            images[0].save(path, save_all=True, append_images=images[1:], duration=int(round(1000 / fps)),
                           loop=0)
        else:
            import subprocess
            subprocess.run(["ffmpeg", "-y", "-loglevel", "error", "-framerate", f"{fps:g}",
                            "-i", os.path.join(tmp, "%05d.png"), "-pix_fmt", "yuv420p",
                            "-vf", "pad=ceil(iw/2)*2:ceil(ih/2)*2", path], check=True)
    return path


def output_files(output_dir: str) -> List[str]:
    """The output files of a folder (``NAME.h5`` with records; checkpoints are left out)."""
    out = []
    for p in sorted(glob.glob(os.path.join(output_dir, "*.h5"))):
        if p.endswith("_checkpoint.h5"):
            continue
        try:
            with _open(p) as f:
                if "steps" in f:
                    out.append(p)
        except OSError:
            continue
    return out


def plot_run(output_dir: str, times: Optional[Iterable[float]] = None, vectors: bool = False,
             pressure: bool = False, animation: bool = False, sensors: bool = True,
             into: Optional[str] = None) -> List[str]:
    """Frames, a strip of six of them (``NAME_strip.png``, when there are several) and
    optionally an animation of every output file of ``output_dir``, and the plots of its
    sensors, written into ``into`` (default ``output_dir``: files of the same
    names are replaced); returns the files written.  ``cipedem plot DIR`` passes
    ``DIR/plots`` unless ``--overwrite`` is given, so the frames a case wrote stay."""
    if not os.path.isdir(output_dir):
        raise FileNotFoundError(f"no output folder {output_dir}")
    files = output_files(output_dir)
    if not files and not sensor_csvs(output_dir):
        raise FileNotFoundError(f"{output_dir} holds no output file (NAME.h5) and no sensor CSV")
    written = []
    for h5 in files:
        name = os.path.splitext(os.path.basename(h5))[0]
        written += frames(output_dir, name, times, title=name.replace("_", " "), vectors=vectors, into=into)
        chosen = record_times(h5) if times is None else list(times)
        if len(chosen) > 1:   # six of them, evenly picked
            chosen = [chosen[int(round(k))] for k in np.linspace(0, len(chosen) - 1, min(6, len(chosen)))]
            written.append(strip(h5, chosen, os.path.join(_folder(into, output_dir), f"{name}_strip.png"),
                                 title=name.replace("_", " ")))
        if pressure:
            written += frames(output_dir, name, times, title=name.replace("_", " "), pressure=True, into=into)
        if animation:
            written.append(animate(output_dir, name, times, title=name.replace("_", " "), vectors=vectors,
                                   into=into))
    if sensors:
        written += series(output_dir, files[0] if files else None, into=into)
    return written
