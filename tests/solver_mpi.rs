//! Rank-count invariance and restart equality of `blastsph run`, through the binary under
//! mpirun: the last snapshots (sorted by id) and the totals series must agree bit for bit.

use blastsph::io::{read_series, read_snapshot, ColumnValues, SnapshotData};
use blastsph::parallel::Serial;
use std::path::{Path, PathBuf};
use std::time::Duration;

mod common;

const CONFIG: &str = concat!(env!("CARGO_MANIFEST_DIR"), "/tests/data/solver_small.toml");

/// A folder of the test `name` alone (each test removes its own when it ends).
fn workdir_of(name: &str) -> PathBuf {
    let d = std::env::temp_dir().join(format!("blastsph-solver-mpi-{name}-{}", std::process::id()));
    std::fs::create_dir_all(&d).unwrap();
    d
}

fn workdir() -> PathBuf {
    let d = std::env::temp_dir().join(format!("blastsph-solver-mpi-{}", std::process::id()));
    std::fs::create_dir_all(&d).unwrap();
    d
}

fn run(ranks: usize, out: &Path, extra: &[&str]) {
    run_config(CONFIG, ranks, out, extra)
}

fn run_config(config: &str, ranks: usize, out: &Path, extra: &[&str]) {
    let mut cmd = common::blastsph(ranks);
    cmd.args(["run", config, "--quiet", "--threads", "1"]);
    if !extra.contains(&"--restart") {
        cmd.arg("-o").arg(out);
    }
    cmd.args(extra);
    common::run(
        &mut cmd,
        &format!("{ranks} ranks {extra:?}"),
        Duration::from_secs(300),
    );
}

/// Rows sorted by id, each column as bit patterns (rank column left out).
fn canonical(s: &SnapshotData) -> Vec<(String, Vec<Vec<u64>>)> {
    let ids = s.values::<u64>("id").unwrap();
    let mut order: Vec<usize> = (0..ids.len()).collect();
    order.sort_by_key(|&i| ids[i]);
    let mut cols: Vec<(String, Vec<Vec<u64>>)> = s
        .columns
        .iter()
        .filter(|c| c.name != "rank")
        .map(|c| {
            let rows: Vec<Vec<u64>> = match &c.values {
                ColumnValues::F64(v) => v.iter().map(|x| vec![x.to_bits()]).collect(),
                ColumnValues::F64x2(v) => v.iter().map(|x| x.map(f64::to_bits).to_vec()).collect(),
                ColumnValues::F64x4(v) => v.iter().map(|x| x.map(f64::to_bits).to_vec()).collect(),
                ColumnValues::U64(v) => v.iter().map(|&x| vec![x]).collect(),
                ColumnValues::I32(v) => v.iter().map(|&x| vec![x as u64]).collect(),
            };
            (
                c.name.clone(),
                order.iter().map(|&i| rows[i].clone()).collect(),
            )
        })
        .collect();
    cols.sort_by(|a, b| a.0.cmp(&b.0));
    cols
}

fn last(path: &Path) -> SnapshotData {
    read_snapshot(&Serial, path, None, |_| true).unwrap()
}

fn assert_same(a: &Path, b: &Path, what: &str) {
    let (sa, sb) = (last(a), last(b));
    assert_eq!(
        (sa.step, sa.time.to_bits()),
        (sb.step, sb.time.to_bits()),
        "{what}: step/time"
    );
    for ((na, ca), (nb, cb)) in canonical(&sa).iter().zip(canonical(&sb).iter()) {
        assert_eq!(na, nb, "{what}: columns");
        assert!(ca == cb, "{what}: column {na} differs");
    }
    let ta = read_series(&Serial, a, "totals").unwrap();
    let tb = read_series(&Serial, b, "totals").unwrap();
    let bits = |rows: &Vec<Vec<f64>>| -> Vec<Vec<u64>> {
        rows.iter()
            .map(|r| r.iter().map(|x| x.to_bits()).collect())
            .collect()
    };
    assert!(
        bits(&ta.rows) == bits(&tb.rows),
        "{what}: totals series differ"
    );
}

