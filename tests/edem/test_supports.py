"""Supports (docs/method.md §2): a plate swinging about a hinge, bitwise on 1
and 2 ranks."""
import numpy as np
import pytest

from cipedem.testing import run_mpi

from .scenes import hinged_plate


def period(t, angle):
    """Mean period from the upward zero crossings of the angle (linear interpolation)."""
    z = np.nonzero((angle[:-1] < 0.0) & (angle[1:] >= 0.0))[0]
    tz = t[z] - angle[z] * (t[z + 1] - t[z]) / (angle[z + 1] - angle[z])
    return np.diff(tz).mean(), len(z)


@pytest.mark.parametrize("group", ["all", "end"])
def test_hinged_plate_swings_as_a_physical_pendulum(group):
    """Small-amplitude period of a plate hanging from a hinge: T = 2 pi sqrt(I_p/(M g l)),
    times 1 + A^2/16 for the amplitude A of the centre of mass (0.075 rad: the plate is let go
    0.05 rad off the vertical, and its lattice's centre of mass lies off its axis).  'all': the whole plate is the rigid
    group; 'end': only the particles within 1.5 d of the hinge are, the rest hangs on its
    bonds (E = 1e8 Pa: nearly rigid)."""
    r = hinged_plate(group=group, periods=2.2)
    T, n = period(r["t"], r["angle"])
    amplitude = np.abs(r["angle"]).max()
    T_theory = float(r["T"]) * (1.0 + amplitude ** 2 / 16.0)
    err = T / T_theory - 1.0
    print(f"hinge group '{group}' ({int(r['n_group'])} particles): period {T:.6f} s over {n} crossings, "
          f"physical pendulum {T_theory:.6f} s ({1e6 * err:+.1f} ppm), amplitude {amplitude:.4f} rad, "
          f"bonds {int(r['bonds'])} of {int(r['bonds0'])}")
    assert n >= 2 and int(r["bonds"]) == int(r["bonds0"])
    assert abs(err) < 1e-4      # measured +0.1 ppm ('all') and +18 ppm ('end')


@pytest.mark.mpi
def test_hinged_plate_bitwise_on_1_and_2_ranks():
    """The hinge point lies on the rank boundary: the group's particles are on both ranks."""
    r1 = run_mpi(1, "tests.edem.scenes:hinged_plate", group="end", periods=0.5)
    r2 = run_mpi(2, "tests.edem.scenes:hinged_plate", group="end", periods=0.5)
    assert len(r2["n_local"]) == 2 and np.all(r2["n_local"] > 0)
    for k in ("x", "v", "omega", "angle"):
        assert r1[k].tobytes() == r2[k].tobytes(), f"{k} differs between 1 and 2 ranks"
