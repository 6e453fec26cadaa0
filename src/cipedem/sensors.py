"""Sensors: gauges and probes a case declares in one line each, sampled by the driver.

A sensor has a ``name`` (its CSV file ``NAME.csv`` in the output folder and its key in
``Simulation.series``), ``columns`` (the names of the numbers it returns), an optional
``interval`` (s; None: every step; the driver shortens a step to land on a sample time), and
``sample()``, which every rank calls after a step and which returns the same numbers on every
rank (the reductions are inside).

Fluid gauges read the liquid fraction of the fluid part, c = φ_l / (1 - φ_s), whose ½ level
is the free surface:

:class:`SurgeFront`     the foremost ½ crossing along a row of cells (a dam-break front)
:class:`SurfaceHeight`  the topmost ½ crossing up a column of cells, at given x (wave gauges,
                        like interFoam's ``interfaceHeight``; a dam-break column height)
:class:`ColumnHeight`   the liquid's height from the column's liquid volume (the flume's wave gauge)
:class:`PointProbe`     p, u, v and c interpolated at points
:class:`MaxSpeed`       the largest |u|, |v| on the grid (the spurious-current measure)
:class:`WallForce`      the pressure force and moment on a side wall of the domain (waves on a wall)

Particle sensors read the EDEM stage's particles (owned ones, reduced over ranks):

:class:`BodyMotion`     centroid (mass-weighted) position and velocity of a body, and the
                        highest and lowest particle (tops and bottoms of floating bodies)
:class:`ParticleTrack`  position of chosen particles (by global id), e.g. a wall's tip
:class:`FluidForce`     the total fluid force on a body (eq. 36), N per m depth
:class:`BondCount`      intact pore springs (and how many broke)
:class:`BondStrain`     the largest strain |L/L0 - 1| of an intact pore spring

Every sensor states its columns' units and meaning (``quantities``: column -> (units, long
name), written to the HDF5 file and used by the plots' labels).  A reading that does not
exist yet (no liquid in a window, a dry gauge column, no particle of a body) is NaN, never
an infinity: the CSVs hold ``nan`` there, and the column's long name says when.  The
reductions over ranks still run on ±inf (an identity of max/min), turned into NaN after.

Scene measurements: :class:`Overturning` (columns with liquid above gas above liquid),
:class:`LiquidTop` (the highest liquid in an x-window: run-up on a wall; :class:`LiquidTopIn`
in a window that may move with a body), :class:`LiquidIn`
(the liquid volume in a window, fixed or following a body), and the end-of-run analyses
:func:`fragments` (pieces of the intact bond graph) and :func:`dominant_frequency`.
"""
from __future__ import annotations

from typing import Sequence

import numpy as np

from .kernels import analysis as analysis_kernels
from .kernels.interp import bilinear


#: a liquid volume below this fraction of one cell's area is no water: the interface's smear
#: leaves traces where no water went (scene 3.3b's lee side: 3.3e-10 m² at 120 cells, 1.3e-3 of
#: a cell's area, 2.5e-12 m² at 160), while the thinnest film a cell resolves is a good fraction
#: of it.  Outcome words that rest on a volume (overtopped, a wet window) use :func:`zero_volume`.
V_ZERO_FRACTION = 1e-2


def zero_volume(grid) -> float:
    """The liquid volume [m² per m depth] at or below which a window holds no water:
    :data:`V_ZERO_FRACTION` of one cell's area."""
    return V_ZERO_FRACTION * grid.dx * grid.dy


def _nan_if_inf(values):
    """NaN where a max/min reduction found nothing (±inf): "no reading" in the CSVs."""
    a = np.asarray(values, dtype=float)
    return tuple(np.where(np.isinf(a), np.nan, a).ravel())


def liquid_level(fluid) -> np.ndarray:
    """c - ½ on the local grid (c the liquid fraction of the fluid part): > 0 in liquid."""
    return fluid.mixture.phi_l / np.maximum(1.0 - fluid.phi_s.a, 1e-12) - 0.5


