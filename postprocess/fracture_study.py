"""Fracture study of a single-hole scene: named variants, each optionally over an ensemble of
realisations, run and scored by `postprocess.fracture`.

    python -m postprocess.fracture_study STUDY.toml [--bin BLASTSPH] [--dry-run | --collect-only]
                                         [-o DIR] [--only CASE ...] [--realisations N]

A study file names a base config, fixed edits, and cases of edits (dotted paths as in
`postprocess.sweep`):

    base = "single_hole.toml"           # relative to the study file
    output = "out/fracture_charges"     # relative to the current directory
    ranks = 2
    methods = ["adaptive"]              # layout methods, each case runs with each
    realisations = 0                    # 0: one run per case and method as configured;
                                        # N: realisations 1..N (particles.realisation = n
                                        # and the rock's flaw_seed = n)
    [set]
    "particles.spacing" = "2 mm"
    [cases.paper]
    [cases.thin_tube]
    "charge.tube_wall" = "4 mm"

An edit whose path starts with `materials.NAME.` changes a key of the materials file's table
NAME for that run (e.g. `"materials.granite.efmin" = 0.01`; the table must exist there); the
value `"(none)"` removes the key (e.g. the flaw keys when `tensile_failure` is not "flaws").
Each run is written as RUN.toml (with a materials copy RUN_materials.toml when the flaw seed
is set or a material is edited) and run in sequence with `mpirun -n RANKS BLASTSPH run RUN.toml -o RUN.h5 --quiet`.
Then study.csv gets one row per run (the acceptance metrics at the last snapshot and the
fastest tip and front speeds), and the table printed at the end gives, per case and method,
the mean and the range over the realisations."""

import copy
import csv
import math
import sys
import tomllib
from pathlib import Path

import numpy as np

from . import fracture, realisation
from .realisation import MATERIAL_EDIT
from .sweep import batch_parser, blastsph_binary, run_case
from .toml_writer import dumps, set_path

MASK64 = (1 << 64) - 1


def _mix(z):
    """splitmix64 (Steele, Lea & Flood 2014), as src/generation/lattice.rs draws placements."""
    z = (z + 0x9E3779B97F4A7C15) & MASK64
    z = ((z ^ (z >> 30)) * 0xBF58476D1CE4E5B9) & MASK64
    z = ((z ^ (z >> 27)) * 0x94D049BB133111EB) & MASK64
    return z ^ (z >> 31)


def lattice_rotation_deg(n, lattice="hex"):
    """Rotation of realisation n's lattice (0 for n = 0): u3 x the symmetry angle."""
    if n == 0:
        return 0.0
    u3 = (_mix(_mix(n) ^ 3) >> 11) / float(1 << 53)
    return u3 * (60.0 if lattice == "hex" else 90.0)


def row_alignment(directions_deg, rotation_deg, fold=6):
    """Mean cos(fold (theta - rotation)) of the crack directions: 1 when every crack runs along
    a row of a hex lattice rotated by `rotation_deg` (rows every 60 deg), 0 on average for
    directions that ignore the rows, -1 when all run between rows (at 30 deg)."""
    if not directions_deg:
        return float("nan")
    t = np.radians(np.asarray(directions_deg, dtype=float) - rotation_deg)
    return float(np.mean(np.cos(fold * t)))


COLUMNS = ("main_cracks", "main_cracks_off_axis_over_20deg", "cracked_fraction_shaped",
           "cracked_fraction_perpendicular", "cracked_beyond_100mm_off_axis", "max_tip_speed",
           "max_front_speed", "tip_radius", "crushed_radius", "row_alignment")


