"""Timing of the crack metrics on a large synthetic snapshot:
`python -m postprocess.bench_cracks [--spacing MM]` (default 1 mm over a 0.5 m block:
about 286 000 particles, a 35 mm crushed zone, five radial cracks to r = 200 mm and 5 %
randomly cracked specks)."""

import argparse
import time

import numpy as np

from . import cracks, synthetic
from .runfile import Snapshot
from .scene import parse_scene


def main(argv=None):
    ap = argparse.ArgumentParser(prog="python -m postprocess.bench_cracks", description=__doc__)
    ap.add_argument("--spacing", type=float, default=1.0, help="particle spacing, mm")
    args = ap.parse_args(argv)
    dx, half = args.spacing * 1e-3, 0.25
    x = synthetic.rock_around_holes((-half, -half), (half, half), dx, [(0.0, 0.0)])
    r = np.hypot(*x.T)
    damage = np.where(r < 0.035, 1.0, 0.2)
    for angle in (0, 60, 120, 180, 300):
        damage[synthetic.paint_crack(x, (0, 0), angle, 0.0, 0.2, 0.6 * dx)] = 1.0
    damage[np.random.default_rng(0).random(len(x)) < 0.05] = 1.0
    snap = Snapshot(7e-4, 1, synthetic.snapshot_columns(x, damage))
    scene = parse_scene(synthetic.config_text([(0, 0, 0)], args.spacing, 250))
    start = time.perf_counter()
    (hole,) = cracks.analyse(snap, scene, rock=0)
    elapsed = time.perf_counter() - start
    found = ", ".join(f"{c.length * 1e3:.0f} mm at {round(c.direction):d} deg" for c in hole.main_cracks)
    print(f"{len(x)} particles: {elapsed:.2f} s; crushed radius {hole.crushed_radius * 1e3:.0f} mm; "
          f"main cracks: {found}")


if __name__ == "__main__":
    main()
