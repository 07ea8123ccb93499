"""plot_verification: records grouped by problem and options, PNGs written, log-unsafe skipped."""

import json
import importlib.util
from pathlib import Path

SPEC = importlib.util.spec_from_file_location(
    "plot_verification", Path(__file__).resolve().parents[1] / "plot_verification.py"
)
pv = importlib.util.module_from_spec(SPEC)
SPEC.loader.exec_module(pv)


def record(problem, options, level, error, wall):
    return {
        "problem": problem, "level": level, "resolution": 1e-3 / 2**level, "norm": "rel",
        "error": error, "tolerance": 0.1, "value": 1.0, "reference": 1.0, "wall_s": wall,
        "particle_steps_per_s": 1e6, "particles": 100, "steps": 10, "ranks": 1, "options": options,
    }


def test_plots_written_and_unplottable_skipped(tmp_path):
    recs = [record("P-wave speed", pv.DEFAULT, k, 0.1 / 2**k, 0.1 * 4**k) for k in range(3)]
    recs += [record("P-wave speed", "wendland h/dx=1.2 lattice", k, 0.2 / 2**k, 0.2 * 4**k) for k in range(3)]
    recs.append(record("JH-2 hydrostatic compression", pv.DEFAULT, 0, 0.0, 0.001))
    recs.append(record("rings", pv.DEFAULT, 0, None, 1.0))  # an infinite error, as JSON null
    path = tmp_path / "v.json"
    path.write_text(json.dumps(recs))
    pv.main([str(path), str(tmp_path / "plots")])
    groups = pv.series(pv.load(path))
    assert set(groups) == {"P-wave speed"}
    assert [r["level"] for r in groups["P-wave speed"][pv.DEFAULT]] == [0, 1, 2]
    assert (tmp_path / "plots" / "p_wave_speed.png").stat().st_size > 1000
    assert (tmp_path / "plots" / "all.png").exists()
