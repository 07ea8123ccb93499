"""Readers for blastsph's HDF5 files (layout reference: docs/io.md).

Layout file (``blastsph generate -o FILE.h5``), root group:

======== ========= ======= ============================================
dataset  shape     type    meaning (SI)
======== ========= ======= ============================================
id       N         u64     global particle id (rank-count independent)
x        N x 2     f64     position, m
region   N         u16     region index into attribute ``regions``
material N         u16     material index into attribute ``materials``
volume   N         f64     m^2 (2-D: per metre of thickness)
mass     N         f64     kg/m (per metre of thickness)
spacing  N         f64     local particle spacing, m
owner    N         i32     rank that generated the particle
======== ========= ======= ============================================

Root attributes: ``format`` = "blastsph-layout", ``version``, ``method``, ``config`` (TOML
text), ``metrics`` (JSON), ``units`` (JSON), ``materials``, ``regions``, ``strip_edges``,
``particles``, ``ranks``.

Run file (``blastsph run -o RUN.h5``): root attributes ``format`` = "blastsph-run",
``version`` and the solver's (e.g. ``config``); ``snapshots/NNNNNN`` groups (attributes
``time``, ``step``, ``particles``) with one dataset per particle column (attribute ``unit``);
``series/NAME`` 2-D datasets (rows x columns, attribute ``columns``). A snapshot group that
still has the attribute ``writing`` was interrupted and is skipped.
"""

from __future__ import annotations

import json
import tomllib
from dataclasses import dataclass, field
from pathlib import Path

import h5py
import numpy as np

LAYOUT_FORMAT = "blastsph-layout"
RUN_FORMAT = "blastsph-run"

_LENGTH_UNITS = {"m": 1.0, "cm": 1e-2, "mm": 1e-3, "um": 1e-6, "µm": 1e-6}


def _text(value) -> str:
    return value.decode() if isinstance(value, bytes) else str(value)


def _names(value) -> list[str]:
    return [_text(v) for v in np.atleast_1d(value)]


def _check_format(f: h5py.File, expected: str, path) -> None:
    found = _text(f.attrs.get("format", ""))
    if found != expected:
        raise ValueError(f"{path}: format = {found!r}, expected {expected!r}")


def length(quantity: str) -> float:
    """A length such as "48 mm" in metres (the units the scene configs use for lengths)."""
    number, _, unit = quantity.strip().partition(" ")
    unit = unit.strip() or "m"
    if unit not in _LENGTH_UNITS:
        raise ValueError(f"unknown length unit in {quantity!r}")
    return float(number) * _LENGTH_UNITS[unit]


@dataclass
class Layout:
    """A whole layout file in memory."""

    path: Path
    id: np.ndarray
    x: np.ndarray
    region: np.ndarray
    material: np.ndarray
    volume: np.ndarray
    mass: np.ndarray
    spacing: np.ndarray
    owner: np.ndarray
    materials: list[str]
    regions: list[str]
    method: str
    config_text: str
    metrics: dict
    units: dict
    version: str
    strip_edges: np.ndarray = field(default_factory=lambda: np.zeros(0))

    def __len__(self) -> int:
        return len(self.id)

    @property
    def config(self) -> dict:
        """The scene config (parsed TOML)."""
        return tomllib.loads(self.config_text) if self.config_text else {}

    def holes(self) -> list[tuple[np.ndarray, float]]:
        """(centre in m, diameter in m) of every hole in the config."""
        return [
            (np.array([length(c) for c in h["centre"]]), length(h["diameter"]))
            for h in self.config.get("holes", [])
        ]


