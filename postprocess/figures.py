"""Every figure of one run file, written next to it:
`python -m postprocess.figures OUT.h5` (crack map, motion/damage, stress fields, gauges)."""

import argparse

from . import crack_map, gauges, motion, stress_field
from .runfile import RunFile


def all_figures(path):
    with RunFile(path) as run:
        return [crack_map.plot(run), motion.plot(run), stress_field.plot(run), gauges.plot(run)]


def main(argv=None):
    ap = argparse.ArgumentParser(prog="python -m postprocess.figures", description=__doc__)
    ap.add_argument("runs", nargs="+", help="HDF5 run files")
    args = ap.parse_args(argv)
    for path in args.runs:
        for png in all_figures(path):
            print(png)


if __name__ == "__main__":
    main()
