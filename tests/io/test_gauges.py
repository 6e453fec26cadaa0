"""The two wave gauges on a flat free surface at every height within a cell (one rank, no step).

A flat surface at y = h cuts its cell at the fraction f = (h - y_face)/Δy; the initial state
holds the exact liquid fractions (1 below, f in the cell, 0 above).
:class:`~cipedem.sensors.ColumnHeight` adds the column's liquid, y0 + Σ c Δy: exact, whatever f.
:class:`~cipedem.sensors.SurfaceHeight` interpolates the ½ crossing linearly between cell
centres, which puts it at y_c + (f - ½)/f Δy for f > ½ (between the cell and the dry one above)
and at y_c - Δy + ½/(1 - f) Δy for f < ½: off by (f - ½)(1/f - 1) Δy and
(½/(1 - f) - ½ - f) Δy, at most 0.0858 Δy (f = 1 - 1/√2 and 1/√2), exact at f = 0, ½ and 1.  On a
wave 5 cells high that is up to 1.7 % of its height at the crest and trough, which is why the
flume (cases/wave_flume.py) reads its heights from the column's liquid.
"""
import math

import numpy as np
import pytest

from cipedem.fluid import FluidSolver
from cipedem.geometry import Below
from cipedem.parallel import boundary
from cipedem.parallel.grid import Grid
from cipedem.sensors import ColumnHeight, SurfaceHeight

N, DY = 8, 0.01


def _crossing_error(f):
    """The ½ crossing's reading less the true height, in cells (module docstring)."""
    if f >= 0.5:
        return (f - 0.5) * (1.0 / f - 1.0)
    return 0.5 / (1.0 - f) - 0.5 - f


@pytest.mark.parametrize("f", [0.02, 0.1, 1 - 1 / math.sqrt(2), 0.4, 0.5, 0.6, 1 / math.sqrt(2), 0.9, 0.98])
def test_gauges_on_a_flat_surface(f):
    grid = Grid(n=(4, N), extent=((0.0, 4 * DY), (0.0, N * DY)), sides={"top": boundary.Open()})
    fluid = FluidSolver(grid)
    h = (3 + f) * DY
    X, Y = grid.cell_centres()
    fluid.set_state(Below(h).signed_distance(X, Y), fraction=np.clip((h - (Y - 0.5 * DY)) / DY, 0.0, 1.0))
    xs = [0.5 * DY, 2.0 * DY]
    column = np.array(ColumnHeight(fluid, xs).sample())
    crossing = np.array(SurfaceHeight(fluid, xs).sample())
    expected = _crossing_error(f)
    print(f"f = {f:.4f}: column gauge {np.abs(column - h).max() / DY:.1e} cells off, crossing "
          f"{(crossing[0] - h) / DY:+.4f} cells (formula {expected:+.4f})")
    assert np.abs(column - h).max() < 1e-12 * DY
    assert np.abs((crossing - h) / DY - expected).max() < 1e-12
    assert abs(expected) <= 0.0858
