"""`./run peers`: blastsph beside PySPH 1.0b2 on the colliding rings (Gray et al. 2001), the
example PySPH ships (pysph/examples/solid_mech/rings.py) against blastsph's
`bench --scenes rings` (the same set-up: src/verify/rings.rs `peer_rings`).

1. Installs PySPH 1.0b2 into its own venv under the cache folder (default .peers/, skipped when
   that venv already imports pysph 1.0b2), with HOME pointed at a scratch folder there for
   PySPH's compiled-code cache.
2. Timing: `--pairs` pairs of runs to `--pair-time` at `--spacing`, interleaved (PySPH, blastsph,
   PySPH, blastsph, ...), one thread each, the load average recorded around every run.
3. Physics: one run of each to the last of `--physics-times` at `--physics-spacing`, the left
   ring's mean vx/v0 at each of those times.
4. Writes the ratios (throughput per core and time to the same simulated time: median and
   range over the pairs), the host (CPU model, cores, load average at start and end) and the
   physics table into docs/benchmarks.md between the markers below (the section is replaced,
   or appended once when the markers are missing), and all runs as JSON to the cache folder.

Run it with the project's Python: `python -m postprocess.peers [options]` (`./run peers` does).
"""

import argparse
import datetime
import json
import os
import shlex
import statistics
import subprocess
import sys
import time
from pathlib import Path

from .units import si

ROOT = Path(__file__).resolve().parents[1]
BEGIN = "<!-- peers:begin: written by ./run peers (postprocess/peers.py); edits here are replaced -->"
END = "<!-- peers:end -->"
PYSPH = "pysph==1.0b2"
PYSPH_VERSION = "1.0b2"
# The build dependencies PySPH's sdist needs in the venv before `--no-build-isolation`.
PYSPH_BUILD_DEPS = ["wheel", "setuptools", "numpy", "cython", "mako", "pytools", "beaker",
                    "compyle", "cyarray"]


class PeerError(RuntimeError):
    """A step of the comparison that failed; the message names it."""


# ---------------------------------------------------------------------------------------------
# Pure logic (tested in postprocess/tests/test_peers.py without PySPH)


def parse_loadavg(text):
    """The 1, 5 and 15 minute load averages of a /proc/loadavg line."""
    parts = text.split()
    if len(parts) < 3:
        raise ValueError(f"not a /proc/loadavg line: {text!r}")
    return tuple(float(p) for p in parts[:3])


def parse_cpu_model(cpuinfo):
    """`model name` of /proc/cpuinfo text, or "unknown"."""
    for line in cpuinfo.splitlines():
        if line.startswith("model name") and ":" in line:
            return line.split(":", 1)[1].strip()
    return "unknown"


def parse_times(text):
    """Comma-separated times with units ("10 us,50 us") -> sorted seconds."""
    times = sorted(si(t.strip(), "time", "time") for t in text.split(",") if t.strip())
    if not times or times[0] <= 0:
        raise ValueError(f"times {text!r}: give one or more positive times")
    return times


def throughput(run):
    """Particle-steps per second of wall time, per thread."""
    return run["particles"] * run["steps"] / run["wall_s"] / max(1, run.get("threads", 1))


def pair_ratios(pysph, blastsph):
    """Per pair: blastsph's throughput per core over PySPH's, and PySPH's wall time to the
    same simulated time over blastsph's."""
    if len(pysph) != len(blastsph) or not pysph:
        raise ValueError("need as many PySPH runs as blastsph runs, at least one")
    out = []
    for p, b in zip(pysph, blastsph):
        if abs(p["end_time_s"] - b["end_time_s"]) > 1e-3 * b["end_time_s"]:
            raise ValueError(f"the pair ran to different times: PySPH {p['end_time_s']} s, "
                             f"blastsph {b['end_time_s']} s")
        out.append({"throughput": throughput(b) / throughput(p),
                    "time": p["wall_s"] / b["wall_s"]})
    return out


def spread(values):
    """Median and range of a list of numbers."""
    return {"median": statistics.median(values), "min": min(values), "max": max(values)}


