"""Parameter sweep of a scene: `python -m postprocess.sweep SWEEP.toml [--bin BLASTSPH]
[--dry-run | --collect-only] [-o DIR] [--realisations N] [--only VALUE ...]`.

A sweep file names a base config, one parameter and its values, and optional fixed edits:

    base = "presplit_3holes.toml"       # relative to the sweep file
    parameter = "hole_spacing"          # or a dotted path: "holes.direction",
    values = ["300 mm", "500 mm"]       #   "charge.explosive_diameter", "holes[1].delay"
    output = "out/sweep_spacing"        # relative to the current directory
    ranks = 2
    realisations = 0                    # N > 0: realisations 1..N of every value
    [set]                               #   (postprocess/realisation.py)
    "particles.spacing" = "2 mm"

`hole_spacing` re-spaces the holes evenly along their line about their centre, moves the
domain edges with the outer holes (same margins) and puts gauges named `midway_IJ` midway
between holes I and J. Each case (a value, and with realisations each realisation n of it:
CASE_n) is written as CASE.toml and run, in sequence, with `mpirun -n RANKS BLASTSPH run
CASE.toml -o CASE.h5 --quiet` (BLASTSPH from --bin, the environment variable BLASTSPH_BIN,
or target/release/blastsph). `--only VALUE ...` runs only those values (as written in
`values`); `--realisations N` overrides the file's count. Then the presplit metrics of every
case whose run file exists go into sweep.csv and sweep.png in the output directory, and the
table printed at the end gives, per value, how many realisations cut every pair through."""

import argparse
import copy
import csv
import os
import re
import shlex
import subprocess
import sys
import tomllib
from pathlib import Path
from typing import NamedTuple, Optional

import numpy as np

from . import launcher, plots, presplit, realisation
from .toml_writer import dumps, set_path
from .units import length_mm, si

HOLE_SPACING = "hole_spacing"
_MIDWAY = re.compile(r"^midway_(\d)(\d)$")


def _centres(doc):
    return np.array([[si(c, f"holes[{k}].centre") for c in h["centre"]]
                     for k, h in enumerate(doc["holes"])])


def apply_hole_spacing(doc, spacing):
    """Re-space the holes evenly (spacing in m) along their line, keeping the domain margins."""
    c = _centres(doc)
    if len(c) < 2:
        raise ValueError("hole_spacing: the base config needs at least two holes")
    axis = c[np.argmax(np.hypot(*(c - c[0]).T))] - c[0]
    u = axis / np.hypot(*axis)
    along = (c - c.mean(axis=0)) @ u
    order = np.argsort(along, kind="stable")
    n = len(c)
    old_half = along.max()
    new_half = 0.5 * (n - 1) * spacing
    centre = c.mean(axis=0)
    new = np.empty_like(c)
    for rank, k in enumerate(order):
        new[k] = centre + (rank - 0.5 * (n - 1)) * spacing * u
    for k, h in enumerate(doc["holes"]):
        h["centre"] = [length_mm(new[k, 0]), length_mm(new[k, 1])]
    grow = (new_half - old_half) * np.abs(u)
    lo = [si(v, "domain.lo") for v in doc["domain"]["lo"]]
    hi = [si(v, "domain.hi") for v in doc["domain"]["hi"]]
    doc["domain"]["lo"] = [length_mm(lo[d] - grow[d]) for d in range(2)]
    doc["domain"]["hi"] = [length_mm(hi[d] + grow[d]) for d in range(2)]
    for g in doc.get("run", {}).get("gauges", []):
        m = _MIDWAY.match(g["name"])
        if m and max(int(m.group(1)), int(m.group(2))) < n:
            mid = 0.5 * (new[int(m.group(1))] + new[int(m.group(2))])
            g["at"] = [length_mm(mid[0]), length_mm(mid[1])]
    return doc


def _slug(value):
    return re.sub(r"[^A-Za-z0-9_.+-]+", "", str(value).replace(" ", "")) or "value"


KEYS = {"base", "parameter", "values", "output", "ranks", "realisations", "set"}


class Case(NamedTuple):
    name: str
    value: object
    realisation: int  # 0: as configured
    doc: dict
    materials: Optional[str]  # the run's own materials file, when the realisation needs one


