"""Shapes, their signed distances and polygons: used both to fill the fluid (the initial level
set and liquid fraction come from a signed distance) and to build EDEM bodies (a packing
fills a polygon).

A shape offers ``signed_distance(x, y)`` (> 0 inside, m; NumPy arrays of any shape) and
``contains(points)`` for points (k, 2).  Shapes:

:class:`Rectangle`   axis-aligned box ``[x0, x1] × [y0, y1]`` (infinite bounds allowed: a
                     water column standing on the floor against a wall is
                     ``Rectangle(-inf, -inf, a, 2a)``, whose distance ignores the walls)
:class:`Below`       the half-plane y < h (a still water surface at h)
:class:`Disk`        centre and radius
:class:`Polygon`     vertices (k, 2); :func:`rectangle`, :func:`u_shape` and :func:`plate`
                     give the paper's body outlines (docs/scenes.md)
:class:`Union`       of several shapes
"""
from __future__ import annotations

import math

import numpy as np


class Shape:
    def signed_distance(self, x, y):
        raise NotImplementedError

    def contains(self, points) -> np.ndarray:
        p = np.asarray(points, dtype=float)
        return self.signed_distance(p[:, 0], p[:, 1]) > 0


class Rectangle(Shape):
    """Axis-aligned box [x0, x1] × [y0, y1] (m); bounds may be infinite."""

    def __init__(self, x0, y0, x1, y1):
        if not (x1 > x0 and y1 > y0):
            raise ValueError(f"Rectangle: need x1 > x0 and y1 > y0, got ({x0}, {y0}, {x1}, {y1})")
        self.x0, self.y0, self.x1, self.y1 = float(x0), float(y0), float(x1), float(y1)

    def signed_distance(self, x, y):
        x, y = np.asarray(x, dtype=float), np.asarray(y, dtype=float)
        inside = (x >= self.x0) & (x <= self.x1) & (y >= self.y0) & (y <= self.y1)
        d_in = np.minimum(np.minimum(x - self.x0, self.x1 - x), np.minimum(y - self.y0, self.y1 - y))
        ox = np.maximum(np.maximum(self.x0 - x, x - self.x1), 0.0)
        oy = np.maximum(np.maximum(self.y0 - y, y - self.y1), 0.0)
        return np.where(inside, d_in, -np.hypot(ox, oy))

    def polygon(self) -> np.ndarray:
        return rectangle(self.x0, self.y0, self.x1, self.y1)


class Below(Shape):
    """The half-plane y < ``h`` (a still surface at height h, m)."""

    def __init__(self, h):
        self.h = float(h)

    def signed_distance(self, x, y):
        return self.h - np.asarray(y, dtype=float) + 0.0 * np.asarray(x, dtype=float)


class Disk(Shape):
    def __init__(self, centre, radius):
        if not radius > 0:
            raise ValueError(f"Disk: radius must be > 0, got {radius}")
        self.centre, self.radius = np.asarray(centre, dtype=float), float(radius)

    def signed_distance(self, x, y):
        return self.radius - np.hypot(np.asarray(x) - self.centre[0], np.asarray(y) - self.centre[1])

    def polygon(self, n: int = 256) -> np.ndarray:
        a = 2 * np.pi * (np.arange(n) + 0.5) / n
        return self.centre + self.radius * np.column_stack((np.cos(a), np.sin(a)))


class Polygon(Shape):
    """A simple polygon of vertices (k, 2), either orientation."""

    def __init__(self, vertices):
        v = np.asarray(vertices, dtype=float)
        if v.ndim != 2 or v.shape[1] != 2 or len(v) < 3:
            raise ValueError(f"Polygon: need (k >= 3, 2) vertices, got shape {v.shape}")
        self.vertices = v

    def contains(self, points) -> np.ndarray:
        return inside_polygon(self.vertices, np.asarray(points, dtype=float))

    def signed_distance(self, x, y):
        x, y = np.asarray(x, dtype=float), np.asarray(y, dtype=float)
        p = np.column_stack((x.ravel(), y.ravel()))
        d = np.full(len(p), np.inf)
        v = self.vertices
        for a in range(len(v)):   # loop over edges (set-up only)
            A, B = v[a], v[(a + 1) % len(v)]
            AB = B - A
            t = np.clip(((p - A) @ AB) / (AB @ AB), 0.0, 1.0)
            d = np.minimum(d, np.hypot(*(p - (A + t[:, None] * AB)).T))
        s = np.where(inside_polygon(v, p), d, -d)
        return s.reshape(x.shape)


class Union(Shape):
    def __init__(self, *shapes):
        self.shapes = shapes

    def signed_distance(self, x, y):
        return np.maximum.reduce([s.signed_distance(x, y) for s in self.shapes])


def inside_polygon(poly: np.ndarray, p: np.ndarray) -> np.ndarray:
    """Even-odd point-in-polygon test, vectorised over points p (k, 2)."""
    inside = np.zeros(len(p), dtype=bool)
    x, y = p[:, 0], p[:, 1]
    m = len(poly)
    for a in range(m):  # loop over polygon edges (set-up only)
        x1, y1 = poly[a]
        x2, y2 = poly[(a + 1) % m]
        cross = (y1 > y) != (y2 > y)
        with np.errstate(divide="ignore", invalid="ignore"):
            xc = x1 + (y - y1) * (x2 - x1) / (y2 - y1)
        inside ^= cross & (x < xc)
    return inside


def rectangle(x0, y0, x1, y1) -> np.ndarray:
    """Vertices of the box [x0, x1] × [y0, y1]."""
    return np.array([[x0, y0], [x1, y0], [x1, y1], [x0, y1]], dtype=float)


def u_shape(x0, y0, width, height, wall, base) -> np.ndarray:
    """Concave U (the paper's body of §3.1–3.2): outer ``width`` × ``height`` with its lower
    left corner at (x0, y0), side walls ``wall`` thick, base ``base`` thick."""
    return np.array([[x0, y0], [x0 + width, y0], [x0 + width, y0 + height],
                     [x0 + width - wall, y0 + height], [x0 + width - wall, y0 + base],
                     [x0 + wall, y0 + base], [x0 + wall, y0 + height], [x0, y0 + height]],
                    dtype=float)


def plate(centre, length, thickness, angle) -> np.ndarray:
    """Rectangle of ``length`` × ``thickness`` centred at ``centre``, axis at ``angle`` [rad]."""
    c, s = math.cos(angle), math.sin(angle)
    ax = np.array([c, s]) * 0.5 * length
    nx = np.array([-s, c]) * 0.5 * thickness
    ctr = np.asarray(centre, dtype=float)
    return np.array([ctr - ax - nx, ctr + ax - nx, ctr + ax + nx, ctr - ax + nx])