def runs(study_path, realisations=None):
    """[(run name, case, method, realisation, config document, materials text or None)] of a
    study file, plus the study settings."""
    study_path = Path(study_path)
    study = tomllib.loads(study_path.read_text())
    for key in ("base", "cases"):
        if key not in study:
            raise ValueError(f"{study_path}: missing key '{key}'")
    unknown = set(study) - {"base", "output", "ranks", "methods", "realisations", "set", "cases"}
    if unknown:
        raise ValueError(f"{study_path}: unknown keys {sorted(unknown)}")
    if realisations is not None:  # the command line's count
        study["realisations"] = realisations
    realisations = realisation.check_count(study.get("realisations", 0), study_path)
    base_path = (study_path.parent / study["base"]).resolve()
    base_text = base_path.read_text()
    out = []
    for case, edits in study["cases"].items():
        for method in study.get("methods", [None]):
            for n in range(1, realisations + 1) if realisations else [None]:
                doc = tomllib.loads(base_text)
                material_edits = {}
                for path, value in {**study.get("set", {}), **edits}.items():
                    if path.startswith(MATERIAL_EDIT):
                        material_edits[path[len(MATERIAL_EDIT):]] = copy.deepcopy(value)
                    else:
                        set_path(doc, path, copy.deepcopy(value))
                name = "_".join(str(p) for p in (case, method, n) if p is not None)
                if method is not None:
                    set_path(doc, "particles.method", method)
                doc.setdefault("scene", {})["name"] = name
                materials = realisation.apply(doc, n, base_path.parent, material_edits,
                                              f"{study_path}: case {case}")
                out.append((name, case, method, n, doc, materials))
    return study, out


def score(path, realisation=0, lattice="hex"):
    """The study row of one run file: the last snapshot's metrics, the fastest speeds, and the
    main cracks' alignment with the rows of the realisation's lattice."""
    rows = fracture.run_metrics(path)
    last = dict(rows[-1])
    last["lattice_rotation_deg"] = lattice_rotation_deg(realisation, lattice)
    last["row_alignment"] = row_alignment(last["directions_deg"], last["lattice_rotation_deg"])
    acc = fracture.acceptance(rows)
    last["max_tip_speed"] = acc["max_tip_speed"]
    last["max_front_speed"] = acc["max_front_speed"]
    last["passes"] = int(all(acc[k] for k in ("tip_speed_below_rayleigh",
                                                "main_cracks_within_20deg",
                                                "sector_ratio_at_least_3",
                                                "no_far_off_axis_cracks")))
    return last


def read_rows(path):
    """The rows of an earlier study.csv (none if it does not exist), with the columns the
    summary uses as numbers and the crack directions as a list again."""
    path = Path(path)
    if not path.exists():
        return []
    rows = []
    with open(path, newline="") as f:
        for r in csv.DictReader(f):
            for c in COLUMNS + ("passes", "realisation", "lattice_rotation_deg"):
                if c in r:
                    r[c] = _number(r[c])
            r["directions_deg"] = _floats(r.get("directions_deg", ""))
            r.setdefault("lattice_rotation_deg", lattice_rotation_deg(int(r["realisation"])))
            rows.append(r)
    return rows


def _number(text):
    """A study.csv cell as written: an int stays an int (so a rewritten file keeps its text)."""
    if text in ("", "nan"):
        return math.nan
    return int(text) if text.lstrip("-").isdigit() else float(text)


def _floats(text):
    text = text.strip().strip("[]")
    return [float(x) for x in text.replace(";", ",").split(",") if x.strip()]


def _stats(values):
    """(mean, min, max) of the finite values; NaN when there are none (no main cracks)."""
    v = np.asarray(values, dtype=float)
    v = v[np.isfinite(v)]
    if len(v) == 0:
        return (math.nan,) * 3
    return float(v.mean()), float(v.min()), float(v.max())


def summary(rows):
    """(case, method) -> {column: (mean, min, max)} over the realisations."""
    groups = {}
    for r in rows:
        groups.setdefault((r["case"], r["method"]), []).append(r)
    out = {}
    for key, members in groups.items():
        out[key] = {c: _stats([m[c] for m in members]) for c in COLUMNS + ("passes",)}
        relative = [d - m["lattice_rotation_deg"] for m in members for d in m["directions_deg"]]
        out[key]["pooled_alignment"] = (row_alignment(relative, 0.0), len(relative))
        out[key]["runs"] = len(members)
    return out


