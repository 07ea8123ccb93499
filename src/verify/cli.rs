//! The `verify` and `bench` subcommands (main.rs only forwards to these).

use super::runner::{run_suite, Depth};
use super::{bench, report, Record};
use crate::parallel::Comm;
use crate::{Error, Result};
use std::path::PathBuf;

#[derive(clap::Args)]
pub struct VerifyArgs {
    /// Only the coarsest level of every problem (seconds); CI runs levels 0 and 1
    /// (tests/verify_quick.rs).
    #[arg(long)]
    pub quick: bool,
    /// Markdown report to write (the records go to the same name with .json).
    #[arg(long, default_value = "docs/verification.md")]
    pub out: PathBuf,
    /// Write PNG plots of error against cost to this directory (runs postprocess/plot_verification.py).
    #[arg(long)]
    pub plots: Option<PathBuf>,
    /// Run these problems only, comma-separated (jh2, pwave, plate, energy, detonation,
    /// cavity, rings, fracture, spall, brazilian, graded, graded_energy, long).
    #[arg(long)]
    pub only: Option<String>,
    /// Levels to run, e.g. 0,1 (default: 0 with --quick, else 0,1,2).
    #[arg(long, value_delimiter = ',')]
    pub levels: Option<Vec<usize>>,
}

fn command_line() -> String {
    let args: Vec<String> = std::env::args().skip(1).collect();
    format!("blastsph {}", args.join(" "))
}

pub fn verify(comm: &dyn Comm, args: &VerifyArgs) -> Result<()> {
    let depth = if args.quick {
        Depth::Quick
    } else {
        Depth::Full
    };
    let root = comm.rank() == 0;
    let records = run_suite(
        comm,
        depth,
        args.only.as_deref(),
        args.levels.as_deref(),
        |r| {
            if root {
                println!(
                    "{:<48} {:<32} level {} dx {:.2e}: error {:.3e} (tol {:.1e}) {} {:.2} s",
                    r.problem,
                    r.options,
                    r.level,
                    r.resolution,
                    r.error,
                    r.tolerance,
                    if r.passed() { "ok" } else { "FAIL" },
                    r.wall_s
                );
            }
        },
    )?;
    if root {
        write_outputs(&records, args)?;
    }
    let failed = records.iter().filter(|r| !r.passed()).count();
    if failed > 0 {
        return Err(Error::Run(format!(
            "{failed} of {} verification records outside their tolerance",
            records.len()
        )));
    }
    Ok(())
}

fn write_outputs(records: &[Record], args: &VerifyArgs) -> Result<()> {
    if let Some(dir) = args.out.parent().filter(|d| !d.as_os_str().is_empty()) {
        std::fs::create_dir_all(dir)?;
    }
    std::fs::write(&args.out, report::markdown(records, &command_line()))?;
    let json = args.out.with_extension("json");
    let text = serde_json::to_string_pretty(records)?;
    std::fs::write(&json, text + "\n")?;
    println!("wrote {} and {}", args.out.display(), json.display());
    if let Some(dir) = &args.plots {
        let python = ["/work/venv/bin/python", ".venv/bin/python", "python3"]
            .into_iter()
            .find(|p| !p.contains('/') || std::path::Path::new(p).exists())
            .unwrap_or("python3");
        let status = std::process::Command::new(python)
            .args(["postprocess/plot_verification.py"])
            .arg(&json)
            .arg(dir)
            .status()?;
        if !status.success() {
            return Err(Error::Run(format!("plotting failed: {status}")));
        }
    }
    Ok(())
}

#[derive(clap::Args)]
pub struct BenchArgs {
    /// Particle counts, e.g. 10k,100k,1M.
    #[arg(long, default_value = "10k,100k,1M")]
    pub sizes: String,
    /// Timed steps per size.
    #[arg(long, default_value_t = 10)]
    pub steps: u64,
    /// Markdown file to append the table to.
    #[arg(long, default_value = "docs/benchmarks.md")]
    pub out: PathBuf,
    /// Micro-benchmarks of the step's kernels instead (on the first size).
    #[arg(long)]
    pub micro: bool,
    /// Scenes: elastic, blast or both; or rings: the colliding rings as PySPH's solid_mech
    /// example sets them up (`./run peers` compares the two codes), run at --spacing to the
    /// last of --at (--sizes and --steps do not apply).
    #[arg(long, default_value = "both")]
    pub scenes: String,
    /// With --scenes rings: the particle spacing, e.g. "0.5 mm" (17,592 particles).
    #[arg(long, default_value = "0.5 mm")]
    pub spacing: String,
    /// With --scenes rings: the simulated times at which the left ring's mean vx/v0 is
    /// sampled, comma-separated; the run ends at the last.
    #[arg(long, default_value = "10 us,50 us,100 us,180 us")]
    pub at: String,
    /// Write the results (with the host) as JSON to this file instead of appending a table
    /// to --out.
    #[arg(long)]
    pub json: Option<PathBuf>,
}

