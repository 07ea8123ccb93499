"""Fracture acceptance metrics of a single-hole run, snapshot by snapshot (issue 12's list).

For each snapshot: the broken-rock front (outermost cracked rock particle beyond the crushed
zone) and the crack tip (outermost particle of the cracked sets connected to the crushed zone
or wall, as `cracks.analyse` links them), each with its growth speed since the previous
snapshot against the Rayleigh speed (rock broken ahead of the tip nucleated there: it moves
the front, not a tip), the main cracks of
at least `min_length` (default 48 mm, two hole radii) with their off-axis angles, the cracked
fraction of rock in the 24-100 mm annulus in the shaped sectors (within `sector` deg of the
shaped axis, both ways) and in the perpendicular sectors (within `sector` deg of the normal),
and the cracked rock beyond 100 mm outside +-30 deg of the axis. The "shear" share of that
cracked rock (annulus, far field) is the part JH-2's damage law broke (D reached 1 under
shear and crushing, or the plastic strain reached FS), the rest broke in tension
(`damage_law_broke`); `tension_sector_ratio` is the sector ratio of the rock broken in
tension alone (a diagnostic of what the acceptance's ratio is made of).

With `--ring`, the cracked fraction of rock in the perpendicular sectors band by band in
radius at the last snapshot, and the shear share of each band (`ring_profile`): how thick
the broken ring around the wall is, and what broke it.

    python -m postprocess.fracture RUN.h5 [--json OUT.json] [--rayleigh 2767] [--ring]
"""

import argparse
import json
import math

import numpy as np

from . import cracks
from . import schema as S
from .runfile import RunFile

# Kuru granite (K 47.2, G 24.9 GPa, rho 2773 kg/m^3): c_R from the Rayleigh equation
# (src/materials/fracture.rs rayleigh_speed, checked against Viktorov's fit).
RAYLEIGH = 2767.0


def _polar(snap, hole):
    """Each particle's distance from the hole's centre and its angle off the shaped axis
    (0-90 deg, folded)."""
    rel = np.asarray(snap[S.POSITION], dtype=float) - np.asarray(hole.centre)
    theta = np.degrees(np.arctan2(rel[:, 1], rel[:, 0]) - hole.direction)
    return np.hypot(*rel.T), cracks._fold(theta)


# The `crack` history's causes (src/materials/jh2.rs BreakCause): 1 tension, 2 JH-2 damage
# reached 1, 3 FS erosion.
CAUSE_TENSION = 1.0


def damage_law_broke(snap, cracked):
    """The cracked particles that JH-2's damage law broke (or FS eroded), not tension: their
    crack records the cause (2 or 3). In a file whose cracks all read 1 the cause is not
    recorded there, and cracked rock whose tensile (flaw) damage stayed below 1 is the
    damage law's; without flaws (no `tensile_damage` column) None: not told apart."""
    code = snap.history(S.CRACK)
    if (code > CAUSE_TENSION).any():
        return cracked & (code > CAUSE_TENSION)
    if "tensile_damage" not in snap.columns:
        return None
    return cracked & (snap.history("tensile_damage") < 1.0)


def snapshot_metrics(snap, scene, rock, min_length=0.048, sector=15.0, r_in=0.024, r_out=0.1,
                     far_sector=30.0):
    hole = scene.holes[0]
    r, off = _polar(snap, hole)
    is_rock = cracks.rock_mask(snap, rock)
    cracked = is_rock & (snap.history(S.CRACK) > 0.0)
    opt = cracks.CrackOptions(min_length=min_length)
    holes = cracks.analyse(snap, scene, rock, opt)
    h = holes[0]
    beyond = cracked & (r >= h.crushed_radius)
    front = float(r[beyond].max()) if beyond.any() else float(hole.radius)

    def fraction(mask):
        n = int(mask.sum())
        return float((cracked & mask).sum()) / n if n else 0.0

    annulus = is_rock & (r >= r_in) & (r <= r_out)
    shaped = fraction(annulus & (off <= sector))
    perpendicular = fraction(annulus & (off >= 90.0 - sector))
    main = [c for c in h.main_cracks]
    on_axis = [c for c in main if c.off_axis <= 20.0]
    sides = {int(abs(((c.direction - math.degrees(hole.direction)) + 180) % 360 - 180) > 90)
             for c in on_axis}
    by_shear = damage_law_broke(snap, cracked)
    far = cracked & (r > r_out) & (off > far_sector)
    # The sectors' rock broken in tension alone (a diagnostic; the acceptance counts all).
    tension = cracked & ~by_shear if by_shear is not None else None

    def tension_fraction(mask):
        n = int(mask.sum())
        return float((tension & mask).sum()) / n if n and tension is not None else math.nan

    shaped_t = tension_fraction(annulus & (off <= sector))
    perpendicular_t = tension_fraction(annulus & (off >= 90.0 - sector))

    def shear_share(mask):
        if by_shear is None:
            return math.nan
        n = int((cracked & mask).sum())
        return float((by_shear & mask).sum()) / n if n else 0.0

    return {
        "shear_share_annulus": shear_share(annulus),
        "shear_share_far": shear_share(far),
        "time": float(snap.time),
        "crushed_radius": float(h.crushed_radius),
        "front_radius": front,
        "tip_radius": max(h.connected_radius, float(hole.radius)),
        "main_cracks": len(main),
        "main_cracks_off_axis_over_20deg": len(main) - len(on_axis),
        "off_axis_deg": [round(c.off_axis, 1) for c in main],
        "directions_deg": [round(c.direction, 2) for c in main],
        "lengths_mm": [round(1e3 * c.length, 1) for c in main],
        "axis_sides_with_a_crack": len(sides),
        "cracked_fraction_shaped": shaped,
        "cracked_fraction_perpendicular": perpendicular,
        "sector_ratio": shaped / perpendicular if perpendicular > 0 else math.inf,
        "tension_sector_ratio": (shaped_t / perpendicular_t if perpendicular_t > 0
                                 else math.inf if perpendicular_t == 0 else math.nan),
        "cracked_beyond_100mm_off_axis": int(far.sum()),
    }


