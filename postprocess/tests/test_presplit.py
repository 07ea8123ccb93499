"""Presplit metrics on a synthetic three-hole run with known cracked lines."""

import numpy as np
import pytest

from postprocess import presplit, synthetic
from postprocess.runfile import RunFile

DX = 0.002


def _three_holes(tmp_path, spacing=0.2):
    centres = [(-spacing, 0.0), (0.0, 0.0), (spacing, 0.0)]
    config = synthetic.config_text([(c[0] * 1e3, 0, 0) for c in centres], DX * 1e3,
                                   (spacing + 0.1) * 1e3, 60,
                                   gauges=[("mid01", -spacing * 500, 0), ("mid12", spacing * 500, 0)])
    x = synthetic.rock_around_holes((-spacing - 0.1, -0.06), (spacing + 0.1, 0.06), DX, centres)
    d = np.zeros(len(x))
    wall_to_wall = spacing - 0.048
    # Pair 0-1 fully cracked; pair 1-2 cracked from hole 1's wall over half the way.
    d[synthetic.paint_crack(x, centres[0], 0.0, 0.0, spacing, 0.6 * DX)] = 1.0
    d[synthetic.paint_crack(x, centres[1], 0.0, 0.0, 0.024 + 0.5 * wall_to_wall, 0.6 * DX)] = 1.0
    t = np.linspace(0.0, 7e-4, 71)
    path = tmp_path / "presplit.h5"
    synthetic.write_run(path, config, [(7e-4, 10, synthetic.snapshot_columns(x, d))],
                        synthetic.gauge_series({"mid01": (t, 100e6 * t / 7e-4),
                                                "mid12": (t, np.full_like(t, 50e6))}))
    return path, wall_to_wall


def test_connection_ratio_and_cut_through(tmp_path):
    path, length = _three_holes(tmp_path)
    with RunFile(path) as run:
        results = presplit.analyse(run)
    assert [(r.a, r.b) for r in results] == [(0, 1), (1, 2)]
    full, half = results
    assert full.connection_ratio == pytest.approx(1.0, abs=DX / length)
    assert full.cut_through
    assert half.connection_ratio == pytest.approx(0.5, abs=DX / length)
    assert not half.cut_through
    # Midway gauges: a ramp to 100 MPa (max 100, mean 50) and a constant 50 MPa.
    assert full.midway_gauge == "mid01" and half.midway_gauge == "mid12"
    assert full.midway_max == pytest.approx(100e6) and full.midway_average == pytest.approx(50e6)
    assert half.midway_max == pytest.approx(50e6)


def test_pairs_follow_the_line_not_the_file_order():
    from postprocess.scene import parse_scene

    scene = parse_scene(synthetic.config_text([(500, 0, 0), (-500, 0, 0), (0, 0, 0)], 2, 750))
    assert presplit.hole_pairs(scene) == [(1, 2), (2, 0)]