class SurgeFront:
    """x (m) of the foremost wet-to-dry crossing of c = ½ along the bottom row of cells
    (linear interpolation between cell centres; the far wall if the row is wet to its end);
    NaN while the bottom row holds no wet-to-dry crossing."""

    columns = ("x_front",)
    quantities = {"x_front": ("m", "surge front position along the floor (foremost c = 0.5 crossing of the "
                                   "bottom row; NaN: no liquid on the bottom row)")}

    def __init__(self, fluid, name="front", interval=None):
        self.fluid, self.name, self.interval = fluid, name, interval

    def sample(self):
        g, G = self.fluid.grid, self.fluid.grid.G
        x_front = -np.inf
        if g.own[1][0] == 0:
            row = liquid_level(self.fluid)[G, G:G + g.nxl + 1]
            wet = np.nonzero(row[:-1] > 0)[0]
            if wet.size:
                i = wet[-1]
                xc = g.xc[G + i]
                if g.own[0][0] + i == g.nx - 1:
                    x_front = g.x1
                elif row[i + 1] <= 0:
                    x_front = xc + row[i] / (row[i] - row[i + 1]) * g.dx
        return _nan_if_inf(g.max(x_front))


class SurfaceHeight:
    """Height y (m) of the topmost wet-to-dry crossing of c = ½ up the column of cells that
    holds each x in ``xs`` (the cell centre's height if the column is wet to its top);
    NaN for a dry column."""

    quantities = {"eta": ("m", "free-surface height y (topmost c = 0.5 crossing) at the gauge's x "
                               "(NaN: no liquid in the gauge's column)")}

    def __init__(self, fluid, xs: Sequence[float], name="surface", interval=None):
        self.fluid, self.name, self.interval = fluid, name, interval
        g = fluid.grid
        self.xs = [float(x) for x in xs]
        if not self.xs:
            raise ValueError(f"{name}: xs is empty; a surface-height sensor needs at least one gauge x (m)")
        for x in self.xs:
            if not g.x0 <= x <= g.x1:
                raise ValueError(f"{name}: gauge x = {x} m is outside the domain [{g.x0}, {g.x1}]")
        self.columns = tuple(f"eta_{k}" for k in range(len(self.xs))) if len(self.xs) > 1 else ("eta",)
        self._cols = [min(int((x - g.x0) / g.dx), g.nx - 1) for x in self.xs]

    def sample(self):
        g, G = self.fluid.grid, self.fluid.grid.G
        level = liquid_level(self.fluid)
        out = np.full(len(self.xs), -np.inf)
        (i0, i1), (j0, _) = g.own
        for k, ic in enumerate(self._cols):
            if not i0 <= ic < i1:
                continue
            col = level[G:G + g.nyl + 1, G + ic - i0]
            wet = np.nonzero(col[:-1] > 0)[0]
            if wet.size:
                j = wet[-1]
                if col[j + 1] <= 0:
                    out[k] = g.yc[G + j] + col[j] / (col[j] - col[j + 1]) * g.dy
                else:
                    out[k] = g.yc[G + j]
        return _nan_if_inf(g.max(out))


class ColumnHeight(SurfaceHeight):
    """Height y (m) of the liquid in the column of cells that holds each x in ``xs``, from its
    volume: y0 + Σ c Δy up the column (the liquid fraction of the fluid part, c = φ_l / (1 - φ_s)).
    A wave gauge that does not depend on the interface's profile across its cell, as the ½
    crossing's linear interpolation does; it counts drops and bubbles in the column as liquid
    and gas, so it is the surface only where the column holds one layer of water (waves that do
    not break, no body in the column)."""

    quantities = {"eta": ("m", "liquid height at the gauge's x from the column's liquid volume, y0 + Σ c Δy")}

    def sample(self):
        g, G = self.fluid.grid, self.fluid.grid.G
        c = liquid_level(self.fluid) + 0.5
        out = np.zeros(len(self.xs))
        (i0, i1), _ = g.own
        for k, ic in enumerate(self._cols):
            if i0 <= ic < i1:
                out[k] = float(np.sum(c[G:G + g.nyl, G + ic - i0])) * g.dy
        out = g.sum(out)
        return tuple(g.y0 + out)


