"""A body falling onto water must reach it at its free-fall speed, and one released in the
surface must start with the surface's added mass (issue: floating bodies).

Greenhow & Lin's (1983) cylinder, D = 0.11 m, ρ_s = 500, reaches still water at 2.955 m/s
(``scenes.water_entry``: rigid, started 0.25 D above the surface).  What the real air
between body and water can take from it, a thin-gap estimate: under a cylinder at the gap h
the squeezed air leaves at most at u = V √(R/(2h)) through a neck √(2Rh) wide, a pressure of
at most ½ ρ_a u² over that neck, F ≤ ρ_a V² R √(R/(2h)), an impulse from the gap h0 to contact
J = ∫ F dh / V ≤ ρ_a V R √(2 R h0): 0.011 N s/m for h0 = 0.25 D, 0.08 % of the body's momentum
(:func:`air_cushion_loss`).  So the speed at contact is the free fall's to well within 1 %.

On the grid the air's cushion is a cell or two thick: the force on the body stays above a
tenth of its weight only from about two cells above the water on (1.9 / 2.0 cells at 15 / 30
cells per diameter, 0.13 / 0.07 D: a reach fixed in cells, not in D as a physical cushion's),
above the weight from 1.2 / 1.3 cells, where a gas 100 times lighter than air passes the
weight only 0.2 / 0.4 cells before contact, and air 100 times more compressible (c = 34 m/s)
0.25 / 0.08 cells.  Within a cell or so of contact no cell of free gas is left: the gap's
gas is part of the water's surface cell, which moves with the water, and of the body's
bottom cell, whose faces the forcing moves with the body.  It cannot leave, and air in a
mixed cell is too stiff to give way, so the body pushes the water through it: braked by
15.5 / 8.0 % at 15 / 30 cells per diameter (3.1 % at 44, ``python run/entry_study.py``),
where the lighter gas leaves 2.5 / 1.6 % (0.6 % at 44) and the softer 2.9 / 1.5 %
(docs/validation.md, Known limits).  The tests assert both halves of that and hold the
air's case to the physics as an expected failure.

A body released in the free surface (the issue's heavy block, "entering too fast") must
start with the added mass of the impulsive free surface, φ = 0: the last test.  Each test
prints its numbers.
"""
import functools
import math

import numpy as np
import pytest

from cipedem.testing import run_mpi
from tests.coupling import panel, scenes

RHO_AIR = 1.2
G, RHO_W = scenes.G, scenes.RHO_WATER


def air_cushion_loss(h0=0.25 * scenes.ENTRY_D, rho_s=500.0, rho_a=RHO_AIR):
    """The thin-gap estimate's bound on the relative speed the air takes from the cylinder
    between the gap ``h0`` and contact: J / (m V), J = ρ_a V R √(2 R h0), m = ρ_s π R²."""
    R, V = 0.5 * scenes.ENTRY_D, scenes.ENTRY_V
    return rho_a * V * R * math.sqrt(2.0 * R * h0) / (rho_s * math.pi * R ** 2 * V)


@functools.lru_cache(maxsize=None)
def _run(cells, gas_rho, gas_c):
    """One cylinder, run once for the tests that share it (the air at 30 cells: two tests)."""
    return run_mpi(1, "tests.coupling.scenes:water_entry", cells_per_d=cells, gas_rho=gas_rho, gas_c=gas_c)


def _entry(cells, gas_rho, gas_c=340.0):
    r = _run(cells, gas_rho, gas_c)
    dx, D = r["dx"], scenes.ENTRY_D
    print(f"{cells} cells/D, gas {gas_rho} kg/m³, c {gas_c} m/s: at contact {r['v_contact']:.4f} m/s "
          f"({100 * r['loss']:.2f} % lost against {scenes.ENTRY_V} m/s; real air's bound "
          f"{100 * air_cushion_loss():.2f} %), force at contact {r['F_contact/W']:.2f} W; "
          f"above 0.1 W from a gap of {r['gap_F01'] / dx:.2f} cells ({r['gap_F01'] / D:.3f} D), above 1 W from "
          f"{r['gap_F1'] / dx:.2f} cells ({r['gap_F1'] / D:.3f} D)")
    return r


@pytest.mark.mpi
@pytest.mark.parametrize("gas_rho, gas_c", [(0.012, 340.0), (RHO_AIR, 34.0)], ids=["lighter", "softer"])
def test_without_the_air_cushion_the_body_reaches_the_water_at_its_free_fall_speed(gas_rho, gas_c):
    """A gas 100 times lighter than air (0.012 kg/m³), or air that compresses 100 times more
    easily (c = 34 m/s): the speed lost by contact at 15 / 30 cells per diameter, measured
    2.5 / 1.6 % (lighter) and 2.95 / 1.5 % (softer), within 3.5 % and the finer no worse; the
    force passes the body's weight within 0.6 cells of contact (measured 0.19 / 0.43 and
    0.25 / 0.08 cells; a step moves it 0.13): the grid's own share of the brake, the smeared
    body edge and free surface.  That the softer gas lets the body through as the lighter
    does says what the cushion is: a layer of gas that cannot leave the gap on the grid and,
    barely compressible, passes the water's resistance on to the body."""
    coarse, fine = _entry(15, gas_rho, gas_c), _entry(30, gas_rho, gas_c)
    assert coarse["loss"] < 0.035 and fine["loss"] < 0.035
    assert fine["loss"] <= coarse["loss"]
    assert coarse["gap_F1"] < 0.6 * coarse["dx"] and fine["gap_F1"] < 0.6 * fine["dx"]


