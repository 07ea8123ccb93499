"""The XDMF index of a real run file, read by two clients that share no code with the writer:

- an XDMF reader written here from the XDMF 3 model (XML + h5py): every grid's time,
  topology, geometry and attributes resolved to their HDF5 datasets and compared value by
  value with the snapshots, each snapshot listed once;
- ParaView's own readers (Xdmf3, the default, and the legacy "XDMF Reader") through
  pvpython, when ParaView is installed (`./run test` installs python3-paraview on Debian):
  every array and every cell at every time, values equal to the HDF5 data.

The run is configs/tiny.toml for a few steps on 2 ranks into a file named `r&d run.h5`, so
the file name needs XML escaping, continued by a restart on 1 rank (each step still once).
"""

import os
import shutil
import subprocess
import xml.etree.ElementTree as ET
from pathlib import Path

import h5py
import numpy as np
import pytest

from postprocess import launcher

REPO = Path(__file__).resolve().parents[2]
BINARY = Path(os.environ.get("BLASTSPH_BIN") or REPO / "target" / "release" / "blastsph")
END_TIME = "0.002 ms"
RESTART_END = "0.0035 ms"  # the restart appends an output time and an end between outputs
INTERVAL = "0.001 ms"

pytestmark = pytest.mark.skipif(
    not BINARY.exists(),
    reason=f"blastsph binary {BINARY} not found: build it (cargo build --release) or set BLASTSPH_BIN")

NUMBER_TYPES = {("Float", "8"): np.float64, ("Float", "4"): np.float32,
                ("Int", "8"): np.int64, ("Int", "4"): np.int32,
                ("UInt", "8"): np.uint64, ("UInt", "4"): np.uint32}


@pytest.fixture(scope="module")
def run_file(tmp_path_factory):
    folder = tmp_path_factory.mktemp("xdmf")
    config = folder / "tiny.toml"
    text = (REPO / "configs" / "tiny.toml").read_text()
    text = text.replace('"materials.toml"', repr(str(REPO / "configs" / "materials.toml")))
    text = text.replace('output_interval = "0.01 ms"', f'output_interval = "{INTERVAL}"')
    config.write_text(text)
    out = folder / "r&d run.h5"
    env = launcher.env()
    mpirun = launcher.mpirun(2) if launcher.command() else []
    subprocess.run(mpirun + [str(BINARY), "run", str(config), "-o", str(out),
                               "--end-time", END_TIME, "--quiet"],
                   check=True, env=env, timeout=300)
    # Continued on another rank count: the XDMF is rewritten with the appended snapshots.
    subprocess.run([str(BINARY), "run", str(config), "--restart", str(out),
                    "--end-time", RESTART_END, "--quiet"],
                   check=True, env=env, timeout=300)
    return out


def snapshots(h5):
    """(time, group) of the complete snapshots, in index order."""
    group = h5["snapshots"]
    names = sorted(n for n in group if "writing" not in group[n].attrs)
    return [(float(group[n].attrs["time"]), group[n]) for n in names]


def resolve(item, folder):
    """The array a DataItem stands for: HDF references opened with h5py, XML inline values,
    HyperSlab items cut from their source (start, stride, count per dimension)."""
    kind = item.get("ItemType", "Uniform")
    dims = tuple(int(d) for d in item.get("Dimensions").split())
    if kind == "HyperSlab":
        slab, source = list(item)
        start, stride, count = resolve(slab, folder).reshape(3, -1)
        values = resolve(source, folder)
        index = tuple(slice(a, a + b * c, b) for a, b, c in zip(start, stride, count))
        return values[index].reshape(dims)
    assert kind == "Uniform", kind
    fmt = item.get("Format", "XML")
    dtype = NUMBER_TYPES[(item.get("NumberType", "Float"), item.get("Precision", "4"))]
    if fmt == "XML":
        return np.array(item.text.split(), dtype=dtype).reshape(dims)
    assert fmt == "HDF", fmt
    file_name, dataset = item.text.strip().rsplit(":/", 1)
    with h5py.File(folder / file_name, "r") as h5:
        values = h5["/" + dataset][...]
    assert values.shape == dims, (item.text, values.shape, dims)
    assert values.dtype == dtype, (item.text, values.dtype, dtype)
    return values


