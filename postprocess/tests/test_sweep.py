"""Sweep driver: case configs, hole re-spacing, and the whole run-and-collect loop with a
stand-in binary that writes synthetic presplit runs whose cracks have a known length."""

import csv
import os
import tomllib
from pathlib import Path

import pytest

from postprocess import sweep
from postprocess.tests.figure_data import capture_savefig
from postprocess.tests.standins import FAKE_MPIRUN, FAKE_RUN_PRELUDE, script
from postprocess.scene import parse_scene
from postprocess.toml_writer import dumps
from postprocess.units import si

CONFIGS = Path(__file__).resolve().parents[2] / "configs"
REPO = CONFIGS.parent


def _sweep_file(tmp_path, parameter, values, extra=""):
    path = tmp_path / "sweep.toml"
    vals = ", ".join(f'"{v}"' if isinstance(v, str) else str(v) for v in values)
    path.write_text(f'base = "{CONFIGS / "presplit_3holes.toml"}"\nparameter = "{parameter}"\n'
                    f'values = [{vals}]\noutput = "{tmp_path / "out"}"\nranks = 2\n{extra}')
    return path


def test_hole_spacing_moves_holes_domain_and_midway_gauges(tmp_path):
    _, cases = sweep.case_configs(_sweep_file(tmp_path, "hole_spacing", ["300 mm", "700 mm"]))
    first, second = cases
    n300, v300, d300, d700 = first.name, first.value, first.doc, second.doc
    assert (n300, v300) == ("hole_spacing_300mm", "300 mm")
    s = parse_scene(dumps(d700))
    assert [h.centre for h in s.holes] == [pytest.approx((-0.7, 0.0)), (0.0, 0.0),
                                          pytest.approx((0.7, 0.0))]
    # Base: holes at +-500 mm in a +-750 mm domain: the 250 mm margins stay.
    assert s.domain[0] == pytest.approx((-0.95, -0.25)) and s.domain[1] == pytest.approx((0.95, 0.25))
    assert s.gauge("midway_01").at == pytest.approx((-0.35, 0.0))
    assert s.gauge("midway_12").at == pytest.approx((0.35, 0.0))
    assert s.gauge("other").at == pytest.approx((0.0, 0.1))  # not a midway gauge: unchanged
    assert parse_scene(dumps(d300)).holes[2].centre == pytest.approx((0.3, 0.0))


def test_fixed_gauges_are_re_spaced_per_case(tmp_path):
    # Gauges given in [set] (as in configs/sweep_spacing.toml) must move with each case's
    # holes, not with the last case's.
    extra = ('[set]\n"run.gauges" = [{ name = "midway_01", at = ["-250 mm", "0 mm"] },'
             ' { name = "midway_12", at = ["250 mm", "0 mm"] }]\n')
    _, cases = sweep.case_configs(_sweep_file(tmp_path, "hole_spacing", ["300 mm", "700 mm"], extra))
    midway = [parse_scene(dumps(c.doc)).gauge("midway_12").at for c in cases]
    assert midway == [pytest.approx((0.15, 0.0)), pytest.approx((0.35, 0.0))]


def test_dotted_parameter_fixed_edits_and_materials_path(tmp_path):
    extra = '[set]\n"particles.spacing" = "2 mm"\n"run.end_time" = "0.1 ms"\n'
    _, cases = sweep.case_configs(_sweep_file(tmp_path, "holes.direction", ["0 deg", "90 deg"], extra))
    doc = cases[1].doc
    assert [h["direction"] for h in doc["holes"]] == ["90 deg"] * 3
    assert doc["particles"]["spacing"] == "2 mm" and doc["run"]["end_time"] == "0.1 ms"
    assert Path(doc["scene"]["materials"]) == (CONFIGS / "materials.toml").resolve()
    assert Path(doc["scene"]["materials"]).exists()
    assert cases[1].name == "holes_direction_90deg" and cases[1].realisation == 0
    assert cases[1].materials is None  # no realisation: the base materials file serves


def test_missing_keys_are_named(tmp_path):
    path = tmp_path / "bad.toml"
    path.write_text('base = "x.toml"\nvalues = [1]\n')
    with pytest.raises(ValueError, match="parameter"):
        sweep.case_configs(path)


def test_unknown_keys_and_bad_realisations_are_named(tmp_path):
    with pytest.raises(ValueError, match=r"unknown keys \['realisation'\]"):
        sweep.case_configs(_sweep_file(tmp_path, "hole_spacing", ["300 mm"], "realisation = 3\n"))
    for bad in ("-1", "2.5", "true", '"3"'):
        with pytest.raises(ValueError, match=f"realisations = .* must be an integer >= 0"):
            sweep.case_configs(_sweep_file(tmp_path, "hole_spacing", ["300 mm"],
                                           f"realisations = {bad}\n"))


def test_realisations_perturb_layout_and_flaws_of_every_value(tmp_path):
    _, cases = sweep.case_configs(_sweep_file(tmp_path, "hole_spacing", ["200 mm", "250 mm"],
                                              "realisations = 3\n"))
    assert [c.name for c in cases] == [f"hole_spacing_{v}mm_{n}" for v in (200, 250)
                                       for n in (1, 2, 3)]
    assert [c.realisation for c in cases] == [1, 2, 3, 1, 2, 3]
    for c in cases:
        assert c.doc["particles"]["realisation"] == c.realisation
        rock = c.doc["fill"]["rock"]
        assert tomllib.loads(c.materials)[rock]["flaw_seed"] == c.realisation
    # Realisations of one value share the geometry.
    assert cases[0].doc["holes"] == cases[2].doc["holes"] != cases[3].doc["holes"]
    # The command line's count overrides the file's.
    _, cases = sweep.case_configs(_sweep_file(tmp_path, "hole_spacing", ["200 mm"],
                                              "realisations = 3\n"), realisations=0)
    assert [(c.name, c.realisation) for c in cases] == [("hole_spacing_200mm", 0)]