def sample_at(run, t):
    """The left ring's vx/v0 of a run at time t (the sample within 1e-3 t of it)."""
    for s in run["samples"]:
        if abs(s["time_s"] - t) <= 1e-3 * t:
            return s["left_vx_over_v0"]
    raise ValueError(f"{run.get('code', 'run')} has no sample at t = {t} s")


def physics_rows(pysph, blastsph, times):
    """(t, blastsph vx/v0, PySPH vx/v0) at each time."""
    return [(t, sample_at(blastsph, t), sample_at(pysph, t)) for t in times]


def replace_section(doc, section):
    """`doc` with the text between BEGIN and END replaced by `section` (the markers kept);
    appended with its markers once when they are missing. Refuses a doc with the markers more
    than once or out of order."""
    block = f"{BEGIN}\n{section.strip()}\n{END}"
    nb, ne = doc.count(BEGIN), doc.count(END)
    if nb == 0 and ne == 0:
        return doc.rstrip("\n") + "\n\n## Peer comparison: PySPH's rings\n\n" + block + "\n"
    if nb != 1 or ne != 1 or doc.index(BEGIN) > doc.index(END):
        raise ValueError("docs/benchmarks.md: the peers markers must appear once each, "
                         "begin before end")
    head, rest = doc.split(BEGIN, 1)
    _, tail = rest.split(END, 1)
    return head + block + tail


def _mm(x):
    return f"{x * 1e3:g} mm"


def _us(t):
    return f"{t * 1e6:g} µs"


def _x(r):
    return f"{r['median']:.1f}× (range {r['min']:.1f}–{r['max']:.1f}×)"


