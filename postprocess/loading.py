"""Loading probe: how hard the charge pushes on the rock, by angle from the shaped axis.

    python -m postprocess.loading CONFIG [--spacing "2 mm"] [--end-time "0.03 ms"]
                                  [--method adaptive] [--ranks 2] [--out DIR]
    python -m postprocess.loading --report RUN.h5

The first form writes CONFIG with gauge rings added (first rock particle outside the wall,
50 mm and 100 mm from the hole centre, at 0, 15, ..., 90 deg from the shaped axis), runs it
(`mpirun -n RANKS blastsph generate` then `run`; binary from --bin, BLASTSPH_BIN or
target/release/blastsph) and prints the report. The report gives, per radius and angle: the
peak radial compression -sigma_r, its arrival time (first reaching 10 % of the peak), the peak
hoop tension sigma_theta, and the peak von Mises stress, from the gauges' full stress every
step (sigma = -p I + s is what the gauge records as its stress).
"""

import argparse
import math
import os
import shlex
import subprocess
import sys
import tomllib
from pathlib import Path

import numpy as np

from . import launcher
from . import schema as S
from . import toml_writer
from .runfile import RunFile

ANGLES = (0, 15, 30, 45, 60, 75, 90)


def probe_gauges(hole_centre, hole_radius, direction, spacing):
    """(name, point) of every probe gauge, radii in metres."""
    radii = {"wall": hole_radius + 1.0 * spacing, "r50": 0.05, "r100": 0.1}
    out = []
    for label, r in radii.items():
        for a in ANGLES:
            t = direction + math.radians(a)
            out.append((f"probe_{label}_{a:02d}",
                        (hole_centre[0] + r * math.cos(t), hole_centre[1] + r * math.sin(t))))
    return out


def probe_config(config_path, spacing_m):
    """The config document with the probe gauges added (materials path made absolute)."""
    from .scene import parse_scene

    text = Path(config_path).read_text()
    doc = tomllib.loads(text)
    scene = parse_scene(text)
    hole = scene.holes[0]
    gauges = doc.setdefault("run", {}).setdefault("gauges", [])
    for name, (x, y) in probe_gauges(hole.centre, hole.radius, hole.direction, spacing_m):
        gauges.append({"name": name, "at": [f"{1e3 * x:.6f} mm", f"{1e3 * y:.6f} mm"]})
    sc = doc.setdefault("scene", {})
    if "materials" in sc:
        sc["materials"] = str((Path(config_path).parent / sc["materials"]).resolve())
    return doc


def polar(stress, x, y):
    """(sigma_r, sigma_theta) of rows of gauge stress (xx, yy, xy, zz) at angle atan2(y, x)."""
    t = math.atan2(y, x)
    c, s = math.cos(t), math.sin(t)
    sxx, syy, sxy = stress[:, 0], stress[:, 1], stress[:, 2]
    sr = c * c * sxx + s * s * syy + 2 * c * s * sxy
    st = s * s * sxx + c * c * syy - 2 * c * s * sxy
    return sr, st


def report(run_path):
    rows = []
    with RunFile(run_path) as run:
        hole = run.scene.holes[0]
        for gauge in sorted(run.gauge_ids):
            if not gauge.startswith("probe_"):
                continue
            series = run.series(S.gauge_series(gauge))
            t = series[S.SERIES_TIME]
            stress = np.stack([series[c] for c in ("sxx", "syy", "sxy", "szz")], axis=1)
            at = np.asarray(run.scene.gauge(gauge).at) - np.asarray(hole.centre)
            sr, st = polar(stress, at[0], at[1])
            compression = -sr
            peak = float(compression.max())
            arrival = float(t[np.argmax(compression >= 0.1 * peak)]) if peak > 0 else math.nan
            _, label, angle = gauge.split("_")
            rows.append({
                "radius": label,
                "angle": int(angle),
                "peak_radial_compression": peak,
                "arrival": arrival,
                "peak_hoop_tension": float(st.max()),
                "peak_von_mises": float(series[S.GAUGE_VON_MISES].max()),
            })
    return rows


def print_report(rows):
    print(f"{'radius':>6} {'angle':>5} {'-sr peak/MPa':>13} {'arrival/us':>10} "
          f"{'s_theta peak/MPa':>16} {'von Mises/MPa':>13}")
    for r in sorted(rows, key=lambda r: ({"wall": 0, "r50": 1, "r100": 2}[r["radius"]], r["angle"])):
        print(f"{r['radius']:>6} {r['angle']:5d} {1e-6 * r['peak_radial_compression']:13.1f} "
              f"{1e6 * r['arrival']:10.2f} {1e-6 * r['peak_hoop_tension']:16.1f} "
              f"{1e-6 * r['peak_von_mises']:13.1f}")


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("config", nargs="?", help="scene config to probe")
    ap.add_argument("--report", help="only report the probe gauges of this run file")
    ap.add_argument("--spacing", default="2 mm")
    ap.add_argument("--end-time", default="0.03 ms")
    ap.add_argument("--method", default="adaptive")
    ap.add_argument("--ranks", type=int, default=2)
    ap.add_argument("--out", default="out/loading")
    ap.add_argument("--bin", help="blastsph binary (default: $BLASTSPH_BIN or target/release/blastsph)")
    args = ap.parse_args(argv)
    if args.report:
        print_report(report(args.report))
        return
    if not args.config:
        ap.error("give a CONFIG to probe, or --report RUN.h5")
    from .units import si

    binary = args.bin or os.environ.get("BLASTSPH_BIN") or "target/release/blastsph"
    if not Path(binary).exists():
        sys.exit(f"loading: blastsph binary {binary} not found (set --bin or BLASTSPH_BIN)")
    out = Path(args.out)
    out.mkdir(parents=True, exist_ok=True)
    doc = probe_config(args.config, si(args.spacing, "length"))
    cfg = out / "probe.toml"
    cfg.write_text(toml_writer.dumps(doc))
    env = launcher.env()
    mpirun = launcher.mpirun(args.ranks) + [binary]
    common = ["--method", args.method, "--spacing", args.spacing, "--quiet"]
    for cmd in (mpirun + ["generate", str(cfg), "-o", str(out / "layout.h5")] + common,
                mpirun + ["run", str(cfg), "--layout", str(out / "layout.h5"), "--end-time",
                          args.end_time, "-o", str(out / "probe.h5")] + common):
        print("+", " ".join(shlex.quote(c) for c in cmd), flush=True)
        subprocess.run(cmd, check=True, env=env)
    print_report(report(out / "probe.h5"))


if __name__ == "__main__":
    main()
