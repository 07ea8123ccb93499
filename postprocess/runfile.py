"""The run file reader (``blastsph run -o RUN.h5``; layout: docs/io.md): attributes, the scene
from the stored config, material names, snapshots in time order and time series, gauge
histories. Names of attributes, columns and series come from `schema`."""

from dataclasses import dataclass, field

import h5py
import numpy as np

from . import schema as S
from .h5io import check_format, names, text
from .scene import parse_scene


def title(run, what):
    """A figure title naming the scene, the layout method and the run file: "tiny, adaptive
    layout (tiny.h5): WHAT"."""
    from pathlib import Path

    return f"{run.scene.name}, {run.method} layout ({Path(run.path).name}): {what}"


@dataclass
class Snapshot:
    """One snapshot: time, step and its columns (numpy arrays by name); `index` is its group
    number in the file, `units` the columns' units."""

    time: float
    step: int
    columns: dict
    index: int = -1
    units: dict = field(default_factory=dict)

    def __getitem__(self, name):
        return self.columns[name]

    def __len__(self):
        return len(self.columns[S.POSITION])

    def history(self, name):
        """A material history column, zeros if the run has none of that name."""
        if name in self.columns:
            return np.asarray(self.columns[name], dtype=float)
        return np.zeros(len(self))


class RunFile:
    """A run file opened for reading (use as a context manager)."""

    def __init__(self, path):
        self.path = str(path)
        self._f = h5py.File(path, "r")
        try:
            check_format(self._f, S.RUN_FORMAT, self.path)
            self.attrs = {k: text(v) for k, v in self._f.attrs.items()}
            if S.ATTR_CONFIG not in self.attrs:
                raise ValueError(f"{self.path}: no '{S.ATTR_CONFIG}' attribute")
        except ValueError:
            self._f.close()
            raise
        self.config_text = self.attrs[S.ATTR_CONFIG]
        self.scene = parse_scene(self.config_text)
        # Run files without the attribute: the config's method (the solver's default).
        self.method = self.attrs.get(S.ATTR_METHOD) or self.scene.method
        self.materials = self.attrs.get(S.ATTR_MATERIALS, "").splitlines()
        self.gauge_ids = {}
        for line in self.attrs.get(S.ATTR_GAUGES, "").splitlines():
            name, _, gid = line.rpartition(" ")
            if name:
                self.gauge_ids[name] = int(gid)
        # Complete snapshots only: a group still marked `writing` was interrupted.
        group = self._f.get(S.SNAPSHOTS, {})
        indices = sorted(int(k) for k in group.keys() if k.isdigit() and "writing" not in group[k].attrs)
        times = np.array([group[f"{i:06d}"].attrs[S.SNAP_TIME] for i in indices], dtype=float)
        order = np.argsort(times, kind="stable")
        # The snapshots' group numbers in time order.
        self.indices = [indices[k] for k in order]
        self.times = times[order]

    def __enter__(self):
        return self

    def __exit__(self, *exc):
        self.close()

    def close(self):
        self._f.close()

    def snapshot_count(self):
        return len(self.indices)

    def snapshot(self, position):
        """Snapshot number `position` in time order (negative counts from the end)."""
        if not self.indices:
            raise ValueError(f"{self.path}: the run file holds no snapshots")
        index = self.indices[position]
        g = self._f[f"{S.SNAPSHOTS}/{index:06d}"]
        columns = {name: ds[...] for name, ds in g.items()}
        units = {name: text(ds.attrs.get("unit", "")) for name, ds in g.items()}
        return Snapshot(float(g.attrs[S.SNAP_TIME]), int(g.attrs[S.SNAP_STEP]), columns, index, units)

    def index_at(self, time):
        """Position of the snapshot nearest to `time` (the last one if time is None)."""
        if time is None:
            return self.snapshot_count() - 1
        return int(np.argmin(np.abs(self.times - time)))

    def snapshot_at(self, time=None):
        return self.snapshot(self.index_at(time))

    def rock_index(self):
        """Material index of the rock, or None when the file does not name its materials."""
        if self.scene.rock in self.materials:
            return self.materials.index(self.scene.rock)
        return None

    def series_names(self):
        """Names of the time series ("totals", "gauges/NAME", ...), sorted."""
        found = []
        if S.SERIES in self._f:
            self._f[S.SERIES].visititems(
                lambda name, obj: found.append(name) if isinstance(obj, h5py.Dataset) else None
            )
        return sorted(found)

    def series(self, name):
        """A time series as {column name: 1-D array}, or None if absent."""
        if name not in self.series_names():
            return None
        ds = self._f[f"{S.SERIES}/{name}"]
        columns = names(ds.attrs[S.SERIES_COLUMNS])
        rows = np.asarray(ds[...], dtype=float).reshape(-1, len(columns))
        return {c: rows[:, k] for k, c in enumerate(columns)}

    def gauge_history(self, gauge):
        """(time, equivalent stress) at one gauge: its series when the run wrote one, else
        from the snapshots (the gauge's particle, or the one nearest the gauge at t = 0)."""
        series = self.series(S.gauge_series(gauge))
        if series is not None and len(series[S.SERIES_TIME]):
            return series[S.SERIES_TIME], series[S.GAUGE_VON_MISES]
        return self._gauge_from_snapshots(gauge)

    def _gauge_from_snapshots(self, gauge):
        from .stress import von_mises

        if gauge in self.gauge_ids:
            gid = self.gauge_ids[gauge]
        else:
            first = self.snapshot(0)
            at = np.asarray(self.scene.gauge(gauge).at)
            gid = first[S.ID][int(np.argmin(np.sum((first[S.POSITION] - at) ** 2, axis=1)))]
        values = []
        for k in range(self.snapshot_count()):
            snap = self.snapshot(k)
            row = int(np.flatnonzero(snap[S.ID] == gid)[0])
            values.append(von_mises(snap[S.DEVIATORIC][row:row + 1])[0])
        return self.times.copy(), np.array(values)
