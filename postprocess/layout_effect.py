"""Does the layout change the fracture? Per case of a fracture study's study.csv, the lattice
and the adaptive realisations compared metric by metric: the two means and the two-sided
permutation p-value of their difference (every split of the pooled runs into two groups of
the same sizes when there are at most `EXACT_SPLITS` of them, else `SAMPLED_SPLITS` random
splits drawn with a fixed seed).

    python -m postprocess.layout_effect out/STUDY/study.csv

A p-value is the share of splits whose difference of means is at least as large (in
magnitude) as the observed one: a small p (below 0.05, say) says the layouts differ beyond
what relabelling the realisations gives; a large p says the ensemble cannot tell them apart.
"""

import argparse
import itertools
import math

import numpy as np

from .fracture_study import read_rows

EXACT_SPLITS = 200_000
SAMPLED_SPLITS = 100_000

# (label, function of a study.csv row)
METRICS = (
    ("main cracks", lambda r: r["main_cracks"]),
    ("off-axis > 20°", lambda r: r["main_cracks_off_axis_over_20deg"]),
    ("broken shaped", lambda r: r["cracked_fraction_shaped"]),
    ("broken perpendicular", lambda r: r["cracked_fraction_perpendicular"]),
    ("sector ratio", lambda r: r["cracked_fraction_shaped"] / r["cracked_fraction_perpendicular"]
     if r["cracked_fraction_perpendicular"] > 0 else math.inf),
    ("tip speed max", lambda r: r["max_tip_speed"]),
    ("passes", lambda r: r["passes"]),
)


def permutation_p(a, b, seed=0):
    """Two-sided permutation p-value of mean(a) - mean(b)."""
    a, b = np.asarray(a, dtype=float), np.asarray(b, dtype=float)
    pooled = np.concatenate([a, b])
    n, k = len(pooled), len(a)
    observed = abs(a.mean() - b.mean())
    total = pooled.sum()
    if math.comb(n, k) <= EXACT_SPLITS:
        sums = np.array([pooled[list(c)].sum() for c in itertools.combinations(range(n), k)])
    else:
        rng = np.random.default_rng(seed)
        sums = np.array([pooled[rng.permutation(n)[:k]].sum() for _ in range(SAMPLED_SPLITS)])
    diffs = np.abs(sums / k - (total - sums) / (n - k))
    # A tolerance for round-off: a split equal to the observed one counts as "as large".
    return float(np.mean(diffs >= observed - 1e-12 * max(1.0, observed)))


def compare(rows):
    """case -> [(metric, lattice mean, adaptive mean, p)] for the cases run on both layouts."""
    out = {}
    for case in dict.fromkeys(r["case"] for r in rows):
        lat = [r for r in rows if r["case"] == case and r["method"] == "lattice"]
        ada = [r for r in rows if r["case"] == case and r["method"] == "adaptive"]
        if len(lat) < 2 or len(ada) < 2:
            continue
        table = []
        for label, f in METRICS:
            a, b = [f(r) for r in lat], [f(r) for r in ada]
            if not all(math.isfinite(v) for v in a + b):
                table.append((label, float(np.mean(a)), float(np.mean(b)), math.nan))
                continue
            table.append((label, float(np.mean(a)), float(np.mean(b)), permutation_p(a, b)))
        out[case] = (len(lat), len(ada), table)
    return out


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("study_csv", help="study.csv of postprocess.fracture_study")
    args = ap.parse_args(argv)
    result = compare(read_rows(args.study_csv))
    if not result:
        raise SystemExit(f"layout_effect: no case of {args.study_csv} has >= 2 runs on both layouts")
    for case, (n_lat, n_ada, table) in result.items():
        print(f"{case}: {n_lat} lattice, {n_ada} adaptive runs")
        print("| metric | lattice mean | adaptive mean | permutation p |")
        print("|---|---|---|---|")
        for label, a, b, p in table:
            print(f"| {label} | {a:.3g} | {b:.3g} | {p:.3f} |")


if __name__ == "__main__":
    main()