def render(results):
    """The markdown of the docs section from a results dict (see `main`)."""
    host, setup = results["host"], results["setup"]
    pairs = results["pairs"]
    ratios = pair_ratios([p["pysph"] for p in pairs], [p["blastsph"] for p in pairs])
    thr, tim = spread([r["throughput"] for r in ratios]), spread([r["time"] for r in ratios])
    p0, b0 = pairs[0]["pysph"], pairs[0]["blastsph"]
    lines = [
        f"Measured {results['finished_utc']} by `{results['command']}` "
        f"({len(pairs)} interleaved pair{'s' if len(pairs) > 1 else ''}, PySPH first in each, "
        "1 thread each).",
        "",
        f"Host: {host['cpu_model']}, {host['cores']} cores; load average (1 / 5 / 15 min) "
        f"{'/'.join(f'{v:.2f}' for v in host['load_start'])} at the start, "
        f"{'/'.join(f'{v:.2f}' for v in host['load_end'])} at the end. "
        f"blastsph's calibration on it: {results.get('calibration_per_s', float('nan')):.3e} "
        "reference evaluations/s (`verify::host::calibrate`).",
        "",
        f"**At {_mm(setup['spacing_m'])} ({b0['particles']:,} particles in blastsph, "
        f"{p0['particles']:,} in PySPH), to t = {_us(setup['pair_time_s'])}: blastsph's "
        f"throughput per core is {_x(thr)} PySPH's, and PySPH takes {_x(tim)} as long to "
        "reach that simulated time.**",
        "",
        "| pair | PySPH: steps, wall s, particle-steps/s | blastsph: steps, wall s, particle-steps/s "
        "| throughput ratio | time ratio | load (1 min) before PySPH / blastsph / after |",
        "|---|---|---|---|---|---|",
    ]
    for k, (pair, r) in enumerate(zip(pairs, ratios), 1):
        p, b = pair["pysph"], pair["blastsph"]
        lines.append(
            f"| {k} | {p['steps']}, {p['wall_s']:.1f}, {throughput(p):.3e} "
            f"| {b['steps']}, {b['wall_s']:.2f}, {throughput(b):.3e} "
            f"| {r['throughput']:.1f}× | {r['time']:.1f}× "
            f"| {pair['load'][0]:.2f} / {pair['load'][1]:.2f} / {pair['load'][2]:.2f} |")
    lines += [
        "",
        "Same set-up on both sides (PySPH's example as shipped, blastsph's `bench --scenes "
        "rings`, `peer_rings` in src/verify/rings.rs): E = 10 MPa, ν = 0.3975, ρ = 1 kg/m³, "
        "radii 30 and 40 mm, centres at ±41 mm, each ring at 0.059 c0 towards the other, "
        "lattice nodes at (i dx, j dx) from each centre, cubic spline, h = 1.5 dx, Monaghan "
        "viscosity α = β = 1, artificial stress ε = 0.3 (n = 4), XSPH ε = 0.5. The time "
        f"integration differs: PySPH's predictor–corrector (two force evaluations per step) at "
        f"the example's dt = {p0['dt_s']:.0e} s, blastsph's leapfrog (one) at its CFL step "
        f"(first dt {b0['first_dt_s']:.2e} s, {b0['first_dt_s'] / p0['dt_s']:.1f}× PySPH's). So "
        "the throughput ratio counts particle-steps, and the time ratio is what a user waits. "
        "Wall times are the time loop only (PySPH's `Application.solve`, blastsph's stepping "
        f"from t = 0), set-up and PySPH's code generation excluded. PySPH {p0['pysph_version']} "
        f"with numpy {p0['numpy_version']}; the example's copy was patched as the command "
        "printed (`pa.G` → `pa.G[0]` in its one print statement), its `dx` and `tf` set.",
    ]
    phys = results.get("physics")
    if phys:
        p, b = phys["pysph"], phys["blastsph"]
        rows = physics_rows(p, b, setup["physics_times_s"])
        lines += [
            "",
            f"Physics, one run each at {_mm(setup['physics_spacing_m'])} ({b['particles']:,} "
            f"/ {p['particles']:,} particles) to {_us(b['end_time_s'])}: the left ring's mean "
            "x velocity over its initial speed (negative: bounced back).",
            "",
            "| t | blastsph | PySPH | difference |",
            "|---|---|---|---|",
        ]
        for t, vb, vp in rows:
            lines.append(f"| {_us(t)} | {vb:.3f} | {vp:.3f} | {vb - vp:+.3f} |")
        pr = pair_ratios([p], [b])[0]
        lines += [
            "",
            f"Those two runs: PySPH {p['steps']} steps in {p['wall_s']:.0f} s, blastsph "
            f"{b['steps']} steps in {b['wall_s']:.1f} s: throughput ratio {pr['throughput']:.1f}×, "
            f"time ratio {pr['time']:.1f}× (load {phys['load'][0]:.2f} / {phys['load'][1]:.2f} / "
            f"{phys['load'][2]:.2f} before PySPH / blastsph / after).",
        ]
    return "\n".join(lines)


# ---------------------------------------------------------------------------------------------
# Running things


def say(msg):
    print(f"[peers] {msg}", flush=True)


def loadavg():
    return parse_loadavg(Path("/proc/loadavg").read_text())


def run_logged(cmd, what, log, env=None, cwd=None):
    """Run `cmd` with its output in `log`; a PeerError naming `what` and the log's last lines
    when it fails or cannot start."""
    log.parent.mkdir(parents=True, exist_ok=True)
    with log.open("w") as f:
        f.write("$ " + shlex.join(str(c) for c in cmd) + "\n")
        f.flush()
        try:
            code = subprocess.call([str(c) for c in cmd], stdout=f, stderr=subprocess.STDOUT,
                                   env=env, cwd=cwd)
        except OSError as e:
            raise PeerError(f"{what}: could not start {cmd[0]}: {e}") from None
    if code != 0:
        tail = "\n".join(log.read_text().splitlines()[-15:])
        raise PeerError(f"{what} failed (exit status {code}); its output is in {log}; "
                        f"last lines:\n{tail}")


def pysph_env(cache):
    """The environment of every PySPH command: its own HOME (compiled-code cache), one thread."""
    home = cache / "home"
    home.mkdir(parents=True, exist_ok=True)
    env = dict(os.environ, HOME=str(home), OMP_NUM_THREADS="1")
    env.pop("PYTHONPATH", None)
    return env