def case_configs(sweep_path, realisations=None):
    """[Case] of a sweep file, plus the sweep settings; `realisations` given overrides the
    file's."""
    sweep_path = Path(sweep_path)
    sweep = tomllib.loads(sweep_path.read_text())
    for key in ("base", "parameter", "values"):
        if key not in sweep:
            raise ValueError(f"{sweep_path}: missing key '{key}'")
    unknown = set(sweep) - KEYS
    if unknown:
        raise ValueError(f"{sweep_path}: unknown keys {sorted(unknown)} (known: {sorted(KEYS)})")
    if realisations is not None:
        sweep["realisations"] = realisations
    count = realisation.check_count(sweep.get("realisations", 0), sweep_path)
    base_path = (sweep_path.parent / sweep["base"]).resolve()
    base_text = base_path.read_text()
    parameter = sweep["parameter"]
    cases = []
    for value in sweep["values"]:
        for n in range(1, count + 1) if count else [None]:
            doc = tomllib.loads(base_text)
            for path, fixed in sweep.get("set", {}).items():
                # A copy per case: the hole re-spacing edits gauge tables in place.
                set_path(doc, path, copy.deepcopy(fixed))
            if parameter == HOLE_SPACING:
                apply_hole_spacing(doc, si(value, "values"))
            else:
                set_path(doc, parameter, value)
            name = f"{_slug(parameter.replace('.', '_'))}_{_slug(value)}"
            if n is not None:
                name += f"_{n}"
            doc.setdefault("scene", {})["name"] = name
            materials = realisation.apply(doc, n, base_path.parent, where=str(sweep_path))
            cases.append(Case(name, value, n or 0, doc, materials))
    return sweep, cases


def blastsph_binary(explicit=None):
    return explicit or os.environ.get("BLASTSPH_BIN") or "target/release/blastsph"


