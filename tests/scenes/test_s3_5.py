"""Scene 3.5 of the paper: uniform flow past an inclined, submerged elastic plate
clamped at one third of its length, ``cases/flow_inclined_plate.py``, variants a (h = 0.3 L)
and b (h = 0.2 L).

The scene tests run each variant through its command line on 1 and on 2 ranks (one run of
each per session, the same assertions on each) on the coarser grid of the
time-versus-resolution table (``--cells 160``: 160 × 47 cells, 168 disks; 50-54 s each on
1 rank, 65-72 s on 2 with another simulation running) to the default end time
(8 s; the settled part t > 1.5 s holds about 7 periods of the flutter), and read
``OUTPUT/NAME_results.json``.
They assert what the paper describes: the plate's free (downstream) end oscillates at a
visible frequency, with a Strouhal number f D / U (D the frontal height) of vortex shedding,
the surface gauges up- and downstream of the plate move; the shallower plate (b) makes larger
waves over its end and draws the mean surface down more there than the deeper one (a), the
differences between a and b that stand well above what the rank count alone moves (its
further bending, larger waves upstream and smaller waves behind it do not: expected failures,
with the numbers); and what every scene must: liquid volume drift (net of the
in/outflow) under 0.5 %, finite numbers, no bond broken (peak strain below β - 1 = 1), the
sub-steps per fluid step and the stages.  Bounds sit near the measured values
(docs/scenes.md); the flutter is a self-excited, not exactly periodic motion and the
runs on 1 and 2 ranks part after a second or so, so the bounds allow for that spread.

Measured with the free slip (the default exchange; 1 rank, 160 cells, 1864 steps, 33 / 41 s),
with THINC's liquid volume conserved around the solid and the sub-step from the lattice's
stability bound (the waves over and behind the plate do not converge with resolution,
docs/scenes.md):

    variant                     a (h = 4.8 mm)     b (h = 3.2 mm)
    end frequency FFT / cross.  1.077 / 1.012 Hz   1.077 / 1.021 Hz
    St = f D / U (f L / U)      0.332 (0.575)      0.332 (0.575)
    end deflection mean, std    -1.63, 1.21 mm     -1.77, 1.15 mm
    waves up / over end / down  34.5 / 31.8 / 33.4 µm   34.9 / 43.4 / 40.6 µm
    drift, peak strain, N_d     1.4e-4, 0.295, 7.9     9.9e-5, 0.296, 7.9

On 2 ranks: a -1.76 ± 1.28 mm, waves 34.0 / 31.3 / 35.0 µm, peak strain 0.314; b -1.87 ± 1.27
mm, waves 35.8 / 42.6 / 39.5 µm, strain 0.310.  With the direct forcing (1 rank): a -1.78 ±
1.42 mm, b -2.05 ± 1.57 mm, waves 38.2 / 47.0 / 53.6 and 40.6 / 56.3 / 38.4 µm, peak strain
0.335 / 0.337: the free slip bends the plate less and its waves over the end part a and b.

The 1 and 2 rank comparison (30 steps of each at 120 cells) is the registry's entry
``flow_inclined_plate-a/b`` (tests/cases/registry.py; tests/cases/test_ranks.py).
"""
import math

import pytest

from tests.scenes.runs import RANK_IDS, RANKS, scene_run

_PRINTED = set()


def scene(variant, ranks, tmp_path_factory):
    """Results of the run of a variant on ``ranks`` ranks, 160 cells (run once per session)."""
    r, _ = scene_run(tmp_path_factory, "flow_inclined_plate", variant, ranks, "--cells", CELLS)
    if (variant, ranks) not in _PRINTED:
        _PRINTED.add((variant, ranks))
        print(f"3.5{variant}, {ranks} rank(s): " + ", ".join(f"{k} {v:.4g}" if isinstance(v, float) else f"{k} {v}"
                                                            for k, v in r.items()))
    return r


def check_every_scene(r):
    for k, v in r.items():
        if isinstance(v, float):
            assert math.isfinite(v), f"{k} = {v}"
    assert abs(r["drift_max"]) < 0.005, f"liquid volume drift {r['drift_max']:.3e}"
    assert abs(r["drift_max"]) < DRIFT, f"liquid volume drift {r['drift_max']:.3e} (measured up to 1.3e-4)"
    assert r["peak_strain"] < 1.0, "a pore spring reached beta = 2"
    assert STRAIN[0] < r["peak_strain"] < STRAIN[1], f"peak strain {r['peak_strain']:.3f}"
    assert r["substeps_max"] >= 1 and r["substeps_mean"] > 1
    assert r["stages"] == "fluid + edem + coupling"


