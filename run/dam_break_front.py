"""Study: the dam-break surge front against Martin & Moyce (1952) Table 2, per point and per shift.

For each grid (default 40², 80², 160²; add 320² with --sizes) runs the dam break of
``cases/dam_break.py`` to t = 0.32 s (T = t √(2g/a) = 3.71, past the last Table 2 point inside
the tank) and prints
  1. the relative error (Z_sim(T - ΔT) - Z)/Z at every Table 2 point with Z ≤ 4, for the
     conventional gate shift ΔT = 0.175 and for none;
  2. the relative RMS over those points against the shift ΔT, and the shift that minimises it;
  3. grid convergence: RMS of Z(T) - Z_finest(T) over T ≤ 3.3 and the wall time of each run;
  4. the residual column height H(τ) against Table 6 (same experiment, τ = t √(g/a) = T/√2)
     unshifted and shifted by the front's delays: whether the column's collapse is late too.
This separates the two parts of the front error: what the grid
changes (the convergence column) and what it does not (the converged front against the shifted
data).  Runs in this process; under mpiexec every grid runs on all ranks:

    python run/dam_break_front.py [--sizes 40,80,160] [--end-time 0.32]
    mpiexec -n 2 python run/dam_break_front.py --sizes 320     (about 2 min on 2 cores)
"""
from __future__ import annotations

import os
import sys
import time

ROOT = os.path.abspath(os.path.join(os.path.dirname(__file__), ".."))
sys.path.insert(0, os.path.join(ROOT, "src"))
sys.path.insert(0, os.path.join(ROOT, "cases"))

import numpy as np  # noqa: E402

import dam_break as db  # noqa: E402

SHIFTS = np.round(np.arange(0.0, 0.4001, 0.005), 3)


def main(argv):
    sizes, t_end = [40, 80, 160], 0.32
    for a, b in zip(argv[::2], argv[1::2]):
        if a == "--sizes":
            sizes = [int(x) for x in b.split(",")]
        elif a == "--end-time":
            t_end = float(b)
        else:
            raise SystemExit(f"unknown option {a!r}; use --sizes N,N,... and --end-time T")
    runs = {}
    for n in sizes:
        t0 = time.perf_counter()
        r = db.simulate(n, t_end=t_end, frames=())
        r["wall"] = time.perf_counter() - t0
        runs[n] = r
        del r["solver"], r["grid"]
    if _rank() != 0:
        return
    print(f"1. Front error per Table 2 point, (Z_sim(T - dT) - Z)/Z in %, dT = {db.SHIFT_T} / 0")
    print(f"{'T':>5} {'Z':>5} " + " ".join(f"{str(n) + '²':>14}" for n in sizes))
    per = {n: (db.front_point_errors(runs[n]["t"], runs[n]["front"], db.SHIFT_T)[2],
               db.front_point_errors(runs[n]["t"], runs[n]["front"], 0.0)[2]) for n in sizes}
    Te, Ze, _ = db.front_point_errors(runs[sizes[0]]["t"], runs[sizes[0]]["front"], db.SHIFT_T)
    for k in range(Te.size):
        cells = [f"{100 * per[n][0][k]:+6.1f} /{100 * per[n][1][k]:+6.1f}" for n in sizes]
        print(f"{Te[k]:5.2f} {Ze[k]:5.2f} " + " ".join(f"{c:>14}" for c in cells))

    print("\n2. Relative RMS (%) against the shift dT")
    table = {n: np.array([db.front_errors(runs[n]["t"], runs[n]["front"], s)[0] for s in SHIFTS]) for n in sizes}
    print(f"{'dT':>6} " + " ".join(f"{str(n) + '²':>7}" for n in sizes))
    for s in (0.0, 0.1, 0.15, db.SHIFT_T, 0.2, 0.225, 0.25, 0.275, 0.3):
        k = int(np.argmin(np.abs(SHIFTS - s)))
        print(f"{s:6.3f} " + " ".join(f"{100 * table[n][k]:7.2f}" for n in sizes))
    print(f"{'best':>6} " + " ".join(f"{100 * table[n].min():7.2f}" for n in sizes))
    print(f"{'at dT':>6} " + " ".join(f"{SHIFTS[np.argmin(table[n])]:7.3f}" for n in sizes))

    print("\n3. Grid convergence (RMS of Z(T) - Z_finest(T) over T <= 3.3) and wall time")
    fine = runs[max(sizes)]
    print(f"{'grid':>5} {'steps':>6} {'wall s':>7} {'dZ_fine':>8} {'front% dT':>9} {'front% 0':>8}")
    for n in sizes:
        r = runs[n]
        dz = db.front_distance(r["t"], r["front"], fine["t"], fine["front"])
        print(f"{n:>4}² {r['steps']:>6} {r['wall']:>7.1f} {dz:>8.4f} {100 * r['err_shift']:>9.2f} "
              f"{100 * r['err_noshift']:>8.2f}")

    tau_end = min(runs[n]["t"][-1] for n in sizes) * np.sqrt(db.G_ACC / db.A)
    npts = db.height_errors(runs[sizes[0]]["t"], runs[sizes[0]]["eta"])[1]
    print(f"\n4. Column height RMS (%) vs Table 6 ({npts} points, tau <= {tau_end:.2f}) "
          "against a delay dtau = dT/sqrt(2)")
    print(f"{'dT':>6} {'dtau':>6} " + " ".join(f"{str(n) + '²':>7}" for n in sizes))
    for dT in (0.0, db.SHIFT_T, 0.25):
        cells = [f"{100 * db.height_errors(runs[n]['t'], runs[n]['eta'], dT / np.sqrt(2.0))[0]:7.2f}" for n in sizes]
        print(f"{dT:6.3f} {dT / np.sqrt(2.0):6.3f} " + " ".join(cells))


def _rank():
    from mpi4py import MPI
    return MPI.COMM_WORLD.rank


if __name__ == "__main__":
    main(sys.argv[1:])
