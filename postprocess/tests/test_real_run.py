"""The real solver on configs/tiny.toml for a few steps, then every post-processing command
on its run file. BLASTSPH_BIN names the binary (default target/release/blastsph); skipped,
saying so, only when the binary is absent."""

import json
import os
import subprocess
from pathlib import Path

import numpy as np
import pytest

from postprocess import crack_map, figures, gauges, launcher, motion, presplit, stress_field, summary, sweep
from postprocess import schema as S
from postprocess.runfile import RunFile

from .figure_data import capture, check_figures

REPO = Path(__file__).resolve().parents[2]
BINARY = Path(os.environ.get("BLASTSPH_BIN") or REPO / "target" / "release" / "blastsph")
END_TIME = "0.002 ms"  # a few tens of steps at the tiny scene's 2 mm spacing

pytestmark = pytest.mark.skipif(
    not BINARY.exists(),
    reason=f"blastsph binary {BINARY} not found: build it (cargo build --release) or set BLASTSPH_BIN")


def _launcher():
    return launcher.mpirun(2) if launcher.command() else []


@pytest.fixture(scope="module")
def tiny_run(tmp_path_factory):
    out = tmp_path_factory.mktemp("real") / "tiny.h5"
    env = launcher.env()
    subprocess.run(_launcher() + [str(BINARY), "run", str(REPO / "configs" / "tiny.toml"), "-o",
                                  str(out), "--end-time", END_TIME, "--quiet"],
                   check=True, env=env, timeout=300)
    return out


def test_run_file_has_what_the_studies_read(tiny_run):
    with RunFile(tiny_run) as run:
        assert run.snapshot_count() >= 2
        assert run.times[-1] == pytest.approx(2e-6, rel=0.2)
        snap = run.snapshot(-1)
        for column in (S.ID, S.POSITION, S.DEVIATORIC, S.MATERIAL, S.DAMAGE):
            assert column in snap.columns, column
        assert run.rock_index() is not None
        for g in run.scene.gauges:
            t, vm = run.gauge_history(g.name)
            assert len(t) > run.snapshot_count() and np.all(np.isfinite(vm))


def test_each_snapshot_once_and_the_last_at_the_end_time(tiny_run):
    with RunFile(tiny_run) as run:
        times = list(run.times)
    assert len(set(times)) == len(times), times
    # The last step is cut to land on the end time (it used to overshoot by up to a step).
    assert times[-1] == pytest.approx(2e-6, rel=1e-12)
    xdmf = tiny_run.with_suffix(".xdmf").read_text()
    listed = [t.split('"')[0] for t in xdmf.split('<Time Value="')[1:]]
    assert len(listed) == len(times) and len(set(listed)) == len(listed), listed


def test_every_command_on_the_real_output(tiny_run, tmp_path, capsys, monkeypatch):
    figs = capture(monkeypatch)
    pngs = figures.all_figures(tiny_run)
    assert [p.name for p in pngs] == ["tiny_cracks.png", "tiny_motion.png", "tiny_stress.png",
                                      "tiny_gauges.png"]
    check_figures(tiny_run, figs)
    crack_map.main([str(tiny_run), "-o", str(tmp_path / "map.png")])
    motion.main([str(tiny_run), "--count", "2", "-o", str(tmp_path / "motion.png")])
    stress_field.main([str(tiny_run), "--count", "2", "-o", str(tmp_path / "stress.png")])
    gauges.main([str(tiny_run), "-o", str(tmp_path / "gauges.png")])
    summary.main([str(tiny_run), str(tiny_run), "-o", str(tmp_path / "summary")])
    presplit.main([str(tiny_run), "--single", str(tiny_run)])
    capsys.readouterr()
    from postprocess import cracks

    cracks.main([str(tiny_run)])
    report = json.loads(capsys.readouterr().out)
    assert len(report["holes"]) == 1
    assert report["holes"][0]["crushed_radius"] == pytest.approx(_crushed_radius(tiny_run))
    assert (tmp_path / "summary" / "summary.csv").exists()
    # The -o figures are the same plots of the same run: the gauges' curves, read back.
    with RunFile(tiny_run) as run:
        g = run.scene.gauges[0]
        t, vm = run.gauge_history(g.name)
    (line, *_) = figs["gauges"].axes[0].get_lines()
    assert np.allclose(line.get_ydata(), np.asarray(vm) / 1e6)


def _crushed_radius(path):
    """The crushed radius written out here: the hole radius plus one spacing for each ring
    (one spacing wide, from the wall out) whose rock's mean damage is ≥ 0.9."""
    with RunFile(path) as run:
        snap, scene = run.snapshot(-1), run.scene
        hole = scene.holes[0]
        rock = snap[S.MATERIAL] == run.rock_index()
        r = np.hypot(*(snap[S.POSITION] - hole.centre).T)
        damage = snap.history(S.DAMAGE)
    radius = hole.radius
    for ring in range(20):
        lo = hole.radius + ring * scene.spacing
        inside = rock & (r >= lo) & (r < lo + scene.spacing)
        if not inside.any() or damage[inside].mean() < 0.9:
            break
        radius = lo + scene.spacing
    return radius


def test_sweep_with_the_real_binary(tmp_path):
    sweep_file = tmp_path / "sweep.toml"
    sweep_file.write_text(
        f'base = "{REPO / "configs" / "tiny.toml"}"\nparameter = "holes.direction"\n'
        f'values = ["0 deg", "90 deg"]\noutput = "{tmp_path / "out"}"\nranks = 2\n'
        f'[set]\n"run.end_time" = "{END_TIME}"\n')
    args = [str(sweep_file), "--bin", str(BINARY)]
    if not _launcher():
        pytest.skip("mpirun not found")
    sweep.main(args)
    rows = (tmp_path / "out" / "sweep.csv").read_text().splitlines()
    assert len(rows) == 3 and rows[1].startswith("holes_direction_0deg")
    with RunFile(tmp_path / "out" / "holes_direction_90deg.h5") as run:
        assert run.scene.holes[0].direction == pytest.approx(np.pi / 2)


def test_titles_name_the_layout_method_and_the_file(tiny_run, tmp_path):
    from postprocess.runfile import title

    with RunFile(tiny_run) as run:
        assert run.method == "adaptive"  # the run file's `method` attribute
        assert title(run, "cracks") == f"tiny, adaptive layout ({tiny_run.name}): cracks"
    # -o keeps an existing file unless --force.
    out = tmp_path / "kept.png"
    out.write_bytes(b"mine")
    with pytest.raises(SystemExit):
        crack_map.main([str(tiny_run), "-o", str(out)])
    assert out.read_bytes() == b"mine"
    crack_map.main([str(tiny_run), "-o", str(out), "--force"])
    assert out.read_bytes()[:4] == b"\x89PNG"