@pytest.mark.mpi
def test_the_air_cushion_is_the_grids_and_its_brake_falls_with_the_cell():
    """Air (1.2 kg/m³): the force passes the body's weight a cell or more before contact
    (measured 1.22 / 1.27 cells at 15 / 30 cells per diameter, against 0.19 / 0.43 cells in the
    lighter gas: the air carries the impact to the body early), and its reach above 0.1 W is
    the same in cells at both resolutions within 15 % (measured 1.91 / 2.02 cells), half as
    far in D at the finer (0.127 / 0.067 D): a cushion of the grid's, not of the air's physics
    (which would act at a gap fixed in D).  The speed lost by contact falls with the cell: the
    finer's loss below 0.6 of the coarser's (measured 15.5 → 8.0 %, 0.52)."""
    coarse, fine = _entry(15, RHO_AIR), _entry(30, RHO_AIR)
    reach = (fine["gap_F01"] / fine["dx"]) / (coarse["gap_F01"] / coarse["dx"])
    print(f"reach above 0.1 W, fine / coarse in cells {reach:.3f}; loss ratio fine / coarse "
          f"{fine['loss'] / coarse['loss']:.3f}")
    assert coarse["gap_F1"] > coarse["dx"] and fine["gap_F1"] > fine["dx"]
    assert abs(reach - 1.0) < 0.15
    assert fine["loss"] < 0.6 * coarse["loss"]


@pytest.mark.mpi
@pytest.mark.xfail(strict=True, reason="the grid's air cushion brakes the body by 8.0 % at 30 cells per "
                                       "diameter (3.1 % at 44); real air takes under 0.1 %")
def test_in_air_the_body_reaches_the_water_at_its_free_fall_speed():
    """Air at 30 cells per diameter: the speed lost by contact within the lighter gas's 3.5 %
    (real air's bound 0.08 %).  Measured 8.0 %: an expected failure until the cushion is
    resolved (44 cells per diameter: 3.1 %)."""
    r = _entry(30, RHO_AIR)
    assert r["loss"] < 0.035


def impulsive_added_mass_at_the_surface(b=0.02, depth=0.131, width=0.2, panel_length=2.5e-4):
    """The added mass (kg/m) of a b × b square half-submerged in the free surface of a tank,
    at the instant of its release (impulsive start: the free surface is φ = 0, Faltinsen,
    Sea Loads, 1990, §4): the odd reflection of the flow in the surface turns the submerged
    half and its image into the whole square translating in a closed tank twice as deep, the
    mirrored floor a lid; half of that square's added mass, by the panel solution."""
    x0, y0 = 0.5 * (width - b), depth - 0.5 * b
    square = panel.rectangle(x0, y0, x0 + b, y0 + b)
    return 0.5 * panel.added_mass(square, panel_length, tank=(0.0, width, 2.0 * depth))


@pytest.mark.mpi
def test_a_heavy_block_released_in_the_free_surface_starts_with_the_impulsive_added_mass():
    """The issue's heavy block (20 × 20 mm, ρ_s = 2120) released from rest with its centre at
    the free surface of 131 mm of water, in a tank ten blocks wide: its acceleration over the
    first 10 ms against (m g - ρ_w g b²/2) / (m + a), a the impulsive added mass of the block
    half in the surface (:func:`impulsive_added_mass_at_the_surface`: 0.243 kg/m, 0.29 of the block's mass).
    Measured -2.6 / -1.3 % at 10 / 20 cells across the block: within 3 % and 1.5 %, the finer
    better.  The mixed cells of the free surface at the body's sides neither lighten it nor
    take its added mass away: a block entering too fast is not made so at its release."""
    a = impulsive_added_mass_at_the_surface()
    errors = []
    for cells in (10, 20):
        r = run_mpi(1, "tests.coupling.scenes:block_entry", cells_per_b=cells, end=0.01)
        t, v, m = r["t"], -r["v"], float(r["mass"])
        a0 = np.polyfit(t, v, 1)[0]
        theory = (m * G - RHO_W * G * 0.5 * 0.02 ** 2) / (m + a)
        errors.append(a0 / theory - 1.0)
        print(f"heavy block at the surface, {cells} cells across: a0 = {a0:.4f} m/s², theory {theory:.4f} "
              f"(m {m:.4f} kg/m, a {a:.4f} kg/m): {100 * errors[-1]:+.2f} %")
    assert abs(errors[0]) < 0.03 and abs(errors[1]) < 0.015
    assert abs(errors[1]) < abs(errors[0])