def test_independent_reader_sees_every_snapshot_column_and_vertex(run_file):
    root = ET.parse(run_file.with_suffix(".xdmf")).getroot()
    assert root.tag == "Xdmf"
    (collection,) = root.find("Domain").findall("Grid")
    assert collection.get("CollectionType") == "Temporal"
    grids = collection.findall("Grid")
    with h5py.File(run_file, "r") as h5:
        snaps = snapshots(h5)
        assert len(snaps) >= 5, "0, 1 and 2 intervals, then the restart's 3 and its end"
        assert snaps[-1][0] == pytest.approx(3.5e-6, rel=1e-9)
        assert len(grids) == len(snaps), "each snapshot listed once"
        times = [float(g.find("Time").get("Value")) for g in grids]
        assert times == [t for t, _ in snaps]
        assert all(b > a for a, b in zip(times, times[1:])), times
        steps = [int(g.attrs["step"]) for _, g in snaps]
        assert len(set(steps)) == len(steps), f"two snapshots of one step: {steps}"
        for grid, (_, group) in zip(grids, snaps):
            n = int(group.attrs["particles"])
            topology = grid.find("Topology")
            assert topology.get("TopologyType") == "Polyvertex"
            assert int(topology.get("NumberOfElements")) == n
            np.testing.assert_array_equal(resolve(topology.find("DataItem"), run_file.parent),
                                          np.arange(n))
            geometry = grid.find("Geometry")
            assert geometry.get("GeometryType") == "XY"
            np.testing.assert_array_equal(resolve(geometry.find("DataItem"), run_file.parent),
                                          group["x"][...])
            shown = {}
            for attribute in grid.findall("Attribute"):
                assert attribute.get("Center") == "Node"
                values = resolve(attribute.find("DataItem"), run_file.parent)
                width = 1 if values.ndim == 1 else values.shape[1]
                assert attribute.get("AttributeType") == ("Scalar" if width == 1 else "Matrix")
                shown[attribute.get("Name")] = values
            assert set(shown) == set(group) - {"x"}, "every column but the geometry"
            for name, values in shown.items():
                np.testing.assert_array_equal(values, group[name][...], err_msg=name)


PVPYTHON = shutil.which("pvpython")


@pytest.mark.skipif(PVPYTHON is None, reason="ParaView (pvpython) not installed")
@pytest.mark.parametrize("reader", ["xdmf3", "legacy"])
def test_paraview_shows_every_array_at_every_time(run_file, reader, tmp_path):
    dump = tmp_path / f"{reader}.npz"
    env = dict(os.environ, PYTHONPATH="")
    subprocess.run([PVPYTHON, str(Path(__file__).with_name("paraview_dump.py")), reader,
                    str(run_file.with_suffix(".xdmf")), str(dump)],
                   check=True, env=env, timeout=300, capture_output=True)
    shown = np.load(dump)
    with h5py.File(run_file, "r") as h5:
        snaps = snapshots(h5)
        np.testing.assert_allclose(shown["times"], [t for t, _ in snaps], rtol=1e-12)
        for k, (_, group) in enumerate(snaps):
            n = int(group.attrs["particles"])
            assert int(shown[f"{k}/cells"]) == n, f"{reader} t[{k}]: cells"
            points = shown[f"{k}/points"]
            np.testing.assert_array_equal(points[:, :2], group["x"][...])
            np.testing.assert_array_equal(points[:, 2], 0.0)
            arrays = {key.split("/", 1)[1] for key in shown.files if key.startswith(f"{k}/")}
            expected = set(group) - {"x"}
            assert arrays - {"points", "cells"} == expected, f"{reader} t[{k}]: arrays"
            for name in expected:
                values = shown[f"{k}/{name}"]
                np.testing.assert_array_equal(values.reshape(group[name].shape),
                                              group[name][...], err_msg=f"{reader} {name}")