#[test]
fn runs_on_1_2_3_ranks_are_bit_identical_and_restart_continues_exactly() {
    let dir = workdir();
    let one = dir.join("one.h5");
    run(1, &one, &[]);
    let s = last(&one);
    // The blast must have moved the rock, or the comparison proves nothing.
    let v = s.values::<[f64; 2]>("v").unwrap();
    let vmax = v.iter().map(|v| v[0].hypot(v[1])).fold(0.0, f64::max);
    assert!(vmax > 1.0 && vmax.is_finite(), "largest speed {vmax} m/s");
    for ranks in [2, 3] {
        let path = dir.join(format!("n{ranks}.h5"));
        run(ranks, &path, &[]);
        assert_same(&one, &path, &format!("{ranks} ranks vs 1"));
    }
    // Interrupted at half time on 1 rank, continued on 2.
    let part = dir.join("restart.h5");
    run(1, &part, &["--end-time", "4 us"]);
    let half = last(&part);
    assert!(
        half.step > 0 && half.step < s.step,
        "interrupted at step {}",
        half.step
    );
    run(2, &part, &["--restart", part.to_str().unwrap()]);
    assert_same(&one, &part, "restart on 2 ranks vs uninterrupted");
    // Interrupted on 2 ranks, continued on 3: the strips read overlap the strips written
    // (a collective read of such windows once left rank 1 with garbage rows).
    let part = dir.join("restart3.h5");
    run(2, &part, &["--end-time", "4 us"]);
    run(3, &part, &["--restart", part.to_str().unwrap()]);
    assert_same(&one, &part, "restart on 3 ranks vs uninterrupted");
    std::fs::remove_dir_all(&dir).ok();
}

/// The graded layout (points relaxed beside each change of spacing, strain rates
/// renormalised on mixed-h particles) on 1 and 2 ranks.
#[test]
fn graded_runs_on_1_and_2_ranks_are_bit_identical() {
    let config = concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/tests/data/solver_small_graded.toml"
    );
    let dir = workdir_of("graded");
    let one = dir.join("one.h5");
    run_config(config, 1, &one, &[]);
    let s = last(&one);
    // Several spacings, and the blast has moved the rock.
    let h = s.values::<f64>("h").unwrap();
    let (lo, hi) = h
        .iter()
        .fold((f64::INFINITY, 0.0f64), |(a, b), &x| (a.min(x), b.max(x)));
    assert!(hi >= 3.0 * lo, "smoothing lengths {lo} .. {hi}");
    let v = s.values::<[f64; 2]>("v").unwrap();
    let vmax = v.iter().map(|v| v[0].hypot(v[1])).fold(0.0, f64::max);
    assert!(vmax > 1.0 && vmax.is_finite(), "largest speed {vmax} m/s");
    let two = dir.join("two.h5");
    run_config(config, 2, &two, &[]);
    assert_same(&one, &two, "graded, 2 ranks vs 1");
    std::fs::remove_dir_all(&dir).ok();
}

/// Multi-rate stepping on the graded layout (levels 0–2 from the wall out): 1, 2 and 3 ranks
/// and a restart at a snapshot (1 rank, continued on 2) give the same bits; the particles
/// step at more than one level, and the run differs from single-rate stepping (or the
/// comparison would prove nothing about the multi-rate path).
#[test]
fn multirate_runs_on_1_2_3_ranks_and_across_restart_are_bit_identical() {
    let config = concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/tests/data/solver_small_graded.toml"
    );
    let dir = workdir_of("multirate");
    let levels = ["--time-levels", "2"];
    let one = dir.join("one.h5");
    run_config(config, 1, &one, &levels);
    let s = last(&one);
    let used: std::collections::BTreeSet<i32> = (1..=3)
        .flat_map(|k| {
            let snap = read_snapshot(&Serial, &one, Some(k), |_| true).unwrap();
            snap.values::<i32>("level").unwrap().to_vec()
        })
        .collect();
    assert!(used.len() >= 2, "levels in use {used:?}");
    let single = dir.join("single.h5");
    run_config(config, 1, &single, &[]);
    let v_of = |s: &SnapshotData| s.values::<[f64; 2]>("v").unwrap().to_vec();
    assert!(
        v_of(&last(&single)) != v_of(&s),
        "multi-rate run equals single-rate"
    );
    for ranks in [2, 3] {
        let path = dir.join(format!("n{ranks}.h5"));
        run_config(config, ranks, &path, &levels);
        assert_same(&one, &path, &format!("multi-rate, {ranks} ranks vs 1"));
    }
    let part = dir.join("restart.h5");
    let mut first = levels.to_vec();
    first.extend(["--end-time", "2 us"]);
    run_config(config, 1, &part, &first);
    let mut rest = levels.to_vec();
    rest.extend(["--restart", part.to_str().unwrap()]);
    run_config(config, 2, &part, &rest);
    assert_same(
        &one,
        &part,
        "multi-rate, restart on 2 ranks vs uninterrupted",
    );
    std::fs::remove_dir_all(&dir).ok();
}

