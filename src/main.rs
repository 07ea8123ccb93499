//! The `blastsph` command line: a thin layer over the library.

use clap::{Parser, Subcommand};
use std::path::PathBuf;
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
}

fn main() -> ExitCode {
    let cli = Cli::parse();
    let result = match cli.command {
        Command::Check { config } => blastsph::config::Config::load(&config).map(|c| {
            println!(
                "{}: {} regions, {} holes, spacing {} m",
                c.scene.name,
                c.scene.regions.len(),
                c.scene.holes.len(),
                c.scene.particles.spacing
            );
        }),
    };
    match result {
        Ok(()) => ExitCode::SUCCESS,
        Err(e) => {
            eprintln!("blastsph: {e}");
            ExitCode::FAILURE
        }
    }
}
