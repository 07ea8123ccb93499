"""Fracture acceptance metrics and the loading probe's geometry on synthetic inputs with
known answers."""

import math

import numpy as np

from postprocess import fracture, loading, synthetic
from postprocess import schema as S

DX = 0.002
HALF = 0.16


def _run(tmp_path, crack_sets):
    """A run with a snapshot every 10 us; crack_sets[k] paints snapshot k's cracks as
    (angle deg, r_to m) radial bands from the wall."""
    config = synthetic.config_text([(0, 0, 0.0)], DX * 1e3, HALF * 1e3)
    x = synthetic.rock_around_holes((-HALF, -HALF), (HALF, HALF), DX, [(0.0, 0.0)])
    snaps = []
    for k, cracks in enumerate(crack_sets):
        d = np.zeros(len(x))
        for angle, r_to in cracks:
            d[synthetic.paint_crack(x, (0, 0), angle, 0.0, r_to, 0.6 * DX)] = 1.0
        snaps.append((k * 1e-5, 10 * k, synthetic.snapshot_columns(x, d)))
    return synthetic.write_run(tmp_path / "run.h5", config, snaps)


def test_two_cracks_on_the_axis_pass_the_acceptance(tmp_path):
    # Cracks along 0 and 180 deg growing 24 -> 40 -> 60 -> 80 mm in 10 us steps: <= 2 km/s.
    path = _run(tmp_path, [[], [(0, 0.04), (180, 0.04)], [(0, 0.06), (180, 0.06)],
                           [(0, 0.08), (180, 0.08)]])
    rows = fracture.run_metrics(path)
    last = rows[-1]
    assert last["main_cracks"] == 2 and last["main_cracks_off_axis_over_20deg"] == 0
    assert last["axis_sides_with_a_crack"] == 2
    assert abs(rows[3]["front_speed"] - 2000.0) < 2 * DX / 1e-5
    assert last["cracked_fraction_perpendicular"] == 0.0
    assert math.isnan(last["shear_share_annulus"])  # no flaw damage in the file
    acc = fracture.acceptance(rows)
    assert all(acc[k] for k in ("front_speed_below_rayleigh", "main_cracks_within_20deg",
                                "sector_ratio_at_least_3", "no_far_off_axis_cracks")), acc


def test_a_fast_front_and_off_axis_cracks_fail_it(tmp_path):
    # A crack at 90 deg from 0 to 150 mm in 10 us (> 10 km/s) and one on one side of the axis.
    path = _run(tmp_path, [[], [(90, 0.15), (0, 0.06)], [(90, 0.15), (0, 0.07)]])
    rows = fracture.run_metrics(path)
    acc = fracture.acceptance(rows)
    assert not acc["front_speed_below_rayleigh"]
    assert not acc["main_cracks_within_20deg"]
    assert not acc["no_far_off_axis_cracks"]
    assert rows[-1]["cracked_beyond_100mm_off_axis"] > 0


def test_the_tip_is_the_wall_connected_crack_not_rock_broken_ahead(tmp_path):
    # A crack along 0 deg growing 24 -> 60 mm, and at 20 us a detached band at 90 deg from
    # 100 to 150 mm: the broken-rock front jumps to 150 mm (> 5 km/s), the tip stays at 60 mm.
    config = synthetic.config_text([(0, 0, 0.0)], DX * 1e3, HALF * 1e3)
    x = synthetic.rock_around_holes((-HALF, -HALF), (HALF, HALF), DX, [(0.0, 0.0)])
    snaps = []
    for k, (r_to, detached) in enumerate([(0.0, False), (0.05, False), (0.06, True)]):
        d = np.zeros(len(x))
        if r_to:
            d[synthetic.paint_crack(x, (0, 0), 0, 0.0, r_to, 0.6 * DX)] = 1.0
        if detached:
            d[synthetic.paint_crack(x, (0, 0), 90, 0.1, 0.15, 0.6 * DX)] = 1.0
        snaps.append((k * 1e-5, 10 * k, synthetic.snapshot_columns(x, d)))
    rows = fracture.run_metrics(synthetic.write_run(tmp_path / "run.h5", config, snaps))
    last = rows[-1]
    assert abs(last["front_radius"] - 0.15) < 2 * DX
    assert abs(last["tip_radius"] - 0.06) < 2 * DX, last["tip_radius"]
    assert last["front_speed"] > 5000.0
    assert abs(last["tip_speed"] - 1000.0) < 2 * DX / 1e-5
    acc = fracture.acceptance(rows)
    assert acc["tip_speed_below_rayleigh"] and not acc["front_speed_below_rayleigh"]


def test_polar_stress_rotates_uniaxial_tension():
    # sigma_xx = 5: at 0 deg it is radial, at 90 deg it is hoop; at 45 deg half of each.
    s = np.array([[5.0, 0.0, 0.0, 0.0]])
    for (x, y), (sr, st) in [((1, 0), (5, 0)), ((0, 1), (0, 5)), ((1, 1), (2.5, 2.5))]:
        r, t = loading.polar(s, x, y)
        assert abs(r[0] - sr) < 1e-12 and abs(t[0] - st) < 1e-12


