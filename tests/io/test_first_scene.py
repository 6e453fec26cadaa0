"""docs/first_scene.md, "your first scene": the page's code block is
run as it stands, at 40 cells (its default; 3-8 s on 1 rank), and the block does what the
page says: it is released above the water, dips into it, comes up and floats at its
Archimedes draft.

Measured (1 rank, the free slip, the default exchange): draft 1.987 mm against 1.949 mm
(+2.0 %) at 40 cells (the direct forcing: +2.4 %; +3.5 % before the bonded body's divergence
source was taken from the particles' own velocity; then +2.4 % at 60 and +14 % at 20, where
the block is two cells tall).  The bound, 10 %, is five times the error at 40 cells and well under the 20-cell one, so a coarser or broken coupling fails it while
rank counts and CPUs (the coupled scenes differ by 1e-12 to 1e-6 relative between them, docs/validation.md)
do not come near it.
"""
import json
import os
import re

import pytest

from cipedem.testing import ROOT, run_script

PAGE = os.path.join(ROOT, "docs", "first_scene.md")
DEPTH, RELEASE_BOTTOM, B_H = 0.015, 0.017, 0.004     # the page's water depth and release (m)

pytestmark = pytest.mark.mpi


def _code():
    with open(PAGE, encoding="utf-8") as fh:
        blocks = re.findall(r"^```python\n(.*?)^```", fh.read(), re.S | re.M)
    assert len(blocks) == 1, "the page holds one Python block"
    return blocks[0]


def test_the_page_names_the_limits_it_promises():
    with open(PAGE, encoding="utf-8") as fh:
        text = fh.read()
    for phrase in ("d ≤ Δx", 'mass="cell"', "**corners**", "**diameter**", "scene_report` needs a `SceneMonitor",
                   "metres"):
        assert phrase in text, phrase
    assert len(_code().strip().splitlines()) <= 45


def test_first_scene_block_floats_at_its_archimedes_draft(tmp_path):
    script = tmp_path / "block_drop.py"
    script.write_text(_code(), encoding="utf-8")
    out = tmp_path / "out"
    proc = run_script(1, str(script), "--output", str(out), "--quiet", "--no-frames", timeout=300)
    with open(out / "block_drop_results.json") as fh:
        r = json.load(fh)
    print({k: r[k] for k in ("draft", "archimedes", "bottom_lowest", "top_end", "drift_max", "substeps_mean")})
    assert r["bottom_lowest"] < DEPTH - 0.25 * r["archimedes"]          # it went into the water
    assert r["top_end"] < RELEASE_BOTTOM + B_H                          # ends below its release height
    assert r["top_end"] > DEPTH                                         # and floats: its top is out
    assert abs(r["draft"] / r["archimedes"] - 1) < 0.10, (r["draft"], r["archimedes"])
    assert abs(r["drift_max"]) < 1e-3                                    # the water is kept
    assert r["units"]["draft"] == "m" and "result draft = " in proc.stdout + proc.stderr


def test_scene_report_without_a_scene_monitor_says_what_to_add():
    """The page's warning: scene_report reads a SceneMonitor; without one it names the fix
    (it used to end a finished run with a bare StopIteration)."""
    from cipedem import case

    class Run:
        sensors = []

    with pytest.raises(ValueError, match=r"no sensor named 'monitor'.*add SceneMonitor\(fluid, edem\)"):
        case.scene_report(Run(), draft=0.0)
