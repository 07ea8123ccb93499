"""PySPH's side of `./run peers`: its solid_mech rings example (pysph/examples/solid_mech/rings.py,
PySPH 1.0b2) at a stated spacing, timed, with the left ring's mean vx/v0 at stated times.

Run with the peers venv's Python (it imports pysph), not the project's:

    .peers/venv/bin/python postprocess/peers_pysph.py --spacing 0.0005 --at 1e-5,5e-5 \\
        --json out.json --work .peers/pysph

The example is run as shipped but for three things, each said on stdout: a copy of it is
patched where numpy 2 refuses an array as a `%g` scalar (`pa.G` -> `pa.G[0]`, the same for
`pa.E` and `pa.nu` in its one print statement); its spacing `dx` (0.5 mm in the file) is set to
--spacing (h = 1.5 dx follows, as in the file); and its end time `tf` to the last of --at.
Everything else (material, ring speed 0.059 c0, ring centres at ±41 mm, cubic spline,
ElasticSolidsScheme's α = β = 1, artificial stress ε = 0.3 with n = 4, XSPH ε = 0.5, EPEC
integrator at dt = 1e-8 s) is the example's own. This file imports nothing of pysph at module
level, so that the patch and the sampling logic can be tested without it.
"""

import argparse
import importlib.util
import json
import os
import re
import sys
import time
from pathlib import Path

EXAMPLE = "pysph/examples/solid_mech/rings.py"
# The one statement of the example that numpy 2 rejects: arrays of one value as %g scalars.
_PRINT_ARGS = re.compile(r"\(\s*pa\.G\s*,\s*pa\.E\s*,\s*pa\.nu\s*\)")
_PRINT_FIXED = "(pa.G[0], pa.E[0], pa.nu[0])"


class PeerError(RuntimeError):
    """A step of the PySPH side that failed, with what failed in its message."""


def patch_example(text):
    """The example's source with its numpy-2 fix; returns (text, list of what was changed).
    Raises PeerError when the example does not look like the one this runner knows."""
    if "class Rings(Application)" not in text or "self.dx = " not in text:
        raise PeerError(f"{EXAMPLE} does not define `class Rings(Application)` with `self.dx`:"
                        " not the PySPH 1.0b2 example this comparison was written for")
    changes = []
    fixed, n = _PRINT_ARGS.subn(_PRINT_FIXED, text)
    if n:
        changes.append(f"print arguments (pa.G, pa.E, pa.nu) -> {_PRINT_FIXED} (numpy 2 refuses"
                       " a 1-element array as a %g scalar)")
    return fixed, changes


def steps_to(t, dt):
    """Steps of size dt to reach time t (PySPH's solver steps from 0 in steps of dt)."""
    return int(round(t / dt))


def left_ring_mean(u, ring, v0):
    """Mean x velocity of the particles with ring == 0 over v0."""
    left = [ui for ui, r in zip(u, ring) if r == 0]
    if not left:
        raise PeerError("no particle of the left ring")
    return sum(left) / len(left) / v0


def find_example():
    """Path of the installed example, or a PeerError naming what is missing."""
    spec = importlib.util.find_spec("pysph")
    if spec is None or not spec.submodule_search_locations:
        raise PeerError("pysph is not importable from " + sys.executable)
    root = Path(list(spec.submodule_search_locations)[0]).parent
    path = root / EXAMPLE
    if not path.is_file():
        raise PeerError(f"PySPH's example {EXAMPLE} not found under {root}")
    return path


def load_patched(work):
    """Copy the example into `work`, patch it, say so, and import it."""
    source = find_example()
    text, changes = patch_example(source.read_text())
    work.mkdir(parents=True, exist_ok=True)
    copy = work / "rings_patched.py"
    copy.write_text(text)
    print(f"peers_pysph: running a copy of {source} at {copy}")
    for c in changes:
        print(f"peers_pysph: patched in the copy: {c}")
    if not changes:
        print("peers_pysph: the example needed no numpy-2 patch")
    spec = importlib.util.spec_from_file_location("rings_patched", copy)
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    return module


def make_app(module, dx, at):
    """The example's Rings with dx and tf set, a ring flag per particle, and the left ring's
    mean vx/v0 recorded at the steps that land on the times `at`."""
    import numpy

    class PeerRings(module.Rings):
        def initialize(self):
            super().initialize()
            self.dx = dx
            self.h = self.hdx * self.dx
            self.tf = max(at)
            self.samples = []
            self.solve_seconds = None

        def create_particles(self):
            [pa] = super().create_particles()
            # The example concatenates the left ring's particles first, then shifts all by
            # +spacing: the left ring is x < spacing.
            pa.add_property("ring")
            pa.ring[:] = numpy.where(pa.x < self.spacing, 0, 1)
            self.v0 = float(abs(pa.u[0]))
            self.sample_steps = {steps_to(t, self.dt): t for t in at}
            return [pa]

        def post_step(self, solver):
            # Called after the integrator's step, before the solver counts it: the particles
            # are at step count + 1, time t + dt.
            k = solver.count + 1
            if k in self.sample_steps:
                pa = self.particles[0]
                self.samples.append({"time_s": float(solver.t + solver.dt), "step": int(k),
                                     "left_vx_over_v0": left_ring_mean(pa.u, pa.ring, self.v0)})

        def solve(self):
            start = time.perf_counter()
            super().solve()
            self.solve_seconds = time.perf_counter() - start

    return PeerRings()


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--spacing", type=float, required=True, help="dx in m")
    ap.add_argument("--at", required=True,
                    help="sample times in s, comma-separated; the run ends at the last")
    ap.add_argument("--json", required=True, help="results file")
    ap.add_argument("--work", required=True, help="scratch folder (patched copy, output)")
    args = ap.parse_args(argv)
    at = sorted(float(t) for t in args.at.split(","))
    work = Path(args.work)
    try:
        module = load_patched(work)
        app = make_app(module, args.spacing, at)
        out = work / "output"
        # The example's own pfreq dumps the particles every 500 steps; one dump at the end
        # (pfreq past the end) keeps the files out of the timing.
        pysph_argv = ["-d", str(out), "--tf", repr(max(at)),
                      "--pfreq", str(10 * steps_to(max(at), 1e-8) + 1)]
        print("peers_pysph: example options " + " ".join(pysph_argv))
        app.run(pysph_argv)
    except PeerError as e:
        print(f"peers_pysph: error: {e}", file=sys.stderr)
        return 2
    import pysph
    import numpy
    pa = app.particles[0]
    result = {
        "code": "pysph",
        "pysph_version": pysph.__version__,
        "numpy_version": numpy.__version__,
        "example": EXAMPLE,
        "spacing_m": app.dx,
        "particles": int(pa.get_number_of_particles()),
        "dt_s": float(app.dt),
        "steps": int(app.solver.count),
        "end_time_s": float(app.solver.t),
        "wall_s": app.solve_seconds,
        "threads": 1 if not app.options.with_openmp else int(os.environ.get("OMP_NUM_THREADS", 0)),
        "samples": app.samples,
    }
    missing = [t for t in at if all(abs(s["time_s"] - t) > 0.5 * app.dt for s in app.samples)]
    if missing:
        print(f"peers_pysph: error: no step landed on {missing}", file=sys.stderr)
        return 2
    Path(args.json).parent.mkdir(parents=True, exist_ok=True)
    Path(args.json).write_text(json.dumps(result, indent=1) + "\n")
    print(f"peers_pysph: wrote {args.json}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
