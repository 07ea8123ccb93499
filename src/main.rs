//! The `blastsph` command line: a thin layer over the library.

use blastsph::config::{Config, LayoutMethod};
use blastsph::parallel::{finish, Comm, MpiComm, Serial, Strips};
use clap::{Parser, Subcommand};
use std::path::{Path, PathBuf};
use std::process::ExitCode;

#[derive(Parser)]
#[command(
    name = "blastsph",
    version,
    about = "2-D SPH for shaped-charge rock blasting"
)]
struct Cli {
    #[command(subcommand)]
    command: Command,
}

#[derive(Subcommand)]
enum Command {
    /// Check a config file and print the resolved scene.
    Check { config: PathBuf },
    /// Lay out the particles of a scene (run under mpirun for several strips).
    Generate(GenerateArgs),
    /// Run a simulation (under mpirun for several strips).
    Run(RunArgs),
    /// Run the verification suite and write docs/verification.md.
    #[cfg(feature = "verify")]
    Verify(blastsph::verify::cli::VerifyArgs),
    /// Measure throughput and memory (under mpirun for several ranks).
    #[cfg(feature = "verify")]
    Bench(blastsph::verify::cli::BenchArgs),
}

#[derive(clap::Args)]
struct RunArgs {
    config: PathBuf,
    /// Run file to write (default: the config's name with .h5 in the current directory). With
    /// --restart: continue in a copy of the restart file at this path.
    #[arg(short = 'o', long)]
    output: Option<PathBuf>,
    /// Continue the run in this file from its last snapshot (the file must have been made
    /// from the same geometry, materials and spacing).
    #[arg(long, conflicts_with_all = ["layout", "method"])]
    restart: Option<PathBuf>,
    /// Read the particles from a `generate` file instead of laying them out (the file must
    /// have been made from the same geometry, materials and spacing).
    #[arg(long)]
    layout: Option<PathBuf>,
    /// Layout method when laying out on the fly (lattice or adaptive).
    #[arg(long)]
    method: Option<String>,
    /// Particle spacing with unit, e.g. "0.5 mm" (a bare number is in metres). With
    /// --restart it must be the spacing the run was made with.
    #[arg(long)]
    spacing: Option<String>,
    /// End time with unit, e.g. "0.1 ms" (overrides run.end_time).
    #[arg(long)]
    end_time: Option<String>,
    /// Multi-rate stepping up to this level, 0–4 (overrides run.time_levels; 0: single rate).
    #[arg(long)]
    time_levels: Option<i64>,
    /// rayon threads per rank (default: cores / ranks on the node).
    #[arg(long)]
    threads: Option<usize>,
    /// Print nothing but errors.
    #[arg(long)]
    quiet: bool,
}