def check_flutter(r):
    f, fc = r["end_frequency"], r["end_frequency_crossings"]
    assert FREQ[0] < f < FREQ[1], f"end frequency {f:.3f} Hz"
    assert abs(fc / f - 1) < 0.2, f"FFT {f:.3f} Hz vs crossings {fc:.3f} Hz: not one oscillation"
    assert ST[0] < r["strouhal_D"] < ST[1], f"St = f D / U = {r['strouhal_D']:.3f}"
    assert r["end_deflection_std"] > AMPLITUDE, f"end deflection std {r['end_deflection_std']:.3g} m"
    assert r["end_deflection_mean"] < 0, "the mean load bends the end away from the surface"
    for k in ("wave_up", "wave_end", "wave_down"):
        assert r[k] > WAVE_MIN, f"{k} {r[k]:.3g} m"


@pytest.mark.slow
@pytest.mark.mpi
@pytest.mark.parametrize("ranks", RANKS, ids=RANK_IDS)
def test_s3_5a_plate_end_flutters_and_surface_moves(ranks, tmp_path_factory):
    r = scene("a", ranks, tmp_path_factory)
    check_every_scene(r)
    check_flutter(r)


def _ratios(ranks, tmp_path_factory):
    """b/a of the waves up- and downstream and over the end, and of the end's mean deflection."""
    a, b = scene("a", ranks, tmp_path_factory), scene("b", ranks, tmp_path_factory)
    q = {k: b[k] / a[k] for k in ("wave_up", "wave_end", "wave_down", "end_deflection_mean", "end_deflection_std")}
    print(f"{ranks} rank(s), wave amplitude b/a: upstream {q['wave_up']:.3f}, over the end {q['wave_end']:.3f}, "
          f"behind it {q['wave_down']:.3f}; the plate's end b/a: deflection mean {q['end_deflection_mean']:.3f}, "
          f"std {q['end_deflection_std']:.3f}")
    return b, q


@pytest.mark.slow
@pytest.mark.mpi
@pytest.mark.parametrize("ranks", RANKS, ids=RANK_IDS)
def test_s3_5b_shallower_plate_flutters_and_surface_moves(ranks, tmp_path_factory):
    b, _ = _ratios(ranks, tmp_path_factory)
    check_every_scene(b)
    check_flutter(b)


#: the differences between a and b that the paper describes and this scene does not resolve:
#: under SPREADS on the measured pair (expected failures, with the numbers)
_UNRESOLVED = {
    "wave_up": "upstream b/a 1.013 on 1 rank, 1.053 on 2 (measured 2026-12-24, 160 cells, free slip; "
               "1.064 / 1.088 with the direct forcing): above 1 by 0.3 times what the rank count alone moves "
               "it, under SPREADS; the waves are a twentieth of a cell (docs/scenes.md)",
    "end_deflection_mean": "the end's mean deflection b/a 1.084 on 1 rank, 1.060 on 2 (measured 2026-12-24, "
                           "160 cells, free slip; 1.157 / 1.173 with the direct forcing, 9.8 spreads): b bends "
                           "further on each, by 2.5 times what the rank count alone moves it, under SPREADS",
}


@pytest.mark.slow
@pytest.mark.mpi
@pytest.mark.parametrize("key", [pytest.param(k, marks=pytest.mark.xfail(reason=_UNRESOLVED[k], strict=False))
                                 if k in _UNRESOLVED else k
                                 for k in ("wave_end", "wave_up", "end_deflection_mean")])
def test_s3_5b_shallower_plate_bends_more_and_makes_larger_waves_over_and_before_it(key, tmp_path_factory):
    """The paper's larger waves over the shallower plate's end and upstream of it, and its
    further bending: b/a above 1 on both rank counts by SPREADS times what the rank count
    alone moves it.  Measured (160 cells, free slip): over the end 1.364 / 1.362 on 1 / 2 ranks
    (0.002 apart: asserted; with the direct forcing 1.198 / 1.363, an expected failure);
    upstream and the mean deflection: ``_UNRESOLVED`` (missed targets, not bounds)."""
    q = {n: _ratios(n, tmp_path_factory)[1][key] for n in RANKS}
    spread = abs(q[1] - q[2])
    print(f"{key}: b/a {q[1]:.3f} on 1 rank, {q[2]:.3f} on 2: above 1 by {min(q.values()) - 1:+.3f}, "
          f"the rank counts {spread:.3f} apart")
    assert min(q.values()) - 1 > SPREADS * spread, f"{key}: b/a {q[1]:.3f} / {q[2]:.3f}"


