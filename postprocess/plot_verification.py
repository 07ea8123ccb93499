"""Log-log plots of error against cost from the records `blastsph verify` writes.

    python postprocess/plot_verification.py docs/verification.json DIR

One PNG per problem (a line per option set, points at the levels, cost = wall seconds) and
all.png with the default options of every problem. Records with a zero or infinite error are
left out (they cannot be drawn on a log axis) and listed on stdout; the observed-order records
(problem names ending in ": observed order", whose error is a difference of orders) are not
error-against-cost data and are left out silently.
"""

import json
import re
import sys
from collections import defaultdict
from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402

DEFAULT = "cubic h/dx=1.2 lattice"
ORDER_SUFFIX = ": observed order"


def slug(name):
    return re.sub(r"[^a-z0-9]+", "_", name.lower()).strip("_")


def drawable(r):
    # JSON has no infinity: the verify command writes an infinite or NaN error as null.
    e = r["error"]
    return e is not None and 0 < e < float("inf") and (r["wall_s"] or 0) > 0


def load(path):
    records = [r for r in json.loads(Path(path).read_text())
               if not r["problem"].endswith(ORDER_SUFFIX)]
    skipped = [r for r in records if not drawable(r)]
    for r in skipped:
        print(f"not drawn: {r['problem']} [{r['options']}] level {r['level']}: error {r['error']}")
    return [r for r in records if drawable(r)]


def series(records):
    """{problem: {options: [records by level]}}."""
    out = defaultdict(lambda: defaultdict(list))
    for r in records:
        out[r["problem"]][r["options"]].append(r)
    for by_opt in out.values():
        for rs in by_opt.values():
            rs.sort(key=lambda r: r["level"])
    return out


def error_against_cost(ax, records, label):
    """One line of error against wall time, a point a level."""
    ax.loglog([r["wall_s"] for r in records], [r["error"] for r in records], "o-", label=label)


def finish(fig, ax, ylabel, title, title_size, legend_size):
    """Labels, legend and grid of an error-against-cost figure."""
    ax.set_xlabel("wall time (s, 1 rank)")
    ax.set_ylabel(ylabel)
    ax.set_title(title, fontsize=title_size)
    ax.legend(fontsize=legend_size)
    ax.grid(True, which="both", lw=0.3)
    fig.tight_layout()
    return fig


def problem_figure(problem, by_options):
    """The figure of one problem (not saved, not closed)."""
    fig, ax = plt.subplots(figsize=(6, 4.2))
    for options, rs in sorted(by_options.items()):
        error_against_cost(ax, rs, options)
    finest = max((rs[-1] for rs in by_options.values()), key=lambda r: r["level"])
    tol = finest["tolerance"]
    ax.axhline(tol, color="grey", lw=0.8, ls="--", label="tolerance (finest level)")
    return finish(fig, ax, "error", f"{problem}\n{rs[0]['norm']}", 8, 7)


def plot_problem(problem, by_options, out_dir):
    fig = problem_figure(problem, by_options)
    path = Path(out_dir) / f"{slug(problem)}.png"
    fig.savefig(path, dpi=120)
    plt.close(fig)
    return path


def all_figure(groups):
    """The default options of every problem on one figure (not saved, not closed)."""
    fig, ax = plt.subplots(figsize=(7, 5))
    for problem, by_options in sorted(groups.items()):
        rs = by_options.get(DEFAULT)
        if rs:
            error_against_cost(ax, rs, problem)
    return finish(fig, ax, "error (each problem's norm)", f"error against cost, {DEFAULT}", 9, 6)


def plot_all(groups, out_dir):
    fig = all_figure(groups)
    path = Path(out_dir) / "all.png"
    fig.savefig(path, dpi=120)
    plt.close(fig)
    return path


def main(argv):
    if len(argv) != 2:
        sys.exit("usage: plot_verification.py RECORDS.json OUT_DIR")
    out_dir = Path(argv[1])
    out_dir.mkdir(parents=True, exist_ok=True)
    groups = series(load(argv[0]))
    paths = [plot_problem(p, by, out_dir) for p, by in sorted(groups.items())]
    paths.append(plot_all(groups, out_dir))
    for p in paths:
        print(f"wrote {p}")


if __name__ == "__main__":
    main(sys.argv[1:])
