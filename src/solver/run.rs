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
    /// Particle-steps (updates: with multi-rate stepping those taken) per second of wall time.
    pub rate: f64,
}

/// Step to the end time, recording every step and writing snapshots to `output` at the output
/// times and at the end (each step at most once). On a breakdown (NaN, collapsing dt) a last
/// snapshot is written before the error is returned.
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
                    let _ = out.final_snapshot(sim);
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
        out.final_snapshot(sim)?;
    }
    let seconds = sim.comm.max_f64(start.elapsed().as_secs_f64());
    let steps = sim.step - first_step;
    // Particle updates: every particle every step, or with multi-rate stepping those taken.
    let by_level = sim.comm.sum_u64(&sim.levels.updates);
    let updates = if sim.run.time_levels > 0 {
        by_level.iter().sum::<u64>() as f64
    } else {
        steps as f64 * particles as f64
    };
    let summary = RunSummary {
        steps,
        particles,
        seconds,
        rate: updates / seconds.max(1e-12),
    };
    let peaks = sim
        .comm
        .all_gather_u64(&[peak_rss(), sim.state.owned as u64]);
    if !quiet && sim.comm.rank() == 0 {
        crate::say!(
            "done: t = {:.4e} s, {} steps, {} particles, {:.1} s wall, {:.3e} particle-steps/s, \
             neighbour lists built {} times",
            sim.time,
            steps,
            particles,
            seconds,
            summary.rate,
            sim.list_builds
        );
        if sim.run.time_levels > 0 {
            let total: u64 = by_level.iter().sum();
            let by_level: Vec<String> = by_level
                .iter()
                .enumerate()
                .filter(|(_, &u)| u > 0)
                .map(|(k, u)| format!("level {k}: {u}"))
                .collect();
            crate::say!(
                "multi-rate: {} base steps in {} blocks; particle updates {} ({}), {:.2}× fewer \
                 than single-rate steps of the finest level",
                sim.levels.base_steps,
                steps,
                total,
                by_level.join(", "),
                (sim.levels.base_steps * particles) as f64 / total.max(1) as f64
            );
        }
        for (rank, p) in peaks.iter().enumerate() {
            crate::say!(
                "rank {rank}: {} particles, peak memory {:.2} MB",
                p[1],
                p[0] as f64 / 1e6
            );
        }
    }
    Ok(summary)
}

/// Peak resident set size of this process in bytes (VmHWM), 0 where /proc is missing.
pub fn peak_rss() -> u64 {
    proc_status_bytes("VmHWM:")
}

/// Current resident set size in bytes (VmRSS).
pub fn current_rss() -> u64 {
    proc_status_bytes("VmRSS:")
}

fn proc_status_bytes(key: &str) -> u64 {
    let text = std::fs::read_to_string("/proc/self/status").unwrap_or_default();
    text.lines()
        .find(|l| l.starts_with(key))
        .and_then(|l| l.split_whitespace().nth(1))
        .and_then(|kb| kb.parse::<u64>().ok())
        .map_or(0, |kb| kb * 1024)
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
    crate::say!(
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

/// Threads per rank: the explicit count, else `RAYON_NUM_THREADS`, else the cores shared among
/// the ranks on this node: `node_ranks` as MPI counts them (MPI_Comm_split_type shared), else
/// the launcher's local size (`OMPI_COMM_WORLD_LOCAL_SIZE`, MPICH's `MPI_LOCALNRANKS`,
/// SLURM's `SLURM_NTASKS_PER_NODE`), else 1.
pub fn threads_per_rank(explicit: Option<usize>, node_ranks: Option<usize>) -> usize {
    if let Some(n) = explicit {
        return n.max(1);
    }
    let env_count = |name: &str| {
        std::env::var(name)
            .ok()
            .and_then(|s| s.trim().parse::<usize>().ok())
            .filter(|&n| n > 0)
    };
    if let Some(n) = env_count("RAYON_NUM_THREADS") {
        return n;
    }
    let cores = std::thread::available_parallelism().map_or(1, |n| n.get());
    let local_ranks = node_ranks
        .or_else(|| env_count("OMPI_COMM_WORLD_LOCAL_SIZE"))
        .or_else(|| env_count("MPI_LOCALNRANKS"))
        .or_else(|| env_count("SLURM_NTASKS_PER_NODE"))
        .unwrap_or(1)
        .max(1);
    (cores / local_ranks).max(1)
}

/// Set up the process for stepping: the allocator keeps freed memory, and the global rayon
/// pool gets [`threads_per_rank`] threads, the calling thread being one of them. Its parallel
/// loops then run in place instead of being handed to a pool thread while it sleeps (those
/// hand-offs took 4 % of a 1-thread rings run), and MPI stays on the thread that initialised
/// it. Returns the pool's thread count (an existing pool is kept).
pub fn init_threads(explicit: Option<usize>, node_ranks: Option<usize>) -> usize {
    keep_freed_memory();
    let _ = rayon::ThreadPoolBuilder::new()
        .num_threads(threads_per_rank(explicit, node_ranks))
        .use_current_thread()
        .build_global();
    rayon::current_num_threads()
}

/// Let glibc keep freed memory for reuse: a step allocates and frees the same large buffers
/// (pair points, neighbour lists). Served by fresh mappings or a trimmed heap, each is handed
/// back to the kernel when freed and faulted in again next step: a rings neighbour build took
/// 1.5 × as long, and the elastic block at 1M particles ran at 0.6 × the rate (sys time 4.4 s
/// of 9.5 s). Peak memory barely changes (the buffers are needed again at once).
fn keep_freed_memory() {
    #[cfg(all(target_os = "linux", target_env = "gnu"))]
    // SAFETY: mallopt only sets allocator parameters; called before the buffers exist.
    unsafe {
        libc::mallopt(libc::M_MMAP_MAX, 0);
        libc::mallopt(libc::M_TRIM_THRESHOLD, 1 << 30);
    }
}

#[cfg(test)]
mod tests {
    use super::threads_per_rank;

    #[test]
    fn threads_share_the_cores_among_the_node_ranks() {
        assert_eq!(threads_per_rank(Some(3), Some(8)), 3);
        assert_eq!(threads_per_rank(Some(0), None), 1);
        if std::env::var_os("RAYON_NUM_THREADS").is_none() {
            let cores = std::thread::available_parallelism().map_or(1, |n| n.get());
            // The MPI's count of ranks on the node wins over any launcher variable.
            assert_eq!(threads_per_rank(None, Some(1)), cores);
            assert_eq!(threads_per_rank(None, Some(cores)), 1);
            assert_eq!(threads_per_rank(None, Some(4 * cores)), 1);
        }
    }
}