/// Every particle whose h changed keeps h ρ^½ of the first snapshot, to round-off, unless it
/// is at the cap (8 × 1.2 × 2 mm): h and ρ move by the same divergence (measured worst
/// 1.3e-15 over 33 particles, 2026-12-21). In this short run the 2 % clamp does not bind even
/// without the step limit; the limit itself is tested in `solver::integrate`.
fn h_follows_density(path: &Path) {
    let (a, b) = (
        read_snapshot(&Serial, path, Some(0), |_| true).unwrap(),
        last(path),
    );
    let kept = |s: &SnapshotData| {
        let (ids, h, rho) = (
            s.values::<u64>("id").unwrap(),
            s.values::<f64>("h").unwrap(),
            s.values::<f64>("rho").unwrap(),
        );
        let mut rows: Vec<(u64, f64, f64)> = (0..ids.len())
            .map(|i| (ids[i], h[i], h[i] * rho[i].sqrt()))
            .collect();
        rows.sort_by_key(|r| r.0);
        rows
    };
    let cap = 8.0 * 1.2 * 2e-3;
    let (mut followed, mut worst) = (0, 0.0f64);
    for (first, now) in kept(&a).iter().zip(kept(&b).iter()) {
        assert_eq!(first.0, now.0, "the same particles in both snapshots");
        if now.1 != first.1 && now.1 < cap * (1.0 - 1e-12) {
            followed += 1;
            worst = worst.max((now.2 / first.2 - 1.0).abs());
        }
    }
    assert!(
        followed >= 10,
        "{followed} particles whose h followed the density"
    );
    // Round-off of the two exponentials over the run's steps, with room for 10^4 steps.
    assert!(
        worst <= 1e-11,
        "h ρ^½ off the first snapshot's by {worst:.3e}"
    );
}

/// Fluid smoothing lengths that follow the density (`run.fluid_h = "density"`): h changes
/// every step, so the halos carry it with the stress fields and the lists are rebuilt on its
/// growth. 1, 2 and 3 ranks and a restart give the same bits.
#[test]
fn fluid_h_runs_on_1_2_3_ranks_and_across_restart_are_bit_identical() {
    let config = concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/tests/data/solver_small_fluid_h.toml"
    );
    // Its own folder: the first test removes `workdir()` when it ends.
    let dir = std::env::temp_dir().join(format!("blastsph-fluid-h-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let one = dir.join("one.h5");
    run_config(config, 1, &one, &[]);
    let s = last(&one);
    // The products' h must have grown, or the comparison proves nothing.
    let h = s.values::<f64>("h").unwrap();
    let hi = h.iter().copied().fold(0.0f64, f64::max);
    assert!(hi > 1.2 * (1.2 * 2e-3), "largest h {hi} m (fixed: 2.4 mm)");
    h_follows_density(&one);
    for ranks in [2, 3] {
        let path = dir.join(format!("n{ranks}.h5"));
        run_config(config, ranks, &path, &[]);
        assert_same(&one, &path, &format!("fluid h, {ranks} ranks vs 1"));
    }
    let part = dir.join("restart.h5");
    run_config(config, 2, &part, &["--end-time", "4 us"]);
    run_config(config, 3, &part, &["--restart", part.to_str().unwrap()]);
    assert_same(&one, &part, "fluid h, restart on 3 ranks vs uninterrupted");
    std::fs::remove_dir_all(&dir).ok();
}