class PointProbe:
    """p [Pa], u, v [m/s] and the liquid fraction c at each point of ``points`` (bilinear)."""

    quantities = {"p": ("Pa", "pressure, gauge, at the probe point (bilinear)"),
                  "u": ("m/s", "velocity, x component, at the probe point (bilinear)"),
                  "v": ("m/s", "velocity, y component, at the probe point (bilinear)"),
                  "c": ("1", "liquid fraction of the fluid part at the probe point (bilinear)")}

    def __init__(self, fluid, points, name="probes", interval=None):
        self.fluid, self.name, self.interval = fluid, name, interval
        self.points = np.atleast_2d(np.asarray(points, dtype=float))
        g = fluid.grid
        if np.any(self.points[:, 0] < g.x0) or np.any(self.points[:, 0] > g.x1) or \
                np.any(self.points[:, 1] < g.y0) or np.any(self.points[:, 1] > g.y1):
            raise ValueError(f"{name}: a probe point lies outside the domain")
        (x_lo, x_hi), (y_lo, y_hi) = g.subdomain
        p = self.points
        self._mine = (p[:, 0] >= x_lo) & (p[:, 1] >= y_lo) & ((p[:, 0] < x_hi) | (x_hi == g.x1)) & \
                     ((p[:, 1] < y_hi) | (y_hi == g.y1))
        self.columns = tuple(f"{q}_{k}" for k in range(len(p)) for q in ("p", "u", "v", "c"))

    def sample(self):
        fl, g = self.fluid, self.fluid.grid
        g.halo(fl.p)
        level = liquid_level(fl) + 0.5
        pts = self.points[self._mine]
        vals = np.zeros((len(self.points), 4))
        if len(pts):
            off = (g.own[0][0] - g.G, g.own[1][0] - g.G)
            got = []
            for a, (ox, oy) in ((fl.p.a, (0.5, 0.5)), (fl.u.f.a, (0.0, 0.5)), (fl.v.f.a, (0.5, 0.0)), (level, (0.5, 0.5))):
                out = np.empty(len(pts))
                bilinear(a, g.x0 + ox * g.dx, g.y0 + oy * g.dy, g.dx, g.dy, off[0], off[1], pts, out)
                got.append(out)
            vals[self._mine] = np.column_stack(got)
        return tuple(g.sum(vals).ravel())


class WallForce:
    """The pressure force on a side wall of the domain [N per m depth], F = ∫ p dy (left, right)
    or ∫ p dx (bottom), and its moment about the wall's lower (left) end [N m per m], from the
    pressure at the centres of the cells beside the wall.

    At a wall the normal velocity is zero at all times, so the normal pressure gradient is the
    body force's alone (zero across a vertical wall, inviscid): the cell centre half a cell away
    holds the wall's pressure to second order.  p is gauge pressure (zero in the open air), so
    F includes the hydrostatic ρ g h² / 2 of still water."""

    columns = ("F", "M")
    quantities = {"F": ("N/m", "pressure force on the side wall, ∫ p along it (positive: pushes outwards)"),
                  "M": ("N", "moment of that pressure about the wall's lower or left end (N m per m)")}

    def __init__(self, fluid, side="right", name="wall_force", interval=None):
        if side not in ("left", "right", "bottom"):
            raise ValueError(f"{name}: side must be 'left', 'right' or 'bottom', got {side!r}")
        self.fluid, self.side, self.name, self.interval = fluid, side, name, interval

    def sample(self):
        g, G = self.fluid.grid, self.fluid.grid.G
        F = M = 0.0
        if g.touches(self.side):
            p = self.fluid.p.a
            if self.side == "bottom":
                line, s, ds = p[G, G:G + g.nxl], g.xc[G:G + g.nxl] - g.x0, g.dx
            else:
                i = G if self.side == "left" else G + g.nxl - 1
                line, s, ds = p[G:G + g.nyl, i], g.yc[G:G + g.nyl] - g.y0, g.dy
            F, M = float(np.sum(line) * ds), float(np.sum(line * s) * ds)
        return tuple(g.sum(np.array([F, M])))


class MaxSpeed:
    """max(|u|, |v|) over the grid's faces after the step [m/s] (from the fluid's diagnostics)."""

    columns = ("u_max",)
    quantities = {"u_max": ("m/s", "largest |u|, |v| over the grid's faces after the step")}

    def __init__(self, fluid, name="speed", interval=None):
        self.fluid, self.name, self.interval = fluid, name, interval

    def sample(self):
        return (self.fluid.last.get("umax", 0.0),)


