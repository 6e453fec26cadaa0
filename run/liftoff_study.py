"""A flat body leaving the floor through a thin gap, against potential flow, with each exchange law.

Runs :func:`tests.coupling.scenes.block_near_floor` (a rigid block 50 × 25 mm, ρ_s = 800, in
a closed 0.4 m box of water, released ``gap`` above the floor) for each ``--cases`` entry
``CELLS:GAP_MM:LAW`` (cells across the beam; LAW ``direct``, the default exchange, or
``slip``, :class:`cipedem.exchange.FreeSlip`) and prints its acceleration over 4-12 ms against
buoyancy over its mass plus the added mass near the floor of the panel solution
(:mod:`tests.coupling.panel`).  ``--added-mass`` adds the submerged rectangle of
``tests/coupling/test_floating.py`` (the same body at the box's centre) with each law.

    python run/liftoff_study.py [--cases 20:0.625:direct,20:0.625:slip] [--added-mass]

What it showed (one run each, 2026-12-24; errors of a0): at 2.5 mm (1 / 2 / 3 cells at 20 / 40
/ 60 cells across the beam) direct forcing -12.9 / -8.5 / -4.8 %, slip -10.1 / -6.7 / -3.5 %;
at 1.25 mm (0.5 / 1 / 1.5 cells) direct -47 / -20 / -30 %, slip -19.6 / -18.7 / -11.6 %; at
0.625 mm and 20 cells direct -71 %, slip -58 %.  A first slip law with one density for a
face's two parts gave -30 % there, but the water beside a light floating body ran up its side
at 0.58 m/s; the law kept gives each part its own density, and with it the slip must fade
where a face is more than half solid (docs/method.md), which in a quarter-cell gap is most
of the gap's faces: hence -58 %.
"""
from __future__ import annotations

import argparse
import os
import sys
import time

import numpy as np

ROOT = os.path.abspath(os.path.join(os.path.dirname(__file__), ".."))
sys.path.insert(0, os.path.join(ROOT, "src"))
sys.path.insert(0, ROOT)

import cipedem  # noqa: E402,F401  (first: PETSc's initialisation)
from tests.coupling import panel, scenes  # noqa: E402

RHO_W, G, B, H, L = 1000.0, 9.81, 0.05, 0.025, 0.4


def law(name):
    """The exchange for a case's LAW."""
    if name not in ("direct", "slip"):
        raise SystemExit(f"LAW must be direct or slip, got {name!r}")
    return name


def lift_off(cells, gap, name, rho_s=800.0):
    n = int(round(cells * L / B))
    r = scenes.block_near_floor(n=n, gap=gap, rho_s=rho_s, exchange=law(name))
    window = r["t"] > 0.004
    a0 = np.polyfit(r["t"][window], r["v"][window], 1)[0]
    added = panel.added_mass(panel.rectangle(0.5 * (L - B), gap, 0.5 * (L + B), gap + H), min(0.25 * gap, 2.5e-4),
                             tank=(0.0, L, L))
    a0_ref = (RHO_W - rho_s) * G * B * H / (float(r["mass"]) + added)
    return a0, a0_ref, added, gap / float(r["dx"])


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0], allow_abbrev=False)
    ap.add_argument("--cases", default="20:2.5:direct,20:2.5:slip,20:0.625:direct,20:0.625:slip",
                    help="comma-separated CELLS:GAP_MM:LAW entries (LAW direct or slip)")
    ap.add_argument("--added-mass", action="store_true", help="also the submerged rectangle at 20 and 40 cells")
    args = ap.parse_args(argv)
    print("| cells across the beam | gap (mm) | gap (cells) | law | a0 (m/s²) | panel's | error | wall (s) |")
    print("|---|---|---|---|---|---|---|---|")
    for entry in args.cases.split(","):
        cells, gap_mm, name = entry.split(":")
        t0 = time.perf_counter()
        a0, a0_ref, _, gap_cells = lift_off(int(cells), 1e-3 * float(gap_mm), name)
        print(f"| {cells} | {float(gap_mm):g} | {gap_cells:.2f} | {name} | {a0:.4f} | {a0_ref:.4f} | "
              f"{100 * (a0 / a0_ref - 1):+.1f} % | {time.perf_counter() - t0:.0f} |", flush=True)
    if args.added_mass:
        from tests.coupling.test_floating import submerged_rectangle_reference
        a_ref = submerged_rectangle_reference()
        for cells in (20, 40):
            for name in ("direct", "slip"):
                r = scenes.submerged_rectangle(n=int(round(cells * L / B)), exchange=law(name))
                window = r["t"] > 0.004
                a0 = -np.polyfit(r["t"][window], r["v"][window], 1)[0]
                added = (1250.0 - RHO_W) * G * B * H / a0 - float(r["mass"])
                print(f"submerged rectangle, {cells} cells across the beam, {name}: added mass {added:.4f} kg/m "
                      f"({100 * (added / a_ref - 1):+.1f} %)", flush=True)


if __name__ == "__main__":
    main()
