"""Why a body falling onto water slows down before it touches it (issue: floating bodies).

A rigid cylinder of diameter D = 0.11 m (ρ_s = 500 or 1000 kg/m³; Greenhow & Lin's 1983
water-entry cylinder, the issue's case) falls onto still water, its bottom starting
``gap0`` D above the surface at the speed that brings it to the surface at 2.955 m/s in free
fall.  Printed per run: the body's speed when its lowest point (the ballistic path's)
reaches the undisturbed surface, against free fall's 2.955 m/s; the fluid force on it then
and its peak before contact (in units of its weight W); the ballistic gap, in cells and in D,
from which on the force stays above 0.1 W and above 1 W until contact (the brake's reach:
a cushion of real air would act at a gap fixed in D, a grid's at a gap fixed in cells); the
force of the first step (the body starts moving in still gas).  Runs differ in one thing
each: the cells per diameter, the gas's density (``gas_rho``: 1.2 or 0.012 kg/m³), the
exchange law, ρ_s.

    python run/entry_study.py                       # the table of docs/validation.md (about 2 min)
    python run/entry_study.py --cases 30:1.2:slip:500,30:0.012:slip:500
    python run/entry_study.py --block 10,20,30,40   # the heavy block's drop (about 5 min)
    python run/entry_study.py --fields 15:1.2:0.7,15:0.012:0.7   # the cells under it at a 0.7-cell gap

Each case is cells per D : gas density : exchange : ρ_s [: the gas's sound speed, default
340 m/s].  The scenes are ``tests.coupling.scenes.water_entry`` and ``block_entry``;
``tests/coupling/test_water_entry.py`` asserts their rows.
"""
import argparse
import os
import sys
import time

import numpy as np

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
sys.path.insert(0, os.path.join(ROOT, "src"))
sys.path.insert(0, ROOT)

import cipedem  # noqa: E402,F401  (first: PETSc's initialisation)
from tests.coupling import scenes  # noqa: E402


def main():
    p = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter,
                                allow_abbrev=False)
    p.add_argument("--cases", default="15:1.2:slip:500,30:1.2:slip:500,44:1.2:slip:500,15:0.012:slip:500,"
                                      "30:0.012:slip:500,44:0.012:slip:500,30:1.2:direct:500,15:1.2:slip:1000,"
                                      "30:1.2:slip:1000,15:1.2:slip:500:34,30:1.2:slip:500:34,15:1.2:slip:500:3400")
    p.add_argument("--block", default=None, metavar="CELLS,...",
                   help="instead: the heavy block (20 x 20 mm, rho_s 2120) released in the free surface at these "
                        "cells across it; its drop at 0.03-0.12 s")
    p.add_argument("--fields", default=None, metavar="CELLS:GAS_RHO:GAP,...",
                   help="instead: stop the cylinder when its ballistic gap is GAP cells and print the cells "
                        "around the water's surface under it (solid and liquid fractions, p, u, v)")
    args = p.parse_args()
    if args.fields:
        for spec in args.fields.split(","):
            c, a, gap = spec.split(":")
            r = scenes.water_entry(int(c), float(a), fields_at_gap=float(gap))
            f = r["fields"]
            print(f"{int(c)} cells/D, gas {float(a)} kg/m³, ballistic gap {float(gap)} cells: the body at "
                  f"{r['v'][-1]:.3f} m/s; rows from the water's surface row (0) up, columns from 6 left of "
                  f"the centre to it (s solid, l liquid, p Pa, u and v m/s on the cell's left and bottom face)")
            for k in range(f["p"].shape[0] - 1, -1, -1):
                print(f"row {k - 2:+d}: " + " | ".join(
                    f"s{f['solid'][k, i]:.2f} l{f['liquid'][k, i]:.2f} p{f['p'][k, i]:7.0f} u{f['u'][k, i]:+6.2f} "
                    f"v{f['v'][k, i]:+5.2f}" for i in range(f["p"].shape[1])), flush=True)
        return
    if args.block:
        for cells in (int(c) for c in args.block.split(",")):
            wall = time.perf_counter()
            r = scenes.block_entry(cells, end=0.12)
            wall = time.perf_counter() - wall
            t, drop, v = r["t"], 1e3 * (r["y"][0] - r["y"]), -r["v"]
            print(f"heavy block, {cells:3d} cells across: drop " + ", ".join(
                f"{np.interp(T, t, drop):.2f} mm ({np.interp(T, t, v):.3f} m/s) at {T:.2f} s"
                for T in (0.03, 0.06, 0.09, 0.12)) + f"; {wall:.1f} s", flush=True)
        return
    for spec in args.cases.split(","):
        c, a, law, rho, *sound = spec.split(":")
        wall = time.perf_counter()
        r = scenes.water_entry(int(c), float(a), law, float(rho), gas_c=float(sound[0]) if sound else 340.0)
        wall = time.perf_counter() - wall
        D, dx = scenes.ENTRY_D, r["dx"]
        print(f"{int(c):3d} cells/D  gas {float(a):6.3f}{' c ' + sound[0] if sound else ''}  {law:6s}  ρs {float(rho):5.0f}: "
              f"at contact {r['v_contact']:.3f} m/s ({100 * r['loss']:.1f} % lost), F {r['F_contact/W']:.2f} W "
              f"(before contact at most {r['Fmax_before/W']:.2f} W); F > 0.1 W from a gap of "
              f"{r['gap_F01'] / dx:.2f} cells ({r['gap_F01'] / D:.3f} D), F > 1 W from {r['gap_F1'] / dx:.2f} cells "
              f"({r['gap_F1'] / D:.3f} D); start-up force {r['F_start/W']:.2f} W; W = {r['weight']:.2f} N/m; "
              f"{r['steps']} samples, {wall:.1f} s", flush=True)


if __name__ == "__main__":
    main()