def _body_mask(ps, body):
    n = ps.n
    return np.ones(n, bool) if body is None else ps["body"][:n] == body


class BodyMotion:
    """Centroid x, y [m] and velocity u, v [m/s] of body ``body`` (index in the DEM's list;
    None: all particles), and its highest and lowest particle centres y_top, y_bottom [m]."""

    columns = ("x", "y", "u", "v", "y_top", "y_bottom")
    quantities = {"x": ("m", "body centroid x (mass-weighted)"), "y": ("m", "body centroid y (mass-weighted)"),
                  "u": ("m/s", "body centroid velocity, x component"),
                  "v": ("m/s", "body centroid velocity, y component"),
                  "y_top": ("m", "highest particle centre of the body (NaN: no particle left)"),
                  "y_bottom": ("m", "lowest particle centre of the body (NaN: no particle left)")}

    def __init__(self, edem, body=None, name="body", interval=None):
        self.edem, self.body, self.name, self.interval = edem, body, name, interval

    def sample(self):
        ps, layer = self.edem.ps, self.edem.layer
        sel = _body_mask(ps, self.body)
        m = ps["m"][: ps.n][sel]
        x = ps["x"][: ps.n][sel]
        v = ps["v"][: ps.n][sel]
        s = layer.sum(np.array([m.sum(), (m * x[:, 0]).sum(), (m * x[:, 1]).sum(),
                                (m * v[:, 0]).sum(), (m * v[:, 1]).sum()]))
        top = layer.max(float(x[:, 1].max()) if len(x) else -np.inf)
        bottom = layer.min(float(x[:, 1].min()) if len(x) else np.inf)
        M = s[0] if s[0] > 0 else np.nan
        return (s[1] / M, s[2] / M, s[3] / M, s[4] / M) + _nan_if_inf([top, bottom])


class ParticleTrack:
    """Positions of the particles with global ids ``gids`` (mean of them if ``mean``) [m];
    NaN for a particle no longer in the scene."""

    quantities = {"x": ("m", "tracked particles' centre x (mean over them; NaN: none left)", "particle"),
                  "y": ("m", "tracked particles' centre y (mean over them; NaN: none left)", "particle")}

    def __init__(self, edem, gids, name="track", mean=True, interval=None):
        self.edem, self.name, self.interval, self.mean = edem, name, interval, bool(mean)
        self.gids = np.asarray(gids, dtype=np.int64)
        self.columns = ("x", "y") if mean else tuple(f"{q}_{g}" for g in self.gids for q in ("x", "y"))

    def sample(self):
        ps, layer = self.edem.ps, self.edem.layer
        gid = ps["gid"][: ps.n]
        out = np.zeros((len(self.gids), 3))
        idx = np.searchsorted(self.gids, gid) if len(self.gids) else gid
        hit = (idx < len(self.gids)) & (self.gids[np.minimum(idx, len(self.gids) - 1)] == gid)
        out[idx[hit], 0:2] = ps["x"][: ps.n][hit]
        out[idx[hit], 2] = 1.0
        out = layer.sum(out)
        found = out[:, 2] > 0
        if self.mean:
            return tuple(out[found, 0:2].mean(axis=0)) if found.any() else (np.nan, np.nan)
        xy = np.where(found[:, None], out[:, 0:2], np.nan)
        return tuple(xy.ravel())


class FluidForce:
    """Total fluid force (pressure and viscous stress, eq. 36) on body ``body`` [N/m]: the sum
    of the particles' ``f_fluid`` (the force they carry into the next step's sub-steps)."""

    columns = ("F_x", "F_y")
    quantities = {"F_x": ("N/m", "fluid force on the body per unit depth, x component (eq. 36)"),
                  "F_y": ("N/m", "fluid force on the body per unit depth, y component (eq. 36)")}

    def __init__(self, edem, body=None, name="force", interval=None):
        self.edem, self.body, self.name, self.interval = edem, body, name, interval

    def sample(self):
        ps = self.edem.ps
        sel = _body_mask(ps, self.body)
        return tuple(self.edem.layer.sum(ps["f_fluid"][: ps.n][sel].sum(axis=0)))


