//! The time loop with output and progress: what `blastsph run` and the benchmarks call.

use super::output::Output;
use super::Simulation;
use crate::Result;
use std::time::Instant;

/// What a finished run reports.
#[derive(Clone, Copy, Debug, Default)]
pub struct RunSummary {
    pub steps: u64,
    pub particles: u64,
    pub seconds: f64,
    /// Particle-steps per second of wall time.
    pub rate: f64,
}

/// Step to the end time, recording every step and writing snapshots to `output`. On a
/// breakdown (NaN, collapsing dt) a last snapshot is written before the error is returned.
pub fn run(
    sim: &mut Simulation,
    mut output: Option<&mut Output>,
    quiet: bool,
) -> Result<RunSummary> {
    let particles = sim.particles();
    let first_step = sim.step;
    let start = Instant::now();
    let mut last_report = start;
    if let Some(out) = output.as_deref_mut() {
        out.maybe_snapshot(sim)?;
    }
    while sim.time < sim.run.end_time {
        match sim.step() {
            Ok(totals) => {
                if let Some(out) = output.as_deref_mut() {
                    out.record(sim, &totals);
                    out.maybe_snapshot(sim)?;
                }
            }
            Err(e) => {
                if let Some(out) = output.as_deref_mut() {
                    // Best effort: the state may hold the NaN that stopped the run.
                    let _ = out.snapshot(sim);
                }
                return Err(e);
            }
        }
        if !quiet && sim.comm.rank() == 0 && last_report.elapsed().as_secs_f64() > 2.0 {
            last_report = Instant::now();
            print_progress(sim, particles, sim.step - first_step, start);
        }
    }
    if let Some(out) = output {
        out.snapshot(sim)?;
    }
    let seconds = sim.comm.max_f64(start.elapsed().as_secs_f64());
    let steps = sim.step - first_step;
    let summary = RunSummary {
        steps,
        particles,
        seconds,
        rate: steps as f64 * particles as f64 / seconds.max(1e-12),
    };
    if !quiet && sim.comm.rank() == 0 {
        println!(
            "done: t = {:.4e} s, {} steps, {} particles, {:.1} s wall, {:.3e} particle-steps/s",
            sim.time, steps, particles, seconds, summary.rate
        );
    }
    Ok(summary)
}

fn print_progress(sim: &Simulation, particles: u64, steps: u64, start: Instant) {
    let wall = start.elapsed().as_secs_f64();
    let rate = steps as f64 / wall;
    let remaining = (sim.run.end_time - sim.time).max(0.0);
    let eta = if sim.dt_prev > 0.0 && rate > 0.0 {
        remaining / sim.dt_prev / rate
    } else {
        f64::NAN
    };
    println!(
        "t = {:.4e} / {:.4e} s ({:5.1} %)  step {}  {:.1} steps/s  {} particles  ETA {:.0} s",
        sim.time,
        sim.run.end_time,
        100.0 * sim.time / sim.run.end_time,
        sim.step,
        rate,
        particles,
        eta
    );
}

/// Threads per rank: the explicit count, else the cores shared among the ranks on this node.
pub fn threads_per_rank(explicit: Option<usize>) -> usize {
    if let Some(n) = explicit {
        return n.max(1);
    }
    let cores = std::thread::available_parallelism().map_or(1, |n| n.get());
    let local_ranks = std::env::var("OMPI_COMM_WORLD_LOCAL_SIZE")
        .ok()
        .and_then(|s| s.parse::<usize>().ok())
        .unwrap_or(1)
        .max(1);
    (cores / local_ranks).max(1)
}
