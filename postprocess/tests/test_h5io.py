"""The run-file reader against a small run file written with h5py following docs/io.md."""

import h5py
import numpy as np
import pytest

from postprocess import h5io
from postprocess.runfile import RunFile


CONFIG = '[particles]\nspacing = "1 mm"\n[[holes]]\ncentre = ["0 mm", "0.5 cm"]\ndiameter = "48 mm"\n'


def write_run(path, n=5):
    with h5py.File(path, "w") as f:
        f.attrs["format"] = "blastsph-run"
        f.attrs["version"] = "test"
        f.attrs["config"] = CONFIG
        for k, t in enumerate([0.0, 2e-6]):
            g = f.create_group(f"snapshots/{k:06d}")
            g.attrs["time"], g.attrs["step"], g.attrs["particles"] = t, np.uint64(7 * k), np.uint64(n)
            g["id"] = np.arange(n, dtype=np.uint64)[::-1]
            g["x"] = np.c_[np.arange(n) * 1e-3, np.zeros(n)] + t
            g["s"] = np.full((n, 4), k, dtype=float)
            for name, unit in (("x", "m"), ("s", "Pa"), ("id", "")):
                g[name].attrs["unit"] = unit
        totals = f.create_dataset("series/totals", data=np.array([[0.0, 1.0], [1e-6, 1.0], [2e-6, 0.99]]))
        totals.attrs["columns"] = ["time", "mass"]
        gauge = f.create_dataset("series/gauges/shaped", data=np.zeros((3, 3)))
        gauge.attrs["columns"] = ["time", "sxx", "vx"]
        # A snapshot interrupted by a crash keeps its `writing` mark and is not listed.
        f.create_group("snapshots/000002").attrs["writing"] = np.uint8(1)


def test_run_file_reader(tmp_path):
    path = tmp_path / "run.h5"
    write_run(path)
    with RunFile(path) as run:
        assert run.indices == [0, 1] and run.snapshot_count() == 2
        np.testing.assert_array_equal(run.times, [0.0, 2e-6])
        last = run.snapshot(-1)
        assert (last.index, last.step, last.time) == (1, 7, 2e-6)
        assert last["s"].shape == (5, 4) and np.all(last["s"] == 1.0)
        assert last.units["s"] == "Pa"
        assert run.snapshot(0)["x"][4, 0] == pytest.approx(4e-3)
        assert run.series_names() == ["gauges/shaped", "totals"]
        totals = run.series("totals")
        assert list(totals) == ["time", "mass"] and totals["mass"].shape == (3,)
        assert run.attrs["config"] == CONFIG
        assert run.scene.holes[0].centre == pytest.approx((0.0, 0.005))
    text = h5io.describe(path)
    assert "2 snapshots" in text and "series totals: 3 rows x [time, mass]" in text


def test_wrong_format_is_refused(tmp_path):
    path = tmp_path / "run.h5"
    write_run(path)
    with pytest.raises(ValueError, match="blastsph-layout"):
        h5io.read_layout(path)


def test_a_run_file_without_its_config_is_refused(tmp_path):
    path = tmp_path / "run.h5"
    write_run(path)
    with h5py.File(path, "a") as f:
        del f.attrs["config"]
    with pytest.raises(ValueError, match="no 'config' attribute"):
        RunFile(path)