FAKE_BLASTSPH = FAKE_RUN_PRELUDE + r'''
centres = [h.centre for h in scene.holes]
x = synthetic.rock_around_holes((x0, y0), (x1, y1), dx, centres)
d = np.zeros(len(x))
for c in centres:  # cracks 100 mm long from each hole wall, both ways along the line
    for angle in (0.0, 180.0):
        d[synthetic.paint_crack(x, c, angle, 0.0, 0.124, 0.6 * dx)] = 1.0
synthetic.write_run(args[3], text, [(1e-4, 10, synthetic.snapshot_columns(x, d))])
'''



def _stand_in_sweep(tmp_path, monkeypatch, extra=""):
    """A 200 mm / 400 mm hole-spacing sweep at 4 mm on a thin strip, run by the stand-in
    binary and launcher: (sweep.main with the stand-ins' arguments, the saved figures)."""
    extra += ('[set]\n"particles.spacing" = "4 mm"\n"domain.lo" = ["-700 mm", "-40 mm"]\n'
              '"domain.hi" = ["700 mm", "40 mm"]\n')
    path = _sweep_file(tmp_path, "hole_spacing", ["200 mm", "400 mm"], extra)
    fake = script(tmp_path / "blastsph", FAKE_BLASTSPH)
    mpirun = script(tmp_path / "mpirun", FAKE_MPIRUN)
    monkeypatch.setenv("PYTHONPATH", str(REPO) + os.pathsep + os.environ.get("PYTHONPATH", ""))
    saved = capture_savefig(monkeypatch)
    return (lambda *more: sweep.main([str(path), "--bin", str(fake), "--mpirun", str(mpirun),
                                      *more])), saved


def test_sweep_runs_every_case_and_collects_the_connection_ratio(tmp_path, monkeypatch):
    run, saved = _stand_in_sweep(tmp_path, monkeypatch)
    run()
    rows = list(csv.DictReader(open(tmp_path / "out" / "sweep.csv")))
    assert [r["case"] for r in rows] == ["hole_spacing_200mm", "hole_spacing_400mm"]
    # Wall-to-wall line s - 48 mm, 2 x 100 mm of it cracked: 200 mm cuts through, 400 mm
    # is cracked over 200/352 of the way.
    close, far = rows
    dx = 0.004
    assert float(close["connection_ratio_min"]) == pytest.approx(1.0, abs=dx / 0.152)
    assert close["all_cut_through"] == "1"
    assert float(far["connection_ratio_mean"]) == pytest.approx(200 / 352, abs=dx / 0.352)
    assert far["all_cut_through"] == "0" and far["pairs_cut_through"] == "0"
    # The figure plots the table: mean and worst ratio per case, filled where all cut through.
    ((fig, png),) = saved
    assert Path(png) == tmp_path / "out" / "sweep.png" and Path(png).exists()
    mean, low, *markers = fig.axes[0].get_lines()
    assert list(mean.get_xdata()) == [200.0, 400.0]
    assert list(mean.get_ydata()) == [float(close["connection_ratio_mean"]),
                                      float(far["connection_ratio_mean"])]
    assert list(low.get_ydata()) == [float(close["connection_ratio_min"]),
                                     float(far["connection_ratio_min"])]
    filled = [m.get_markerfacecolor() != "white" for m in markers[:2]]
    assert filled == [True, False]
    written = tomllib.loads((tmp_path / "out" / "hole_spacing_400mm.toml").read_text())
    assert si(written["holes"][0]["centre"][0]) == pytest.approx(-0.4)


def test_only_runs_the_named_values_and_collect_keeps_every_run(tmp_path, monkeypatch, capsys):
    run, _ = _stand_in_sweep(tmp_path, monkeypatch, "realisations = 2\n")
    with pytest.raises(SystemExit, match="not in values"):
        run("--only", "300 mm")
    run("--only", "400 mm")
    out = tmp_path / "out"
    assert sorted(p.name for p in out.glob("*.h5")) == ["hole_spacing_400mm_1.h5",
                                                        "hole_spacing_400mm_2.h5"]
    assert "not run yet (no run file): hole_spacing_200mm_1 hole_spacing_200mm_2" in capsys.readouterr().out
    # The realisation's materials copy is what the run config names.
    written = tomllib.loads((out / "hole_spacing_400mm_2.toml").read_text())
    assert Path(written["scene"]["materials"]) == out / "hole_spacing_400mm_2_materials.toml"
    assert written["particles"]["realisation"] == 2
    run("--only", "200 mm")
    rows = list(csv.DictReader(open(out / "sweep.csv")))
    assert [(r["case"], r["realisation"]) for r in rows] == [
        ("hole_spacing_200mm_1", "1"), ("hole_spacing_200mm_2", "2"),
        ("hole_spacing_400mm_1", "1"), ("hole_spacing_400mm_2", "2")]
    table = sweep.summary_table(rows)
    assert "| 200 mm | 2 | 2 of 2 | 4 of 4 |" in table
    assert "| 400 mm | 2 | 0 of 2 | 0 of 4 |" in table
