"""Ghost-cell fill at a physical boundary, one side at a time.

The kernels act along the last array axis (``a[row, i]``); the grid passes ``a`` for the
left/right sides and ``a.T`` for the bottom/top ones.  ``G`` is the ghost width and ``n`` the
number of owned cells along the axis.  ``face`` is true when the field's nodes lie on faces
normal to the axis (u along x, v along y): then the boundary node itself is a face node
(index ``G`` on the low side, ``G + n`` on the high side).  Rule codes: 0 even (mirror),
1 odd (value on the boundary: g = 2 value - mirror), 2 copy (constant extrapolation),
3 keep (a face node on the boundary is an unknown of its own: leave it, copy it outwards;
centre fields: as copy), 4 value (every ghost, and a boundary face node, takes the value:
volume fractions at an inflow, where a mirror would give 2 C_b - C).
See :mod:`cipedem.parallel.boundary` for what each physical condition maps to.
"""
import numba as nb

EVEN, ODD, COPY, KEEP, VALUE = 0, 1, 2, 3, 4


@nb.njit(cache=True)
def fill_low(a, G, n, face, rule, value):
    """Fill the ghosts before index ``G`` (left or bottom side); ``value`` has one entry per row."""
    for r in range(a.shape[0]):
        if face:
            b = G  # the boundary node
            if rule == ODD or rule == VALUE:
                a[r, b] = value[r]
            for k in range(1, G + 1):
                if rule == EVEN:
                    a[r, b - k] = a[r, b + k]
                elif rule == ODD:
                    a[r, b - k] = 2.0 * value[r] - a[r, b + k]
                elif rule == VALUE:
                    a[r, b - k] = value[r]
                else:
                    a[r, b - k] = a[r, b]
        else:
            for k in range(G):
                if rule == EVEN:
                    a[r, G - 1 - k] = a[r, G + k]
                elif rule == ODD:
                    a[r, G - 1 - k] = 2.0 * value[r] - a[r, G + k]
                elif rule == VALUE:
                    a[r, G - 1 - k] = value[r]
                else:
                    a[r, G - 1 - k] = a[r, G]


@nb.njit(cache=True)
def fill_high(a, G, n, face, rule, value):
    """Fill the ghosts from index ``G + n`` on (right or top side)."""
    last = G + n - 1  # last owned cell
    for r in range(a.shape[0]):
        if face:
            b = G + n  # the boundary node, first ghost of the array
            if rule == ODD or rule == VALUE:
                a[r, b] = value[r]
            elif rule != KEEP:
                a[r, b] = a[r, b - 1]
            for k in range(1, G):
                if rule == EVEN:
                    a[r, b + k] = a[r, b - k]
                elif rule == ODD:
                    a[r, b + k] = 2.0 * value[r] - a[r, b - k]
                elif rule == VALUE:
                    a[r, b + k] = value[r]
                elif rule == KEEP:
                    a[r, b + k] = a[r, b]
                else:
                    a[r, b + k] = a[r, b - 1]
        else:
            for k in range(G):
                if rule == EVEN:
                    a[r, last + 1 + k] = a[r, last - k]
                elif rule == ODD:
                    a[r, last + 1 + k] = 2.0 * value[r] - a[r, last - k]
                elif rule == VALUE:
                    a[r, last + 1 + k] = value[r]
                else:
                    a[r, last + 1 + k] = a[r, last]


@nb.njit(cache=True)
def fill_sides(a, G, nx, ny, face_x, face_y, codes, vl, vr, vb, vt):
    """All four sides in one call, in the order left, right, bottom, top (the corners take
    the bottom/top rules last, as four separate calls would): ``codes[s]`` the rule code of
    side s, or -1 where this rank's block does not touch it (a neighbour rank's ghosts, or a
    periodic side); ``vl`` ... ``vt`` the rule values along each side."""
    if codes[0] >= 0:
        fill_low(a, G, nx, face_x, codes[0], vl)
    if codes[1] >= 0:
        fill_high(a, G, nx, face_x, codes[1], vr)
    if codes[2] >= 0:
        fill_low(a.T, G, ny, face_y, codes[2], vb)
    if codes[3] >= 0:
        fill_high(a.T, G, ny, face_y, codes[3], vt)
