"""Work against error: the dam break onto an elastic plate (docs/performance.md, "Work against error").

Runs ``cases/elastic_plate.py`` to t = 0.5 s at several grids (``--sizes``, N × N cells; the
plate's disks are d ≈ Δx/2 in a whole number of rows) on each rank count (``--ranks``), each
as its own process, and prints one table: cells, ranks, rows of disks, particles, the tip's
peak displacement and its time, the peak's error against the four published curves' mean
peak (46.6 mm; their range 45-48 mm at 0.22-0.26 s), the RMS distance of the curve to their
mean over 0.1-0.4 s (their own spread about it: 3.4 mm), the liquid volume drift, the fluid
steps, and the wall and CPU time of the process (all ranks).  With ``--plot PNG`` it draws
the RMS distance and the peak error against the wall time.

    python run/elastic_plate_work_error.py [--sizes 73,110,146] [--ranks 1,2] [--plot FILE.png]

Run it alone (2 cores): ``flock /tmp/cipedem-cpu.lock python run/elastic_plate_work_error.py``.
"""
from __future__ import annotations

import argparse
import json
import os
import sys
import tempfile
import time

import numpy as np

ROOT = os.path.abspath(os.path.join(os.path.dirname(__file__), ".."))
sys.path.insert(0, os.path.join(ROOT, "src"))

from cipedem.testing import timed_case  # noqa: E402
from cipedem.validation import elastic_plate  # noqa: E402



def run(cells: int, ranks: int, end_time: float, out: str) -> dict:
    _, wall, cpu = timed_case(ranks, "elastic_plate.py", "--cells", cells, "--end-time", end_time, "--output", out,
                              "--quiet", "--log-every", "0")
    with open(os.path.join(out, "elastic_plate_results.json")) as fh:
        res = json.load(fh)
    res.update(cells=cells, ranks=ranks, wall=wall, cpu=cpu)
    return res


def main() -> None:
    ap = argparse.ArgumentParser(allow_abbrev=False, description=__doc__.splitlines()[0])
    ap.add_argument("--sizes", default="73,110,146")
    ap.add_argument("--ranks", default="1,2")
    ap.add_argument("--end-time", type=float, default=0.5)
    ap.add_argument("--plot", default=None, help="write the work-error plot to this PNG")
    a = ap.parse_args()
    peaks = elastic_plate.peaks()
    ref_peak = float(np.mean([p for p, _ in peaks.values()]))
    rows = []
    with tempfile.TemporaryDirectory() as tmp:
        for n in (int(s) for s in a.sizes.split(",")):
            for r in (int(s) for s in a.ranks.split(",")):
                rows.append(run(n, r, a.end_time, os.path.join(tmp, f"{n}_{r}")))
                x = rows[-1]
                print(f"# {n}² on {r}: peak {1e3 * x['peak_displacement']:.2f} mm at {x['peak_time']:.3f} s, "
                      f"RMS {1e3 * x['rms_to_reference_mean']:.2f} mm, {x['wall']:.1f} s", flush=True)
    print(f"\nelastic plate in a dam break to t = {a.end_time} s; references' mean peak {1e3 * ref_peak:.2f} mm "
          f"({time.strftime('%Y-%m-%d %H:%M')}, load {os.getloadavg()[0]:.1f})\n")
    print("| cells | ranks | rows | particles | peak (mm) | peak time (s) | peak error | RMS to the mean (mm) | "
          "drift | wall (s) | CPU (s) |")
    print("|---|---|---|---|---|---|---|---|---|---|---|")
    for x in rows:
        print(f"| {x['cells']}² | {x['ranks']} | {x['rows']} | {x['particles']} | {1e3 * x['peak_displacement']:.2f} | "
              f"{x['peak_time']:.3f} | {100 * (x['peak_displacement'] / ref_peak - 1):+.1f} % | "
              f"{1e3 * x['rms_to_reference_mean']:.2f} | {x['drift']:+.2e} | {x['wall']:.1f} | {x['cpu']:.1f} |")
    if a.plot:
        import matplotlib
        matplotlib.use("Agg")
        import matplotlib.pyplot as plt
        fig, ax = plt.subplots(figsize=(6, 4))
        for r in sorted({x["ranks"] for x in rows}):
            sel = [x for x in rows if x["ranks"] == r]
            ax.loglog([x["wall"] for x in sel], [1e3 * x["rms_to_reference_mean"] for x in sel], "o-",
                      label=f"RMS to the references' mean, {r} rank(s)")
            ax.loglog([x["wall"] for x in sel], [1e3 * abs(x["peak_displacement"] - ref_peak) for x in sel], "s--",
                      label=f"|peak - mean peak|, {r} rank(s)")
            for x in sel:
                ax.annotate(f"{x['cells']}²", (x["wall"], 1e3 * x["rms_to_reference_mean"]), fontsize=8)
        spread = 1e3 * rows[0]["reference_spread"]
        ax.axhline(spread, color="grey", lw=0.8, ls=":", label=f"the references' own spread ({spread:.1f} mm)")
        ax.set_xlabel("wall time (s)")
        ax.set_ylabel("error (mm)")
        ax.set_title("elastic plate in a dam break: error against work")
        ax.legend(fontsize=7)
        fig.tight_layout()
        fig.savefig(a.plot, dpi=120)
        print(f"\nplot: {a.plot}")


if __name__ == "__main__":
    main()
