"""Fracture study driver: run expansion (cases x methods x realisations, the flaw seed in a
materials copy), bad study files, and the run-and-score loop with a stand-in binary whose
cracks are known: a case with two axial cracks passes the acceptance, one with a
perpendicular crack does not."""

import csv
import os
import tomllib
from pathlib import Path

import pytest

from postprocess import fracture_study
from postprocess.tests.standins import FAKE_MPIRUN, FAKE_RUN_PRELUDE, script

CONFIGS = Path(__file__).resolve().parents[2] / "configs"
REPO = CONFIGS.parent

# Writes a single-hole run whose cracks depend on the tube wall: 8 mm (the base) gives two
# cracks along the axis to 80 mm; 4 mm adds one at 90 deg to 150 mm.
FAKE_BLASTSPH = FAKE_RUN_PRELUDE + r'''
x = synthetic.rock_around_holes((x0, y0), (x1, y1), dx, [(0.0, 0.0)])
snaps = [(0.0, 0, synthetic.snapshot_columns(x, np.zeros(len(x))))]
d = np.zeros(len(x))
for angle in (0.0, 180.0):
    d[synthetic.paint_crack(x, (0, 0), angle, 0.0, 0.08, 0.6 * dx)] = 1.0
if 'tube_wall = "4 mm"' in text:
    d[synthetic.paint_crack(x, (0, 0), 90.0, 0.0, 0.15, 0.6 * dx)] = 1.0
snaps.append((1e-4, 10, synthetic.snapshot_columns(x, d)))
synthetic.write_run(args[3], text, snaps)
'''



def _study(tmp_path, extra):
    path = tmp_path / "study.toml"
    path.write_text(f'base = "{CONFIGS / "single_hole.toml"}"\noutput = "{tmp_path / "out"}"\n'
                    f'ranks = 2\n{extra}')
    return path


def test_runs_expand_cases_methods_and_realisations(tmp_path):
    path = _study(tmp_path, 'methods = ["lattice", "adaptive"]\nrealisations = 2\n'
                  '[set]\n"particles.spacing" = "4 mm"\n'
                  '[cases.paper]\n[cases.thin]\n"charge.tube_wall" = "4 mm"\n')
    _, runs = fracture_study.runs(path)
    names = [r[0] for r in runs]
    assert names == ["paper_lattice_1", "paper_lattice_2", "paper_adaptive_1", "paper_adaptive_2",
                     "thin_lattice_1", "thin_lattice_2", "thin_adaptive_1", "thin_adaptive_2"]
    name, case, method, n, doc, materials = runs[5]
    assert (case, method, n) == ("thin", "lattice", 2)
    assert doc["particles"]["realisation"] == 2 and doc["particles"]["method"] == "lattice"
    assert doc["particles"]["spacing"] == "4 mm" and doc["charge"]["tube_wall"] == "4 mm"
    assert tomllib.loads(materials)["granite"]["flaw_seed"] == 2
    assert tomllib.loads(runs[0][5])["granite"]["weibull_m"] == 9.0
    # The command line's count overrides the file's.
    _, runs = fracture_study.runs(path, realisations=1)
    assert [r[0] for r in runs] == ["paper_lattice_1", "paper_adaptive_1", "thin_lattice_1",
                                    "thin_adaptive_1"]


def test_material_edits_go_into_a_materials_copy(tmp_path):
    path = _study(tmp_path, '[cases.paper]\n[cases.floor]\n"materials.granite.efmin" = 0.01\n'
                  '[cases.air]\n"fill.gap" = "air"\n')
    _, runs = fracture_study.runs(path)
    by_case = {r[1]: r for r in runs}
    assert by_case["paper"][5] is None and by_case["air"][5] is None
    assert by_case["air"][4]["fill"]["gap"] == "air"
    floor = tomllib.loads(by_case["floor"][5])
    assert floor["granite"]["efmin"] == 0.01 and "flaw_seed" not in floor["granite"]
    assert "materials" not in by_case["floor"][4] or "granite" not in by_case["floor"][4]["materials"]
    _, runs = fracture_study.runs(_study(tmp_path, '[cases.hydro]\n"materials.granite.tensile_failure"'
                                        ' = "hydro"\n"materials.granite.weibull_m" = "(none)"\n'))
    hydro = tomllib.loads(runs[0][5])["granite"]
    assert hydro["tensile_failure"] == "hydro" and "weibull_m" not in hydro
    with pytest.raises(ValueError, match="materials.marble.efmin: the materials file has no table"):
        fracture_study.runs(_study(tmp_path, '[cases.x]\n"materials.marble.efmin" = 0.01\n'))