def batch_parser(module, doc, what):
    """The parser of `python -m postprocess.<module> FILE.toml`, a batch of runs described by a
    `what` file ("sweep", "study"): the binary, the output directory, the MPI launcher and
    --dry-run / --collect-only."""
    ap = argparse.ArgumentParser(prog=f"python -m postprocess.{module}", description=doc,
                                 formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument(what, help=f"{what} file (TOML)")
    ap.add_argument("--bin", help="blastsph binary (default: $BLASTSPH_BIN or target/release/blastsph)")
    ap.add_argument("-o", "--output", help=f"output directory (default: the {what} file's `output`)")
    ap.add_argument("--mpirun", default=None,
                    help="MPI launcher command (default: $BLASTSPH_MPIEXEC or mpirun; "
                         "postprocess/launcher.py)")
    mode = ap.add_mutually_exclusive_group()
    mode.add_argument("--dry-run", action="store_true", help="write the run configs only")
    mode.add_argument("--collect-only", action="store_true", help="only read the existing run files")
    return ap


def run_case(binary, config, output, ranks, mpirun=None):
    """`MPIRUN -n RANKS BINARY run CONFIG -o OUTPUT --quiet`; `mpirun` given is used as it is,
    else the launcher of postprocess/launcher.py."""
    prefix = shlex.split(mpirun) + ["-n", str(ranks)] if mpirun else launcher.mpirun(ranks)
    cmd = prefix + [binary, "run", str(config), "-o", str(output), "--quiet"]
    env = launcher.env()
    print("+", " ".join(shlex.quote(c) for c in cmd), flush=True)
    subprocess.run(cmd, check=True, env=env)


def collect(cases, out_dir):
    """Presplit metrics of every case whose run file exists into sweep.csv; returns the rows
    and the names of the cases without a run file."""
    from .runfile import RunFile

    rows, missing = [], []
    for case in cases:
        path = out_dir / f"{case.name}.h5"
        if not path.exists():
            missing.append(case.name)
            continue
        with RunFile(path) as run:
            pairs = presplit.analyse(run)
            end = run.times[-1] if run.snapshot_count() else float("nan")
        ratios = [p.connection_ratio for p in pairs]
        mids = [p.midway_max for p in pairs if p.midway_gauge]
        rows.append({
            "case": case.name, "value": case.value, "value_si": si(case.value, "values"),
            "realisation": case.realisation,
            "end_time_ms": f"{end * 1e3:.3f}",
            "pairs": len(pairs),
            "pairs_cut_through": sum(p.cut_through for p in pairs),
            "all_cut_through": int(bool(pairs) and all(p.cut_through for p in pairs)),
            "connection_ratio_mean": f"{np.mean(ratios):.3f}" if ratios else "",
            "connection_ratio_min": f"{np.min(ratios):.3f}" if ratios else "",
            "connection_ratios": " ".join(f"{r:.3f}" for r in ratios),
            "midway_max_mpa": f"{np.mean(mids) / 1e6:.1f}" if mids else "",
        })
    if not rows:
        raise SystemExit(f"sweep: no run file in {out_dir} (run the sweep first)")
    with open(out_dir / "sweep.csv", "w", newline="") as f:
        w = csv.DictWriter(f, fieldnames=list(rows[0]))
        w.writeheader()
        w.writerows(rows)
    return rows, missing


def by_value(rows):
    """{value: rows of that value}, in the sweep's order."""
    out = {}
    for r in rows:
        out.setdefault(r["value"], []).append(r)
    return out


def summary_table(rows):
    """Markdown table: per value, the realisations that cut every pair through, the pairs cut,
    and the mean connection ratio's mean and range over the realisations."""
    lines = ["| value | runs | all pairs cut through | pairs cut | connection ratio mean "
             "(range) | worst pair |", "|---|---|---|---|---|---|"]
    for value, rs in by_value(rows).items():
        mean = [float(r["connection_ratio_mean"] or "nan") for r in rs]
        low = [float(r["connection_ratio_min"] or "nan") for r in rs]
        lines.append(
            f"| {value} | {len(rs)} | {sum(int(r['all_cut_through']) for r in rs)} of {len(rs)} | "
            f"{sum(int(r['pairs_cut_through']) for r in rs)} of "
            f"{sum(int(r['pairs']) for r in rs)} | {np.mean(mean):.3f} "
            f"({min(mean):.3f}-{max(mean):.3f}) | {min(low):.3f} |")
    return "\n".join(lines)


def _display(values):
    """Numbers to plot and their unit label, from the values as written ("500 mm")."""
    unit = ""
    numbers = []
    for v in values:
        if isinstance(v, str):
            m = re.match(r"\s*([+-]?[\d.eE+-]+)\s*(.*)$", v)
            numbers.append(float(m.group(1)))
            unit = m.group(2)
        else:
            numbers.append(float(v))
    return numbers, unit


def plot(rows, parameter, out_dir):
    """Mean and worst connection ratio per value (the mean and the minimum over realisations);
    with realisations, each run's mean ratio as a marker, filled where it cut every pair."""
    groups = by_value(rows)
    x, unit = _display(list(groups))
    mean = [np.mean([float(r["connection_ratio_mean"] or "nan") for r in rs])
            for rs in groups.values()]
    low = [min(float(r["connection_ratio_min"] or "nan") for r in rs) for rs in groups.values()]
    fig, ax = plots.plt.subplots(figsize=(6.5, 4))
    ax.plot(x, mean, "-", color="C0", label="mean over hole pairs")
    ax.plot(x, low, ":", color="C1", label="worst hole pair")
    for xi, rs in zip(x, groups.values()):
        for r in rs:
            filled = bool(int(r["all_cut_through"]))
            ax.plot(xi, float(r["connection_ratio_mean"] or "nan"), "o", color="C0",
                    mfc="C0" if filled else "white", ms=7, alpha=0.8 if len(rs) > 1 else 1.0)
    ax.plot([], [], "o", color="C0", label="all pairs cut through")
    ax.plot([], [], "o", color="C0", mfc="white", label="not all cut through")
    ax.set_ylim(-0.03, 1.05)
    ax.set_xlabel(f"{parameter}" + (f" ({unit})" if unit else ""))
    ax.set_ylabel("connection ratio")
    ax.set_title("cracked fraction of the line between neighbouring holes")
    ax.grid(alpha=0.3)
    ax.legend(fontsize=8)
    fig.tight_layout()
    path = out_dir / "sweep.png"
    fig.savefig(path, dpi=150)
    plots.plt.close(fig)
    return path


def main(argv=None):
    ap = batch_parser("sweep", __doc__, "sweep")
    ap.add_argument("--ranks", type=int, help="MPI ranks per case (default: the sweep file's `ranks`)")
    ap.add_argument("--realisations", type=int, metavar="N",
                    help="realisations 1..N of every value (default: the sweep file's)")
    ap.add_argument("--only", nargs="+", metavar="VALUE",
                    help="run only these values (as written in `values`); collect every run file")
    args = ap.parse_args(argv)

    try:
        sweep, cases = case_configs(args.sweep, args.realisations)
    except ValueError as e:
        sys.exit(f"sweep: {e}")
    if args.only:
        written = [str(v) for v in sweep["values"]]
        unknown = [v for v in args.only if v not in written]
        if unknown:
            sys.exit(f"sweep: --only {unknown}: not in values {written} of {args.sweep}")
    out_dir = Path(args.output or sweep.get("output", "out/sweep"))
    out_dir.mkdir(parents=True, exist_ok=True)
    ranks = args.ranks or int(sweep.get("ranks", 2))
    binary = blastsph_binary(args.bin)
    if not (args.dry_run or args.collect_only) and not Path(binary).exists():
        sys.exit(f"sweep: blastsph binary {binary} not found (set --bin or BLASTSPH_BIN)")
    for case in cases:
        config = out_dir / f"{case.name}.toml"
        doc = case.doc
        if case.materials is not None:
            mpath = out_dir / f"{case.name}_materials.toml"
            mpath.write_text(case.materials)
            doc = copy.deepcopy(doc)
            doc["scene"]["materials"] = str(mpath.resolve())
        config.write_text(f"# case {case.name} of the sweep {args.sweep}\n" + dumps(doc))
        selected = not args.only or str(case.value) in args.only
        if selected and not (args.dry_run or args.collect_only):
            run_case(binary, config, out_dir / f"{case.name}.h5", ranks, args.mpirun)
    if args.dry_run:
        print(f"wrote {len(cases)} case configs in {out_dir}")
        return
    rows, missing = collect(cases, out_dir)
    png = plot(rows, sweep["parameter"], out_dir)
    for r in rows:
        print(f"{r['case']}: connection ratio mean {r['connection_ratio_mean']} min "
              f"{r['connection_ratio_min']}, {r['pairs_cut_through']}/{r['pairs']} pairs cut through")
    if missing:
        print(f"not run yet (no run file): {' '.join(missing)}")
    print(summary_table(rows))
    print(out_dir / "sweep.csv")
    print(png)


if __name__ == "__main__":
    main()