def read_layout(path) -> Layout:
    """Read a layout file written by ``blastsph generate -o``."""
    path = Path(path)
    with h5py.File(path, "r") as f:
        _check_format(f, LAYOUT_FORMAT, path)
        a = f.attrs
        metrics_text = _text(a.get("metrics", ""))
        return Layout(
            path=path,
            id=f["id"][...],
            x=f["x"][...].reshape(-1, 2),
            region=f["region"][...],
            material=f["material"][...],
            volume=f["volume"][...],
            mass=f["mass"][...],
            spacing=f["spacing"][...],
            owner=f["owner"][...],
            materials=_names(a["materials"]),
            regions=_names(a["regions"]),
            method=_text(a["method"]),
            config_text=_text(a["config"]),
            metrics=json.loads(metrics_text) if metrics_text.strip() else {},
            units=json.loads(_text(a["units"])),
            version=_text(a["version"]),
            strip_edges=np.asarray(a.get("strip_edges", np.zeros(0)), dtype=float),
        )


@dataclass
class Snapshot:
    index: int
    time: float
    step: int
    columns: dict[str, np.ndarray]
    units: dict[str, str]

    def __getitem__(self, name: str) -> np.ndarray:
        return self.columns[name]


class RunFile:
    """A run file written by ``blastsph run``; open it with ``with RunFile(path) as run:``."""

    def __init__(self, path):
        self.path = Path(path)
        self._f = h5py.File(self.path, "r")
        _check_format(self._f, RUN_FORMAT, self.path)

    def __enter__(self):
        return self

    def __exit__(self, *exc):
        self.close()

    def close(self) -> None:
        self._f.close()

    @property
    def attrs(self) -> dict[str, str]:
        return {k: _text(v) for k, v in self._f.attrs.items()}

    def snapshot_indices(self) -> list[int]:
        """Indices of the complete snapshots (a group still marked ``writing`` is skipped)."""
        if "snapshots" not in self._f:
            return []
        group = self._f["snapshots"]
        return sorted(int(k) for k in group.keys() if k.isdigit() and "writing" not in group[k].attrs)

    def times(self) -> np.ndarray:
        return np.array([self._f[f"snapshots/{i:06d}"].attrs["time"] for i in self.snapshot_indices()])

    def snapshot(self, index: int | None = None) -> Snapshot:
        """Snapshot ``index`` (None = the last)."""
        indices = self.snapshot_indices()
        if not indices:
            raise ValueError(f"{self.path}: no snapshots")
        index = indices[-1] if index is None else index
        g = self._f[f"snapshots/{index:06d}"]
        columns = {name: ds[...] for name, ds in g.items()}
        units = {name: _text(ds.attrs.get("unit", "")) for name, ds in g.items()}
        return Snapshot(index, float(g.attrs["time"]), int(g.attrs["step"]), columns, units)

    def series_names(self) -> list[str]:
        names: list[str] = []
        if "series" in self._f:
            self._f["series"].visititems(
                lambda name, obj: names.append(name) if isinstance(obj, h5py.Dataset) else None
            )
        return sorted(names)

    def series(self, name: str) -> tuple[list[str], np.ndarray]:
        """(column names, rows x columns array) of the time series ``name``."""
        ds = self._f[f"series/{name}"]
        return _names(ds.attrs["columns"]), ds[...]


def describe(path) -> str:
    """A short text summary of a layout or run file."""
    path = Path(path)
    with h5py.File(path, "r") as f:
        kind = _text(f.attrs.get("format", ""))
    if kind == LAYOUT_FORMAT:
        layout = read_layout(path)
        counts = np.bincount(layout.material, minlength=len(layout.materials))
        per = ", ".join(f"{m} {c}" for m, c in zip(layout.materials, counts))
        return f"{path}: layout ({layout.method}, blastsph {layout.version}), {len(layout)} particles: {per}"
    with RunFile(path) as run:
        lines = [f"{path}: run file, {len(run.snapshot_indices())} snapshots"]
        for i, t in zip(run.snapshot_indices(), run.times()):
            lines.append(f"  snapshot {i:06d}: t = {t:.6e} s")
        for name in run.series_names():
            columns, rows = run.series(name)
            lines.append(f"  series {name}: {len(rows)} rows x [{', '.join(columns)}]")
        return "\n".join(lines)


if __name__ == "__main__":
    import sys

    for arg in sys.argv[1:]:
        print(describe(arg))
