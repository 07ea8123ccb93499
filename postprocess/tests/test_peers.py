"""`./run peers`'s logic without PySPH: parsing, ratios, the docs section, the example's patch,
and the errors that name what failed."""

import sys

import pytest

from postprocess import peers, peers_pysph


def run(code, particles, steps, wall, end, samples=(), **extra):
    return dict(code=code, particles=particles, steps=steps, wall_s=wall, end_time_s=end,
                threads=1, samples=[{"time_s": t, "left_vx_over_v0": v} for t, v in samples],
                **extra)


def test_host_lines_parse():
    assert peers.parse_loadavg("6.19 5.70 4.56 3/812 12345\n") == (6.19, 5.70, 4.56)
    with pytest.raises(ValueError):
        peers.parse_loadavg("")
    info = "processor\t: 0\nvendor_id\t: GenuineIntel\nmodel name\t: Intel(R) Xeon(R) CPU @ 2.00GHz\n"
    assert peers.parse_cpu_model(info) == "Intel(R) Xeon(R) CPU @ 2.00GHz"
    assert peers.parse_cpu_model("processor: 0\n") == "unknown"


def test_times_parse_with_units_and_sort():
    assert peers.parse_times("50 us, 10 us,180 us") == pytest.approx([1e-5, 5e-5, 1.8e-4])
    for bad in ["", "10 mm", "-1 us"]:
        with pytest.raises(ValueError):
            peers.parse_times(bad)


def test_ratios_per_pair_and_their_spread():
    # PySPH: 1000 steps of 17,592 particles in 200 s; blastsph: 220 steps of 17,592 in 4 s.
    p = [run("pysph", 17592, 1000, 200.0, 1e-5), run("pysph", 17592, 1000, 300.0, 1e-5)]
    b = [run("blastsph", 17592, 220, 4.0, 1e-5), run("blastsph", 17592, 220, 5.0, 1e-5)]
    r = peers.pair_ratios(p, b)
    assert r[0]["throughput"] == pytest.approx((220 / 4.0) / (1000 / 200.0))  # 11
    assert r[0]["time"] == pytest.approx(50.0)
    assert r[1]["time"] == pytest.approx(60.0)
    s = peers.spread([x["time"] for x in r] + [40.0])
    assert (s["median"], s["min"], s["max"]) == (50.0, 40.0, 60.0)
    # Threads count: a 2-thread run has half the throughput per core.
    assert peers.throughput(dict(b[0], threads=2)) == pytest.approx(peers.throughput(b[0]) / 2)
    with pytest.raises(ValueError, match="different times"):
        peers.pair_ratios(p[:1], [run("blastsph", 17592, 220, 4.0, 2e-5)])
    with pytest.raises(ValueError):
        peers.pair_ratios(p, b[:1])


def test_physics_rows_pick_the_samples_at_the_times():
    times = [1e-5, 5e-5]
    p = run("pysph", 1, 1, 1.0, 5e-5, [(1.0000000000000004e-5, 0.84), (5e-5, 0.57)])
    b = run("blastsph", 1, 1, 1.0, 5e-5, [(1e-5, 0.841), (5e-5, 0.567)])
    assert peers.physics_rows(p, b, times) == [(1e-5, 0.841, 0.84), (5e-5, 0.567, 0.57)]
    with pytest.raises(ValueError, match="no sample"):
        peers.sample_at(b, 1e-4)


def test_the_section_is_replaced_not_duplicated():
    doc = "# Benchmarks\n\nintro\n"
    once = peers.replace_section(doc, "first")
    assert once.count(peers.BEGIN) == 1 and "first" in once and once.startswith(doc.rstrip())
    twice = peers.replace_section(once, "second")
    assert twice.count(peers.BEGIN) == 1 and twice.count(peers.END) == 1
    assert "second" in twice and "first" not in twice
    # Text after the section stays.
    with_tail = once + "\n## Later\n\nkept\n"
    assert peers.replace_section(with_tail, "third").endswith("## Later\n\nkept\n")
    with pytest.raises(ValueError, match="once each"):
        peers.replace_section(once + once, "x")