fn parse_size(s: &str) -> Result<usize> {
    let t = s.trim().to_ascii_lowercase();
    let (num, mul) = match t.chars().last() {
        Some('k') => (&t[..t.len() - 1], 1e3),
        Some('m') => (&t[..t.len() - 1], 1e6),
        _ => (&t[..], 1.0),
    };
    num.parse::<f64>()
        .ok()
        .filter(|v| *v > 0.0)
        .map(|v| (v * mul).round() as usize)
        .ok_or_else(|| Error::field("--sizes", s, "must be a count like 10k, 100k or 1M"))
}

/// Messages and KiB the busiest rank sent per step.
fn sent(r: &bench::Row) -> String {
    format!(
        "{:.1} messages, {:.1} KiB",
        r.messages_per_step,
        r.bytes_per_step / 1024.0
    )
}

pub fn bench(comm: &dyn Comm, args: &BenchArgs) -> Result<()> {
    let mut sizes = args
        .sizes
        .split(',')
        .map(parse_size)
        .collect::<Result<Vec<_>>>()?;
    sizes.sort_unstable();
    let root = comm.rank() == 0;
    // Every rank calibrates at once, as loaded as in the timed runs; the slowest sets the ratio.
    let mut host = super::host::Host::detect();
    let fastest = comm.max_f64(host.calibration_per_s);
    host.calibration_per_s = comm.min_f64(host.calibration_per_s);
    let mut text = format!(
        "\n### `{}`\n\n{} Ranks' calibrations {:.3e}–{:.3e}/s.\n\n",
        command_line(),
        host.describe(),
        host.calibration_per_s,
        fastest
    );
    if root {
        println!("{}", host.describe());
    }
    if args.scenes == "rings" {
        return bench_rings(comm, args, &host, text);
    }
    if args.micro {
        let rows = bench::micro(comm, sizes[0])?;
        text.push_str(&format!(
            "{} rank(s) × {} thread(s).\n\n| kernel | particles | s per call | ns per particle |\n|---|---|---|---|\n",
            comm.size(),
            rayon::current_num_threads()
        ));
        for m in rows {
            if root {
                println!(
                    "{:<60} {:>9} particles {:.3e} s {:.1} ns/particle",
                    m.name, m.particles, m.seconds_per_call, m.ns_per_particle
                );
            }
            text.push_str(&format!(
                "| {} | {} | {:.3e} | {:.1} |\n",
                m.name, m.particles, m.seconds_per_call, m.ns_per_particle
            ));
        }
    } else {
        let baseline = bench::current_rss();
        text.push_str("| scene | particles | ranks | threads/rank | steps | wall s | particle-steps/s | per core | per core / calibration | peak RSS above start, bytes/particle | halo exchange share of wall | sent per step, busiest rank |\n|---|---|---|---|---|---|---|---|---|---|---|---|\n");
        for &n in &sizes {
            let mut rows = Vec::new();
            if args.scenes != "blast" {
                rows.push(bench::elastic(comm, n, args.steps, baseline)?);
            }
            if args.scenes != "elastic" {
                rows.push(bench::blasting(comm, n, args.steps, baseline)?);
            }
            for r in rows {
                let cores = (r.ranks * r.threads) as f64;
                if root {
                    println!(
                        "{:<18} {:>8} particles, {} ranks x {} threads: {:.3e} particle-steps/s ({:.3e} per core, {:.3e} of the calibration), {:.0} B/particle, halo exchange {:.1} % of wall, {}",
                        r.name, r.particles, r.ranks, r.threads, r.particle_steps_per_s, r.particle_steps_per_s / cores, host.ratio(r.particle_steps_per_s / cores), r.bytes_per_particle, 100.0 * r.exchange_share, sent(&r)
                    );
                }
                text.push_str(&format!(
                    "| {} | {} | {} | {} | {} | {:.2} | {:.3e} | {:.3e} | {:.3e} | {:.0} | {:.1} % | {} |\n",
                    r.name,
                    r.particles,
                    r.ranks,
                    r.threads,
                    r.steps,
                    r.wall_s,
                    r.particle_steps_per_s,
                    r.particle_steps_per_s / cores,
                    host.ratio(r.particle_steps_per_s / cores),
                    r.bytes_per_particle,
                    100.0 * r.exchange_share,
                    sent(&r)
                ));
            }
        }
    }
    if root {
        append_table(&args.out, &text)?;
    }
    Ok(())
}

