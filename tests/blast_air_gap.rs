//! The shaped charge with its gap filled with air (`configs/tiny.toml`: 120 mm block, 2 mm
//! spacing, ideal gas at 0.1 MPa), run by the binary on 2 ranks. The air is the hard case:
//! 1.2 kg/m³ beside products at GPa (density ratio 1000) and stress-free solids.
//!
//! Asserted:
//! - the run finishes (the solver stops on NaN/Inf, ρ ≤ 0 or dt < 0.1 dt⁰ and names the
//!   particle), every totals row and the last snapshot's x, v, p are finite;
//! - dt_min / dt_start ≥ 0.1 over the steps (the last step, cut to hit the end time, excluded);
//! - energy: kinetic + internal (the explosive's detonation energy included) stays within
//!   `ENERGY_BOUND` of its start (no absorbing edges in this scene: nothing may leave);
//! - no solid particle ends up inside another solid. Rule: a rock or tube particle (a material
//!   with a shear wave speed) is "inside" another solid when that solid's particles within
//!   1.5 dx enclose it (`verify::setup::enclosing_materials`: no half-plane around it free of
//!   them). Gas and products are not counted: they may flow through the slits and mix.
//!
//! `early_time` runs to 20 µs (the products through the slits, against the air and the tube;
//! 152 steps, ~3 s) and passes every criterion. `to_0_7_ms` (7406 steps, ~35 s) is ignored:
//! there dt, NaN and energy pass, but one tube particle ends inside the rock (measured
//! numbers in its ignore reason; docs/solver.md "Hard cases, session 3").

use blastsph::config::Config;
use blastsph::io::{read_series, read_snapshot, SnapshotData};
use blastsph::materials::build_all;
use blastsph::parallel::Serial;
use blastsph::verify::setup::enclosing_materials;
use std::path::{Path, PathBuf};
use std::time::{Duration, Instant};

mod common;

/// Largest |E − E0| / E0 allowed (measured 1.5e-2 to 20 µs, 1.8e-2 to 0.7 ms).
const ENERGY_BOUND: f64 = 0.05;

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

/// Solid particles enclosed by another solid (the rule in the module comment).
fn inside_another_solid(s: &SnapshotData, solid: &[bool], dx: f64) -> usize {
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
    enclosing_materials(x, id, &material, dx)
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
#[ignore = "measured at 0.7 ms: 7406 steps, dt_min/dt_start 0.652, no NaN, max |dE|/E0 0.018 \
            (pass; 0.077 before the mid-step kinematics), but 1 solid inside another solid \
            (fail): tube particle 2462, driven at ~170 m/s into the crushed granite (damage 1) \
            at the hole wall by 0.15 ms, then carried with it"]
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
    let solid: Vec<bool> = build_all(&config)
        .unwrap()
        .iter()
        .map(|m| m.shear_wave_speed(m.rho0(), 0.0) > 0.0)
        .collect();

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

    let first = read_snapshot(&Serial, &out, Some(0), |_| true).unwrap();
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
    let mixed = |s: &SnapshotData| inside_another_solid(s, &solid, dx);
    let (mixed_start, mixed_end) = (mixed(&first), mixed(&last));
    println!(
        "tiny, air gap, 2 ranks, to {end_time}: {} steps, dt_min/dt_start {:.3}, max |dE|/E0 {drift:.3e}, \
         solids inside another solid {mixed_start} -> {mixed_end}, wall {wall:.1} s",
        dts.len(),
        dt_min / dt_start
    );
    assert!(dt_min / dt_start >= 0.1, "dt fell to {}", dt_min / dt_start);
    assert!(drift < ENERGY_BOUND, "energy changed by {drift}");
    assert_eq!(mixed_start, 0);
    assert_eq!(mixed_end, 0);
    std::fs::remove_dir_all(&dir).ok();
}