fn run(comm: &dyn Comm, args: &RunArgs) -> Result<(), blastsph::Error> {
    use blastsph::solver::{output, run, Simulation};
    // The pool was set up in main with --threads.
    let threads = rayon::current_num_threads();
    let mut config = load_with_overrides(
        &args.config,
        args.method.as_deref(),
        args.spacing.as_deref(),
    )?;
    if let Some(t) = &args.end_time {
        config.run.end_time = blastsph::units::parse_quantity(t, blastsph::units::Dim::TIME)
            .and_then(|v| {
                if v > 0.0 {
                    Ok(v)
                } else {
                    Err("must be positive".to_string())
                }
            })
            .map_err(|e| blastsph::Error::field("--end-time", t, &e))?;
    }
    if args.time_levels.is_some() {
        config.run.time_levels =
            blastsph::config::time_levels(args.time_levels, config.run.sph.xsph, "--time-levels")?;
    }
    let quiet = args.quiet;
    if let Some(from) = &args.restart {
        let path = restart_file(comm, from, args.output.as_deref())?;
        let path = &path;
        let point = output::read_restart(comm, path, &config)?;
        let snapshot = point.snapshot.clone();
        let mut sim = Simulation::restore(comm, &config, point)?;
        let mut out = output::Output::resume(comm, path, &snapshot, &config.output)?;
        if !quiet && comm.rank() == 0 {
            blastsph::say!(
                "restart from {} at t = {:.4e} s, step {}",
                path.display(),
                sim.time,
                sim.step
            );
        }
        run::run(&mut sim, Some(&mut out), quiet)?;
        return Ok(());
    }
    let out_path = args
        .output
        .clone()
        .unwrap_or_else(|| PathBuf::from(format!("{}.h5", config.scene.name)));
    blastsph::io::check_output_path("-o", &out_path)?;
    if let Some(layout) = &args.layout {
        if same_file(layout, &out_path) {
            return Err(blastsph::Error::field(
                "-o",
                out_path.display(),
                &format!(
                    "is the layout file --layout {}: the run would overwrite what it reads (choose another -o)",
                    layout.display()
                ),
            ));
        }
    }
    // The layout method that made the particles: the layout file's, else the config's.
    let (layout, method) = match &args.layout {
        Some(path) => {
            // Rank r reads a uniform strip of the domain; the solver balances the strips.
            let (domain, rank, size) = (config.scene.domain, comm.rank(), comm.size());
            let keep = move |p| Strips::in_uniform_strip(p, domain, rank, size);
            let (layout, info) = blastsph::io::read_layout(comm, path, keep)?;
            let what = format!("layout {}", path.display());
            blastsph::config::check_scene(&info.scene, &config, &what)?;
            (layout, info.method)
        }
        None => {
            let method = config.scene.particles.method;
            let layout = blastsph::generation::generate(comm, &config, method)?.0;
            (layout, method.name().to_string())
        }
    };
    let mut sim = Simulation::new(comm, &config, layout)?;
    test_failure_hook(comm)?;
    let mut out = output::Output::create(&sim, &out_path, &config, &method)?;
    let particles = sim.particles();
    if !quiet && comm.rank() == 0 {
        for m in &sim.materials {
            for w in m.warnings() {
                eprintln!("blastsph: warning: material {}: {w}", m.name());
            }
        }
    }
    if !quiet && comm.rank() == 0 {
        blastsph::say!(
            "{}: {} particles on {} ranks x {} threads, end time {:.4e} s -> {}",
            config.scene.name,
            particles,
            comm.size(),
            threads,
            config.run.end_time,
            out_path.display()
        );
    }
    run::run(&mut sim, Some(&mut out), quiet)?;
    Ok(())
}

/// The run file a restart continues in: `from` itself, or a copy of it at `output` (made by
/// rank 0 before any rank opens it).
fn restart_file(
    comm: &dyn Comm,
    from: &Path,
    output: Option<&Path>,
) -> Result<PathBuf, blastsph::Error> {
    let Some(to) = output.filter(|to| !same_file(from, to)) else {
        return Ok(from.to_path_buf());
    };
    blastsph::io::check_output_path("-o", to)?;
    let copied = if comm.rank() == 0 {
        std::fs::copy(from, to)
            .map(|_| ())
            .map_err(|source| blastsph::Error::Copy {
                from: from.to_path_buf(),
                to: to.to_path_buf(),
                source,
            })
    } else {
        Ok(())
    };
    blastsph::parallel::agree(comm, copied)?;
    Ok(to.to_path_buf())
}

/// Whether two paths name the same file (an existing file by its canonical path; a missing
/// one by its folder's).
fn same_file(a: &Path, b: &Path) -> bool {
    let canonical = |p: &Path| {
        p.canonicalize().ok().or_else(|| {
            let parent = match p.parent() {
                Some(d) if !d.as_os_str().is_empty() => d,
                _ => Path::new("."),
            };
            Some(parent.canonicalize().ok()?.join(p.file_name()?))
        })
    };
    match (canonical(a), canonical(b)) {
        (Some(x), Some(y)) => x == y,
        _ => a == b,
    }
}

