import math

import pytest

from postprocess.scene import parse_scene
from postprocess.synthetic import config_text
from postprocess.units import length_mm, si


def test_quantities_to_si():
    assert si("48 mm") == pytest.approx(0.048)
    assert si("0.7 ms") == pytest.approx(7e-4)
    assert si("90 deg") == pytest.approx(math.pi / 2)
    assert si("4.5 GPa") == pytest.approx(4.5e9)
    assert si("-1.5e2 mm") == pytest.approx(-0.15)
    assert si("4900 m/s") == 4900.0
    assert si(0.25) == 0.25 and si(3) == 3.0
    assert si("2") == 2.0


@pytest.mark.parametrize("bad", ["mm 48", "48 furlong", "", "1..2 mm", True, None])
def test_bad_quantities_name_the_field(bad):
    with pytest.raises(ValueError, match="holes.diameter"):
        si(bad, "holes.diameter")


def test_length_round_trip():
    assert si(length_mm(0.3)) == pytest.approx(0.3)
    assert length_mm(0.5) == "500 mm"


def test_scene_from_config():
    scene = parse_scene(config_text([(-500, 0, 0), (500, 0, 30)], 2, 750, 250,
                                    gauges=[("mid", 0, 0)], end_time_ms=0.5))
    assert scene.spacing == pytest.approx(0.002)
    assert [h.centre for h in scene.holes] == [(-0.5, 0.0), (0.5, 0.0)]
    assert scene.holes[1].direction == pytest.approx(math.radians(30))
    assert scene.holes[0].radius == pytest.approx(0.024)
    assert scene.gauge("mid").at == (0.0, 0.0)
    assert scene.end_time == pytest.approx(5e-4)
    assert scene.domain == ((-0.75, -0.25), (0.75, 0.25))
