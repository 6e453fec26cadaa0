"""What a scene's pictures show, read from a short coupled run of
§3.3a (48 cells, 0.08 s: the surge has hit the wall and runs up it; about 10 s on one
core): the strip of the scene's moments and the GIF the case writes, colour bars and a
legend on a frame, mm axes with round ticks for a mm-sized scene, the particles as disks at
their radius in data units coloured by their strain, and the free surface kept out of the
solid cells."""
import json
import os
import subprocess
import sys

import numpy as np
import pytest

from cipedem import plot
from cipedem.testing import ROOT

NAME = "dam_break_elastic_wall_a"
#: the records of the run (every 0.01 s to 0.08 s)
TIMES = [round(0.01 * k, 2) for k in range(9)]


@pytest.fixture(scope="module")
def run(tmp_path_factory):
    out = str(tmp_path_factory.mktemp("pictures") / "a")
    proc = subprocess.run([sys.executable, os.path.join(ROOT, "cases", "dam_break_elastic_wall.py"), "--variant", "a",
                           "--cells", "48", "--end-time", "0.08", "--output-interval", "0.01", "--output", out,
                           "--quiet", "--animate"], capture_output=True, text=True, cwd=ROOT, timeout=600)
    assert proc.returncode == 0, proc.stdout[-2000:] + proc.stderr[-2000:]
    return out


def _h5(out):
    return os.path.join(out, f"{NAME}.h5")


def _main_axes(fig):
    return fig.axes[0]


def _outside(fig):
    """The axes (with their labels, ticks, legends) that reach out of the figure by more
    than a pixel: a fixed-aspect panel can push its labels off the page."""
    fig.canvas.draw()
    renderer, page = fig.canvas.get_renderer(), fig.bbox
    return [a for a in fig.axes if not (page.x0 - 1 <= a.get_tightbbox(renderer).x0
                                        and a.get_tightbbox(renderer).x1 <= page.x1 + 1
                                        and page.y0 - 1 <= a.get_tightbbox(renderer).y0
                                        and a.get_tightbbox(renderer).y1 <= page.y1 + 1)]


def test_the_case_writes_a_strip_of_its_moments_and_a_gif(run):
    """The case's strip holds its moments up to the run's end (0, 0.04, 0.06, 0.08 s: 2 × 2
    panels for a scene 2.4 times wider than high), at the figure's size in pixels; the GIF
    has a frame per record, each the size of a frame at its resolution (90 dpi)."""
    from PIL import Image
    with Image.open(os.path.join(run, f"{NAME}_strip.png")) as im:
        strip_px = im.size
    fig = plot.strip_figure(_h5(run), (0.0, 0.04, 0.06, 0.08))
    try:
        assert len(fig.panels) == 4
        assert plot.strip_layout(4, 0.06, 0.025) == (2, 2)
        w, h = fig.get_size_inches()
        assert strip_px == (int(w * 110), int(h * 110))     # matplotlib truncates
        assert [p.get_title() for p in fig.panels] == [f"t = {t:.3f} s" for t in (0.0, 0.04, 0.06, 0.08)]
    finally:
        plot._pyplot().close(fig)
    with Image.open(os.path.join(run, f"{NAME}.gif")) as gif:
        assert gif.n_frames == len(TIMES)
        fig = plot.frame_figure(_h5(run), 0.0)
        w, h = fig.get_size_inches()
        plot._pyplot().close(fig)
        assert gif.size == (int(w * 90), int(h * 90))
    for t in (0.0, 0.04, 0.06, 0.08):
        assert os.path.exists(os.path.join(run, f"{NAME}_t{t:.3f}.png"))


def test_a_strip_of_six_has_six_panels_filling_its_width(tmp_path, run):
    """Six moments: 3 rows of 2 panels; the panels of a row take most of the PNG's width
    (the rest is the colour bars), so width ≈ columns × panel width."""
    from PIL import Image
    png = plot.strip(_h5(run), (0.0, 0.02, 0.04, 0.05, 0.06, 0.08), str(tmp_path / "s.png"), title="3.3a")
    fig = plot.strip_figure(_h5(run), (0.0, 0.02, 0.04, 0.05, 0.06, 0.08), title="3.3a")
    try:
        fig.canvas.draw()
        boxes = [p.get_window_extent() for p in fig.panels]
        assert len(boxes) == 6
        assert len({round(b.x0) for b in boxes}) == 2 and len({round(b.y0) for b in boxes}) == 3
        with Image.open(png) as im:
            width = im.size[0]
        dpi = fig.dpi
        row = sum(b.width for b in boxes[:2]) * 110 / dpi
        assert 0.6 * width < row < width
        assert abs(boxes[0].width - boxes[1].width) < 1
        assert _outside(fig) == []
    finally:
        plot._pyplot().close(fig)