/// Test hook: `BLASTSPH_TEST_FAIL_RANK=R` makes rank R (and only it) of `blastsph run` fail
/// between the set-up of the simulation and the creation of the run file, where the other
/// ranks wait in a collective call. The integration tests use it to check that an error on
/// one rank ends every rank (tests/failures_mpi.rs); it is read nowhere else.
fn test_failure_hook(comm: &dyn Comm) -> Result<(), blastsph::Error> {
    const VAR: &str = "BLASTSPH_TEST_FAIL_RANK";
    match std::env::var(VAR) {
        Ok(r) if r.trim() == comm.rank().to_string() => Err(blastsph::Error::Run(format!(
            "failure injected on this rank by the test hook {VAR}={r}"
        ))),
        _ => Ok(()),
    }
}

#[derive(clap::Args)]
struct GenerateArgs {
    config: PathBuf,
    /// Layout method (default: the config's particles.method).
    #[arg(long)]
    method: Option<String>,
    /// Particle spacing with unit, e.g. "0.5 mm" (default: the config's particles.spacing).
    #[arg(long)]
    spacing: Option<String>,
    /// Write the layout to this HDF5 file.
    #[arg(short = 'o', long)]
    output: Option<PathBuf>,
    /// Write the layout as LS-DYNA keywords to this file.
    #[arg(long)]
    lsdyna: Option<PathBuf>,
    /// Write the metrics as JSON to this file.
    #[arg(long)]
    metrics_json: Option<PathBuf>,
    /// Print nothing but errors.
    #[arg(long)]
    quiet: bool,
}

/// Load the config with command-line overrides written into its text, so that the usual
/// validation (e.g. the resolution check) applies and the stored config text is what ran.
fn load_with_overrides(
    path: &Path,
    method: Option<&str>,
    spacing: Option<&str>,
) -> Result<Config, blastsph::Error> {
    let text = std::fs::read_to_string(path).map_err(|source| blastsph::Error::ConfigRead {
        path: path.to_path_buf(),
        source,
    })?;
    if method.is_none() && spacing.is_none() {
        return Config::from_text(&text, path);
    }
    let mut doc: toml::Table =
        toml::from_str(&text).map_err(|source| blastsph::Error::ConfigSyntax {
            path: path.to_path_buf(),
            source,
        })?;
    let particles = doc
        .entry("particles")
        .or_insert_with(|| toml::Value::Table(toml::Table::new()));
    if let toml::Value::Table(t) = particles {
        if let Some(m) = method {
            LayoutMethod::parse(m, "--method")?;
            t.insert("method".into(), toml::Value::String(m.into()));
        }
        if let Some(s) = spacing {
            t.insert("spacing".into(), toml::Value::String(s.into()));
        }
    }
    let text = toml::to_string(&doc)?;
    Config::from_text(&text, path)
}

