"""The added mass of a 2-D body moving in still water near a plane wall, by a boundary-element
(panel) solution of potential flow, written for the tests (independent of the solver).

Constant-strength source panels (Hess & Smith, Prog. Aerospace Sci. 8 (1967) 1; Katz &
Plotkin, Low-Speed Aerodynamics, 2001, §11.2) on the body's outline and, optionally, on the
side walls and the lid of a tank; the floor y = 0 is taken by the method of images (every panel
has its mirror in y = 0), so ∂φ/∂n = 0 holds there exactly.  The body moves upwards at unit
speed: ∂φ/∂n = n_y on its outline, 0 on the tank's walls.  Its added mass is twice the fluid's
kinetic energy, a = -ρ ∮ φ n_y ds (n out of the body, into the water).

Checked against closed forms (tests/coupling/test_near_walls.py): a circle far from walls
gives ρπR² to 0.17 % with 800 panels (first order in the panel); a circle near a wall the
method of images' series (:func:`tests.coupling.scenes.cylinder_near_wall_added_mass`) to
0.3 %; a rectangle with B/H = 2 moving across its beam C_A = 1.364 against DNV-RP-H103's 1.36
(Table A-1).  A flat body near the floor: the added mass grows as the squeeze film under it,
a → (2/3) ρ b³/h for a gap h ≪ b = B/2, plus the flow round its ends.
"""
import math

import numpy as np


def _panel_potential_velocity(X, Y, x1, y1, x2, y2):
    """Potential and velocity (u, v) at points (X, Y) [n_points, 1] of unit-strength source
    panels from (x1, y1) to (x2, y2) [1, n_panels]: φ = (1/2π) ∫ ln r ds, by the closed form."""
    L = np.hypot(x2 - x1, y2 - y1)
    tx, ty = (x2 - x1) / L, (y2 - y1) / L
    nx, ny = ty, -tx
    dx, dy = X - x1, Y - y1
    xi = dx * tx + dy * ty
    eta = dx * nx + dy * ny
    r1 = np.hypot(xi, eta)
    r2 = np.hypot(xi - L, eta)
    th = np.arctan2(eta, xi - L) - np.arctan2(eta, xi)
    with np.errstate(divide="ignore", invalid="ignore"):
        l1 = np.where(r1 > 0, np.log(np.where(r1 > 0, r1, 1.0)), 0.0)
        l2 = np.where(r2 > 0, np.log(np.where(r2 > 0, r2, 1.0)), 0.0)
    phi = (xi * l1 + (L - xi) * l2 - L + eta * th) / (2 * math.pi)
    u_xi = (l1 - l2) / (2 * math.pi)
    u_eta = th / (2 * math.pi)
    return phi, u_xi * tx + u_eta * nx, u_xi * ty + u_eta * ny


def _polygon_panels(points, panel_length, closed=True):
    """Panels along the polygon ``points`` (closed: counter-clockwise, the normal (t_y, -t_x)
    points out; open: the normal on the right of the way), each side cut into pieces of at
    most ``panel_length``."""
    out = []
    for k in range(len(points) if closed else len(points) - 1):
        (ax, ay), (bx, by) = points[k], points[(k + 1) % len(points)]
        n = max(1, int(math.ceil(math.hypot(bx - ax, by - ay) / panel_length)))
        s = np.linspace(0.0, 1.0, n + 1)
        for a, b in zip(s[:-1], s[1:]):
            out.append((ax + a * (bx - ax), ay + a * (by - ay), ax + b * (bx - ax), ay + b * (by - ay)))
    return np.array(out)


def _solve(body, panel_length, tank):
    """The panels (the body's first, then the tank's walls and lid) and their source
    strengths for the body moving upwards at unit speed (:func:`added_mass`)."""
    P = _polygon_panels(body, panel_length)
    nb = len(P)
    if tank is not None:
        xl, xr, top = tank
        walls = np.concatenate([_polygon_panels([(xl, 0.0), (xl, top)], 4 * panel_length, False),   # the walls'
                                _polygon_panels([(xr, top), (xr, 0.0)], 4 * panel_length, False),   # normals point
                                _polygon_panels([(xl, top), (xr, top)], 4 * panel_length, False)])  # into the water
        P = np.concatenate([P, walls])
    x1, y1, x2, y2 = (P[:, k][None, :] for k in range(4))
    L = np.hypot(x2 - x1, y2 - y1)[0]
    nx, ny = ((y2 - y1) / L)[0], (-(x2 - x1) / L)[0]
    xc, yc = (0.5 * (x1 + x2)).T, (0.5 * (y1 + y2)).T
    phi, u, v = _panel_potential_velocity(xc, yc, x1, y1, x2, y2)
    # the panel's own normal velocity on its water side is 1/2 (the jump of a source sheet)
    un = u * nx[:, None] + v * ny[:, None]
    np.fill_diagonal(un, 0.5)
    phi_i, u_i, v_i = _panel_potential_velocity(xc, yc, x1, -y1, x2, -y2)   # the mirror panels
    un += u_i * nx[:, None] + v_i * ny[:, None]
    phi += phi_i
    rhs = np.zeros(len(P))
    rhs[:nb] = ny[:nb]
    # in a closed tank the Neumann problem fixes φ up to a constant (the equations have a null
    # space; the net flux through the body is zero, so they are consistent), which adds
    # nothing to ∮ φ n_y ds: any least-squares solution serves
    sigma = np.linalg.lstsq(un, rhs, rcond=None)[0] if tank is not None else np.linalg.solve(un, rhs)
    return P, nb, L, ny, phi @ sigma, sigma


def added_mass(body, panel_length, tank=None, rho=1000.0):
    """Vertical added mass [kg/m] of the polygon ``body`` (counter-clockwise (x, y) points, all
    above the floor y = 0) moving upwards; ``tank``: (x_left, x_right, lid height) of the tank's
    side walls and lid (None: unbounded water above the floor)."""
    P, nb, L, ny, phi_c, _ = _solve(body, panel_length, tank)
    return -rho * float(np.sum(phi_c[:nb] * ny[:nb] * L[:nb]))


def velocity(body, panel_length, X, Y, tank=None):
    """The potential flow's velocity (u, v) at the points (X, Y) (arrays of one shape, in the
    water) round the polygon ``body`` moving upwards at unit speed (:func:`added_mass`)."""
    P, _, _, _, _, sigma = _solve(body, panel_length, tank)
    x1, y1, x2, y2 = (P[:, k][None, :] for k in range(4))
    pts_x, pts_y = np.ravel(X)[:, None], np.ravel(Y)[:, None]
    _, u, v = _panel_potential_velocity(pts_x, pts_y, x1, y1, x2, y2)
    _, u_i, v_i = _panel_potential_velocity(pts_x, pts_y, x1, -y1, x2, -y2)
    return (u + u_i) @ sigma, (v + v_i) @ sigma


def rectangle(x0, y0, x1, y1):
    """The counter-clockwise corners of a rectangle."""
    return [(x0, y0), (x1, y0), (x1, y1), (x0, y1)]