def test_a_window_shows_that_part_of_the_scene_with_its_labels_on_the_page(run):
    """``window`` (m) limits a frame and a strip to part of the scene (a structure in a long
    flume): the axes span the window in the scene's unit, and a window 4 times wider than high
    keeps its colour bars' labels and ticks on the page."""
    window = (0.01, 0.05, 0.0, 0.01)
    fig = plot.frame_figure(_h5(run), 0.06, window=window)
    try:
        ax = _main_axes(fig)
        assert ax.get_xlim() == pytest.approx((10.0, 50.0)) and ax.get_ylim() == pytest.approx((0.0, 10.0))
        assert _outside(fig) == []
    finally:
        plot._pyplot().close(fig)
    fig = plot.strip_figure(_h5(run), (0.0, 0.04, 0.06, 0.08), window=window)
    try:
        assert all(p.get_xlim() == pytest.approx((10.0, 50.0)) for p in fig.panels)
        assert _outside(fig) == []
    finally:
        plot._pyplot().close(fig)


def test_a_frame_has_colour_bars_a_legend_and_mm_axes_with_round_ticks(run):
    fig = plot.frame_figure(_h5(run), 0.06)
    try:
        ax = _main_axes(fig)
        bars = [a for a in fig.axes if hasattr(a, "_colorbar")]
        labels = " ".join(a.get_ylabel() for a in bars)
        assert len(bars) == 2 and "liquid fraction" in labels and "strain" in labels
        legend = [a.get_legend() for a in fig.axes if a.get_legend() is not None]
        texts = [t.get_text() for lg in legend for t in lg.get_texts()]
        assert any("free surface" in t for t in texts) and any("particle" in t for t in texts)
        assert ax.get_xlabel() == "x (mm)" and ax.get_ylabel() == "y (mm)"
        assert ax.get_xlim() == pytest.approx((0.0, 60.0)) and ax.get_ylim() == pytest.approx((0.0, 25.0))
        ticks = ax.get_xticks()
        assert np.allclose(np.diff(ticks), 10.0)
        assert _outside(fig) == []
    finally:
        plot._pyplot().close(fig)
    assert plot.length_unit(0.06, 0.025) == ("mm", 1e3) and plot.length_unit(0.5, 1.0) == ("m", 1.0)
    assert [plot.tick_step(s) for s in (60.0, 120.0, 1.0, 0.06)] == pytest.approx([10.0, 20.0, 0.2, 0.01])


def test_particles_are_disks_at_their_radius_coloured_by_their_strain(run):
    """One EllipseCollection of the bonded disks in data units (mm): centres and diameters
    are the records' x and 2 r times 1000, placed by the data transform (their size follows
    the axes, not fixed pixels), coloured by the records' per-particle strain, which is
    bounded by the run's peak pore-spring strain and not zero once the water pushes."""
    from matplotlib.collections import EllipseCollection
    import h5py
    with h5py.File(_h5(run), "r", driver=None) as f:
        key = sorted(f["steps"], key=lambda s: abs(f["steps"][s].attrs["time"] - 0.08))[0]
        p = {k: f["steps"][key]["particles"][k][...] for k in ("x", "r", "n_bonds", "strain")}
        assert f["steps"][key]["particles"]["strain"].attrs["units"] == "1"
    with open(os.path.join(run, f"{NAME}_results.json")) as fh:
        peak = json.load(fh)["peak_strain"]
    assert 0 < p["strain"].max() <= peak + 1e-12
    fig = plot.frame_figure(_h5(run), 0.08)
    try:
        ax = _main_axes(fig)
        colls = [c for c in ax.collections if isinstance(c, EllipseCollection)]
        bonded = p["n_bonds"] > 0
        assert bonded.all() and len(colls) == 1
        c = colls[0]
        assert c._units == "xy" and c.get_offset_transform() is ax.transData
        assert np.allclose(c.get_offsets(), 1e3 * p["x"])
        assert np.allclose(2 * c._widths, 2e3 * p["r"]) and np.allclose(2 * c._heights, 2e3 * p["r"])
        assert np.allclose(c.get_array(), p["strain"])
    finally:
        plot._pyplot().close(fig)


