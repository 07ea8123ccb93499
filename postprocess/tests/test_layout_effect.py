"""The layout comparison's permutation test on groups with known p-values."""

import math

from postprocess import layout_effect


def test_separated_groups_give_the_two_extreme_splits_of_all():
    # 5 and 5 fully separated: only the observed split and its mirror are as extreme,
    # 2 of C(10, 5) = 252.
    p = layout_effect.permutation_p([0, 0, 0, 0, 0], [1, 1, 1, 1, 1])
    assert math.isclose(p, 2 / 252), p


def test_equal_groups_cannot_be_told_apart():
    assert layout_effect.permutation_p([1, 2, 3], [1, 2, 3]) == 1.0


def test_sampled_splits_agree_with_the_exact_count(monkeypatch):
    a, b = [0, 1, 0, 2, 1, 3], [2, 3, 4, 2, 5, 3]
    exact = layout_effect.permutation_p(a, b)
    monkeypatch.setattr(layout_effect, "EXACT_SPLITS", 0)
    monkeypatch.setattr(layout_effect, "SAMPLED_SPLITS", 20_000)
    sampled = layout_effect.permutation_p(a, b)
    assert abs(sampled - exact) < 0.01, (sampled, exact)


def _row(case, method, main, ratio_perp, passes):
    return {"case": case, "method": method, "main_cracks": main,
            "main_cracks_off_axis_over_20deg": 0, "cracked_fraction_shaped": 0.12,
            "cracked_fraction_perpendicular": ratio_perp, "max_tip_speed": 2000.0,
            "passes": passes}


def test_compare_takes_the_cases_run_on_both_layouts():
    rows = ([_row("c", "lattice", 2, 0.06, 0) for _ in range(4)]
            + [_row("c", "adaptive", 2, 0.03, 1) for _ in range(4)]
            + [_row("lone", "lattice", 1, 0.05, 0) for _ in range(3)])
    out = layout_effect.compare(rows)
    assert list(out) == ["c"]
    n_lat, n_ada, table = out["c"]
    metrics = {label: (a, b, p) for label, a, b, p in table}
    assert (n_lat, n_ada) == (4, 4)
    assert metrics["main cracks"] == (2.0, 2.0, 1.0)
    a, b, p = metrics["sector ratio"]
    assert math.isclose(a, 2.0) and math.isclose(b, 4.0) and math.isclose(p, 2 / 70)
