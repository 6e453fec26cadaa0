"""Martin & Moyce (1952), n² = 2: the collapse of a water column a wide and 2a high.

Surge front Z = x/a against T = t √(2g/a) (their Table 2) and residual column height
H = η/(2a) against τ = t √(g/a) (Table 6), from ``validation/mm1952_*``.  The experiment's
gate takes a moment to lift, so the front is also compared after a shift ΔT
(Z_exp(T) against Z_sim(T - ΔT)); the shift is stated with the result (docs/validation.md).
"""
from __future__ import annotations

import numpy as np

from . import table

G = 9.81                 # m/s², the g of the scalings
SHIFT_T = 0.175          # the usual gate-opening shift in T
FRONT = "mm1952_n2_2_front_table2.csv"
HEIGHT = "mm1952_n2_2_height_table6.csv"
FILES = (FRONT, HEIGHT)


def front_point_errors(t, x_front, a, shift=SHIFT_T):
    """Table 2 points inside a 4a tank (Z ≤ 4) reached by the run, for a shift ΔT:
    (T, Z, (Z_sim(T - ΔT) - Z)/Z)."""
    d = table(FRONT)
    T_sim = np.asarray(t) * np.sqrt(2 * G / a)
    Z_sim = np.asarray(x_front) / a
    m = (d["Z"] <= 4.0) & (d["T"] - shift >= 0) & (d["T"] - shift <= T_sim[-1]) & (d["T"] > 0)
    Zs = np.interp(d["T"][m] - shift, T_sim, Z_sim)
    return d["T"][m], d["Z"][m], (Zs - d["Z"][m]) / d["Z"][m]


def front_error(t, x_front, a, shift=SHIFT_T):
    """Relative RMS |Z_sim - Z|/Z over the Table 2 points inside the tank, and their count."""
    _, _, e = front_point_errors(t, x_front, a, shift)
    if e.size == 0:
        return float("nan"), 0
    return float(np.sqrt(np.mean(e ** 2))), int(e.size)


def height_error(t, eta, a, delay_tau=0.0):
    """Relative RMS of H = η/(2a) against Table 6 over the simulated range (H_exp(τ) against
    H_sim(τ - Δτ) for a delay Δτ), and the number of points."""
    d = table(HEIGHT)
    tau = np.asarray(t) * np.sqrt(G / a)
    H = np.asarray(eta) / (2 * a)
    m = (d["tau"] > 0) & (d["tau"] <= tau[-1])
    if not m.any():
        return float("nan"), 0
    Hs = np.interp(d["tau"][m] - delay_tau, tau, H)
    return float(np.sqrt(np.mean(((Hs - d["H"][m]) / d["H"][m]) ** 2))), int(m.sum())


def front_distance(t_a, x_a, t_b, x_b, a, T_max=3.3):
    """RMS of Z_a(T) - Z_b(T) over 0 ≤ T ≤ min(T_max, both runs' ends): how far two fronts are."""
    scale = np.sqrt(2 * G / a)
    T_a, T_b = np.asarray(t_a) * scale, np.asarray(t_b) * scale
    Tc = np.linspace(0.0, min(T_max, T_a[-1], T_b[-1]), 331)
    return float(np.sqrt(np.mean((np.interp(Tc, T_a, np.asarray(x_a) / a)
                                  - np.interp(Tc, T_b, np.asarray(x_b) / a)) ** 2)))


def report(t, x_front, eta, a):
    """The comparison lines a dam-break run prints at its end."""
    e_shift, n = front_error(t, x_front, a, SHIFT_T)
    e_none, _ = front_error(t, x_front, a, 0.0)
    e_h, _ = height_error(t, eta, a)
    return (f"front RMS vs Martin & Moyce Table 2: {100 * e_shift:.2f} % with the gate shift dT = {SHIFT_T}, "
            f"{100 * e_none:.2f} % without ({n} points)\n"
            f"column height RMS vs Table 6: {100 * e_h:.2f} %")
