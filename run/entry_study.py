"""Why a body falling onto water slows down before it touches it (issue: floating bodies).

A rigid cylinder of diameter D = 0.11 m (ρ_s = 500 or 1000 kg/m³; Greenhow & Lin's 1983
water-entry cylinder, the issue's case) falls onto still water, its bottom starting
``gap0`` D above the surface at the speed that brings it to the surface at 2.955 m/s in free
fall.  Printed per run: the body's speed when its lowest point (the ballistic path's)
reaches the undisturbed surface, against free fall's 2.955 m/s; the fluid force on it then
and its peak before contact (N/m, and in units of its weight); the time of the force's
first rise above 5 % of the weight, relative to the ballistic contact (ms) and as the gap
then (in cells).  Runs differ in one thing each: the cells per diameter, the gas's density
(``air_rho``: 1.2 or 0.012 kg/m³: a cushion of air scales with it), the exchange law.

    python run/entry_study.py                       # the table of docs/validation.md (about 1 min)
    python run/entry_study.py --cases 30:1.2:slip:500,30:0.012:slip:500

Each case is cells per D : gas density : exchange : ρ_s.
"""
import argparse
import math
import time

import numpy as np

import cipedem  # noqa: F401
from cipedem.coupling import Coupling
from cipedem.edem import Body, DEMSolver, Material
from cipedem.fluid import FluidSolver, TimeStep
from cipedem.fluid.phases import AIR, WATER, Phase
from cipedem.geometry import Below, Disk
from cipedem.parallel import boundary
from cipedem.parallel.grid import Grid
from cipedem.parallel.particles import ParticleLayer
from cipedem.sensors import BodyMotion, FluidForce
from cipedem.simulation import Output, Simulation

G = 9.81
D, V_CONTACT = 0.11, 2.955          # m, m/s (Greenhow & Lin 1983)
WIDTH, DEPTH, AIR_H = 6 * D, 3 * D, 1.5 * D


def entry(cells_per_d, air_rho, exchange, rho_s, gap0=0.25, after=0.3):
    """One run; returns the table row (dict).  ``after``: run on until the ballistic
    penetration is ``after`` D."""
    n = int(round(cells_per_d * WIDTH / D))
    ny = int(round(n * (DEPTH + AIR_H) / WIDTH))
    grid = Grid(n=(n, ny), extent=((0.0, WIDTH), (0.0, DEPTH + AIR_H)), sides={"top": boundary.Open()})
    gas = Phase(air_rho, AIR.mu, AIR.c, "gas")
    fluid = FluidSolver(grid, liquid=WATER, gas=gas, gravity=(0.0, -G), time_step=TimeStep(cfl=0.5))
    X, Y = grid.cell_centres()
    fluid.set_state(Below(DEPTH).signed_distance(X, Y))
    R = 0.5 * D
    gap = gap0 * D
    v0 = math.sqrt(V_CONTACT ** 2 - 2.0 * G * gap)          # free fall brings it to the surface at V_CONTACT
    t_contact = (V_CONTACT - v0) / G
    d = 0.5 * grid.dx
    mat = Material(E=1e6, nu=0.25, density=rho_s, beta=10.0, damping_ratio=0.1)
    body = Body(Disk((0.5 * WIDTH, DEPTH + gap + R), R).polygon(256), d, mat, velocity=(0.0, -v0), rigid=True)
    lowest0 = float((body.x[:, 1] - body.r).min())
    body.x[:, 1] += DEPTH + gap - lowest0                     # its lowest disk's edge gap above the surface
    edem = DEMSolver(ParticleLayer.from_grid(grid), ((0.0, WIDTH), (0.0, DEPTH + AIR_H)), [body],
                     walls=("left", "right", "bottom"), gravity=(0.0, -G), mass="cell")
    coupling = Coupling(fluid, edem, exchange=exchange)
    t_end = t_contact + after * D / V_CONTACT
    sim = Simulation(grid, fluid=fluid, solid=edem, coupling=coupling, end_time=t_end,
                     sensors=[BodyMotion(edem), FluidForce(edem)], output=Output(progress=False))
    wall = time.perf_counter()
    sim.run()
    wall = time.perf_counter() - wall
    b, f = sim.sensor_table("body"), sim.sensor_table("force")
    t, v, Fy = b["t"], -b["v"], f["F_y"]
    m = edem.layer.sum(float(edem.ps["m"][: edem.ps.n].sum()))
    weight = m * G
    v_contact = float(np.interp(t_contact, t, v))
    before = t <= t_contact
    rise = np.nonzero(Fy > 0.05 * weight)[0]
    t_rise = float(t[rise[0]]) if len(rise) else math.nan
    # the free-fall path's gap at the force's rise, in cells
    gap_rise = (gap - (v0 * t_rise + 0.5 * G * t_rise ** 2)) / grid.dx if len(rise) else math.nan
    return {"cells/D": cells_per_d, "air": air_rho, "law": exchange, "rho_s": rho_s,
            "v_contact": v_contact, "loss": 1.0 - v_contact / V_CONTACT,
            "F_contact/W": float(np.interp(t_contact, t, Fy)) / weight,
            "Fmax_before/W": float(Fy[before].max()) / weight,
            "rise_ms": 1e3 * (t_rise - t_contact), "rise_gap_cells": gap_rise,
            "v_end": float(v[-1]), "steps": len(t), "wall_s": wall}


def main():
    p = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter,
                                allow_abbrev=False)
    p.add_argument("--cases", default="15:1.2:slip:500,30:1.2:slip:500,44:1.2:slip:500,15:0.012:slip:500,"
                                          "30:0.012:slip:500,30:1.2:direct:500")
    args = p.parse_args()
    rows = []
    for spec in args.cases.split(","):
        c, a, law, rho = spec.split(":")
        rows.append(entry(int(c), float(a), law, float(rho)))
        r = rows[-1]
        print(f"{r['cells/D']:3d} cells/D  gas {r['air']:6.3f}  {r['law']:6s}  ρs {r['rho_s']:5.0f}: "
              f"at contact {r['v_contact']:.3f} m/s ({100 * r['loss']:.1f} % lost), F {r['F_contact/W']:.2f} W, "
              f"before contact F max {r['Fmax_before/W']:.2f} W, F > 0.05 W from {r['rise_ms']:+.2f} ms "
              f"(gap {r['rise_gap_cells']:.2f} cells); {r['steps']} samples, {r['wall_s']:.1f} s", flush=True)


if __name__ == "__main__":
    main()
