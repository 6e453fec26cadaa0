"""Scene 3.5, a against b: the free surface over x from the two variants' runs (issue 26,
must-have 1: the up- and downstream difference in a picture).

    python run/plate_waves.py [A_DIR B_DIR [OUT.png]]
    # default: out/flow_inclined_plate_a out/flow_inclined_plate_b -> out/flow_inclined_plate_waves.png

Reads each run's gauges (``level.csv``: 16 gauges from 0.05 to 0.95 of the channel;
``waves.csv``: upstream of the plate, over its end, behind it; every fluid step) and draws,
over the settled part (t > 1.5 s, as the case's results), for a and b:

- the mean surface elevation over the channel's mean level (µm): where the plate backs the
  water up and where it draws it down;
- the waves: the std of the surface height over the channel's mean level (µm), the case's
  ``wave_up``, ``wave_end``, ``wave_down`` at their three gauges.

The vertical axes are micrometres on a channel 120 mm long: the elevations are
exaggerated some hundreds of times against the horizontal (the plot says so).  The gauges'
positions are the case's (``cases/flow_inclined_plate.py``).
"""
import math
import os
import sys

import numpy as np

W, L, X_UP, ALPHA, SETTLED = 0.12, 0.016, 0.03, math.radians(20.0), 1.5   # as cases/flow_inclined_plate.py
LEVEL_X = np.linspace(0.05, 0.95, 16) * W
WAVE_X = np.array([X_UP - 0.25 * L, X_UP + L * math.cos(ALPHA), X_UP + L * math.cos(ALPHA) + 0.5 * L])
WAVE_NAMES = ("upstream", "over the end", "behind")


def read_csv(path):
    data = np.genfromtxt(path, delimiter=",", names=True)
    return {k: np.asarray(data[k], dtype=float) for k in data.dtype.names}


def profile(folder):
    """(x of all gauges, mean elevation, std) over the settled part, and the three wave
    gauges' std (m), relative to the channel's mean level (the 16 level gauges' mean)."""
    lev, wv = read_csv(os.path.join(folder, "level.csv")), read_csv(os.path.join(folder, "waves.csv"))
    lev_eta = np.array([lev[f"eta_{k}"] for k in range(len(LEVEL_X))])
    mean_level = lev_eta.mean(axis=0)
    t_end = lev["t"][-1]
    late = lev["t"] > min(SETTLED, 0.5 * t_end)
    assert np.array_equal(lev["t"], wv["t"]), f"{folder}: level.csv and waves.csv at other times"
    wv_eta = np.array([wv[f"eta_{k}"] for k in range(len(WAVE_X))])
    x = np.concatenate((LEVEL_X, WAVE_X))
    dev = np.concatenate((lev_eta, wv_eta)) - mean_level
    order = np.argsort(x)
    mean, std = dev[:, late].mean(axis=1), dev[:, late].std(axis=1)
    return x[order], mean[order], std[order], std[len(LEVEL_X):]


def main(a_dir, b_dir, png):
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    fig, (ax0, ax1) = plt.subplots(2, 1, figsize=(8.0, 5.6), sharex=True)
    for folder, label, colour in ((a_dir, "a: h = 4.8 mm (0.3 L)", "tab:blue"), (b_dir, "b: h = 3.2 mm (0.2 L)", "tab:red")):
        x, mean, std, waves = profile(folder)
        ax0.plot(x * 1e3, mean * 1e6, "o-", color=colour, ms=3.5, lw=1.2, label=label)
        ax1.plot(x * 1e3, std * 1e6, "o-", color=colour, ms=3.5, lw=1.2, label=label)
        ax1.plot(WAVE_X * 1e3, waves * 1e6, "s", color=colour, ms=7, mfc="none")
        print(f"{label}: waves " + ", ".join(f"{n} {w * 1e6:.1f} µm" for n, w in zip(WAVE_NAMES, waves)))
    x0, x1 = X_UP, X_UP + L * math.cos(ALPHA)
    for ax in (ax0, ax1):
        ax.axvspan(x0 * 1e3, x1 * 1e3, color="0.85", zorder=0, label="the plate's x-extent")
        ax.grid(alpha=0.3)
    ax0.axhline(0.0, color="k", lw=0.6)
    ax0.set_ylabel("mean surface elevation\nover the channel's mean (µm)")
    ax1.set_ylabel("waves: std of the surface\nover the channel's mean (µm)")
    ax1.set_xlabel("x (mm); the current flows to the right, 30 mm/s")
    ax1.set_ylim(bottom=0.0)
    ax0.legend(fontsize="small", loc="best")
    ax1.legend(fontsize="small", loc="best", title="squares: the case's wave_up / wave_end / wave_down",
               title_fontsize="small")
    fig.suptitle("3.5: the free surface over x, settled part (t > 1.5 s)\n"
                 "vertical in µm, horizontal in mm: exaggerated some hundreds of times (the waves are a twentieth of a cell)",
                 fontsize="medium")
    fig.tight_layout()
    fig.savefig(png, dpi=110)
    plt.close(fig)
    print(f"wrote {png}")


if __name__ == "__main__":
    argv = sys.argv[1:]
    a_dir = argv[0] if len(argv) > 0 else "out/flow_inclined_plate_a"
    b_dir = argv[1] if len(argv) > 1 else "out/flow_inclined_plate_b"
    png = argv[2] if len(argv) > 2 else "out/flow_inclined_plate_waves.png"
    main(a_dir, b_dir, png)
