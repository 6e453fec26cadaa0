"""Where a submerged body's excess added mass sits on the grid (issue #22).

A rigid rectangle 50 × 25 mm (beam horizontal) released from rest at the centre of a closed
0.4 m box of water (the scene of ``tests/coupling/scenes.py``, ``submerged_rectangle``); over
its first steps, after each step's projection, the grid's vertical velocity at the cell
centres is compared with the body's: in the cells the solid fills (φ_s > 0.999: is the grid's
solid region rigid?) and in the partly solid cells of its edge (how much of the water there
moves with the body).  Printed per case: the body's speed over the full cells' mean, their
spread (max − min over the mean), the edge cells' mean over the body's, the water volume in
the edge cells (Σ (1 − φ_s) ΔV over them), and the added mass from the acceleration over the
run against the reference of tests/coupling/test_floating.py (DNV-RP-H103's rectangle, a/b = 2:
C_A = 1.36, a = C_A ρ π (B/2)², plus the box's confinement: 2.719 kg/m).

With ``--profiles``, the grid's velocity at the run's end against potential flow's (the panel
solution of the box, tests/coupling/panel.py) on three lines beside, above and below the body,
and the fluid's kinetic energy on the faces against potential flow's on the same faces (docs/
validation.md, known limits).

    python run/footprint_study.py [--cases CELLS:RHO_S,...] [--exchange slip|direct] [--end 0.006] [--profiles]

CELLS is the grid across the box (160: 20 cells across the beam).  About 1-40 s a case.
"""
from __future__ import annotations

import argparse
import os
import sys

import numpy as np

ROOT = os.path.abspath(os.path.join(os.path.dirname(__file__), ".."))
sys.path.insert(0, os.path.join(ROOT, "src"))
sys.path.insert(0, ROOT)

import cipedem  # noqa: E402,F401  (first: PETSc's initialisation)
from cipedem.coupling import Coupling  # noqa: E402
from cipedem.edem import Body, Material  # noqa: E402
from cipedem.sensors import BodyMotion  # noqa: E402
from cipedem.simulation import Output, Simulation  # noqa: E402
from tests.coupling import scenes  # noqa: E402
from tests.coupling.test_floating import submerged_rectangle_reference  # noqa: E402

L, BEAM, HEIGHT, RHO_W, G = 0.4, 0.05, 0.025, 1000.0, 9.81