/// Append a table to the benchmark file (with its header when the file is new).
fn append_table(out: &std::path::Path, text: &str) -> Result<()> {
    use std::io::Write;
    let new = !out.exists();
    let mut f = std::fs::OpenOptions::new()
        .create(true)
        .append(true)
        .open(out)?;
    if new {
        f.write_all(
            b"# Benchmarks\n\nEach table was appended by the command above it (release build).\n",
        )?;
    }
    f.write_all(text.as_bytes())?;
    Ok(())
}

fn parse_quantity(flag: &str, text: &str, dim: crate::units::Dim) -> Result<f64> {
    crate::units::parse_quantity(text.trim(), dim)
        .map_err(|e| Error::field(flag, text, &e))
        .and_then(|v| {
            if v > 0.0 && v.is_finite() {
                Ok(v)
            } else {
                Err(Error::field(flag, text, "must be positive"))
            }
        })
}

/// `bench --scenes rings`: one timed run of the rings of PySPH's example, printed, and
/// written as JSON (--json) or appended as a table to --out.
fn bench_rings(
    comm: &dyn Comm,
    args: &BenchArgs,
    host: &super::host::Host,
    mut text: String,
) -> Result<()> {
    use crate::units::Dim;
    let dx = parse_quantity("--spacing", &args.spacing, Dim::LENGTH)?;
    let at = args
        .at
        .split(',')
        .map(|t| parse_quantity("--at", t, Dim::TIME))
        .collect::<Result<Vec<_>>>()?;
    let r = bench::rings(comm, dx, &at)?;
    if comm.rank() != 0 {
        return Ok(());
    }
    let cores = (r.ranks * r.threads) as f64;
    let samples: Vec<String> = r
        .samples
        .iter()
        .map(|s| format!("{:.3} at {:.4e} s", s.left_vx_over_v0, s.time_s))
        .collect();
    println!(
        "rings (PySPH's set-up), dx {:.3e} m: {} particles, {} steps to {:.4e} s in {:.3} s, \
         {:.3e} particle-steps/s ({:.3e} per core, {:.3e} of the calibration) on {} ranks x {} \
         threads; first dt {:.3e} s; left ring mean vx/v0 {}",
        r.spacing_m,
        r.particles,
        r.steps,
        r.end_time_s,
        r.wall_s,
        r.particle_steps_per_s,
        r.particle_steps_per_s / cores,
        host.ratio(r.particle_steps_per_s / cores),
        r.ranks,
        r.threads,
        r.first_dt_s,
        samples.join(", ")
    );
    if let Some(path) = &args.json {
        #[derive(serde::Serialize)]
        struct Report<'a> {
            command: String,
            host: &'a super::host::Host,
            rings: &'a bench::RingsRun,
        }
        let report = Report {
            command: command_line(),
            host,
            rings: &r,
        };
        let json = serde_json::to_string_pretty(&report)?;
        std::fs::write(path, json + "\n")?;
        return Ok(());
    }
    text.push_str("| scene | spacing m | particles | ranks | threads/rank | steps | simulated s | wall s | particle-steps/s | per core / calibration | left ring mean vx/v0 |\n|---|---|---|---|---|---|---|---|---|---|---|\n");
    text.push_str(&format!(
        "| rings (PySPH's set-up) | {:.3e} | {} | {} | {} | {} | {:.4e} | {:.3} | {:.3e} | {:.3e} | {} |\n",
        r.spacing_m,
        r.particles,
        r.ranks,
        r.threads,
        r.steps,
        r.end_time_s,
        r.wall_s,
        r.particle_steps_per_s,
        host.ratio(r.particle_steps_per_s / cores),
        samples.join(", ")
    ));
    append_table(&args.out, &text)
}
