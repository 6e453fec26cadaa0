"""Pictures of a run from its output files, without re-running it.

:func:`frames` draws PNG frames of any run's HDF5 output at chosen times: liquid (blue), gas
(white), solid (brown: the grid's φ_s), the free surface (c = ½), and the particles (bonded
ones dark, loose ones light) when the file has them.  Cases call it at the end of a run;
``cipedem plot DIR`` calls the same function.  Reads the file serially on one process.
"""
from __future__ import annotations

import os
from typing import Iterable, List, Optional

import numpy as np


def _records(f):
    steps = sorted(f["steps"])
    return [(float(f["steps"][s].attrs["time"]), s) for s in steps]


def frame(h5path: str, time: float, png: str, title: Optional[str] = None, dpi: int = 110) -> str:
    """Draw the record of ``h5path`` nearest to ``time`` into ``png``; returns the path."""
    import h5py
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    from matplotlib.colors import ListedColormap

    with h5py.File(h5path, "r", driver=None) as f:
        g = f["grid"].attrs
        nx, ny, x0, y0, dx, dy = (g[k] for k in ("nx", "ny", "x0", "y0", "dx", "dy"))
        recs = _records(f)
        t, key = min(recs, key=lambda r: abs(r[0] - time))
        rec = f["steps"][key]
        fields = rec["fields"] if "fields" in rec else {}
        phi_s = fields["phi_s"][...] if "phi_s" in fields else np.zeros((ny, nx))
        if "liquid" in fields:
            c = fields["liquid"][...]
        elif "levelset" in fields:
            c = (fields["levelset"][...] > 0).astype(float)
        else:
            c = None
        parts = None
        if "particles" in rec:
            pg = rec["particles"]
            parts = {k: pg[k][...] for k in ("x", "r", "n_bonds") if k in pg}
    xe = x0 + dx * np.arange(nx + 1)
    ye = y0 + dy * np.arange(ny + 1)
    w = (xe[-1] - xe[0])
    h = (ye[-1] - ye[0])
    fig, ax = plt.subplots(figsize=(6.0, max(2.0, 6.0 * h / w) + 0.6))
    if c is not None:
        phi_l = (1.0 - phi_s) * c
        # liquid, gas and solid fractions as one RGB image
        rgb = np.ones((ny, nx, 3))
        water, solid = np.array([0.25, 0.5, 0.9]), np.array([0.6, 0.4, 0.2])
        rgb = rgb * (1 - phi_l - phi_s)[..., None] + water * phi_l[..., None] + solid * phi_s[..., None]
        ax.imshow(np.clip(rgb, 0, 1), origin="lower", extent=(xe[0], xe[-1], ye[0], ye[-1]),
                  interpolation="nearest")
        xc, yc = 0.5 * (xe[1:] + xe[:-1]), 0.5 * (ye[1:] + ye[:-1])
        if 0 < c.min() < 1 or (c.min() < 0.5 < c.max()):
            ax.contour(xc, yc, c, levels=[0.5], colors="k", linewidths=0.6)
    if parts is not None and "x" in parts and len(parts["x"]):
        x = parts["x"]
        bonded = parts.get("n_bonds", np.zeros(len(x))) > 0
        r = parts.get("r", np.full(len(x), 0.5 * dx))
        # marker area in points² from the radius in data units
        scale = fig.get_size_inches()[0] * 72 / w
        size = (2 * r * scale * 0.8) ** 2
        ax.scatter(x[~bonded, 0], x[~bonded, 1], s=size[~bonded], c="#d9a441", linewidths=0)
        ax.scatter(x[bonded, 0], x[bonded, 1], s=size[bonded], c="#5a3a1a", linewidths=0)
    ax.set_xlim(xe[0], xe[-1])
    ax.set_ylim(ye[0], ye[-1])
    ax.set_aspect("equal")
    ax.set_xlabel("x [m]")
    ax.set_ylabel("y [m]")
    ax.set_title(f"{title + ': ' if title else ''}t = {t:.3f} s")
    fig.tight_layout()
    fig.savefig(png, dpi=dpi)
    plt.close(fig)
    return png


def frames(output_dir: str, name: str, times: Iterable[float], title: Optional[str] = None) -> List[str]:
    """PNG frames ``NAME_t0.100.png`` ... of ``output_dir/NAME.h5`` at ``times`` (nearest records)."""
    h5 = os.path.join(output_dir, f"{name}.h5")
    return [frame(h5, t, os.path.join(output_dir, f"{name}_t{t:.3f}.png"), title=title) for t in times]
