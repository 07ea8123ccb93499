//! The shaped charge with its gap filled with air (`configs/tiny.toml`: 120 mm block, 2 mm
//! spacing, ideal gas at 0.1 MPa), run by the binary on 2 ranks. The air is the hard case:
//! 1.2 kg/m³ beside products at GPa (density ratio 1000) and stress-free solids.
//!
//! Asserted:
//! - the run finishes (the solver stops on NaN/Inf, ρ ≤ 0 or dt < 0.1 dt⁰ and names the
//!   particle), every totals row and the last snapshot's x, v, p are finite;
//! - dt_min / dt_start over the steps (the last step, cut to hit the end time, excluded) at
//!   least 0.8 of its measured value ([`DT_BOUND`]);
//! - energy: kinetic + internal (the explosive's detonation energy included) stays within
//!   `ENERGY_BOUND` of its start (no absorbing edges in this scene: nothing may leave);
//! - no solid particle is inside another solid in any snapshot. Rule: a rock or tube
//!   particle (a material with a shear wave speed) is "inside" another solid when that
//!   solid's particles within 1.5 dx enclose it (`verify::setup::enclosing_materials_among`:
//!   no half-plane around it free of them), every particle of it counted (`strict`).
//!   Both runs hold this: 0 in every snapshot ([`STRICT_KNOWN`]). Beside it, with fragments
//!   (failed and below their reference density: opened cracks, no tension; here p = 0 and no
//!   shear) not counted as enclosing,
//!   the count must be 0 throughout: no solid particle inside intact solid or compacted
//!   failed rock. Gas and products are not counted: they may flow through the slits and mix.
//!
//! `early_time` runs to 20 µs (354 steps): the products through the slits, against the air
//! and the tube. `to_0_7_ms` (7728 steps; 147 s with a study beside it, 2026-12-21): in
//! this 120 mm block with free edges the rock is cracked everywhere by 50 µs and dilates
//! (median ρ/ρ0 0.45 at 0.7 ms).

use blastsph::config::Config;
use blastsph::io::{read_series, read_snapshot, snapshot_count, SnapshotData};
use blastsph::materials::{build_all, History, Material, HISTORY};
use blastsph::parallel::Serial;
use blastsph::verify::setup::{enclosing_materials_among, is_fragment};
use std::path::{Path, PathBuf};
use std::time::{Duration, Instant};

mod common;

/// Largest |E − E0| / E0 allowed: measured 4.97e-3 to 20 µs and 6.49e-3 to 0.7 ms
/// (2026-12-21), margin × 2 on the larger.
const ENERGY_BOUND: f64 = 0.013;

/// Smallest dt_min / dt_start allowed per run: measured 0.176 to 20 µs and to 0.7 ms
/// (2026-12-21; the smallest step is the fluid h's step limit while the products and the air
/// move fastest, before 20 µs), margin × 0.8. The solver itself stops below 0.1
/// (`run.min_dt_fraction`), so that floor alone could not fail the test.
const DT_BOUND: f64 = 0.8 * 0.176;

/// Solids inside another solid by the strict rule, per run: the most in any snapshot,
/// measured 2026-12-21 (0 to 20 µs and to 0.7 ms), a count, no margin.
const STRICT_KNOWN: usize = 0;

fn config_path() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("configs/tiny.toml")
}

fn run_tiny(out: &Path, end_time: &str) {
    common::run(
        common::blastsph(2)
            .arg("run")
            .arg(config_path())
            .args(["--quiet", "--threads", "1", "--end-time", end_time, "-o"])
            .arg(out),
        "the air-gap run",
        Duration::from_secs(600),
    );
}

fn column(columns: &[String], name: &str) -> usize {
    columns.iter().position(|c| c == name).unwrap()
}

/// Solid particles enclosed by another solid (the rule in the module comment): `strict`,
/// every particle encloses; else only the particles that are not fragments (see
/// [`is_fragment`]).
fn inside_another_solid(
    s: &SnapshotData,
    materials: &[Box<dyn Material>],
    dx: f64,
    strict: bool,
) -> usize {
    let solid: Vec<bool> = materials
        .iter()
        .map(|m| m.shear_wave_speed(m.rho0(), 0.0) > 0.0)
        .collect();
    let material: Vec<u16> = s
        .values::<i32>("material")
        .unwrap()
        .iter()
        .map(|&m| m as u16)
        .collect();
    let solids = solid
        .iter()
        .enumerate()
        .filter(|(_, &s)| s)
        .fold(0u64, |mask, (m, _)| mask | 1 << m);
    let x = s.values::<[f64; 2]>("x").unwrap();
    let id = s.values::<u64>("id").unwrap();
    let rho = s.values::<f64>("rho").unwrap();
    let slots: Vec<&[f64]> = (0..HISTORY)
        .map(|k| s.values::<f64>(&format!("history_{k}")).unwrap())
        .collect();
    let encloses: Vec<bool> = (0..x.len())
        .map(|i| {
            let m = &materials[material[i] as usize];
            let history: History = std::array::from_fn(|k| slots[k][i]);
            strict || !is_fragment(&**m, &history, rho[i])
        })
        .collect();
    enclosing_materials_among(x, id, &material, &encloses, dx)
        .iter()
        .zip(&material)
        .filter(|(mask, &m)| solid[m as usize] && *mask & solids != 0)
        .count()
}

