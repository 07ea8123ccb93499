"""The layout file reader, the format checks both HDF5 readers share, and ``python -m
postprocess.h5io FILE.h5...`` (a summary of layout and run files; the run file reader is
`runfile.RunFile`). Reference: docs/io.md.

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
"""

from __future__ import annotations

import json
import tomllib
from dataclasses import dataclass, field
from pathlib import Path

import h5py
import numpy as np

from .units import si

LAYOUT_FORMAT = "blastsph-layout"


def text(value) -> str:
    """An HDF5 string attribute as text."""
    return value.decode() if isinstance(value, bytes) else str(value)


def names(value) -> list[str]:
    """An HDF5 attribute holding one name or several, as a list of texts."""
    return [text(v) for v in np.atleast_1d(value)]


def check_format(f: h5py.File, expected: str, path) -> None:
    found = text(f.attrs.get("format", ""))
    if found != expected:
        raise ValueError(f"{path}: format = {found!r}, expected {expected!r}")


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
            (
                np.array([si(c, f"holes[{k}].centre", "length") for c in h["centre"]]),
                si(h["diameter"], f"holes[{k}].diameter", "length"),
            )
            for k, h in enumerate(self.config.get("holes", []))
        ]


def read_layout(path) -> Layout:
    """Read a layout file written by ``blastsph generate -o``."""
    path = Path(path)
    with h5py.File(path, "r") as f:
        check_format(f, LAYOUT_FORMAT, path)
        a = f.attrs
        metrics_text = text(a.get("metrics", ""))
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
            materials=names(a["materials"]),
            regions=names(a["regions"]),
            method=text(a["method"]),
            config_text=text(a["config"]),
            metrics=json.loads(metrics_text) if metrics_text.strip() else {},
            units=json.loads(text(a["units"])),
            version=text(a["version"]),
            strip_edges=np.asarray(a.get("strip_edges", np.zeros(0)), dtype=float),
        )


def describe(path) -> str:
    """A short text summary of a layout or run file."""
    path = Path(path)
    with h5py.File(path, "r") as f:
        kind = text(f.attrs.get("format", ""))
    if kind == LAYOUT_FORMAT:
        layout = read_layout(path)
        counts = np.bincount(layout.material, minlength=len(layout.materials))
        per = ", ".join(f"{m} {c}" for m, c in zip(layout.materials, counts))
        return f"{path}: layout ({layout.method}, blastsph {layout.version}), {len(layout)} particles: {per}"
    from .runfile import RunFile

    with RunFile(path) as run:
        lines = [f"{path}: run file, {run.snapshot_count()} snapshots"]
        for i, t in zip(run.indices, run.times):
            lines.append(f"  snapshot {i:06d}: t = {t:.6e} s")
        for name in run.series_names():
            series = run.series(name)
            rows = len(next(iter(series.values()))) if series else 0
            lines.append(f"  series {name}: {rows} rows x [{', '.join(series)}]")
        return "\n".join(lines)


if __name__ == "__main__":
    import sys

    for arg in sys.argv[1:]:
        print(describe(arg))