def installed_pysph(python, env):
    """The pysph version the venv imports, or None."""
    if not python.exists():
        return None
    r = subprocess.run([str(python), "-c", "import pysph; print(pysph.__version__)"],
                       capture_output=True, text=True, env=env)
    return r.stdout.strip() if r.returncode == 0 else None


def ensure_pysph(cache):
    """The peers venv's Python with PySPH 1.0b2, installed when missing."""
    venv = cache / "venv"
    python = venv / "bin" / "python"
    env = pysph_env(cache)
    found = installed_pysph(python, env)
    if found == PYSPH_VERSION:
        say(f"PySPH {found} found in {venv}: not reinstalling")
        return python, env
    if found:
        say(f"{venv} has PySPH {found}; installing {PYSPH}")
    logs = cache / "logs"
    if not python.exists():
        say(f"creating the venv {venv}")
        run_logged(["python3", "-m", "venv", venv],
                   "creating the PySPH venv (python3 -m venv)", logs / "venv.log")
    pip = [python, "-m", "pip", "install", "--disable-pip-version-check"]
    say("installing PySPH's build dependencies: " + " ".join(PYSPH_BUILD_DEPS))
    run_logged(pip + PYSPH_BUILD_DEPS, "pip install of PySPH's build dependencies",
               logs / "pip_deps.log", env=env)
    say(f"installing {PYSPH} --no-build-isolation (compiles its Cython; about 5 min)")
    run_logged(pip + ["--no-build-isolation", PYSPH], f"pip install {PYSPH}",
               logs / "pip_pysph.log", env=env)
    found = installed_pysph(python, env)
    if found != PYSPH_VERSION:
        raise PeerError(f"after installing, {python} imports pysph {found!r}, not {PYSPH_VERSION}")
    return python, env


def run_pysph(python, env, cache, dx, at, tag):
    out = cache / "runs" / f"pysph_{tag}.json"
    out.parent.mkdir(parents=True, exist_ok=True)
    cmd = [python, ROOT / "postprocess" / "peers_pysph.py", "--spacing", repr(dx),
           "--at", ",".join(repr(t) for t in at), "--json", out, "--work", cache / "pysph" / tag]
    say(f"PySPH {tag}: dx {_mm(dx)} to {_us(max(at))}")
    run_logged(cmd, f"PySPH's rings example ({tag})", cache / "logs" / f"pysph_{tag}.log",
               env=env)
    r = json.loads(out.read_text())
    say(f"  {r['particles']} particles, {r['steps']} steps, {r['wall_s']:.1f} s, "
        f"{throughput(r):.3e} particle-steps/s")
    return r


def run_blastsph(binary, cache, dx, at, tag):
    out = cache / "runs" / f"blastsph_{tag}.json"
    out.parent.mkdir(parents=True, exist_ok=True)
    env = dict(os.environ, RAYON_NUM_THREADS="1")
    cmd = [binary, "bench", "--scenes", "rings", "--spacing", f"{dx!r} m",
           "--at", ",".join(f"{t!r} s" for t in at), "--json", out]
    say(f"blastsph {tag}: dx {_mm(dx)} to {_us(max(at))}")
    run_logged(cmd, f"blastsph's rings ({tag})", cache / "logs" / f"blastsph_{tag}.log",
               env=env, cwd=ROOT)
    report = json.loads(out.read_text())
    r = dict(report["rings"], code="blastsph", calibration_per_s=report["host"]["calibration_per_s"])
    say(f"  {r['particles']} particles, {r['steps']} steps, {r['wall_s']:.2f} s, "
        f"{throughput(r):.3e} particle-steps/s")
    return r


def write_results(results, cache, doc, started):
    """Stamp the results with the time and the load now, and write them: JSON to the cache,
    the section into `doc`."""
    results["finished_utc"] = datetime.datetime.now(datetime.timezone.utc).strftime(
        "%Y-%m-%d %H:%M UTC")
    results["minutes"] = (time.time() - started) / 60
    results["host"]["load_end"] = loadavg()
    (cache / "results.json").write_text(json.dumps(results, indent=1) + "\n")
    section = render(results)
    doc.write_text(replace_section(doc.read_text() if doc.exists() else "", section))
    print(section)
    say(f"wrote the peers section of {doc} and {cache / 'results.json'}")