def test_probe_gauges_ring_the_hole_along_the_axis():
    g = dict(loading.probe_gauges((0.1, 0.0), 0.024, math.radians(30.0), 0.002))
    assert len(g) == 3 * len(loading.ANGLES)
    x, y = g["probe_r50_00"]
    assert abs(math.hypot(x - 0.1, y) - 0.05) < 1e-12
    assert abs(math.degrees(math.atan2(y, x - 0.1)) - 30.0) < 1e-9
    x, y = g["probe_wall_90"]
    assert abs(math.hypot(x - 0.1, y) - 0.026) < 1e-12


def test_the_shear_share_counts_cracked_rock_its_flaws_did_not_break(tmp_path):
    # Two equal cracks along the axis; the flaws broke the one at 0 deg (tensile damage 1),
    # JH-2's shear damage the one at 180 deg: half the cracked annulus is the shear share.
    config = synthetic.config_text([(0, 0, 0.0)], DX * 1e3, HALF * 1e3)
    x = synthetic.rock_around_holes((-HALF, -HALF), (HALF, HALF), DX, [(0.0, 0.0)])
    d, dt = np.zeros(len(x)), np.zeros(len(x))
    east = synthetic.paint_crack(x, (0, 0), 0, 0.0, 0.08, 0.6 * DX)
    d[east] = dt[east] = 1.0
    d[synthetic.paint_crack(x, (0, 0), 180, 0.0, 0.08, 0.6 * DX)] = 1.0
    columns = synthetic.snapshot_columns(x, d)
    columns["tensile_damage"] = dt
    path = synthetic.write_run(tmp_path / "run.h5", config, [(1e-5, 10, columns)])
    row = fracture.run_metrics(path)[-1]
    assert 0.45 < row["shear_share_annulus"] < 0.55, row["shear_share_annulus"]
    assert row["shear_share_far"] == 0.0  # nothing cracked beyond 100 mm


def test_the_ring_profile_counts_the_perpendicular_bands(tmp_path):
    # A crack at 90 deg from the wall to 30 mm: the perpendicular bands out to 30 mm hold some
    # cracked rock, those beyond none; a crack along the axis is outside the sector.
    path = _run(tmp_path, [[(90, 0.03), (0, 0.08)]])
    with fracture.RunFile(path) as run:
        bands = fracture.ring_profile(run.snapshot(0), run.scene, run.rock_index())
    assert [round(1e3 * a) for a, *_ in bands] == [24, 26, 28, 30, 35, 40]
    inner = [f for a, _, f, _ in bands if a < 0.029]
    assert all(0.0 < f < 1.0 for f in inner), bands
    assert all(f == 0.0 for a, _, f, _ in bands if a >= 0.030), bands
    # The synthetic cracks read 1 (tension) and carry no flaw damage: not told apart.
    assert all(math.isnan(s) for *_, s in bands)


def test_the_crack_cause_code_gives_the_shear_share(tmp_path):
    # Two equal cracks along the axis, one recorded as broken in tension (1), the other by
    # JH-2's damage law (2), both with the flaws' tensile damage at 1 (it kept growing after
    # the break): the code, not the tensile damage, decides, and half is the shear share.
    config = synthetic.config_text([(0, 0, 0.0)], DX * 1e3, HALF * 1e3)
    x = synthetic.rock_around_holes((-HALF, -HALF), (HALF, HALF), DX, [(0.0, 0.0)])
    d = np.zeros(len(x))
    east = synthetic.paint_crack(x, (0, 0), 0, 0.0, 0.08, 0.6 * DX)
    west = synthetic.paint_crack(x, (0, 0), 180, 0.0, 0.08, 0.6 * DX)
    d[east] = d[west] = 1.0
    columns = synthetic.snapshot_columns(x, d)
    columns[S.CRACK] = np.where(west, 2.0, columns[S.CRACK])
    columns["tensile_damage"] = d.copy()
    path = synthetic.write_run(tmp_path / "run.h5", config, [(1e-5, 10, columns)])
    row = fracture.run_metrics(path)[-1]
    assert 0.45 < row["shear_share_annulus"] < 0.55, row["shear_share_annulus"]


def test_the_tension_sector_ratio_leaves_out_what_the_damage_law_broke(tmp_path):
    # Cracks along the axis both ways broken in tension, and one at 90 deg broken by the
    # damage law: the acceptance's ratio counts the 90 deg crack, the tension-only one not.
    config = synthetic.config_text([(0, 0, 0.0)], DX * 1e3, HALF * 1e3)
    x = synthetic.rock_around_holes((-HALF, -HALF), (HALF, HALF), DX, [(0.0, 0.0)])
    d = np.zeros(len(x))
    for angle in (0, 180):
        d[synthetic.paint_crack(x, (0, 0), angle, 0.0, 0.08, 0.6 * DX)] = 1.0
    north = synthetic.paint_crack(x, (0, 0), 90, 0.0, 0.04, 0.6 * DX)
    d[north] = 1.0
    columns = synthetic.snapshot_columns(x, d)
    columns[S.CRACK] = np.where(north, 2.0, columns[S.CRACK])
    columns["tensile_damage"] = np.where(north, 0.0, d)
    path = synthetic.write_run(tmp_path / "run.h5", config, [(1e-5, 10, columns)])
    row = fracture.run_metrics(path)[-1]
    assert 1.0 < row["sector_ratio"] < math.inf, row["sector_ratio"]
    assert row["tension_sector_ratio"] == math.inf