class BondCount:
    """Intact pore springs in the scene and the number broken since the start."""

    columns = ("bonds", "broken")
    quantities = {"bonds": ("count", "intact pore springs (bonds) in the scene"),
                  "broken": ("count", "pore springs broken since the start")}

    def __init__(self, edem, name="bonds", interval=None):
        self.edem, self.name, self.interval = edem, name, interval

    def sample(self):
        intact = self.edem.count()[0]
        return (intact, self.edem.n_bonds0 - intact)



class BondStrain:
    """The largest strain |L/L0 - 1| over the intact pore springs [1] (a body's peak strain:
    the maximum of this series over the run)."""

    columns = ("strain",)
    quantities = {"strain": ("1", "largest strain |L/L0 - 1| over the intact pore springs")}

    def __init__(self, edem, name="strain", interval=None):
        self.edem, self.name, self.interval = edem, name, interval

    def sample(self):
        ps, P = self.edem.ps, self.edem.ps.pairs
        local = analysis_kernels.max_bond_strain(ps.n, ps["x"], P.ptr, self.edem.neighbours.partner,
                                                 P["kind"], P["state"], P["L0"])
        return (self.edem.layer.max(float(local)),)


class Overturning:
    """How many columns of cells hold liquid above gas above liquid (gas at least ``gap``
    cells, the upper liquid at least ``thick`` cells): > 0 when the free surface overturns.

    ``above_solid``: look only above the highest solid cell (φ_s > ½) of each column, the
    cells at and below it counting as liquid; otherwise a solid cell, whose fluid part is
    empty, reads as gas, and a submerged body (a wall bent over in a current) with water
    under and over it would count as an overturned surface.  ``where``: also the columns
    ``x_min``, ``x_max`` [m], the first and last overturned column's centre (NaN when none)."""

    columns = ("overturned",)
    quantities = {"overturned": ("count", "columns of cells with liquid above gas above liquid (an overturned "
                                          "free surface)"),
                  "x_min": ("m", "centre x of the first overturned column (NaN: none)"),
                  "x_max": ("m", "centre x of the last overturned column (NaN: none)")}

    def __init__(self, fluid, name="overturning", interval=None, gap=2, thick=2, x_range=None, above_solid=False,
                 where=False):
        self.fluid, self.name, self.interval, self.gap, self.thick = fluid, name, interval, int(gap), int(thick)
        self.x_range, self.above_solid, self.where = x_range, bool(above_solid), bool(where)
        if self.where:
            self.columns = ("overturned", "x_min", "x_max")

    def sample(self):
        g = self.fluid.grid
        c = g.gather(liquid_level(self.fluid) + 0.5)
        if self.above_solid:
            solid = g.gather(self.fluid.phi_s.a) > 0.5
            under = np.flip(np.cumsum(np.flip(solid, axis=0), axis=0), axis=0) > 0
            c = np.where(under, 1.0, c)
        if self.x_range is not None:
            xc = g.x0 + (np.arange(g.nx) + 0.5) * g.dx
            c = np.ascontiguousarray(c[:, (xc >= self.x_range[0]) & (xc <= self.x_range[1])])
        if not self.where:
            return (analysis_kernels.overturned_columns(c, self.gap, self.thick),)
        xc = g.x0 + (np.arange(g.nx) + 0.5) * g.dx
        if self.x_range is not None:
            xc = xc[(xc >= self.x_range[0]) & (xc <= self.x_range[1])]
        x = xc[analysis_kernels.overturned_flags(np.ascontiguousarray(c), self.gap, self.thick)]
        return (len(x), float(x.min()) if len(x) else np.nan, float(x.max()) if len(x) else np.nan)


class LiquidTop:
    """Height [m] of the highest cell centre with liquid (c > ½) among the columns in
    x0 ≤ x ≤ x1 (run-up on a wall's face); NaN while there is none (before the water
    arrives)."""

    columns = ("y_top",)
    quantities = {"y_top": ("m", "highest cell centre with liquid (c > 0.5) in the window (NaN: no liquid "
                                 "in it yet)")}

    def __init__(self, fluid, x0, x1, name="runup", interval=None):
        self.fluid, self.name, self.interval = fluid, name, interval
        g = fluid.grid
        G = g.G
        xc = g.xc[G:G + g.nxl]
        self._cols = np.nonzero((xc >= x0) & (xc <= x1))[0]

    def sample(self):
        g, G = self.fluid.grid, self.fluid.grid.G
        top = -np.inf
        if len(self._cols):
            lev = liquid_level(self.fluid)[G:G + g.nyl, G:G + g.nxl][:, self._cols]
            rows = np.nonzero((lev > 0).any(axis=1))[0]
            if rows.size:
                top = float(g.yc[G + rows[-1]])
        return _nan_if_inf(g.max(top))


