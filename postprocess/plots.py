"""Shared plotting helpers: particles drawn at their true size, hole outlines, file names."""

from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402

from . import schema as S  # noqa: E402

MATERIAL_COLOURS = {"granite": "#b9b4a8", "pvc": "#3b7dd8", "emulsion": "#e8542a", "air": "#cfe8f5"}
CRACK_COLOUR = "black"


def figure_path(run_path, suffix, out=None):
    """`out` if given, else <run file stem>_<suffix>.png next to the run file."""
    if out:
        return Path(out)
    run_path = Path(run_path)
    return run_path.with_name(f"{run_path.stem}_{suffix}.png")


def set_window(ax, window):
    (x0, y0), (x1, y1) = window
    ax.set_xlim(x0 * 1e3, x1 * 1e3)
    ax.set_ylim(y0 * 1e3, y1 * 1e3)
    ax.set_aspect("equal")
    ax.set_xlabel("x (mm)")
    ax.set_ylabel("y (mm)")


def marker_size(ax, spacing):
    """Scatter size (points²) of a disc one spacing across, for the axes' current limits."""
    ax.apply_aspect()
    fig = ax.figure
    width_in = ax.get_position().width * fig.get_figwidth()
    span_mm = abs(np.diff(ax.get_xlim())[0])
    diameter_pt = spacing * 1e3 * width_in * 72.0 / span_mm
    return max(diameter_pt, 0.3) ** 2


def particles(ax, x, values, spacing, **kw):
    """Particles (positions in m) as discs one spacing across; the axes limits must be set."""
    return ax.scatter(x[:, 0] * 1e3, x[:, 1] * 1e3, c=values, s=marker_size(ax, spacing),
                      marker="o", linewidths=0, **kw)


def in_window(x, window, pad):
    (x0, y0), (x1, y1) = window
    return (x[:, 0] > x0 - pad) & (x[:, 0] < x1 + pad) & (x[:, 1] > y0 - pad) & (x[:, 1] < y1 + pad)


def hole_outlines(ax, scene, **kw):
    style = {"fill": False, "color": "0.3", "lw": 0.6, "ls": "--"} | kw
    for h in scene.holes:
        ax.add_patch(plt.Circle((h.centre[0] * 1e3, h.centre[1] * 1e3), h.radius * 1e3, **style))


def domain_window(scene, snap=None):
    lo, hi = scene.domain
    if np.all(np.isfinite(lo + hi)):
        return lo, hi
    x = snap[S.POSITION]
    return tuple(x.min(axis=0)), tuple(x.max(axis=0))


def hole_window(scene, half_width):
    """A square window of half-width `half_width` around the first hole (or the holes' box)."""
    c = np.array([h.centre for h in scene.holes])
    lo, hi = c.min(axis=0) - half_width, c.max(axis=0) + half_width
    return tuple(lo), tuple(hi)


def material_colours(names, material):
    """RGB colour per particle from its material index."""
    from matplotlib.colors import to_rgb

    table = [to_rgb(MATERIAL_COLOURS.get(n, "#888888")) for n in names] or [to_rgb("#b9b4a8")]
    index = np.clip(material.astype(int), 0, len(table) - 1)
    return np.array(table)[index]


def pick_times(times, count):
    """Indices of up to `count` snapshots evenly spread over the run, the last included."""
    n = len(times)
    if n <= count:
        return list(range(n))
    targets = np.linspace(times[0], times[-1], count + 1)[1:]
    return sorted({int(np.argmin(np.abs(times - t))) for t in targets})


def time_label(t):
    """"t = 0.350 ms", or in µs for the first microseconds of a run."""
    return f"t = {t * 1e6:.3g} µs" if 0 < t < 1e-5 else f"t = {t * 1e3:.3f} ms"


def save(fig, run_path, suffix, out=None, dpi=150):
    """Write `fig` to `figure_path(run_path, suffix, out)`, close it and return the path."""
    path = figure_path(run_path, suffix, out)
    fig.savefig(path, dpi=dpi)
    plt.close(fig)
    return path


def hide_y_labels(axes):
    """No y label and tick labels on `axes` (panels right of the first share its y axis)."""
    for ax in axes:
        ax.set_ylabel("")
        ax.tick_params(labelleft=False)


def stress_history(ax, t, stress, *style, **kw):
    """A stress history (s, Pa) drawn in ms and MPa."""
    return ax.plot(np.asarray(t) * 1e3, np.asarray(stress) / 1e6, *style, **kw)


def stress_history_axes(ax, title):
    """Labels, grid and legend of an axes holding stress histories."""
    ax.set_xlabel("time (ms)")
    ax.set_ylabel("equivalent stress (MPa)")
    ax.set_title(title)
    ax.grid(alpha=0.3)
    ax.legend(fontsize=8)