# Radius bands of `ring_profile`, m: the wall (24 mm) outwards.
RING_EDGES = (0.024, 0.026, 0.028, 0.030, 0.035, 0.040, 0.050)


def ring_profile(snap, scene, rock, edges=RING_EDGES, sector=15.0):
    """[(r_from, r_to, cracked fraction, shear share)] of the rock within `sector` deg of the
    normal to the shaped axis (both ways), band by band between consecutive `edges` (m): the
    cracked fraction of the band's rock and the part of its cracked rock that JH-2's damage
    law broke (`damage_law_broke`; NaN where not told apart or nothing cracked); a band
    without rock gets NaN."""
    r, off = _polar(snap, scene.holes[0])
    perp = cracks.rock_mask(snap, rock) & (off >= 90.0 - sector)
    cracked = snap.history(S.CRACK) > 0.0
    by_shear = damage_law_broke(snap, cracked)
    out = []
    for a, b in zip(edges, edges[1:]):
        band = perp & (r >= a) & (r < b)
        n, c = int(band.sum()), int((cracked & band).sum())
        share = (float((by_shear & band).sum()) / c if by_shear is not None and c
                 else math.nan)
        out.append((a, b, c / n if n else math.nan, share))
    return out


def run_metrics(path, every=1):
    with RunFile(path) as run:
        rock = run.rock_index()
        rows = [snapshot_metrics(run.snapshot(k), run.scene, rock)
                for k in range(0, run.snapshot_count(), every)]
    for prev, row in zip(rows, rows[1:]):
        dt = row["time"] - prev["time"]
        for key in ("front", "tip"):
            row[f"{key}_speed"] = ((row[f"{key}_radius"] - prev[f"{key}_radius"]) / dt
                                   if dt > 0 else 0.0)
    if rows:
        rows[0]["front_speed"] = rows[0]["tip_speed"] = 0.0
    return rows


def acceptance(rows, rayleigh=RAYLEIGH):
    """Issue 12's acceptance, at the last snapshot (speeds: over all snapshots)."""
    last = rows[-1]
    return {
        "max_front_speed": max(r["front_speed"] for r in rows),
        "max_tip_speed": max(r["tip_speed"] for r in rows),
        "tip_speed_below_rayleigh": all(r["tip_speed"] <= rayleigh for r in rows),
        "front_speed_below_rayleigh": all(r["front_speed"] <= rayleigh for r in rows),
        "main_cracks_within_20deg": last["main_cracks_off_axis_over_20deg"] == 0
        and last["axis_sides_with_a_crack"] == 2,
        "sector_ratio_at_least_3": last["sector_ratio"] >= 3.0,
        "no_far_off_axis_cracks": last["cracked_beyond_100mm_off_axis"] == 0,
    }


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("run", help="HDF5 run file")
    ap.add_argument("--json", help="write the rows and the acceptance here")
    ap.add_argument("--rayleigh", type=float, default=RAYLEIGH, help="Rayleigh speed, m/s")
    ap.add_argument("--every", type=int, default=1, help="use every n-th snapshot")
    ap.add_argument("--ring", action="store_true",
                    help="also print the perpendicular sectors' cracked fraction by radius band")
    args = ap.parse_args(argv)
    rows = run_metrics(args.run, args.every)
    print(f"{'t/us':>6} {'crushed':>8} {'front':>7} {'speed':>7} {'tip':>6} {'speed':>6} "
          f"{'main':>5} {'off>20':>6} "
          f"{'shaped':>7} {'perp':>6} {'far':>6} {'shear%':>6} {'far%':>5}  off-axis angles")
    for r in rows:
        print(f"{1e6 * r['time']:6.1f} {1e3 * r['crushed_radius']:8.1f} {1e3 * r['front_radius']:7.1f} "
              f"{r['front_speed']:7.0f} {1e3 * r['tip_radius']:6.1f} {r['tip_speed']:6.0f} "
              f"{r['main_cracks']:5d} {r['main_cracks_off_axis_over_20deg']:6d} "
              f"{r['cracked_fraction_shaped']:7.3f} {r['cracked_fraction_perpendicular']:6.3f} "
              f"{r['cracked_beyond_100mm_off_axis']:6d} {100 * r['shear_share_annulus']:6.0f} "
              f"{100 * r['shear_share_far']:5.0f}  {r['off_axis_deg']}")
    acc = acceptance(rows, args.rayleigh)
    print(json.dumps(acc))
    last = rows[-1]
    print(f"sector ratio {last['sector_ratio']:.2f}; counting only rock broken in tension "
          f"{last['tension_sector_ratio']:.2f}")
    if args.ring:
        with RunFile(args.run) as run:
            snap = run.snapshot(run.snapshot_count() - 1)
            bands = ring_profile(snap, run.scene, run.rock_index())
        print(f"perpendicular sectors at {1e6 * snap.time:.1f} us, cracked fraction by radius "
              f"(shear share of it):")
        print("  ".join(f"{1e3 * a:.0f}-{1e3 * b:.0f} mm {f:.2f} ({s:.2f})"
                        for a, b, f, s in bands))
    if args.json:
        with open(args.json, "w") as f:
            json.dump({"rows": rows, "acceptance": acc}, f, indent=1)


if __name__ == "__main__":
    main()