class LiquidIn:
    """Liquid volume [m² per m depth] and the mean liquid fraction of the fluid part in a
    window: fixed ``box`` = (x0, x1, y0, y1), or ``box`` a callable returning it (collective;
    e.g. a body's concavity from its particles) evaluated at each sample."""

    columns = ("V_liquid", "c_mean")
    quantities = {"V_liquid": ("m2", "liquid volume in the window per unit depth, as measured (the scenes "
                                     "count a value at or below 1e-2 of a cell's area as no water: "
                                     "cipedem.sensors.zero_volume)"),
                  "c_mean": ("1", "mean liquid fraction of the window's fluid part (NaN: no fluid part)")}

    def __init__(self, fluid, box, name="window", interval=None):
        self.fluid, self.box, self.name, self.interval = fluid, box, name, interval

    def sample(self):
        fl, g = self.fluid, self.fluid.grid
        G = g.G
        x0, x1, y0, y1 = self.box() if callable(self.box) else self.box
        xc, yc = g.xc[G:G + g.nxl], g.yc[G:G + g.nyl]
        sel = np.ix_((yc >= y0) & (yc <= y1), (xc >= x0) & (xc <= x1))
        phi_l = fl.mixture.phi_l[G:G + g.nyl, G:G + g.nxl][sel]
        phi_f = 1.0 - fl.phi_s.a[G:G + g.nyl, G:G + g.nxl][sel]
        vl, vf = g.sum(np.array([phi_l.sum(), phi_f.sum()])) * g.dx * g.dy
        return (vl, vl / vf if vf > 0 else np.nan)


def body_box(edem, body=None):
    """(x_min, x_max, y_min, y_max) of a body's particle centres (collective)."""
    ps = edem.ps
    sel = _body_mask(ps, body)
    x = ps["x"][: ps.n][sel]
    lo = edem.layer.min(np.array([x[:, 0].min(), x[:, 1].min()]) if len(x) else np.array([np.inf, np.inf]))
    hi = edem.layer.max(np.array([x[:, 0].max(), x[:, 1].max()]) if len(x) else np.array([-np.inf, -np.inf]))
    return float(lo[0]), float(hi[0]), float(lo[1]), float(hi[1])


def fragments(edem, min_size=1):
    """The pieces of the bonded bodies: connected components of the intact pore springs.

    Returns ``{"gid", "label", "size", "x", "top", "bottom", "body"}`` on every rank: each
    particle's global id and the label of its piece (the smallest gid in it), each piece's
    particle count, its centroid, its highest and lowest particle centre (y) and its body
    index (pieces smaller than ``min_size`` particles are not listed in size/x/top/bottom/body;
    loose particles are pieces of one)."""
    ps, P = edem.ps, edem.ps.pairs
    n = ps.n
    row = np.repeat(np.arange(n), np.diff(P.ptr[: n + 1]))
    live = (P["kind"] == 1) & (P["state"] == 1)
    gid = ps["gid"][:n]
    pairs = np.column_stack((gid[row[live]], P["gid"][live])).astype(np.int64)
    pairs = pairs[pairs[:, 0] < pairs[:, 1]]
    layer = edem.layer
    all_pairs = layer.allgather_rows(pairs.reshape(-1, 2))
    g = layer.gather(ps, ["x", "body"])
    order = g["gid"]
    index = np.searchsorted(order, all_pairs)
    label = analysis_kernels.components(len(order), index.reshape(-1, 2).astype(np.int64))
    labels, inverse, size = np.unique(label, return_inverse=True, return_counts=True)
    keep = size >= min_size
    cx = np.bincount(inverse, weights=g["x"][:, 0]) / size
    cy = np.bincount(inverse, weights=g["x"][:, 1]) / size
    top = np.full(len(labels), -np.inf)
    bottom = np.full(len(labels), np.inf)
    np.maximum.at(top, inverse, g["x"][:, 1])
    np.minimum.at(bottom, inverse, g["x"][:, 1])
    body = np.zeros(len(labels), np.int64)
    body[inverse] = g["body"]
    return {"gid": order, "label": order[label], "size": size[keep],
            "x": np.column_stack((cx, cy))[keep], "top": top[keep], "bottom": bottom[keep], "body": body[keep]}