def profiles(grid, fluid, vb, spacing, wet=None, reference=None, water_top=None):
    """The grid's fluid velocity against potential flow's (the panel solution of the box,
    :func:`tests.coupling.panel.velocity`) on the three lines that carry the heave's flow: the
    vertical velocity v/v_b along the body's mid-height beside it and along the axis above it,
    and the outward u/v_b just below its bottom; then the fluid's kinetic energy, the grid's
    Σ ½ (1 - φ_s) ρ u² ΔV on each face family against potential flow's on the same faces (0
    inside the body), split into the partly solid faces and the rest.  Positions are printed
    from the body's axis and its centre (the still water level with ``water_top``).  ``wet``: the body's
    wetted rectangle (x0, y0, x1, y1; default the submerged one); ``reference``: (polygon,
    tank) of the panel solution (default the body in the box); ``water_top``: the faces above
    this height are left out (the floating body's air), the line above the body then runs
    beside it at the still water level."""
    from tests.coupling import panel
    Gh = grid.G
    x0b, y0b, x1b, y1b = wet or (0.5 * (L - BEAM), 0.5 * (L - HEIGHT), 0.5 * (L + BEAM), 0.5 * (L + HEIGHT))
    body, tank = reference or (panel.rectangle(x0b, y0b, x1b, y1b), (0.0, L, L))
    xm, ym = 0.5 * (x0b + x1b), 0.5 * (y0b + y1b)
    y_ref = ym if water_top is None else water_top     # the printed heights: from the body's centre or the still water
    phi = fluid.phi_s.a
    out = []
    # v on y-faces: (j, i) at (xc[i], yf[j]); u on x-faces at (xf[i], yc[j])
    fields = {0: (fluid.u.f.a, grid.xf, grid.yc), 1: (fluid.v.f.a, grid.xc, grid.yf)}
    # a face's solid fraction, the mean of its two cells (u[j, i] lies between cells i - 1 and i)
    face_phi = {axis: np.zeros_like(fields[axis][0]) for axis in (0, 1)}
    face_phi[0][:, 1:phi.shape[1]] = 0.5 * (phi[:, 1:] + phi[:, :-1])
    face_phi[1][1:phi.shape[0], :] = 0.5 * (phi[1:, :] + phi[:-1, :])
    lines = [("v beside the body, mid-height", 1, "x", ym, x1b - 2 * grid.dx, x1b + 12 * grid.dx),
             ("u below the bottom, outwards", 0, "x", y0b - 0.5 * grid.dy, xm, x1b + 8 * grid.dx)]
    if water_top is None:
        lines.insert(1, ("v above the body, on its axis", 1, "y", xm + 0.25 * grid.dx, y1b - 2 * grid.dy, y1b + 12 * grid.dy))
    else:
        lines.insert(1, ("v beside the body, the last face below the still water level", 1, "x",
                         water_top - grid.dy, x1b - 2 * grid.dx, x1b + 12 * grid.dx))
    for title, axis, along, at, lo, hi in lines:
        a, xs, ys = fields[axis]
        xs, ys = xs[:a.shape[1]], ys[:a.shape[0]]
        if along == "x":
            j = int(np.argmin(np.abs(ys - at)))
            idx = [(j, i) for i in range(a.shape[1]) if lo <= xs[i] <= hi]
        else:
            i = int(np.argmin(np.abs(xs - at)))
            idx = [(j, i) for j in range(a.shape[0]) if lo <= ys[j] <= hi]
        X = np.array([xs[i] for _, i in idx])
        Y = np.array([ys[j] for j, _ in idx])
        up, vp = panel.velocity(body, spacing, X, Y, tank)
        ref = (up, vp)[axis]
        inside = (X > x0b) & (X < x1b) & (Y > y0b) & (Y < y1b)
        ref = np.where(inside, 1.0, ref) if axis == 1 else np.where(inside, 0.0, ref)
        out.append(f"{title}:")
        for (j, i), x, y, r in zip(idx, X, Y, ref):
            fs = face_phi[axis][j, i]
            out.append(f"  x {1e3 * (x - xm):+7.2f} mm  y {1e3 * (y - y_ref):+7.2f} mm  φ_s,f {fs:.3f}  "
                       f"grid {a[j, i] / vb:+.4f}  potential {r:+.4f}")
    for axis in (0, 1):
        a, xs, ys = fields[axis]
        sl = (slice(Gh, Gh + grid.nyl + axis), slice(Gh, Gh + grid.nxl + (1 - axis)))
        A = a[sl]
        Y, X = np.meshgrid(ys[:a.shape[0]][sl[0]], xs[:a.shape[1]][sl[1]], indexing="ij")
        fs = face_phi[axis][sl]
        up, vp = panel.velocity(body, spacing, X, Y, tank)
        ref = ((up, vp)[axis]).reshape(A.shape) * vb
        inside = (X > x0b) & (X < x1b) & (Y > y0b) & (Y < y1b)
        ref[inside] = 0.0
        w = 0.5 * RHO_W * grid.dx * grid.dy * (1.0 - fs)
        if water_top is not None:
            w = np.where(Y < water_top, w, 0.0)
        part = (fs > 1e-3)
        ke_g, ke_p = w * A * A, w * ref * ref
        out.append(f"KE {'uv'[axis]}: grid {ke_g.sum() / vb ** 2:.4f}  potential {ke_p.sum() / vb ** 2:.4f} "
                   f"(× v_b², J/m: partly solid faces {ke_g[part].sum() / vb ** 2:.4f} / {ke_p[part].sum() / vb ** 2:.4f}, "
                   f"the rest {ke_g[~part].sum() / vb ** 2:.4f} / {ke_p[~part].sum() / vb ** 2:.4f})")
    return "\n".join(out)


def case(n, rho_s, exchange, end, show_profiles=False):
    grid, fluid = scenes._tank(n, ((0.0, L), (0.0, L)), level=10.0)
    d = 0.5 * grid.dx
    mat = Material(E=1e6, nu=0.25, density=rho_s, beta=10.0, damping_ratio=0.1)
    body = Body.rectangle(0.5 * (L - BEAM), 0.5 * (L - HEIGHT), 0.5 * (L + BEAM), 0.5 * (L + HEIGHT), d, mat, rigid=True)
    edem = scenes._edem(grid, [body])
    coupling = Coupling(fluid, edem, exchange=exchange)
    sim = Simulation(grid, fluid=fluid, solid=edem, coupling=coupling, end_time=end, sensors=[BodyMotion(edem)],
                     output=Output(progress=False))
    Gh, rows = grid.G, []

    def look(sim, dt):
        phi = fluid.phi_s.a[Gh:Gh + grid.nyl, Gh:Gh + grid.nxl]
        vf = fluid.v.f.a
        vc = 0.5 * (vf[Gh:Gh + grid.nyl, Gh:Gh + grid.nxl] + vf[Gh + 1:Gh + grid.nyl + 1, Gh:Gh + grid.nxl])
        vb = float(edem.ps["v"][:edem.ps.n, 1].mean())
        full, edge = phi > 0.999, (phi > 0.01) & (phi <= 0.999)
        rows.append((vb / vc[full].mean(), (vc[full].max() - vc[full].min()) / abs(vc[full].mean()),
                     vc[edge].mean() / vb, float(((1.0 - phi[edge]) * grid.dx * grid.dy).sum())))

    sim.hooks.add("after_step", look)
    sim.run()
    tab = sim.sensor_table("body")
    t, v = np.asarray(tab["t"]), np.asarray(tab["v"])
    m = float(body.n * body.cell_area * rho_s)
    acc = np.polyfit(t[t > 0.001], v[t > 0.001], 1)[0]
    added = (RHO_W - rho_s) * G * BEAM * HEIGHT / acc - m
    r = np.array(rows[1:])          # past the impulsive first step
    if show_profiles:
        print(profiles(grid, fluid, float(edem.ps["v"][:edem.ps.n, 1].mean()), 0.25 * grid.dx), flush=True)
    return dict(cells_beam=BEAM / grid.dx, body_over_full=r[:, 0].mean(), spread=r[:, 1].mean(),
                edge_over_body=r[:, 2].mean(), edge_water=r[:, 3].mean(), added=added,
                excess=added / submerged_rectangle_reference(BEAM, HEIGHT, L) - 1.0)