def results():
    pair = lambda w: {  # noqa: E731
        "pysph": run("pysph", 17592, 1000, w, 1e-5, dt_s=1e-8, pysph_version="1.0b2",
                     numpy_version="2.2.0"),
        "blastsph": run("blastsph", 17592, 216, 4.0, 1e-5, first_dt_s=4.6e-8),
        "load": [2.0, 2.1, 2.2]}
    times = [1e-5, 1.8e-4]
    return {
        "command": "./run peers", "finished_utc": "2026-01-01 00:00 UTC",
        "host": {"cpu_model": "Test CPU", "cores": 2, "load_start": (2.0, 1.0, 0.5),
                 "load_end": (2.5, 1.5, 1.0)},
        "calibration_per_s": 9e7,
        "setup": {"spacing_m": 5e-4, "pair_time_s": 1e-5, "physics_spacing_m": 1e-3,
                  "physics_times_s": times},
        "pairs": [pair(180.0), pair(200.0), pair(220.0)],
        "physics": {"pysph": run("pysph", 4416, 18000, 900.0, 1.8e-4,
                                 [(1e-5, 0.84), (1.8e-4, -0.05)]),
                    "blastsph": run("blastsph", 4416, 2000, 10.0, 1.8e-4,
                                    [(1e-5, 0.841), (1.8e-4, -0.053)]),
                    "load": [1.0, 1.0, 1.0]},
    }


def test_the_section_states_host_load_ratios_and_physics():
    text = peers.render(results())
    assert "Test CPU, 2 cores" in text and "2.00/1.00/0.50 at the start" in text
    # Throughput ratio (216/4)/(1000/200) = 10.8 at the median; time ratios 45-55.
    assert "10.8× (range 9.7–11.9×)" in text
    assert "50.0× (range 45.0–55.0×)" in text
    assert "| 180 µs | -0.053 | -0.050 | -0.003 |" in text
    assert "4.6× PySPH's" in text


def test_the_example_patch():
    example = ("class Rings(Application):\n    def initialize(self):\n        self.dx = 0.0005\n"
               "        print(\"G = %g, E = %g, nu =%g\"\n              % (pa.G, pa.E, pa.nu))\n")
    fixed, changes = peers_pysph.patch_example(example)
    assert "(pa.G[0], pa.E[0], pa.nu[0])" in fixed and len(changes) == 1
    # Already fixed: nothing to change, nothing claimed.
    again, none = peers_pysph.patch_example(fixed)
    assert again == fixed and none == []
    with pytest.raises(peers_pysph.PeerError, match="not the PySPH 1.0b2 example"):
        peers_pysph.patch_example("print('hello')\n")
    assert peers_pysph.steps_to(1e-5, 1e-8) == 1000
    assert peers_pysph.left_ring_mean([1.0, 3.0, -5.0], [0, 0, 1], 2.0) == 1.0


def test_a_failing_step_is_named(tmp_path):
    with pytest.raises(peers.PeerError, match=r"pip install pysph==1.0b2 failed \(exit status 3\)"):
        peers.run_logged([sys.executable, "-c", "print('no such version'); raise SystemExit(3)"],
                         "pip install pysph==1.0b2", tmp_path / "pip.log")
    assert "no such version" in (tmp_path / "pip.log").read_text()
    with pytest.raises(peers.PeerError, match="could not start"):
        peers.run_logged([tmp_path / "missing-binary"], "blastsph's rings", tmp_path / "b.log")


def test_a_missing_binary_is_a_clear_error(tmp_path, capsys):
    code = peers.main(["--blastsph", str(tmp_path / "none"), "--cache", str(tmp_path)])
    assert code == 1
    assert "blastsph binary" in capsys.readouterr().out


def test_the_section_without_physics_runs():
    text = peers.render(dict(results(), physics=None))
    assert "10.8×" in text and "Physics" not in text
