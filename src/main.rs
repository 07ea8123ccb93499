//! The `blastsph` command line: a thin layer over the library.

use blastsph::config::{Config, LayoutMethod};
use blastsph::parallel::{Comm, MpiComm};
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
    let text = std::fs::read_to_string(path)
        .map_err(|e| blastsph::Error::Config(format!("cannot read {}: {e}", path.display())))?;
    if method.is_none() && spacing.is_none() {
        return Config::from_text(&text, path);
    }
    let mut doc: toml::Table = toml::from_str(&text)
        .map_err(|e| blastsph::Error::Config(format!("{}: {e}", path.display())))?;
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
    let text = toml::to_string(&doc).map_err(|e| blastsph::Error::Config(e.to_string()))?;
    Config::from_text(&text, path)
}

fn generate(comm: &dyn Comm, args: &GenerateArgs) -> Result<(), blastsph::Error> {
    let config = load_with_overrides(
        &args.config,
        args.method.as_deref(),
        args.spacing.as_deref(),
    )?;
    let method = config.scene.particles.method;
    let (layout, report) = blastsph::generation::generate(comm, &config, method)?;
    let mut metrics = blastsph::generation::metrics(comm, &config, &layout, &report.strips);
    metrics.record(&report);
    if comm.rank() == 0 {
        if !args.quiet {
            print!("{}", metrics.table());
            if !report.converged {
                println!(
                    "relaxation stopped at particles.max_iterations = {} with the largest move {:.3e} dx > tolerance {:.1e}",
                    report.iterations, report.max_move_over_dx, config.scene.particles.tolerance
                );
            }
        }
        if let Some(path) = &args.metrics_json {
            let json = serde_json::to_string_pretty(&metrics)
                .map_err(|e| blastsph::Error::Io(e.to_string()))?;
            std::fs::write(path, json + "\n")?;
        }
    }
    if args.output.is_some() || args.lsdyna.is_some() {
        return Err(blastsph::Error::Run(
            "-o and --lsdyna need the io module, which this build does not have yet".into(),
        ));
    }
    Ok(())
}

fn main() -> ExitCode {
    let cli = Cli::parse();
    let result = match cli.command {
        Command::Check { config } => Config::load(&config).map(|c| {
            println!(
                "{}: {} regions, {} holes, spacing {} m",
                c.scene.name,
                c.scene.regions.len(),
                c.scene.holes.len(),
                c.scene.particles.spacing
            );
        }),
        Command::Generate(args) => match MpiComm::init() {
            Some(comm) => generate(&comm, &args),
            None => Err(blastsph::Error::Run("MPI was already initialised".into())),
        },
    };
    match result {
        Ok(()) => ExitCode::SUCCESS,
        Err(e) => {
            eprintln!("blastsph: {e}");
            ExitCode::FAILURE
        }
    }
}
