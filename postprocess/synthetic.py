"""Small synthetic run files in the io layout, for the tests (and for trying the commands
without a solver run): a hex lattice of rock around holes, with damage painted on."""

import h5py
import numpy as np

from . import schema as S

MATERIALS = ["granite", "pvc", "emulsion", "air"]


def config_text(holes, spacing_mm, half_width_mm, half_height_mm=None, gauges=(),
                end_time_ms=0.7):
    """A config in the project's TOML format: holes = [(x_mm, y_mm, direction_deg)]."""
    hh = half_height_mm if half_height_mm is not None else half_width_mm
    lines = [
        '[scene]', 'name = "synthetic"', 'materials = "materials.toml"', '',
        '[domain]', f'lo = ["{-half_width_mm} mm", "{-hh} mm"]',
        f'hi = ["{half_width_mm} mm", "{hh} mm"]', '',
        '[particles]', f'spacing = "{spacing_mm} mm"', '',
        '[fill]', 'rock = "granite"', '',
    ]
    for x, y, direction in holes:
        lines += ['[[holes]]', f'centre = ["{x} mm", "{y} mm"]', 'diameter = "48 mm"',
                  'charge = "shaped"', f'direction = "{direction} deg"', '']
    lines += ['[run]', f'end_time = "{end_time_ms} ms"', 'gauges = [']
    lines += [f'  {{ name = "{n}", at = ["{gx} mm", "{gy} mm"] }},' for n, gx, gy in gauges]
    lines += [']']
    return "\n".join(lines) + "\n"


def hex_lattice(lo, hi, dx):
    """Points of a hexagonal lattice of spacing dx filling the box lo..hi (m)."""
    dy = dx * np.sqrt(3.0) / 2.0
    ys = np.arange(lo[1] + dy / 2, hi[1], dy)
    rows = []
    for k, y in enumerate(ys):
        xs = np.arange(lo[0] + dx / 2 + (k % 2) * dx / 2, hi[0], dx)
        rows.append(np.column_stack([xs, np.full_like(xs, y)]))
    return np.vstack(rows)


def rock_around_holes(lo, hi, dx, centres, radius=0.024):
    """Lattice points outside every hole."""
    x = hex_lattice(lo, hi, dx)
    keep = np.ones(len(x), dtype=bool)
    for c in centres:
        keep &= np.hypot(*(x - np.asarray(c)).T) >= radius
    return x[keep]


def snapshot_columns(x, damage, s=None, material=None):
    n = len(x)
    return {
        S.ID: np.arange(n, dtype=np.uint64),
        S.POSITION: np.asarray(x, dtype=float),
        S.VELOCITY: np.zeros((n, 2)),
        S.DENSITY: np.full(n, 2773.0),
        S.PRESSURE: np.zeros(n),
        S.DEVIATORIC: np.zeros((n, 4)) if s is None else np.asarray(s, dtype=float),
        S.ENERGY: np.zeros(n),
        S.MATERIAL: np.zeros(n, dtype=np.int32) if material is None else material.astype(np.int32),
        S.OWNER: np.zeros(n, dtype=np.int32),
        S.DAMAGE: np.asarray(damage, dtype=float),
        S.CRACK: (np.asarray(damage) >= 1.0).astype(float),
    }


def gauge_rows(t, von_mises):
    """Rows of one gauge series (columns schema.GAUGE_COLUMNS) with only the equivalent stress."""
    rows = np.zeros((len(t), len(S.GAUGE_COLUMNS)))
    rows[:, S.GAUGE_COLUMNS.index(S.SERIES_TIME)] = t
    rows[:, S.GAUGE_COLUMNS.index(S.GAUGE_VON_MISES)] = von_mises
    return rows


def gauge_series(histories):
    """series argument of write_run from {gauge name: (t, von_mises)}."""
    return {S.gauge_series(name): (S.GAUGE_COLUMNS, gauge_rows(t, vm))
            for name, (t, vm) in histories.items()}


def write_run(path, config, snapshots, series=None, materials=MATERIALS):
    """A run file: snapshots = [(time, step, columns)], series = {name: (columns, rows)}."""
    with h5py.File(path, "w") as f:
        f.attrs[S.ATTR_FORMAT] = S.RUN_FORMAT
        f.attrs[S.ATTR_VERSION] = "synthetic"
        f.attrs[S.ATTR_CONFIG] = config
        f.attrs[S.ATTR_MATERIALS] = "\n".join(materials)
        snaps = f.create_group(S.SNAPSHOTS)
        for k, (time, step, columns) in enumerate(snapshots):
            g = snaps.create_group(f"{k:06d}")
            g.attrs[S.SNAP_TIME] = float(time)
            g.attrs[S.SNAP_STEP] = int(step)
            for name, data in columns.items():
                g.create_dataset(name, data=data)
        f.create_group(S.SERIES)
        for name, (columns, rows) in (series or {}).items():
            ds = f.create_dataset(f"{S.SERIES}/{name}", data=np.asarray(rows, dtype=float))
            ds.attrs[S.SERIES_COLUMNS] = list(columns)
    return path


def paint_crack(x, centre, angle_deg, r_from, r_to, half_width):
    """Mask of points on a straight radial band from r_from to r_to at angle_deg."""
    u = np.array([np.cos(np.radians(angle_deg)), np.sin(np.radians(angle_deg))])
    rel = x - np.asarray(centre)
    along = rel @ u
    across = rel @ np.array([-u[1], u[0]])
    return (along >= r_from) & (along <= r_to) & (np.abs(across) <= half_width)
