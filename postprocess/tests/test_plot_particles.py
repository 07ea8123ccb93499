"""Tests of the layout readers, the grid nearest-neighbour search and the particle plot.

A layout comes from the blastsph binary (env BLASTSPH_BIN, default target/release/blastsph)
when it is built; the other tests write a small layout with h5py following docs/io.md.
"""

import json
import os
import subprocess
from pathlib import Path

import h5py
import numpy as np
import pytest

from postprocess import h5io, plot_particles
from postprocess.tests.figure_data import capture_savefig

ROOT = Path(__file__).resolve().parents[2]
BIN = Path(os.environ.get("BLASTSPH_BIN", ROOT / "target/release/blastsph"))

CONFIG = """[scene]
name = "synthetic"

[[holes]]
centre = ["0 mm", "0 mm"]
diameter = "20 mm"
charge = "plain"
"""


def write_synthetic_layout(path: Path, dx: float = 1e-3) -> int:
    """A square lattice of spacing dx on [-30 mm, 30 mm]^2, 'emulsion' inside the 20 mm hole."""
    g = (np.arange(60) - 29.5) * dx
    x = np.stack(np.meshgrid(g, g, indexing="ij"), axis=-1).reshape(-1, 2)
    n = len(x)
    material = (np.hypot(x[:, 0], x[:, 1]) < 10e-3).astype(np.uint16)
    with h5py.File(path, "w") as f:
        f["id"] = np.arange(n, dtype=np.uint64)
        f["x"] = x
        f["region"] = material
        f["material"] = material
        f["volume"] = np.full(n, dx * dx)
        f["mass"] = np.where(material == 0, 2700.0, 1200.0) * dx * dx
        f["spacing"] = np.full(n, dx)
        f["owner"] = (x[:, 0] > 0).astype(np.int32)
        a = f.attrs
        a["format"] = "blastsph-layout"
        a["version"] = "test"
        a["method"] = "lattice"
        a["config"] = CONFIG
        a["metrics"] = json.dumps({"particles": n})
        a["units"] = json.dumps({"x": "m", "mass": "kg/m"})
        a["materials"] = ["granite", "emulsion"]
        a["regions"] = ["rock", "explosive"]
        a["strip_edges"] = np.array([-np.inf, 0.0, np.inf])
    return n


def check_layout_figure(fig, paths, hole=0, size=1.6):
    """The saved figure draws each layout's particles in its window (positions in mm, colour
    by material) and its nearest-neighbour ratios' CV (the legend), column by column."""
    from matplotlib.collections import EllipseCollection
    from matplotlib.colors import to_rgba

    assert len(fig.axes) == 2 * len(paths)
    for col, path in enumerate(paths):
        layout = h5io.read_layout(path)
        ax, hist = fig.axes[col], fig.axes[len(paths) + col]
        lo, hi, _ = plot_particles.zoom_window(layout, hole, size)
        dx = float(np.median(layout.spacing))
        inside = np.all((layout.x >= lo - dx) & (layout.x <= hi + dx), axis=1)
        (dots,) = [c for c in ax.collections if isinstance(c, EllipseCollection)]
        assert np.allclose(dots.get_offsets(), layout.x[inside] * 1e3)
        colours = [to_rgba(plot_particles.material_colour(m, i)) for i, m in enumerate(layout.materials)]
        want = np.array([colours[m] for m in layout.material[inside]])
        assert np.allclose(dots.get_facecolors(), want)
        assert ax.get_xlim() == pytest.approx((lo[0] * 1e3, hi[0] * 1e3))
        ratio = plot_particles.nearest_neighbour_distances(
            layout.x, cell=1.5 * float(layout.spacing.max())) / layout.spacing
        label = hist.get_legend().get_texts()[0].get_text()
        assert label == f"all: CV {100 * plot_particles.cv(ratio):.2f} %", label