def dominant_frequency(t, y):
    """Frequency [Hz] of the largest peak of the spectrum of y(t) - mean (resampled evenly)."""
    t, y = np.asarray(t, float), np.asarray(y, float)
    if len(t) < 8 or t[-1] <= t[0]:
        return float("nan")
    tt = np.linspace(t[0], t[-1], 4 * len(t))
    yy = np.interp(tt, t, y)
    yy -= yy.mean()
    spec = np.abs(np.fft.rfft(yy * np.hanning(len(yy))))
    f = np.fft.rfftfreq(len(yy), tt[1] - tt[0])
    k = 1 + int(np.argmax(spec[1:]))
    return float(f[k])


class SceneMonitor:
    """What every coupled scene reports: the liquid volume's drift [1], the EDEM sub-steps of
    the fluid step, the peak pore-spring strain [1], the particles removed through open sides
    and the particles' kinetic energy [J/m], every step."""

    columns = ("drift", "N_d", "strain", "removed", "KE_solid")
    quantities = {"drift": ("1", "liquid volume drift, (V - V0) / V0"),
                  "N_d": ("count", "EDEM sub-steps in the fluid step"),
                  "strain": ("1", "largest strain |L/L0 - 1| over the intact pore springs"),
                  "removed": ("count", "particles removed through open sides since the start"),
                  "KE_solid": ("J/m", "kinetic energy of the particles (translation and rotation)")}

    def __init__(self, fluid, edem, name="monitor", interval=None):
        self.fluid, self.edem, self.name, self.interval = fluid, edem, name, interval
        self._strain = BondStrain(edem)

    def sample(self):
        removed = getattr(getattr(self.edem, "neighbours", None), "n_removed", 0)
        return (self.fluid.last.get("drift", 0.0), getattr(self.edem, "last_n_d", 0),
                self._strain.sample()[0], removed, self.edem.kinetic_energy())


class LiquidTopIn:
    """Height [m] of the highest cell centre with liquid (c > ½) in a window: fixed ``box`` =
    (x0, x1, y0, y1), or ``box`` a callable returning it (collective; e.g. the strip in front
    of a wall that slides, from its particles), evaluated at each sample; NaN while there is
    none (before the water arrives).  The moving-window form of :class:`LiquidTop` (run-up on
    a wall that moves)."""

    columns = ("y_top",)
    quantities = LiquidTop.quantities

    def __init__(self, fluid, box, name="runup", interval=None):
        self.fluid, self.box, self.name, self.interval = fluid, box, name, interval

    def sample(self):
        g, G = self.fluid.grid, self.fluid.grid.G
        x0, x1, y0, y1 = self.box() if callable(self.box) else self.box
        xc, yc = g.xc[G:G + g.nxl], g.yc[G:G + g.nyl]
        rows = (yc >= y0) & (yc <= y1)
        cols = (xc >= x0) & (xc <= x1)
        top = -np.inf
        if rows.any() and cols.any():
            wet = (liquid_level(self.fluid)[G:G + g.nyl, G:G + g.nxl][np.ix_(rows, cols)] > 0).any(axis=1)
            if wet.any():
                top = float(yc[rows][np.nonzero(wet)[0][-1]])
        return _nan_if_inf(g.max(top))


def crossing_frequency(t, y):
    """Frequency [Hz] from the mean interval between upward crossings of the mean of y(t)
    (linear interpolation between samples): a check on :func:`dominant_frequency`, whose
    resolution is 1/(t_end - t_start); nan with fewer than two crossings."""
    t, y = np.asarray(t, float), np.asarray(y, float)
    z = y - y.mean()
    k = np.nonzero((z[:-1] < 0) & (z[1:] >= 0))[0]
    if len(k) < 2:
        return float("nan")
    tc = t[k] - z[k] * (t[k + 1] - t[k]) / (z[k + 1] - z[k])
    return float((len(tc) - 1) / (tc[-1] - tc[0]))
