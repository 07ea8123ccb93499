//! blastsph: MPI-distributed 2-D SPH for shaped-charge rock blasting.
//!
//! Architecture, bottom up: [`units`], [`geometry`] (signed-distance shapes), [`kernel`] (the
//! smoothing kernels), [`isa`] (the instruction set the hot loops run with) and [`parallel`]
//! (the one communication layer, serial or MPI, that everything else goes through) import
//! nothing else of the crate; [`config`] and [`materials`] turn TOML scenes into SI values
//! and material models; [`layout`] holds the particles one rank owns, which [`generation`]
//! lays out (lattice or adaptive relaxation), [`io`] writes and reads (HDF5, LS-DYNA) and
//! [`solver`] runs over the [`neighbours`] lists; `verify` is the verification suite and
//! the benchmark (the `verify` feature, on by default; a crate that only lays out and runs
//! scenes can depend on blastsph with `default-features = false`).

pub mod config;
pub mod generation;
pub mod geometry;
pub mod io;
pub mod isa;
pub mod kernel;
pub mod layout;
pub mod materials;
pub mod neighbours;
pub mod parallel;
pub mod solver;
pub mod units;
#[cfg(feature = "verify")]
pub mod verify;

use std::fmt::Display;
use std::path::PathBuf;

/// Errors shown to the user: each names what is wrong and where. What a caller may act on
/// is kept as data (the config field and value, the file and its format, the underlying I/O,
/// HDF5, TOML or JSON error, a breakdown's particle); the string variants carry messages for
/// conditions only a person acts on (a file's inner layout, an export's limits, a run that
/// cannot start).
#[derive(Debug, thiserror::Error)]
pub enum Error {
    /// A config key with a bad value.
    #[error("config error: {field} = {value}: {message}")]
    Field {
        field: String,
        value: String,
        message: String,
    },
    /// A config, materials or study file that cannot be read.
    #[error("config error: cannot read {}: {source}", path.display())]
    ConfigRead {
        path: PathBuf,
        #[source]
        source: std::io::Error,
    },
    /// A TOML document that does not parse or has unknown keys.
    #[error("config error: {}: {source}", path.display())]
    ConfigSyntax {
        path: PathBuf,
        #[source]
        source: toml::de::Error,
    },
    /// A materials file whose top-level entry is not a table.
    #[error("config error: {}: top-level entry '{name}' = {value} is not a material table", path.display())]
    NotAMaterial {
        path: PathBuf,
        name: String,
        value: String,
    },
    /// A material a region or a query names that the materials file does not define.
    #[error("config error: material '{0}' is not defined")]
    UnknownMaterial(String),
    /// A file (restart, layout) made for another scene than the config, or without the scene
    /// record to compare with.
    #[error("config error: {}", scene_mismatch(what, config, differ))]
    SceneMismatch {
        /// What the file is ("restart file out/x.h5").
        what: String,
        config: PathBuf,
        /// The differing keys with the file's and the config's values; empty when the file
        /// has no scene record.
        differ: Vec<(String, String, String)>,
    },
    /// A file that is not a blastsph file of the kind expected, or of another format version.
    #[error("I/O error: {}: {}", path.display(), wrong_format(kind, expected, found))]
    WrongFormat {
        path: PathBuf,
        kind: &'static str,
        expected: &'static str,
        found: Option<String>,
    },
    /// A file that cannot be written (or copied to).
    #[error("I/O error: cannot write {}: {source}", path.display())]
    Write {
        path: PathBuf,
        #[source]
        source: std::io::Error,
    },
    /// A file that cannot be copied (a restart's run file onto a new output).
    #[error("I/O error: cannot copy {} to {}: {source}", from.display(), to.display())]
    Copy {
        from: PathBuf,
        to: PathBuf,
        #[source]
        source: std::io::Error,
    },
    #[error("I/O error: {0}")]
    Os(#[from] std::io::Error),
    /// An HDF5 file that cannot be opened or created.
    #[error("I/O error: {}: {source}", path.display())]
    Hdf5Open {
        path: PathBuf,
        #[source]
        source: hdf5::Error,
    },
    #[error("I/O error: {0}")]
    Hdf5(#[from] hdf5::Error),
    /// A raw HDF5 library call that failed (the call and what it was for).
    #[error("I/O error: HDF5: {0} failed")]
    Hdf5Call(String),
    #[error("I/O error: JSON: {0}")]
    Json(#[from] serde_json::Error),
    #[error("I/O error: TOML: {0}")]
    TomlWrite(#[from] toml::ser::Error),
    /// Data that does not fit a file's layout: columns, rows, units, attributes, snapshots.
    #[error("I/O error: {0}")]
    Schema(String),
    /// A layout the LS-DYNA export cannot write.
    #[error("I/O error: LS-DYNA export: {0}")]
    Export(String),
    #[error("{0}")]
    Run(String),
    /// A run that broke down (time step collapse, non-finite state), with the particle that
    /// caused it, for the CLI to print and for callers to inspect.
    #[error("{0}")]
    Breakdown(Box<solver::Breakdown>),
    /// Another rank failed (it reports its own error; this one is never printed).
    #[error("rank {0} failed")]
    Elsewhere(usize),
}

fn scene_mismatch(
    what: &str,
    config: &std::path::Path,
    differ: &[(String, String, String)],
) -> String {
    let cfg = config.display();
    match differ.first() {
        None => format!(
            "{what} has no scene record to compare with {cfg}: make it again with this blastsph"
        ),
        Some((first, theirs, ours)) => {
            let keys: Vec<&str> = differ.iter().map(|d| d.0.as_str()).collect();
            format!(
                "{what} was made for another scene than {cfg}: {} differ{}; {first} is {theirs} in the file, {ours} in {cfg}",
                keys.join(", "),
                if keys.len() == 1 { "s" } else { "" },
            )
        }
    }
}

fn wrong_format(kind: &str, expected: &str, found: &Option<String>) -> String {
    match found {
        None => format!("not a blastsph {kind} file (no format attribute)"),
        Some(f) => format!("format = {f:?}, expected {expected:?}"),
    }
}

impl Error {
    pub fn field(field: &str, value: impl Display, message: &str) -> Error {
        Error::Field {
            field: field.to_string(),
            value: value.to_string(),
            message: message.to_string(),
        }
    }
}

pub type Result<T> = std::result::Result<T, Error>;

/// `println!` that ignores a closed stdout: `blastsph run … | head -1` runs on quietly
/// instead of panicking on the broken pipe.
#[macro_export]
macro_rules! say {
    ($($arg:tt)*) => {{
        use std::io::Write as _;
        let _ = writeln!(std::io::stdout(), $($arg)*);
    }};
}

/// Program version, stored with every output file.
pub const VERSION: &str = env!("CARGO_PKG_VERSION");
