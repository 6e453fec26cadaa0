"""The force of regular waves on a vertical wall against linear theory (issue #27, must-have 3),
through ``cases/wave_flume.py --end wall``: second-order Stokes waves, kh = 1, H/L = 2 %, made
by the relaxation zone and the wave inflow side, run over two wave lengths of free flume onto
the vertical wall at its end; depth 0.4 m.  The wave the wall reflects crosses back to the
generation zone, which absorbs it; the flume then holds a standing wave.

Linear theory (Dean & Dalrymple 1991, §11.2): a vertical wall reflects the incident amplitude a
whole, the surface at the wall is 2 a cos ωt and the pressure ρ g η cosh k(y - bed) / cosh kh
integrates over the depth to F = ρ g h²/2 + ρ g H tanh(kh)/k cos ωt, H = 2 a.  Measured over the
last three periods (``cipedem.sensors.WallForce``: the pressure at the cell centres beside the
wall) at L/50 × H/10 and L/100 × H/10:

- the force's first harmonic against ρ g H tanh(kh)/k with the target H: what a user of the flume
  gets, which includes the height lost on the way (the decay along the flume, 1.5 % per wave
  length at L/50, 0.5 % at L/100: tests/waves/test_flume.py); within the issue's 3 % at L/100,
  the finer no worse;
- the same with the first-harmonic amplitude of the surface at the wall in place of H: the
  pressure's distribution over the depth, whatever height arrived;
- the wall's reflection coefficient (Mansard & Funke's three gauges half a wave into the free
  flume): 1 in theory, less by what the reflected wave loses on its way back.
"""
import pytest

from tests.cases.helpers import results, run_case

RESOLUTIONS = ((50, 10), (100, 10))
KH, STEEPNESS = 1.0, 0.02
NPROCS = 2
_RUNS = {}


def _runs(factory):
    for n, m in RESOLUTIONS:
        if (n, m) not in _RUNS:
            out = factory.mktemp(f"wall_{n}_{m}")
            run_case(NPROCS, "wave_flume", out, "--end", "wall", "--kh", KH, "--steepness", STEEPNESS,
                     "--cells", n, "--cells-per-height", m, "--output-interval", 100.0)
            _RUNS[(n, m)] = results(out, "wave_flume")
    return [_RUNS[key] for key in RESOLUTIONS]


@pytest.mark.mpi
@pytest.mark.slow
def test_wall_force_against_linear_theory(tmp_path_factory):
    """The first harmonic of the wall force within 3 % of ρ g H tanh(kh)/k at L/100 × H/10, the
    finer no worse.  Measured: -4.77 % at L/50 (the incident height 4.0 % low there), -2.08 %
    at L/100 (1.4 % low)."""
    coarse, fine = _runs(tmp_path_factory)
    for (n, m), r in zip(RESOLUTIONS, (coarse, fine)):
        print(f"L/{n} x H/{m}: wall force first harmonic {r['wall_force_first']:.2f} N/m, linear theory "
              f"{r['wall_force_theory']:.2f} N/m: {100 * r['wall_force_error']:+.2f} %; incident height "
              f"{100 * r['incident_height_error']:+.2f} %, second harmonic {r['wall_force_second_ratio']:.4f} of the "
              f"first, mean above the still water's {r['wall_force_mean_excess']:.2f} N/m")
    assert abs(fine["wall_force_error"]) < 0.03
    assert abs(fine["wall_force_error"]) <= abs(coarse["wall_force_error"])


@pytest.mark.mpi
@pytest.mark.slow
def test_wall_pressure_distribution_against_linear_theory(tmp_path_factory):
    """The force over the antinode's height within 1.5 % of linear theory's ρ g tanh(kh)/k at both
    resolutions: the pressure under the standing wave falls off with depth as cosh k(y - bed) /
    cosh kh.  Measured: -0.81 % at L/50, -0.93 % at L/100 (-0.99 % with the ½-crossing gauge)."""
    runs = _runs(tmp_path_factory)
    for (n, m), r in zip(RESOLUTIONS, runs):
        print(f"L/{n} x H/{m}: wall force over linear theory's with the measured antinode "
              f"{100 * r['wall_force_error_local']:+.2f} %; antinode {100 * r['antinode_error']:+.2f} % of H")
    assert all(abs(r["wall_force_error_local"]) < 0.015 for r in runs)


@pytest.mark.mpi
@pytest.mark.slow
def test_vertical_wall_reflects_the_wave(tmp_path_factory):
    """K_r of the wall within 3.5 % of 1 at both resolutions, the finer closer.  Measured: 0.9661
    at L/50 (the reflected wave's three wave lengths back to the gauges at 1.5 % per L; 0.9687
    with the ½-crossing gauge), 1.0002 at L/100."""
    coarse, fine = _runs(tmp_path_factory)
    for (n, m), r in zip(RESOLUTIONS, (coarse, fine)):
        print(f"L/{n} x H/{m}: the wall's K_r = {r['wall_reflection']:.4f}")
    assert all(abs(r["wall_reflection"] - 1.0) < 0.035 for r in (coarse, fine))
    assert abs(fine["wall_reflection"] - 1.0) <= abs(coarse["wall_reflection"] - 1.0)