def test_nearest_neighbours_of_lattices_are_the_spacing():
    dx = 2e-3
    g = np.arange(40) * dx
    square = np.stack(np.meshgrid(g, g), axis=-1).reshape(-1, 2)
    d = plot_particles.nearest_neighbour_distances(square)
    np.testing.assert_allclose(d, dx, rtol=1e-12)
    # Hexagonal lattice: rows dx*sqrt(3)/2 apart, every other row shifted by dx/2.
    rows = [np.c_[g + (j % 2) * dx / 2, np.full(len(g), j * dx * np.sqrt(3) / 2)] for j in range(30)]
    hexagonal = np.vstack(rows)
    np.testing.assert_allclose(plot_particles.nearest_neighbour_distances(hexagonal), dx, rtol=1e-12)


def test_nearest_neighbours_match_brute_force_on_random_points():
    rng = np.random.default_rng(7)
    x = rng.random((700, 2))
    brute = np.sqrt(((x[:, None, :] - x[None, :, :]) ** 2).sum(-1) + np.diag(np.full(len(x), np.inf))).min(1)
    # A cell larger than every NN distance finds them all exactly.
    grid = plot_particles.nearest_neighbour_distances(x, cell=brute.max() * 1.01)
    np.testing.assert_allclose(grid, brute, rtol=0, atol=0)
    # An isolated point has no neighbour within the cell.
    far = np.vstack([x * 0.01, [[10.0, 10.0]]])
    assert np.isnan(plot_particles.nearest_neighbour_distances(far, cell=0.05)[-1])


def test_reader_returns_documented_shapes(tmp_path):
    path = tmp_path / "synthetic.h5"
    n = write_synthetic_layout(path)
    layout = h5io.read_layout(path)
    assert len(layout) == n
    assert layout.x.shape == (n, 2)
    for name in ("id", "region", "material", "volume", "mass", "spacing", "owner"):
        assert getattr(layout, name).shape == (n,), name
    assert layout.materials == ["granite", "emulsion"]
    assert layout.units["mass"] == "kg/m"
    (centre, diameter), = layout.holes()
    assert diameter == pytest.approx(0.02)
    np.testing.assert_array_equal(centre, [0.0, 0.0])


def test_plot_of_two_layouts_draws_their_particles(tmp_path, monkeypatch):
    a, b = tmp_path / "a.h5", tmp_path / "b.h5"
    write_synthetic_layout(a)
    write_synthetic_layout(b, dx=1.5e-3)
    out = tmp_path / "two.png"
    saved = capture_savefig(monkeypatch)
    assert plot_particles.main([str(a), str(b), "-o", str(out), "--zoom-hole", "0"]) == 0
    ((fig, png),) = saved
    assert Path(png) == out and out.exists()
    check_layout_figure(fig, [a, b])
    with pytest.raises(SystemExit):
        plot_particles.main([str(a), "-o", str(tmp_path / "three.png"), "--zoom-hole", "3"])
    # An existing -o file is kept unless --force.
    with pytest.raises(SystemExit):
        plot_particles.main([str(a), "-o", str(out)])
    assert plot_particles.main([str(a), "-o", str(out), "--force"]) == 0


@pytest.mark.skipif(not BIN.exists(), reason=f"{BIN} not built")
def test_plot_of_a_generated_layout(tmp_path, monkeypatch):
    path = tmp_path / "tiny.h5"
    done = subprocess.run(
        [str(BIN), "generate", str(ROOT / "configs/tiny.toml"), "--method", "lattice", "-o", str(path), "--quiet"],
        env={**os.environ, "OMPI_ALLOW_RUN_AS_ROOT": "1", "OMPI_ALLOW_RUN_AS_ROOT_CONFIRM": "1"},
        capture_output=True,
        text=True,
        timeout=120,
    )
    if done.returncode != 0 and "does not have yet" in done.stderr:
        pytest.xfail(f"this build cannot write layouts yet: {done.stderr.strip()}")
    assert done.returncode == 0, done.stderr
    layout = h5io.read_layout(path)
    assert layout.x.shape == (len(layout), 2)
    assert layout.method == "lattice"
    assert len(layout.holes()) == 1
    # Volumes add up to the block's area (the generator's own guarantee, 0.5 %).
    assert layout.volume.sum() == pytest.approx(0.12 * 0.12, rel=5e-3)
    out = tmp_path / "tiny.png"
    saved = capture_savefig(monkeypatch)
    plot_particles.main([str(path), "-o", str(out)])
    ((fig, _),) = saved
    check_layout_figure(fig, [path])