def main(argv=None):
    ap = argparse.ArgumentParser(prog="./run peers", description=__doc__.split("\n\n")[0])
    ap.add_argument("--spacing", default="0.5 mm", help="spacing of the timed pairs")
    ap.add_argument("--pairs", type=int, default=3, help="interleaved pairs (at least 1)")
    ap.add_argument("--pair-time", default="10 us", help="simulated time of the timed pairs")
    ap.add_argument("--physics-spacing", default="1 mm",
                    help="spacing of the physics runs (0.5 mm: about 2 h of PySPH on 1 core)")
    ap.add_argument("--physics-times", default="10 us,50 us,100 us,180 us",
                    help="sample times of the physics runs; they end at the last")
    ap.add_argument("--no-physics", action="store_true", help="timed pairs only")
    ap.add_argument("--cache", default=str(ROOT / ".peers"), help="venv, logs and runs")
    ap.add_argument("--doc", default=str(ROOT / "docs" / "benchmarks.md"),
                    help="file whose peers section is rewritten")
    ap.add_argument("--blastsph", help="the blastsph binary (default: $BLASTSPH_BIN, else "
                    "target/release/blastsph)",
                    default=os.environ.get("BLASTSPH_BIN", str(ROOT / "target" / "release" / "blastsph")))
    args = ap.parse_args(argv)
    try:
        dx = si(args.spacing, "--spacing", "length")
        pair_time = si(args.pair_time, "--pair-time", "time")
        physics_dx = si(args.physics_spacing, "--physics-spacing", "length")
        physics_times = parse_times(args.physics_times)
    except ValueError as e:
        ap.error(str(e))
    if args.pairs < 1:
        ap.error("--pairs must be at least 1")
    cache, binary = Path(args.cache).resolve(), Path(args.blastsph)
    try:
        if not binary.exists():
            raise PeerError(f"blastsph binary {binary} not found (./run build)")
        python, env = ensure_pysph(cache)
        cpu = parse_cpu_model(Path("/proc/cpuinfo").read_text())
        cores = len(os.sched_getaffinity(0))
        load_start = loadavg()
        say(f"host {cpu}, {cores} cores, load average {load_start}")
        started = time.time()
        pairs = []
        for k in range(1, args.pairs + 1):
            before = loadavg()[0]
            p = run_pysph(python, env, cache, dx, [pair_time], f"pair{k}")
            mid = loadavg()[0]
            b = run_blastsph(binary, cache, dx, [pair_time], f"pair{k}")
            pairs.append({"pysph": p, "blastsph": b, "load": [before, mid, loadavg()[0]]})
        results = {
            "command": "./run peers" + "".join(" " + shlex.quote(a) for a in (argv or sys.argv[1:])),
            "host": {"cpu_model": cpu, "cores": cores, "load_start": load_start},
            "calibration_per_s": pairs[0]["blastsph"]["calibration_per_s"],
            "setup": {"spacing_m": dx, "pair_time_s": pair_time,
                      "physics_spacing_m": physics_dx, "physics_times_s": physics_times},
            "pairs": pairs,
            "physics": None,
        }
        # Written after the pairs already, so that a failing physics run keeps them.
        write_results(results, cache, Path(args.doc), started)
        if not args.no_physics:
            before = loadavg()[0]
            p = run_pysph(python, env, cache, physics_dx, physics_times, "physics")
            mid = loadavg()[0]
            b = run_blastsph(binary, cache, physics_dx, physics_times, "physics")
            results["physics"] = {"pysph": p, "blastsph": b, "load": [before, mid, loadavg()[0]]}
            write_results(results, cache, Path(args.doc), started)
    except PeerError as e:
        say(f"error: {e}")
        return 1
    return 0


if __name__ == "__main__":
    sys.exit(main())
