"""Parameter sweep of a scene: `python -m postprocess.sweep SWEEP.toml [--bin BLASTSPH]
[--dry-run | --collect-only] [-o DIR]`.

A sweep file names a base config, one parameter and its values, and optional fixed edits:

    base = "presplit_3holes.toml"       # relative to the sweep file
    parameter = "hole_spacing"          # or a dotted path: "holes.direction",
    values = ["300 mm", "500 mm"]       #   "charge.explosive_diameter", "holes[1].delay"
    output = "out/sweep_spacing"        # relative to the current directory
    ranks = 2
    [set]
    "particles.spacing" = "2 mm"

`hole_spacing` re-spaces the holes evenly along their line about their centre, moves the
domain edges with the outer holes (same margins) and puts gauges named `midway_IJ` midway
between holes I and J. Each case is written as CASE.toml and run, in sequence, with
`mpirun -n RANKS BLASTSPH run CASE.toml -o CASE.h5 --quiet` (BLASTSPH from --bin, the
environment variable BLASTSPH_BIN, or target/release/blastsph); then the presplit metrics of
every case go into sweep.csv and sweep.png in the output directory."""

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

import numpy as np

from . import launcher, plots, presplit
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


def case_configs(sweep_path):
    """[(case name, value, config document)] of a sweep file, plus the sweep settings."""
    sweep_path = Path(sweep_path)
    sweep = tomllib.loads(sweep_path.read_text())
    for key in ("base", "parameter", "values"):
        if key not in sweep:
            raise ValueError(f"{sweep_path}: missing key '{key}'")
    base_path = (sweep_path.parent / sweep["base"]).resolve()
    base_text = base_path.read_text()
    parameter = sweep["parameter"]
    cases = []
    for value in sweep["values"]:
        doc = tomllib.loads(base_text)
        for path, fixed in sweep.get("set", {}).items():
            # A copy per case: the hole re-spacing edits gauge tables in place.
            set_path(doc, path, copy.deepcopy(fixed))
        if parameter == HOLE_SPACING:
            apply_hole_spacing(doc, si(value, "values"))
        else:
            set_path(doc, parameter, value)
        name = f"{_slug(parameter.replace('.', '_'))}_{_slug(value)}"
        scene = doc.setdefault("scene", {})
        scene["name"] = name
        if "materials" in scene:  # keep the materials file reachable from the case's folder
            scene["materials"] = str((base_path.parent / scene["materials"]).resolve())
        cases.append((name, value, doc))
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
    """Presplit metrics of every case's run file into sweep.csv and sweep.png."""
    from .runfile import RunFile

    rows = []
    for name, value, _ in cases:
        path = out_dir / f"{name}.h5"
        with RunFile(path) as run:
            pairs = presplit.analyse(run)
            end = run.times[-1] if run.snapshot_count() else float("nan")
        ratios = [p.connection_ratio for p in pairs]
        mids = [p.midway_max for p in pairs if p.midway_gauge]
        rows.append({
            "case": name, "value": value, "value_si": si(value, "values"),
            "end_time_ms": f"{end * 1e3:.3f}",
            "pairs": len(pairs),
            "pairs_cut_through": sum(p.cut_through for p in pairs),
            "all_cut_through": int(bool(pairs) and all(p.cut_through for p in pairs)),
            "connection_ratio_mean": f"{np.mean(ratios):.3f}" if ratios else "",
            "connection_ratio_min": f"{np.min(ratios):.3f}" if ratios else "",
            "connection_ratios": " ".join(f"{r:.3f}" for r in ratios),
            "midway_max_mpa": f"{np.mean(mids) / 1e6:.1f}" if mids else "",
        })
    with open(out_dir / "sweep.csv", "w", newline="") as f:
        w = csv.DictWriter(f, fieldnames=list(rows[0]))
        w.writeheader()
        w.writerows(rows)
    return rows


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
    x, unit = _display([r["value"] for r in rows])
    mean = [float(r["connection_ratio_mean"] or "nan") for r in rows]
    low = [float(r["connection_ratio_min"] or "nan") for r in rows]
    cut = [bool(r["all_cut_through"]) for r in rows]
    fig, ax = plots.plt.subplots(figsize=(6.5, 4))
    ax.plot(x, mean, "-", color="C0", label="mean over hole pairs")
    ax.plot(x, low, ":", color="C1", label="worst hole pair")
    for xi, yi, c in zip(x, mean, cut):
        ax.plot(xi, yi, "o", color="C0", mfc="C0" if c else "white", ms=7)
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
    args = ap.parse_args(argv)

    sweep, cases = case_configs(args.sweep)
    out_dir = Path(args.output or sweep.get("output", "out/sweep"))
    out_dir.mkdir(parents=True, exist_ok=True)
    ranks = args.ranks or int(sweep.get("ranks", 2))
    binary = blastsph_binary(args.bin)
    for name, _, doc in cases:
        config = out_dir / f"{name}.toml"
        config.write_text(f"# case {name} of the sweep {args.sweep}\n" + dumps(doc))
        if not (args.dry_run or args.collect_only):
            if not Path(binary).exists():
                sys.exit(f"sweep: blastsph binary {binary} not found (set --bin or BLASTSPH_BIN)")
            run_case(binary, config, out_dir / f"{name}.h5", ranks, args.mpirun)
    if args.dry_run:
        print(f"wrote {len(cases)} case configs in {out_dir}")
        return
    rows = collect(cases, out_dir)
    png = plot(rows, sweep["parameter"], out_dir)
    for r in rows:
        print(f"{r['case']}: connection ratio mean {r['connection_ratio_mean']} min "
              f"{r['connection_ratio_min']}, {r['pairs_cut_through']}/{r['pairs']} pairs cut through")
    print(out_dir / "sweep.csv")
    print(png)


if __name__ == "__main__":
    main()