#[test]
fn early_time() {
    air_gap_shaped_charge_runs_on_two_ranks("0.02 ms");
}

#[test]
fn to_0_7_ms() {
    air_gap_shaped_charge_runs_on_two_ranks("0.7 ms");
}

fn air_gap_shaped_charge_runs_on_two_ranks(end_time: &str) {
    let dir = std::env::temp_dir().join(format!(
        "blastsph-air-gap-{}-{}",
        std::process::id(),
        end_time.replace(' ', "")
    ));
    std::fs::create_dir_all(&dir).unwrap();
    let out = dir.join("tiny_air.h5");
    let start = Instant::now();
    run_tiny(&out, end_time);
    let wall = start.elapsed().as_secs_f64();

    let config = Config::load(&config_path()).unwrap();
    let materials = build_all(&config).unwrap();

    let totals = read_series(&Serial, &out, "totals").unwrap();
    let (t, ke, ie) = (
        column(&totals.columns, "time"),
        column(&totals.columns, "kinetic"),
        column(&totals.columns, "internal"),
    );
    assert!(totals.rows.iter().flatten().all(|v| v.is_finite()));
    let energy: Vec<f64> = totals.rows.iter().map(|r| r[ke] + r[ie]).collect();
    let drift = energy
        .iter()
        .map(|e| ((e - energy[0]) / energy[0]).abs())
        .fold(0.0, f64::max);
    let times: Vec<f64> = totals.rows.iter().map(|r| r[t]).collect();
    let dts: Vec<f64> = times.windows(2).map(|w| w[1] - w[0]).collect();
    let dt_start = dts[0];
    let dt_min = dts[..dts.len() - 1]
        .iter()
        .copied()
        .fold(f64::INFINITY, f64::min);

    let last = read_snapshot(&Serial, &out, None, |_| true).unwrap();
    for name in ["x", "v"] {
        assert!(last
            .values::<[f64; 2]>(name)
            .unwrap()
            .iter()
            .flatten()
            .all(|v| v.is_finite()));
    }
    assert!(last
        .values::<f64>("p")
        .unwrap()
        .iter()
        .all(|v| v.is_finite()));
    let dx = config.scene.particles.spacing;
    // Every snapshot, not only the last: a particle may pass through and out of a hull.
    let (mixed, strict): (Vec<usize>, Vec<usize>) = (0..snapshot_count(&Serial, &out).unwrap())
        .map(|k| {
            let s = read_snapshot(&Serial, &out, Some(k), |_| true).unwrap();
            (
                inside_another_solid(&s, &materials, dx, false),
                inside_another_solid(&s, &materials, dx, true),
            )
        })
        .unzip();
    let mixed_max = mixed.iter().copied().max().unwrap();
    let strict_max = strict.iter().copied().max().unwrap();
    println!(
        "tiny, air gap, 2 ranks, to {end_time}: {} steps, dt_min/dt_start {:.3}, max |dE|/E0 {drift:.3e}, \
         solids inside another solid at most {strict_max} (strict), {mixed_max} (fragments not \
         enclosing) over {} snapshots, wall {wall:.1} s",
        dts.len(),
        dt_min / dt_start,
        mixed.len()
    );
    assert!(
        dt_min / dt_start >= DT_BOUND,
        "dt fell to {} (bound {DT_BOUND})",
        dt_min / dt_start
    );
    assert!(drift < ENERGY_BOUND, "energy changed by {drift}");
    assert_eq!(
        mixed_max, 0,
        "solids inside another solid (fragments not enclosing) per snapshot: {mixed:?}"
    );
    assert_eq!(
        strict_max, STRICT_KNOWN,
        "solids inside another solid (strict) per snapshot: {strict:?}"
    );
    std::fs::remove_dir_all(&dir).ok();
}
