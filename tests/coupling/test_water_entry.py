"""A body falling onto water must reach it at its free-fall speed (issue: floating bodies).

Greenhow & Lin's (1983) cylinder, D = 0.11 m, ρ_s = 500, reaches still water at 2.955 m/s
(``scenes.water_entry``: rigid, started 0.25 D above the surface).  What the real air
between body and water can take from it, a thin-gap estimate: under a cylinder at the gap h
the squeezed air leaves at most at u = V √(R/(2h)) through a neck √(2Rh) wide, a pressure of
at most ½ ρ_a u² over that neck, F ≤ ρ_a V² R √(R/(2h)), an impulse from the gap h0 to contact
J = ∫ F dh / V ≤ ρ_a V R √(2 R h0): 0.011 N s/m for h0 = 0.25 D, 0.08 % of the body's momentum
(:func:`air_cushion_loss`).  So the speed at contact is the free fall's to well within 1 %.

On the grid the air between body and water cannot be thinner than a cell: the force on
the body rises about 0.23 D above the water at every resolution (already about four times the
estimate's bound there) and grows as the gap closes to a few cells, where the grid cannot
carry the air's escape (its thinnest layer a cell, the water's surface smeared over two).  It
brakes the body by 15.5 / 8.0 % at 15 / 30 cells per diameter (3.1 %
at 44, ``python run/entry_study.py``), where a gas 100 times lighter leaves 2.5 / 1.6 %:
what the smeared free surface and body edge (their force rises 1.5 cells before contact)
take.  The tests assert both halves of that cause and hold the air's case to the physics
as an expected failure.  Each prints its numbers.
"""
import math

import pytest

from cipedem.testing import run_mpi
from tests.coupling import scenes

RHO_AIR = 1.2


def air_cushion_loss(h0=0.25 * scenes.ENTRY_D, rho_s=500.0, rho_a=RHO_AIR):
    """The thin-gap estimate's bound on the relative speed the air takes from the cylinder
    between the gap ``h0`` and contact: J / (m V), J = ρ_a V R √(2 R h0), m = ρ_s π R²."""
    R, V = 0.5 * scenes.ENTRY_D, scenes.ENTRY_V
    return rho_a * V * R * math.sqrt(2.0 * R * h0) / (rho_s * math.pi * R ** 2 * V)


def _entry(cells, gas_rho):
    r = run_mpi(1, "tests.coupling.scenes:water_entry", cells_per_d=cells, gas_rho=gas_rho)
    print(f"{cells} cells/D, gas {gas_rho} kg/m³: at contact {r['v_contact']:.4f} m/s "
          f"({100 * r['loss']:.2f} % lost against {scenes.ENTRY_V} m/s; real air's bound "
          f"{100 * air_cushion_loss():.2f} %), force at contact {r['F_contact/W']:.2f} W, above 5 % of W from "
          f"{r['rise_ms']:+.2f} ms: a gap of {r['rise_gap'] / scenes.ENTRY_D:.3f} D = {r['rise_gap_cells']:.2f} cells")
    return r


@pytest.mark.mpi
def test_without_the_air_cushion_the_body_reaches_the_water_at_its_free_fall_speed():
    """The gas 100 times lighter than air (0.012 kg/m³): the speed lost by contact at 15 / 30
    cells per diameter, measured 2.5 / 1.6 %, within 3 % and the finer no worse; the force
    rises within 2 cells of contact (measured 1.59 / 1.47 cells): the grid's share of the
    brake, the smeared interface and body edge."""
    coarse, fine = _entry(15, 0.012), _entry(30, 0.012)
    assert coarse["loss"] < 0.03 and fine["loss"] < 0.03
    assert fine["loss"] <= coarse["loss"]
    assert coarse["rise_gap_cells"] < 2.0 and fine["rise_gap_cells"] < 2.0


@pytest.mark.mpi
def test_the_air_cushion_acts_at_a_physical_gap_and_its_brake_falls_with_the_cell():
    """Air (1.2 kg/m³): the force rises at least 0.2 D above the water at both resolutions
    (measured 0.217 / 0.233 D, 3.3 / 7.0 cells: a cushion, not the grid's 1.5 cells), and the
    speed lost by contact falls faster than the cell, 15 → 30 cells per diameter: the finer's
    loss below 0.6 of the coarser's (measured 15.5 → 8.0 %, 0.52)."""
    coarse, fine = _entry(15, RHO_AIR), _entry(30, RHO_AIR)
    print(f"loss ratio fine / coarse {fine['loss'] / coarse['loss']:.3f}")
    assert coarse["rise_gap"] > 0.2 * scenes.ENTRY_D and fine["rise_gap"] > 0.2 * scenes.ENTRY_D
    assert fine["loss"] < 0.6 * coarse["loss"]


@pytest.mark.mpi
@pytest.mark.xfail(strict=True, reason="the grid's air cushion brakes the body by 8.0 % at 30 cells per "
                                       "diameter (3.1 % at 44); real air takes under 0.1 %")
def test_in_air_the_body_reaches_the_water_at_its_free_fall_speed():
    """Air at 30 cells per diameter: the speed lost by contact within the light gas's 3 %
    (real air's bound 0.08 %).  Measured 8.0 %: an expected failure until the cushion is
    resolved (44 cells per diameter: 3.1 %)."""
    r = _entry(30, RHO_AIR)
    assert r["loss"] < 0.03