def _fmt(stat, scale=1.0, digits=0):
    mean, lo, hi = (scale * v for v in stat)
    if math.isclose(lo, hi):
        return f"{mean:.{digits}f}"
    return f"{mean:.{digits}f} ({lo:.{digits}f}-{hi:.{digits}f})"


def main(argv=None):
    ap = batch_parser("fracture_study", __doc__, "study")
    ap.add_argument("--only", nargs="+", help="run only these cases")
    ap.add_argument("--realisations", type=int, metavar="N",
                    help="realisations 1..N of every case (default: the study file's)")
    args = ap.parse_args(argv)

    study, todo = runs(args.study, args.realisations)
    if args.only:
        missing = set(args.only) - {t[1] for t in todo}
        if missing:
            sys.exit(f"fracture_study: no case {sorted(missing)} in {args.study}")
        todo = [t for t in todo if t[1] in args.only]
    out_dir = Path(args.output or study.get("output", "out/fracture_study"))
    out_dir.mkdir(parents=True, exist_ok=True)
    binary = blastsph_binary(args.bin)
    rows = []
    for name, case, method, n, doc, materials in todo:
        config = out_dir / f"{name}.toml"
        if materials is not None:
            mpath = out_dir / f"{name}_materials.toml"
            mpath.write_text(materials)
            doc["scene"]["materials"] = str(mpath.resolve())
        config.write_text(f"# run {name} of the study {args.study}\n" + dumps(doc))
        if args.dry_run:
            continue
        if not args.collect_only:
            if not Path(binary).exists():
                sys.exit(f"fracture_study: blastsph binary {binary} not found (set --bin or BLASTSPH_BIN)")
            run_case(binary, config, out_dir / f"{name}.h5", int(study.get("ranks", 2)), args.mpirun)
        row = {"run": name, "case": case, "method": method or "", "realisation": n or 0}
        lattice = doc.get("particles", {}).get("lattice", "hex") if method != "adaptive" else "hex"
        row.update(score(out_dir / f"{name}.h5", n or 0, lattice))
        rows.append(row)
    if args.dry_run:
        print(f"wrote {len(todo)} run configs in {out_dir}")
        return
    keys = ["run", "case", "method", "realisation", "passes", *COLUMNS, "time",
            "axis_sides_with_a_crack", "off_axis_deg", "directions_deg", "lengths_mm"]
    if args.only:
        # The other cases' rows of an earlier study.csv are kept (in the study's order).
        kept = [r for r in read_rows(out_dir / "study.csv") if r["case"] not in args.only]
        order = {t[0]: i for i, t in enumerate(runs(args.study, args.realisations)[1])}
        rows = sorted(kept + rows, key=lambda r: order.get(r["run"], len(order)))
    with open(out_dir / "study.csv", "w", newline="") as f:
        w = csv.DictWriter(f, fieldnames=keys, extrasaction="ignore")
        w.writeheader()
        w.writerows(rows)
    print("| case | method | runs | main cracks | off-axis > 20° | broken shaped / perp. "
          "(24-100 mm) | broken > 100 mm off-axis | tip speed max (m/s) | passes | "
          "row alignment (cracks) |")
    print("|---|---|---|---|---|---|---|---|---|---|")
    for (case, method), s in summary(rows).items():
        print(f"| {case} | {method} | {s['runs']} | {_fmt(s['main_cracks'])} | "
              f"{_fmt(s['main_cracks_off_axis_over_20deg'])} | "
              f"{_fmt(s['cracked_fraction_shaped'], digits=3)} / "
              f"{_fmt(s['cracked_fraction_perpendicular'], digits=3)} | "
              f"{_fmt(s['cracked_beyond_100mm_off_axis'])} | {_fmt(s['max_tip_speed'])} | "
              f"{int(s['passes'][0] * s['runs'])}/{s['runs']} | "
              f"{s['pooled_alignment'][0]:.2f} ({s['pooled_alignment'][1]}) |")
    print(out_dir / "study.csv")


if __name__ == "__main__":
    main()
