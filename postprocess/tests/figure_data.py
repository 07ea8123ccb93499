"""Checks of what the figure commands plot, read back from the matplotlib artists and compared
with the run file: every particle drawn once, the colours the snapshot's damage or stress, the
gauge curves the gauge series. `capture` records each figure as `plots.save` writes it."""

import numpy as np

from postprocess import plots
from postprocess import schema as S
from postprocess.cracks import CrackOptions, cracked_mask, rock_mask
from postprocess.runfile import RunFile


def capture(monkeypatch):
    """{suffix: figure} of every figure saved from now on (the PNG is still written)."""
    saved = {}
    original = plots.save

    def keep(fig, run_path, suffix, out=None, dpi=150):
        saved[suffix] = fig
        return original(fig, run_path, suffix, out, dpi)

    monkeypatch.setattr(plots, "save", keep)
    return saved


def capture_savefig(monkeypatch):
    """[(figure, path)] of every matplotlib figure saved from now on (the file is still
    written): for the commands that call `savefig` themselves."""
    from matplotlib.figure import Figure

    saved = []
    original = Figure.savefig

    def keep(fig, fname, *args, **kwargs):
        saved.append((fig, fname))
        return original(fig, fname, *args, **kwargs)

    monkeypatch.setattr(Figure, "savefig", keep)
    return saved


def _colour_mapped(ax):
    """The scatter collections of `ax` that carry a value array (colour-mapped)."""
    return [c for c in ax.collections if c.get_array() is not None and len(c.get_offsets())]


def _points(ax):
    return sum(len(c.get_offsets()) for c in ax.collections)


def check_damage_panel(ax, snap, rock):
    """All particles drawn once; the colour-mapped ones are the uncracked rock, coloured by
    their damage."""
    assert _points(ax) == len(snap[S.ID])
    damage = snap.history(S.DAMAGE)
    uncracked = rock_mask(snap, rock) & ~cracked_mask(snap, CrackOptions().threshold, rock)
    (sc,) = _colour_mapped(ax)
    assert np.allclose(np.sort(np.asarray(sc.get_array())), np.sort(damage[uncracked]))
    drawn = np.asarray(sc.get_offsets())
    assert np.allclose(np.sort(drawn[:, 0]), np.sort(snap[S.POSITION][uncracked][:, 0] * 1e3))


def j2_equivalent_mpa(s):
    """√(3/2 s:s) of the traceless deviator rows (xx, yy, xy, zz), in MPa."""
    s = np.asarray(s, dtype=float)
    ss = s[:, 0] ** 2 + s[:, 1] ** 2 + s[:, 3] ** 2 + 2.0 * s[:, 2] ** 2
    return np.sqrt(1.5 * ss) / 1e6


def check_figures(path, figs):
    """The four figures of `figures.all_figures(path)` against the run file at `path`."""
    with RunFile(path) as run:
        rock = run.rock_index()
        picks = plots.pick_times(run.times, 4)
        # Damage map: the last snapshot (no time asked).
        check_damage_panel(figs["cracks"].axes[0], run.snapshot(-1), rock)
        # Motion: one column per picked snapshot, the damage panels below.
        # (subplots in row order, then the colour bar's axes)
        n = len(picks)
        assert len(figs["motion"].axes) == 2 * n + 1
        panels = figs["motion"].axes[: 2 * n]
        for col, k in enumerate(picks):
            check_damage_panel(panels[len(picks) + col], run.snapshot(k), rock)
        # Stress: every particle coloured by its equivalent stress, per picked snapshot.
        assert len(figs["stress"].axes) == n + 1
        stress_axes = figs["stress"].axes[:n]
        for ax, k in zip(stress_axes, picks):
            snap = run.snapshot(k)
            (sc,) = _colour_mapped(ax)
            want = j2_equivalent_mpa(snap[S.DEVIATORIC])
            assert np.allclose(np.asarray(sc.get_array()), want, rtol=1e-9, atol=1e-9)
        # Gauges: one curve per gauge, its series in ms and MPa.
        lines = figs["gauges"].axes[0].get_lines()
        assert len(lines) == len(run.scene.gauges)
        for line, g in zip(lines, run.scene.gauges):
            t, vm = run.gauge_history(g.name)
            assert line.get_label().startswith(g.name)
            assert np.allclose(line.get_xdata(), np.asarray(t) * 1e3)
            assert np.allclose(line.get_ydata(), np.asarray(vm) / 1e6)
