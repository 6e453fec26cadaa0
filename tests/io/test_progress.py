"""The progress line's ETA (:class:`cipedem.progress.RecentRate`) on a synthetic run whose
steps slow down 3 x halfway, against the true time left.

The run: 2000 steps of 5e-4 s simulated (end time 1 s); the first step costs 10 s of wall time
(the kernels' compilation), the next 999 cost 0.05 s each (rate r1 = 0.01 s/s), the last
1000 cost 0.15 s each (r2 = r1 / 3).  The estimator's window is W = 20 s (at least 5 steps).

Derived bounds (δ = 0.15 s, the longest step):

* before the window holds 5 steps after the first, it says nothing (``ETA --``);
* in the fast half the estimate is the constant-rate time left, (1 - t) / r1, to round-off (the
  first step is not counted): no estimate from the past can know of the slow-down;
* a wall time s after the slow-down the window holds the slow rate over s of its length L,
  W <= L <= W + δ, so its rate is (r1 (L - s) + r2 s) / L and ETA / true = 1 / (3 - 2 s / L):
  between 1 / (3 - 2 s / (W + δ)) and 1, for s < W + δ;
* from s >= W + δ the window holds only slow steps: the estimate is the true time left to
  round-off.

The old estimate (wall time so far × simulated time left / simulated time done) is printed
beside it: after the first step it is the 10 s compilation scaled to the whole run.
"""
import numpy as np
import pytest

from cipedem.progress import RecentRate

T_END, N, DT = 1.0, 2000, 5e-4
W0, W1, W2 = 10.0, 0.05, 0.15          # wall s: the first step, the fast half, the slow half
R1, R2 = DT / W1, DT / W2
WINDOW, DELTA = 20.0, W2


def synthetic_run():
    """Per step k = 1..N: wall at its end, t at its end."""
    cost = np.r_[W0, np.full(N // 2 - 1, W1), np.full(N // 2, W2)]
    return np.cumsum(cost), DT * np.arange(1, N + 1)


def test_eta_tracks_the_time_left_through_a_slow_down():
    wall, t = synthetic_run()
    t_switch, w_switch = t[N // 2 - 1], wall[N // 2 - 1]
    true_left = wall[-1] - wall                 # wall time the rest of the run really takes
    est = RecentRate(window=WINDOW, min_steps=5, skip=1)
    rows = []
    for k in range(N):
        est.add(wall[k], t[k], k + 1)
        rows.append(est.eta(T_END - t[k]))
    old = wall * (T_END - t) / t
    eta = np.array([np.nan if e is None else e for e in rows])

    # nothing before 5 steps after the first
    assert all(e is None for e in rows[:5]) and rows[5] is not None
    print(f"progress: first ETA (step 6) {eta[5]:.1f} s, true {true_left[5]:.1f} s, the old estimate then "
          f"{old[5]:.0f} s (after step 1: {old[0]:.0f} s)")

    # the fast half: the first step (the compilation) is never in the window, so from step 6 on
    # the estimate is the constant-rate one
    fast = (np.arange(N) >= 5) & (t <= t_switch)
    rel = np.abs(eta[fast] / ((T_END - t[fast]) / R1) - 1)
    print(f"progress: fast half, |ETA / ((1 - t)/r1) - 1| <= {rel.max():.2e} over {fast.sum()} steps")
    assert rel.max() < 1e-9

    # after the slow-down
    s = wall - w_switch
    slow = (s > 0) & (t < T_END)
    ratio = eta[slow] / true_left[slow]
    lower = 1.0 / (3.0 - 2.0 * np.minimum(s[slow] / (WINDOW + DELTA), 1.0))
    settled = s[slow] >= WINDOW + DELTA
    print(f"progress: after the slow-down ETA / true in [{ratio.min():.4f}, {ratio.max():.4f}]; derived "
          f"lower bound at the switch {lower[0]:.4f}; from {WINDOW + DELTA:.2f} s on "
          f"|ETA / true - 1| <= {np.abs(ratio[settled] - 1).max():.2e}")
    assert np.all(ratio >= lower * (1 - 1e-12)) and np.all(ratio <= 1 + 1e-12)
    assert np.abs(ratio[settled] - 1).max() < 1e-9
    # the old estimate, at three quarters of the run (simulated), for comparison
    q = int(0.75 * N)
    print(f"progress: at t = {t[q]:.3f} s true {true_left[q]:.1f} s, ETA {eta[q]:.1f} s, old {old[q]:.1f} s")


def test_eta_says_nothing_without_a_rate_and_zero_at_the_end():
    est = RecentRate()
    assert est.eta(1.0) is None and est.rate() is None and est.steps_per_second() is None
    for k in range(7):
        est.add(float(k), 0.1 * k, k)
    assert est.eta(0.0) == 0.0
    assert est.rate() == pytest.approx(0.1) and est.eta(0.5) == pytest.approx(5.0)


@pytest.mark.parametrize("kw, word", [(dict(window=0), "window"), (dict(min_steps=0), "min_steps"),
                                      (dict(skip=-1), "skip")])
def test_bad_settings_name_the_parameter(kw, word):
    with pytest.raises(ValueError, match=word):
        RecentRate(**kw)
