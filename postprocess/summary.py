"""Summary table of the single-hole study, ours beside the paper's (markdown + CSV):
`python -m postprocess.summary LATTICE.h5 ADAPTIVE.h5 -o DIR`.

Per layout: max and time-average equivalent stress at the first shaped and the first other
gauge over [0, t_end] (t_end = 0.7 ms or the end of the run), the difference of the averages,
the main cracks (count, lengths, directions), the crushed-zone radius and the mean damage in
the shaped and the other sectors."""

import argparse
import csv
from pathlib import Path

from . import cracks, gauges, paper
from .runfile import RunFile

LAYOUTS = (("conventional (lattice)", paper.CONVENTIONAL), ("adaptive", paper.ADAPTIVE))


def _first(stats, kind):
    for s in stats:
        if s.kind == kind:
            return s
    return None


def _mpa(value):
    return None if value is None else value / 1e6


def layout_results(path, t_end=paper.RESULT_TIME):
    """Our numbers for one run file, as {quantity: value} (stresses MPa, lengths mm)."""
    with RunFile(path) as run:
        stats = gauges.gauge_stats(run, t_end)
        holes = cracks.analyse(run.snapshot_at(t_end), run.scene, run.rock_index())
        time = run.snapshot_at(t_end).time
    shaped, other = _first(stats, "shaped"), _first(stats, "other")
    hole = holes[0]
    main = hole.main_cracks
    out = {
        "result_time_ms": (shaped or other).t_end * 1e3 if (shaped or other) else None,
        "snapshot_time_ms": time * 1e3,
        "gauges": f"{shaped.name if shaped else '-'} / {other.name if other else '-'}",
        "gauge_distance_mm": (shaped or other).distance * 1e3 if (shaped or other) else None,
        "shaped_max": _mpa(shaped.maximum) if shaped else None,
        "shaped_average": _mpa(shaped.average) if shaped else None,
        "other_max": _mpa(other.maximum) if other else None,
        "other_average": _mpa(other.average) if other else None,
        "average_difference": _mpa(shaped.average - other.average) if shaped and other else None,
        "final_difference": _mpa(shaped.final - other.final) if shaped and other else None,
        "main_cracks_shaped": hole.count("shaped"),
        "main_cracks_other": hole.count("other"),
        "crack_lengths_mm": " ".join(f"{c.length * 1e3:.0f}" for c in main) or "-",
        "crack_paths_mm": " ".join(f"{c.path_length * 1e3:.0f}" for c in main) or "-",
        "crack_directions_deg": " ".join(f"{round(c.direction):d}" for c in main) or "-",
        "crushed_radius_mm": hole.crushed_radius * 1e3,
        "damage_shaped_sector": hole.damage_shaped,
        "damage_other_sector": hole.damage_other,
    }
    return out


ROWS = (
    ("result_time_ms", "ms", "end of the averaging window"),
    ("snapshot_time_ms", "ms", "snapshot used for the cracks"),
    ("gauges", "", "shaped / other gauge"),
    ("gauge_distance_mm", "mm", "gauge distance from the hole centre"),
    ("shaped_max", "MPa", "max equivalent stress, shaped gauge"),
    ("shaped_average", "MPa", "mean equivalent stress, shaped gauge"),
    ("other_max", "MPa", "max equivalent stress, other gauge"),
    ("other_average", "MPa", "mean equivalent stress, other gauge"),
    ("average_difference", "MPa", "difference of the means (shaped - other)"),
    ("final_difference", "MPa", "difference at the end time (shaped - other)"),
    ("main_cracks_shaped", "", "main cracks along the shaped axis"),
    ("main_cracks_other", "", "main cracks in other directions"),
    ("crack_lengths_mm", "mm", "main-crack radial lengths"),
    ("crack_paths_mm", "mm", "main-crack path lengths"),
    ("crack_directions_deg", "deg", "main-crack mean directions"),
    ("crushed_radius_mm", "mm", "crushed-zone radius (ring damage >= 0.9)"),
    ("damage_shaped_sector", "", "mean damage, shaped sectors (+-15 deg)"),
    ("damage_other_sector", "", "mean damage, other sectors (+-15 deg)"),
)


def _fmt(v):
    if v is None:
        return "-"
    if isinstance(v, float):
        return f"{v:.3g}" if abs(v) < 10 else f"{v:.0f}"
    return str(v)


def write_summary(results, out_dir):
    """results = [ours for the conventional layout, ours for the adaptive]; writes
    summary.md and summary.csv in out_dir; returns the markdown text."""
    out_dir = Path(out_dir)
    out_dir.mkdir(parents=True, exist_ok=True)
    header = ["quantity", "unit"]
    for (name, _), _ in zip(LAYOUTS, results):
        header += [f"{name}: ours", f"{name}: paper"]
    table = []
    for key, unit, label in ROWS:
        row = [label, unit]
        for (_, ref), ours in zip(LAYOUTS, results):
            row += [_fmt(ours.get(key)), _fmt(ref.get(key))]
        table.append(row)
    with open(out_dir / "summary.csv", "w", newline="") as f:
        w = csv.writer(f)
        w.writerow(["key"] + header)
        for (key, _, _), row in zip(ROWS, table):
            w.writerow([key] + row)
    lines = ["| " + " | ".join(header) + " |", "|" + "---|" * len(header)]
    lines += ["| " + " | ".join(row) + " |" for row in table]
    text = "\n".join(lines) + "\n"
    (out_dir / "summary.md").write_text(
        "# Single-hole study: ours beside the seed paper (§5, Figs. 7 and 9)\n\n" + text
        + "\nMeans are time averages of the gauge's equivalent stress over [0, end time]; the"
        " paper does not say how it averaged.\n")
    return text


def main(argv=None):
    ap = argparse.ArgumentParser(prog="python -m postprocess.summary", description=__doc__)
    ap.add_argument("lattice", help="run file of the conventional (lattice) layout")
    ap.add_argument("adaptive", help="run file of the adaptive layout")
    ap.add_argument("-o", "--output", default=".", help="directory for summary.md and summary.csv")
    ap.add_argument("--time", type=float, default=paper.RESULT_TIME,
                    help="end of the averaging window and crack snapshot, s (default 0.7 ms)")
    args = ap.parse_args(argv)
    results = [layout_results(p, args.time) for p in (args.lattice, args.adaptive)]
    print(write_summary(results, args.output), end="")
    print(f"written: {Path(args.output) / 'summary.md'}, {Path(args.output) / 'summary.csv'}")


if __name__ == "__main__":
    main()