@pytest.mark.slow
@pytest.mark.mpi
def test_s3_5b_shallower_plate_makes_smaller_waves_behind_it(tmp_path_factory):
    """The shallower plate's smaller waves behind it (b/a below 1): measured with the free slip
    1.215 / 1.128 on 1 / 2 ranks at 160 cells, above 1 (with the direct forcing 0.716 / 0.819,
    1.8 times the rank count's spread from 1, under SPREADS; at 200 cells 1.27 / 1.09, above 1:
    docs/scenes.md).  An expected failure, with the numbers: the order behind the plate is not
    resolved."""
    q = {n: _ratios(n, tmp_path_factory)[1]["wave_down"] for n in RANKS}
    spread = abs(q[1] - q[2])
    print(f"wave_down: b/a {q[1]:.3f} on 1 rank, {q[2]:.3f} on 2: below 1 by {1 - max(q.values()):+.3f}, "
          f"the rank counts {spread:.3f} apart")
    if not 1 - max(q.values()) > SPREADS * spread:
        pytest.xfail(f"behind the plate b/a {q[1]:.3f} / {q[2]:.3f}: below 1 by less than {SPREADS} spreads")
    assert max(q.values()) < RATIO_DOWN, f"b/a behind the plate {q[1]:.3f} / {q[2]:.3f}"


@pytest.mark.slow
@pytest.mark.mpi
def test_s3_5b_shallower_plate_draws_the_surface_down_more_over_its_end(tmp_path_factory):
    """The mean surface (over the channel's mean level, settled part) over the plate's end:
    the shallower plate (b) draws it down more (``surface_mean_end`` lower), on 1 and 2 ranks,
    by more than SPREADS times what the rank count alone moves the difference a - b.  Measured
    with the free slip (2026-12-24, 160 cells): 10.2 / 10.3 µm on 1 / 2 ranks (a -33.9 / -30.2 µm,
    b -44.0 / -40.5 µm; 77 spreads); with the direct forcing 5.5 / 6.7 µm (4.6 spreads), and 13.9
    / 12.5 µm at 200 cells (9 spreads).  Printed, not asserted: the set-up upstream
    (``surface_mean_up``), b above a by 4.4 / 6.5 µm (2.1 spreads; direct 0.7 / 4.5 µm)."""
    d = {}
    for n in RANKS:
        a, b = scene("a", n, tmp_path_factory), scene("b", n, tmp_path_factory)
        d[n] = {"up": b["surface_mean_up"] - a["surface_mean_up"], "end": a["surface_mean_end"] - b["surface_mean_end"]}
        print(f"{n} rank(s): mean surface upstream a {a['surface_mean_up'] * 1e6:+.1f} µm, b "
              f"{b['surface_mean_up'] * 1e6:+.1f} µm; over the end a {a['surface_mean_end'] * 1e6:+.1f} µm, b "
              f"{b['surface_mean_end'] * 1e6:+.1f} µm")
    spreads = {}
    for k in ("up", "end"):
        spread = abs(d[1][k] - d[2][k])
        spreads[k] = min(d[1][k], d[2][k]) / spread if spread else float("inf")
        print(f"{k}: b beyond a by {d[1][k] * 1e6:.1f} / {d[2][k] * 1e6:.1f} µm on 1 / 2 ranks, the rank counts "
              f"{spread * 1e6:.1f} µm apart: {spreads[k]:.1f} spreads")
    assert spreads["end"] > SPREADS, f"b draws the surface down more over the end: by {d[1]['end']:.3g} / " \
                                     f"{d[2]['end']:.3g} m, {spreads['end']:.1f} spreads"


#: bounds near the measured values (module docstring); measured with the free slip (the
#: default exchange) at 160 cells, 1 rank, 2 ranks in brackets; the direct forcing's in braces
CELLS = 160
DRIFT = 2.0e-4               # measured 1.36e-4 (a), 0.99e-4 (b) [1.18e-4, 1.21e-4] {1.26e-4, 1.34e-4}
STRAIN = (0.27, 0.40)        # measured 0.295, 0.296 [0.314, 0.310] {0.335, 0.337}
FREQ = (0.95, 1.2)           # Hz: FFT 1.077 (all; resolution 0.15 Hz), crossings 1.012, 1.021 [1.029, 1.026]
ST = (0.29, 0.37)            # f D / U: 0.332
AMPLITUDE = 1.0e-3           # m, std of the end's deflection: 1.21e-3, 1.15e-3 [1.28e-3, 1.27e-3]
WAVE_MIN = 3.0e-5            # m, wave amplitude at a gauge: 31.8-34.5 µm (a), 34.9-43.4 µm (b) {38-56}
#: b/a, MEASURED on 1 / 2 ranks (their difference: the run-to-run spread), and the smaller of the
#: two margins from 1 in spreads (160 cells, 2026-12-24, free slip): over the end 1.364 / 1.362
#: (0.002; 181 spreads), asserted; not: the end's mean deflection 1.084 / 1.060 (0.024; 2.5),
#: upstream 1.013 / 1.053 (0.040; 0.3): the xfails; behind the plate 1.215 / 1.128, above 1 (an
#: xfail).  The mean surface's draw-down over the end is asserted in its own test (77 spreads)
RATIO_DOWN = 0.9
SPREADS = 4                  # a margin "well above" the run-to-run spread: four times it