fn generate(comm: &dyn Comm, args: &GenerateArgs) -> Result<(), blastsph::Error> {
    let config = load_with_overrides(
        &args.config,
        args.method.as_deref(),
        args.spacing.as_deref(),
    )?;
    // Every output path is checked before the layout is made.
    let outputs = [
        ("-o", &args.output),
        ("--lsdyna", &args.lsdyna),
        ("--metrics-json", &args.metrics_json),
    ];
    for (flag, path) in outputs {
        if let Some(path) = path {
            blastsph::io::check_output_path(flag, path)?;
        }
    }
    let method = config.scene.particles.method;
    let (layout, report) = blastsph::generation::generate(comm, &config, method)?;
    let mut metrics = blastsph::generation::metrics(comm, &config, &layout, &report.strips);
    metrics.record(&report);
    if comm.rank() == 0 && !args.quiet {
        blastsph::say!("{}", metrics.table().trim_end());
        if let Some(t) = &report.transition {
            blastsph::say!(
                "beside the changes of spacing: {} points relaxed in {} Newton steps, largest h|s| {:.2e} -> {:.2e}, largest move {:.3} spacing, largest volume change {:.1} %",
                t.mobile, t.iterations, t.residual_before, t.residual_after, t.max_move,
                100.0 * t.max_volume_change
            );
        }
        if !report.converged {
            blastsph::say!(
                "relaxation stopped at particles.max_iterations = {} with the largest move {:.3e} dx > tolerance {:.1e}",
                report.iterations, report.max_move_over_dx, config.scene.particles.tolerance
            );
        }
    }
    // Only rank 0 writes the metrics; the others must know if that failed before they go on.
    let written = match &args.metrics_json {
        Some(path) if comm.rank() == 0 => serde_json::to_string_pretty(&metrics)
            .map_err(blastsph::Error::from)
            .and_then(|json| {
                std::fs::write(path, json + "\n").map_err(|source| blastsph::Error::Write {
                    path: path.to_path_buf(),
                    source,
                })
            }),
        _ => Ok(()),
    };
    blastsph::parallel::agree(comm, written)?;
    if let Some(path) = &args.output {
        let json = serde_json::to_string(&metrics)?;
        let info = blastsph::io::LayoutInfo::new(&config, method.name(), json, &report.strips);
        blastsph::io::write_layout(comm, path, &layout, &info)?;
    }
    if let Some(path) = &args.lsdyna {
        blastsph::io::write_keyword(comm, path, &layout, &config)?;
    }
    Ok(())
}

/// The commands that run without MPI.
fn without_mpi(command: &Command) -> bool {
    match command {
        Command::Check { .. } => true,
        #[cfg(feature = "verify")]
        Command::Verify(_) => true,
        _ => false,
    }
}

fn main() -> ExitCode {
    let cli = Cli::parse();
    // Commands without MPI set their threads here; the others once MPI counts the node's ranks.
    let threads = match &cli.command {
        Command::Run(args) => args.threads,
        _ => None,
    };
    if without_mpi(&cli.command) {
        blastsph::solver::run::init_threads(None, None);
    }
    let failed = match cli.command {
        Command::Check { config } => {
            let checked = Config::load(&config).and_then(|c| {
                for (name, table) in &c.materials {
                    for w in blastsph::materials::from_table(name, table)?.warnings() {
                        eprintln!("blastsph: warning: material {name}: {w}");
                    }
                }
                blastsph::say!("{}", c.describe());
                Ok(())
            });
            finish(&Serial, checked)
        }
        Command::Generate(args) => with_mpi(threads, |comm| generate(comm, &args)),
        Command::Run(args) => with_mpi(threads, |comm| {
            // One rank needs no message passing (and MPI's singleton collectives are slow).
            if comm.size() == 1 {
                run(&Serial, &args)
            } else {
                run(comm, &args)
            }
        }),
        #[cfg(feature = "verify")]
        Command::Verify(args) => finish(&Serial, blastsph::verify::cli::verify(&Serial, &args)),
        #[cfg(feature = "verify")]
        Command::Bench(args) => with_mpi(threads, |comm| {
            // As for `run`: one rank steps without message passing.
            if comm.size() == 1 {
                blastsph::verify::cli::bench(&Serial, &args)
            } else {
                blastsph::verify::cli::bench(comm, &args)
            }
        }),
    };
    if failed {
        ExitCode::FAILURE
    } else {
        ExitCode::SUCCESS
    }
}

/// Run `command` on MPI's world, with `threads` rayon threads (default: the node's cores over
/// its ranks), and end it on every rank with one report of any error
/// ([`finish`]: a rank that fails alone ends the job rather than leave the others waiting).
fn with_mpi(
    threads: Option<usize>,
    command: impl FnOnce(&MpiComm) -> Result<(), blastsph::Error>,
) -> bool {
    match MpiComm::init() {
        Some(comm) => {
            blastsph::solver::run::init_threads(threads, Some(comm.node_ranks()));
            let result = command(&comm);
            finish(&comm, result)
        }
        None => finish(
            &Serial,
            Err(blastsph::Error::Run("MPI was already initialised".into())),
        ),
    }
}
