"""Reading a blastsph run file for the studies: snapshots as dicts of numpy arrays, the
gauge series, the scene from the stored config. All file names come from `schema`."""

from dataclasses import dataclass

import h5py
import numpy as np

from . import schema as S
from .scene import parse_scene


def _text(value):
    if isinstance(value, bytes):
        return value.decode()
    if isinstance(value, np.ndarray):
        return [_text(v) for v in value.tolist()]
    return value


@dataclass
class Snapshot:
    time: float
    step: int
    columns: dict

    def __getitem__(self, name):
        return self.columns[name]

    def get(self, name, default=None):
        return self.columns.get(name, default)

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
        self.file = h5py.File(self.path, "r")
        attrs = self.file.attrs
        if S.ATTR_CONFIG not in attrs:
            raise ValueError(f"{self.path}: no '{S.ATTR_CONFIG}' attribute (not a run file?)")
        self.config_text = _text(attrs[S.ATTR_CONFIG])
        self.scene = parse_scene(self.config_text)
        self.materials = list(_text(attrs[S.ATTR_MATERIALS])) if S.ATTR_MATERIALS in attrs else []
        group = self.file.get(S.SNAPSHOTS)
        keys = list(group.keys()) if group is not None else []
        self._snap_keys = sorted(keys, key=lambda k: float(group[k].attrs[S.SNAP_TIME]))
        self.times = np.array([float(group[k].attrs[S.SNAP_TIME]) for k in self._snap_keys])

    def __enter__(self):
        return self

    def __exit__(self, *exc):
        self.close()

    def close(self):
        self.file.close()

    def snapshot_count(self):
        return len(self._snap_keys)

    def snapshot(self, index):
        """Snapshot `index` (in time order; negative counts from the end)."""
        if not self._snap_keys:
            raise ValueError(f"{self.path}: the run file holds no snapshots")
        g = self.file[S.SNAPSHOTS][self._snap_keys[index]]
        columns = {name: g[name][()] for name in g.keys()}
        return Snapshot(float(g.attrs[S.SNAP_TIME]), int(g.attrs[S.SNAP_STEP]), columns)

    def index_at(self, time):
        """Index of the snapshot nearest to `time` (the last one if time is None)."""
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

    def series(self, name):
        """A time series as {column name: 1-D array}, or None if absent."""
        group = self.file.get(S.SERIES)
        if group is None or name not in group:
            return None
        ds = group[name]
        columns = _text(ds.attrs[S.SERIES_COLUMNS])
        data = np.atleast_2d(ds[()])
        return {c: data[:, k] for k, c in enumerate(columns)}

    def gauge_history(self, gauge):
        """(time, equivalent stress) at one gauge: from the gauge series when the run wrote
        one, else from the snapshots (the particle nearest to the gauge point at t = 0)."""
        series = self.series(S.GAUGE_SERIES)
        column = S.gauge_column(gauge, S.GAUGE_VON_MISES)
        if series is not None and column in series:
            return series[S.SERIES_TIME], series[column]
        return self._gauge_from_snapshots(gauge)

    def _gauge_from_snapshots(self, gauge):
        from .stress import von_mises

        at = np.asarray(self.scene.gauge(gauge).at)
        first = self.snapshot(0)
        nearest = int(np.argmin(np.sum((first[S.POSITION] - at) ** 2, axis=1)))
        gid = first[S.ID][nearest]
        values = []
        for k in range(self.snapshot_count()):
            snap = self.snapshot(k)
            row = int(np.flatnonzero(snap[S.ID] == gid)[0])
            values.append(von_mises(snap[S.DEVIATORIC][row:row + 1])[0])
        return self.times.copy(), np.array(values)