def test_the_free_surface_has_no_vertex_inside_a_mostly_solid_cell(run):
    """At 0.05-0.08 s the liquid = ½ contour of the raw field crosses cells with φ_s > ½
    (c reaches 1 in the wall's cells); the frame's surface line has no vertex in one."""
    from matplotlib.contour import ContourSet
    plt = plot._pyplot()
    crossed = 0
    for t in (0.05, 0.06, 0.07, 0.08):
        d = plot._read(_h5(run), t)
        phi_s, c = d["fields"]["phi_s"], d["fields"]["liquid"]

        def cells(v):   # the cell holding each vertex (mm -> index)
            i = np.clip(np.floor((v[:, 0] / 1e3 - d["x0"]) / d["dx"]).astype(int), 0, d["nx"] - 1)
            j = np.clip(np.floor((v[:, 1] / 1e3 - d["y0"]) / d["dy"]).astype(int), 0, d["ny"] - 1)
            return phi_s[j, i]

        fig = plot.frame_figure(_h5(run), t)
        try:
            line = _main_axes(fig).surface_line
            assert isinstance(line, ContourSet) and list(line.levels) == [0.5]
            v = np.concatenate(line.allsegs[0])
            assert len(v) > 10 and cells(v).max() <= 0.5, t
        finally:
            plt.close(fig)
        fig, ax = plt.subplots()      # the raw contour, for contrast
        xc = 1e3 * (d["x0"] + d["dx"] * (np.arange(d["nx"]) + 0.5))
        yc = 1e3 * (d["y0"] + d["dy"] * (np.arange(d["ny"]) + 0.5))
        raw = np.concatenate(ax.contour(xc, yc, c, levels=[0.5]).allsegs[0])
        crossed += int((cells(raw) > 0.5).sum())
        plt.close(fig)
    assert crossed > 0


def test_the_per_particle_strain_against_hand_values():
    """The records' ``strain`` (the kernel behind it): particle 0 has two intact pore springs,
    to 1 (L = 1.1, L0 = 1: 0.1) and to 2 (L = 0.7, L0 = 1: 0.3), and a contact and a broken
    spring that do not count; particle 1 one spring (0.1); particle 2 none of its own rows."""
    from cipedem.kernels.analysis import bond_strain_per_particle
    from cipedem.kernels.edem_forces import BOND
    x = np.array([[0.0, 0.0], [1.1, 0.0], [0.0, 0.7]])
    ptr = np.array([0, 4, 5, 5])
    partner = np.array([1, 2, 1, 2, 0])
    kind = np.array([BOND, BOND, 1 - BOND, BOND, BOND], dtype=np.int8)
    state = np.array([1, 1, 1, 0, 1], dtype=np.int8)
    L0 = np.array([1.0, 1.0, 1.0, 2.0, 1.0])
    out = np.full(3, -1.0)
    bond_strain_per_particle(3, x, ptr, partner, kind, state, L0, out)
    assert out == pytest.approx([0.3, 0.1, 0.0])


def test_a_metre_scene_less_wide_keeps_its_labels_on_the_page(tmp_path):
    """The io fixture's 1.2 × 0.8 m grid with 61 disks (no free surface, bond counts but no
    strain in its records): axes in m, the disks coloured by their bond count, nothing
    drawn off the page in a frame or a strip (a 40 × 30 mm frame lost its y labels once)."""
    from cipedem.testing import run_mpi
    path = str(tmp_path / "particles.h5")
    run_mpi(1, "tests.io.scenes:particle_run", path=path)
    fig = plot.frame_figure(path, 0.1)
    try:
        ax = _main_axes(fig)
        assert ax.get_xlabel() == "x (m)" and _outside(fig) == []
        bars = [a for a in fig.axes if hasattr(a, "_colorbar")]
        assert [a.get_ylabel() for a in bars] == ["intact pore springs of the particle"]
    finally:
        plot._pyplot().close(fig)
    fig = plot.strip_figure(path, plot.record_times(path))
    try:
        assert len(fig.panels) == 3 and _outside(fig) == []
    finally:
        plot._pyplot().close(fig)


def test_velocity_arrows_are_the_liquid_s(run):
    """``--vectors``: every arrow starts in a cell more than half liquid (the air's fast,
    meaningless velocities used to set the arrows' scale), and a key gives a round speed."""
    from matplotlib.quiver import Quiver, QuiverKey
    fig = plot.frame_figure(_h5(run), 0.06, vectors=True)
    try:
        ax = _main_axes(fig)
        (q,) = [c for c in ax.collections if isinstance(c, Quiver)]
        d = plot._read(_h5(run), 0.06)
        phi_l = (1 - d["fields"]["phi_s"]) * d["fields"]["liquid"]
        xy = q.get_offsets() / 1e3
        i = np.floor((xy[:, 0] - d["x0"]) / d["dx"]).astype(int)
        j = np.floor((xy[:, 1] - d["y0"]) / d["dy"]).astype(int)
        assert len(xy) > 5 and (phi_l[j, i] > 0.5).all()
        assert any(isinstance(a, QuiverKey) for a in ax.artists + ax.texts + ax.get_children())
    finally:
        plot._pyplot().close(fig)
