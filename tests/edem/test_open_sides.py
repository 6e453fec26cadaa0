"""Particles leaving through an open side are removed and counted, and a fluid force
``f_fluid`` acts on every sub-step and travels with its particle."""
import numpy as np
import pytest

from cipedem.testing import run_mpi

pytestmark = pytest.mark.mpi


def test_particles_leaving_an_open_side_are_removed_and_counted():
    """A bonded bar and loose grains drift out through the open right side at 2 m/s: every
    particle whose centre passed x = 1 is removed at the next neighbour rebuild (at most
    half a skin later), the count grows in the diagnostics, the remaining bonds are
    consistent on both ends (each intact bond appears from both of its particles), and the
    run is bitwise the same on 1 and 2 ranks."""
    r1 = run_mpi(1, "tests.edem.scenes:leaving_run")
    r2 = run_mpi(2, "tests.edem.scenes:leaving_run")
    removed, left = r1["removed"], len(r1["gid"])
    x_max = r1["x"][:, 0].max()
    pairs = {tuple(p) for p in r1["bond_pairs"].tolist()}
    print(f"removed after each tenth of the run: {removed.tolist()}; {left} of {int(r1['n_created'])} left, "
          f"x_max = {x_max:.4f} m; {int(r1['bonds'])} intact bonds")
    assert removed[-1] > 0 and np.all(np.diff(removed) >= 0)
    assert removed[-1] + left == int(r1["n_created"])
    assert x_max <= 1.0 + 0.5 * 0.005          # half a skin (d/2) at most past the side
    assert all((b, a) in pairs for a, b in pairs), "an intact bond is missing its other end"
    assert len(pairs) == 2 * int(r1["bonds"])
    for k in ("gid", "x", "v", "removed", "bond_pairs"):
        assert r1[k].tobytes() == r2[k].tobytes(), f"{k} differs between 1 and 2 ranks"


def test_fluid_force_acts_every_substep_and_migrates():
    """f_fluid = m a on every particle (no gravity, no contacts): after t, v = a t and the
    displacement a t^2/2 (to the first order of the explicit update), the field keeps its
    values on the particles that crossed the rank boundary, and f_ext stays zero."""
    r1 = run_mpi(1, "tests.edem.scenes:fluid_force_run")
    r2 = run_mpi(2, "tests.edem.scenes:fluid_force_run")
    t, a = float(r1["t"]), r1["a"]
    v_err = np.abs(r1["v"] - a * t).max() / np.linalg.norm(a * t)
    f_err = np.abs(r1["f_fluid"] - r1["m"][:, None] * a).max()
    print(f"t = {t:.4f} s: max |v - a t|/|a t| = {v_err:.2e}, f_fluid kept to {f_err:.1e} N, "
          f"particles per rank at the end (2 ranks, all started on rank 0): {r2['n_local'].tolist()}")
    assert v_err < 1e-9 and f_err == 0.0 and np.all(r1["f_ext"] == 0.0)
    assert list(r2["n_local"]) == [0, len(r1["gid"])]      # all started on rank 0
    for k in ("x", "v", "f_fluid"):
        assert r1[k].tobytes() == r2[k].tobytes(), f"{k} differs between 1 and 2 ranks"
