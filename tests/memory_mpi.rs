//! Memory stays bounded over a long run: on 2 ranks, configs/tiny.toml (4071 particles,
//! blasting) to 0.15 ms, about 1370 steps and a snapshot every 0.01 ms, against the same run to
//! 0.01 ms. `blastsph run` reports each rank's peak resident memory (VmHWM) and particle count.
//!
//! Bounds, per rank:
//! - the target of a cluster run: peak ≤ 1 KB per owned particle + 200 MB;
//! - growth from the short to the long run ≤ 1 byte per owned particle and step (a 1000-step
//!   run may grow by 1 KB per particle at most) + 1 MB per extra snapshot (HDF5 keeps some
//!   metadata of every object it wrote, about 0.3 MB per snapshot here). A rank that kept
//!   every step's series rows (≈ 11 bytes per particle and step) fails it.

use std::time::Duration;

mod common;

const LIMIT: Duration = Duration::from_secs(600);

/// (steps, per rank (owned particles, peak bytes)) of a `blastsph run` report.
fn report(text: &str) -> (u64, Vec<(u64, f64)>) {
    let done = text
        .lines()
        .find(|l| l.starts_with("done:"))
        .unwrap_or_else(|| panic!("no done line in\n{text}"));
    let steps = done
        .split(", ")
        .find_map(|p| p.strip_suffix(" steps"))
        .and_then(|n| n.parse().ok())
        .unwrap_or_else(|| panic!("no step count in {done}"));
    let ranks = text
        .lines()
        .filter_map(|l| l.strip_prefix("rank "))
        .map(|l| {
            let (_, rest) = l.split_once(": ").unwrap();
            let (n, rest) = rest.split_once(" particles, peak memory ").unwrap();
            let mb: f64 = rest.strip_suffix(" MB").unwrap().parse().unwrap();
            (n.parse().unwrap(), mb * 1e6)
        })
        .collect();
    (steps, ranks)
}

#[test]
fn memory_does_not_grow_with_the_step_count() {
    let (dir, text) = common::tiny_in_scratch("memory");
    let (config, layout) = common::config_and_layout(&dir, "tiny.toml", &text, LIMIT);
    let run = |end: &str| {
        let out = dir.join(format!("run_{}.h5", end.replace(' ', "")));
        let mut cmd = common::blastsph(2);
        cmd.args([
            "run",
            config.to_str().unwrap(),
            "--end-time",
            end,
            "--layout",
        ])
        .arg(&layout)
        .arg("-o")
        .arg(&out);
        report(&common::run_output(
            &mut cmd,
            &format!("run to {end}"),
            LIMIT,
        ))
    };
    let (short_steps, short) = run("0.01 ms");
    let (long_steps, long) = run("0.15 ms");
    let steps = long_steps - short_steps;
    assert!(long_steps >= 1000, "{long_steps} steps");
    let extra_snapshots = 14.0;
    for (rank, (&(_, before), &(owned, after))) in short.iter().zip(&long).enumerate() {
        let target = 1e3 * owned as f64 + 200e6;
        assert!(
            after <= target,
            "rank {rank}: peak {:.1} MB > 1 KB x {owned} particles + 200 MB",
            after / 1e6
        );
        let allowed = owned as f64 * steps as f64 + 1e6 * extra_snapshots;
        eprintln!(
            "rank {rank}: {owned} particles, peak {:.1} MB after {short_steps} steps, {:.1} MB after {long_steps} (allowed growth {:.1} MB)",
            before / 1e6,
            after / 1e6,
            allowed / 1e6
        );
        assert!(
            after - before <= allowed,
            "rank {rank}: peak grew from {:.1} MB to {:.1} MB in {steps} more steps \
             ({:.1} bytes per particle and step; allowed {:.1} MB)",
            before / 1e6,
            after / 1e6,
            (after - before) / (owned as f64 * steps as f64),
            allowed / 1e6
        );
    }
    std::fs::remove_dir_all(&dir).ok();
}