def floating(cells, beam_over_draft, exchange, end, rho_s=500.0):
    """The floating rectangle of tests/coupling/test_floating.py (beam 50 mm, ρ_s = 500, rigid, in
    water 0.2 m deep in a 1 m tank), released 0.2 drafts below its equilibrium: its impulsive
    added mass from the acceleration over ``end``, against the panel solution of the double body
    (the wetted part and its mirror in the still water level, φ = 0 there: the high-frequency
    limit, half the double body's added mass), and :func:`profiles` against that flow.  A
    ``rho_s`` above 500 is carried by a steady lift on the particles, so that the body floats at
    the same draft with a denser (stiffer, in the projection) solid region."""
    from tests.coupling import panel
    width, depth, draft = 1.0, 0.2, BEAM / beam_over_draft
    # the scene of the heave tests (E = 0.1 MPa, ζ = 0.1, 0.1 m of air, released 0.2 T low)
    grid, fluid, body, edem = scenes.floating_rectangle(BEAM, draft, cells, 0.2, width, depth, 0.1, 1e5, 0.1, 0.0,
                                                        0.5, True, None, rho_s)
    x0b, x1b, y0 = 0.5 * (width - BEAM), 0.5 * (width + BEAM), depth - 1.2 * draft
    sim = Simulation(grid, fluid=fluid, solid=edem, coupling=Coupling(fluid, edem, exchange=exchange), end_time=end,
                     sensors=[BodyMotion(edem)], output=Output(progress=False))
    sim.run()
    tab = sim.sensor_table("body")
    t, v = np.asarray(tab["t"]), np.asarray(tab["v"])
    acc = np.polyfit(t[t > 0.001], v[t > 0.001], 1)[0]
    m = float(body.n * body.cell_area * rho_s)
    added = RHO_W * G * BEAM * 0.2 * draft / acc - m
    double = panel.rectangle(x0b, y0, x1b, 2.0 * depth - y0)
    tank = (0.0, width, 2.0 * depth)
    a_ref = 0.5 * panel.added_mass(double, 0.25 * grid.dx, tank)
    vb = float(edem.ps["v"][:edem.ps.n, 1].mean())
    print(f"floating B/T = {beam_over_draft:g}, ρ_s {rho_s:g}, {cells} cells across the beam ({exchange}): impulsive added mass "
          f"{added:.4f} kg/m against the double body's half {a_ref:.4f} ({100 * (added / a_ref - 1):+.1f} %)")
    print(profiles(grid, fluid, vb, 0.25 * grid.dx, wet=(x0b, y0, x1b, depth), reference=(double, tank),
                   water_top=depth), flush=True)


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0], allow_abbrev=False)
    ap.add_argument("--cases", default="80:2000,160:2000,320:2000,160:1250,160:4000",
                    help="comma-separated CELLS:RHO_S entries (cells across the 0.4 m box)")
    ap.add_argument("--exchange", choices=("slip", "direct"), default="slip")
    ap.add_argument("--end", type=float, default=0.006, help="simulated time (s)")
    ap.add_argument("--profiles", action="store_true",
                    help="print the fluid's velocity on three lines and its kinetic energy against potential flow")
    ap.add_argument("--floating", default=None, metavar="CELLS:B/T[:RHO_S],...",
                    help="the floating rectangle's impulsive added mass and flow instead (cells across the beam)")
    args = ap.parse_args(argv)
    if args.floating:
        for entry in args.floating.split(","):
            n, bt, *rho = entry.split(":")
            floating(int(n), float(bt), args.exchange, args.end, float(rho[0]) if rho else 500.0)
        return
    print("| cells across the beam | ρ_s | body / full cells' mean | full cells' spread | edge cells / body "
          "| water in the edge cells (m²) | added mass (kg/m) | over the reference's 2.719 |")
    print("|---|---|---|---|---|---|---|---|")
    for entry in args.cases.split(","):
        n, rho_s = entry.split(":")
        r = case(int(n), float(rho_s), args.exchange, args.end, args.profiles)
        print(f"| {r['cells_beam']:.0f} | {float(rho_s):g} | {r['body_over_full']:.4f} | {100 * r['spread']:.1f} % | "
              f"{r['edge_over_body']:.3f} | {r['edge_water']:.3g} | {r['added']:.4f} | {100 * r['excess']:+.1f} % |",
              flush=True)


if __name__ == "__main__":
    main()
