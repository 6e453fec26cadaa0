"""Hydrostatic tank (DESIGN.md §5): still water under air, closed and open tank, 1 s.

Bottom-minus-top pressure within 0.5 % of ρ g h (water column plus the air above), and the
spurious velocity below 1e-3 m/s over the whole run; also on two ranks.
"""
import os
import sys

import pytest

sys.path.insert(0, os.path.join(os.path.dirname(__file__), "..", "..", "cases"))
import hydrostatic_tank  # noqa: E402
from cipedem.testing import run_mpi  # noqa: E402


@pytest.mark.parametrize("open_top", [False, True])
def test_hydrostatic_tank(open_top):
    r = hydrostatic_tank.simulate(n=20, t_end=1.0, open_top=open_top)
    print(r)
    assert abs(r["rel_err"]) < 5e-3
    assert r["umax_run"] < 1e-3
    assert abs(r["drift"]) < 1e-6


def test_hydrostatic_tank_two_ranks():
    r = run_mpi(2, "cases.hydrostatic_tank:simulate", n=20, t_end=1.0)
    assert abs(float(r["rel_err"])) < 5e-3
    assert float(r["umax_run"]) < 1e-3