def test_bad_study_files_are_named(tmp_path):
    with pytest.raises(ValueError, match="unknown keys \\['case'\\]"):
        fracture_study.runs(_study(tmp_path, '[case.paper]\n[cases.paper]\n'))
    with pytest.raises(ValueError, match="realisations = -1"):
        fracture_study.runs(_study(tmp_path, 'realisations = -1\n[cases.paper]\n'))
    with pytest.raises(ValueError, match="missing key 'cases'"):
        fracture_study.runs(_study(tmp_path, ''))


def _two_case_study(tmp_path, monkeypatch):
    """The arguments that run a study of two cases (paper, thin) with the stand-in binary."""
    path = _study(tmp_path, '[set]\n"particles.spacing" = "4 mm"\n"domain.lo" = ["-160 mm", '
                  '"-160 mm"]\n"domain.hi" = ["160 mm", "160 mm"]\n'
                  '[cases.paper]\n[cases.thin]\n"charge.tube_wall" = "4 mm"\n')
    fake = script(tmp_path / "blastsph", FAKE_BLASTSPH)
    mpirun = script(tmp_path / "mpirun", FAKE_MPIRUN)
    monkeypatch.setenv("PYTHONPATH", str(REPO) + os.pathsep + os.environ.get("PYTHONPATH", ""))
    return [str(path), "--bin", str(fake), "--mpirun", str(mpirun)]


def test_the_study_scores_every_run(tmp_path, monkeypatch, capsys):
    fracture_study.main(_two_case_study(tmp_path, monkeypatch))
    rows = {r["case"]: r for r in csv.DictReader(open(tmp_path / "out" / "study.csv"))}
    assert rows["paper"]["passes"] == "1" and rows["paper"]["main_cracks"] == "2"
    assert rows["thin"]["passes"] == "0" and int(rows["thin"]["cracked_beyond_100mm_off_axis"]) > 0
    assert "| paper |  | 1 | 2 | 0 |" in capsys.readouterr().out


def test_only_reruns_its_cases_and_keeps_the_other_rows(tmp_path, monkeypatch, capsys):
    common = _two_case_study(tmp_path, monkeypatch)
    fracture_study.main(common)
    study = tmp_path / "out" / "study.csv"
    before = study.read_text()
    (tmp_path / "out" / "paper.h5").unlink()
    # Only "thin" is run again: the "paper" row is kept as written, in the study's order.
    fracture_study.main(common + ["--only", "thin"])
    assert study.read_text() == before
    out = capsys.readouterr().out
    assert "| paper |  | 1 | 2 | 0 |" in out.split("study.csv")[-2]
    with pytest.raises(SystemExit, match="no case"):
        fracture_study.main(common + ["--only", "thick"])


def test_lattice_rotations_match_the_generator_and_alignment_reads_rows():
    # The same values src/generation/lattice.rs asserts for realisations 1 and 2.
    assert fracture_study.lattice_rotation_deg(1) == pytest.approx(31.60307973430967, abs=1e-9)
    assert fracture_study.lattice_rotation_deg(2) == pytest.approx(42.4995637025822, abs=1e-9)
    assert fracture_study.lattice_rotation_deg(0) == 0.0
    rows = [10.0 + 60.0 * k for k in range(6)]
    assert fracture_study.row_alignment(rows, 10.0) == pytest.approx(1.0)
    assert fracture_study.row_alignment([d + 30.0 for d in rows], 10.0) == pytest.approx(-1.0)
    spread = list(range(0, 360, 5))
    assert abs(fracture_study.row_alignment(spread, 10.0)) < 1e-12
