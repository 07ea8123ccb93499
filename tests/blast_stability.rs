//! Stability at the explosive: the single-hole shaped charge (configs/single_hole.toml, its
//! charge, tube and materials unchanged, the gap void; the block cut to 120 mm × 120 mm and a
//! 2 mm spacing so that it runs in seconds) goes to 0.7 ms with no NaN and no time-step
//! collapse (the solver stops on either), on 2 ranks. Energy may only leave (absorbing edges);
//! the largest gain of kinetic + internal energy over its start must stay below 1.9 %
//! (measured 9.30e-3 on 2026-12-21, margin × 2) and dt_min / dt_first above 0.40 (measured
//! 0.497, margin × 0.8).
//!
//! The `#[ignore]`d `mpi_child` test is the MPI program; the outer test starts this executable
//! under `mpirun -n 2`.

use blastsph::generation::generate;
use blastsph::parallel::{Comm, MpiComm};
use blastsph::solver::Simulation;
use blastsph::verify::setup::coarse_single_hole;
use std::time::{Duration, Instant};

mod common;

/// Run to the end; returns (particles, steps, max (E − E0) / E0, smallest dt / first dt).
fn run(comm: &dyn Comm) -> (u64, u64, f64, f64) {
    let config = coarse_single_hole().unwrap();
    let method = config.scene.particles.method;
    let (layout, _) = generate(comm, &config, method).unwrap();
    let mut sim = Simulation::new(comm, &config, layout).unwrap();
    let mut e0 = None;
    let mut drift: f64 = 0.0;
    let mut min_dt = f64::INFINITY;
    let mut last_time = 0.0;
    sim.run_to_end(|s, t| {
        let e = t.kinetic + t.internal;
        let e0 = *e0.get_or_insert(e);
        drift = drift.max((e - e0) / e0);
        if s.time < s.run.end_time {
            min_dt = min_dt.min(s.time - last_time);
        }
        last_time = s.time;
    })
    .unwrap_or_else(|e| panic!("rank {}: {e}", comm.rank()));
    (sim.particles(), sim.step, drift, min_dt / sim.dt_first)
}

#[test]
#[ignore = "the MPI program that the outer test starts under mpirun"]
fn mpi_child() {
    if !common::started_as_mpi_child() {
        return;
    }
    let comm = MpiComm::init().expect("MPI initialised twice");
    let start = Instant::now();
    let (particles, steps, drift, dt_ratio) = run(&comm);
    if comm.rank() == 0 {
        println!(
            "single hole, 2 mm, 120 mm block, {} ranks: {particles} particles, {steps} steps to 0.7 ms, \
             max energy gain (E - E0)/E0 {drift:.3e}, min dt / first dt {dt_ratio:.3}, {:.1} s",
            comm.size(),
            start.elapsed().as_secs_f64()
        );
    }
    // The gain comes in the first ~15 µs (the products' expansion into the void at 2 mm), then
    // the absorbing edges drain it; `--nocapture` prints the present value.
    assert!(drift < 0.019, "energy grew by {drift}");
    assert!(dt_ratio > 0.40, "dt fell to {dt_ratio} of its first value");
}

#[test]
fn single_hole_runs_to_0_7_ms_on_two_ranks() {
    common::run(
        common::mpi_child(2).arg("--nocapture"),
        "the 2-rank blast run",
        Duration::from_secs(300),
    );
}
