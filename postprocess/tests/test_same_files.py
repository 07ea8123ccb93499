"""`python -m postprocess.same_files`: the bit-for-bit file comparison `./run test-mpich` uses."""

import h5py
import numpy as np

from postprocess import same_files


def write(path, x=None, extra=False, attr="a"):
    with h5py.File(path, "w") as f:
        f.attrs["format"] = "blastsph-run"
        f.attrs["label"] = attr
        g = f.create_group("snapshots/000000")
        g["x"] = np.array([[0.0, np.nan], [1.5, -0.0]]) if x is None else x
        g["id"] = np.arange(2, dtype=np.uint64)
        g["x"].attrs["unit"] = "m"
        f["series/totals"] = np.ones((3, 2))
        if extra:
            f["series/more"] = np.zeros(1)


def test_equal_files_with_nan_and_negative_zero(tmp_path):
    write(tmp_path / "a.h5")
    write(tmp_path / "b.h5")
    out, datasets, values = same_files.differences(tmp_path / "a.h5", tmp_path / "b.h5")
    assert out == [] and datasets == 3 and values == 4 + 2 + 6
    assert same_files.main([str(tmp_path / "a.h5"), str(tmp_path / "b.h5")]) == 0


def test_one_bit_a_missing_dataset_and_an_attribute_differ(tmp_path, capsys):
    write(tmp_path / "a.h5")
    x = np.array([[0.0, np.nan], [1.5, -0.0]])
    x.view(np.uint64)[1, 0] ^= 1  # the last bit of 1.5
    write(tmp_path / "b.h5", x=x, extra=True, attr="b")
    out, _, _ = same_files.differences(tmp_path / "a.h5", tmp_path / "b.h5")
    assert any(line.startswith("/snapshots/000000/x: values differ in 1 of 2 rows, first row 1") for line in out), out
    assert any(line.startswith("/series/more: only in") for line in out), out
    assert any(line.startswith("/ @label:") for line in out), out
    assert len(out) == 3
    assert same_files.main([str(tmp_path / "a.h5"), str(tmp_path / "b.h5")]) == 1
    assert "3 differences" in capsys.readouterr().out
    # -0.0 against +0.0 is a difference too (the bits differ)
    write(tmp_path / "c.h5", x=np.array([[0.0, np.nan], [1.5, 0.0]]))
    out, _, _ = same_files.differences(tmp_path / "a.h5", tmp_path / "c.h5")
    assert len(out) == 1 and "values differ" in out[0]


def test_ignored_attribute(tmp_path):
    write(tmp_path / "a.h5", attr="x")
    write(tmp_path / "b.h5", attr="y")
    assert same_files.differences(tmp_path / "a.h5", tmp_path / "b.h5", {"label"})[0] == []


def test_a_missing_file(tmp_path, capsys):
    write(tmp_path / "a.h5")
    assert same_files.main([str(tmp_path / "a.h5"), str(tmp_path / "none.h5")]) == 2
    assert "none.h5 does not exist" in capsys.readouterr().err
