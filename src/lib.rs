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

/// Errors shown to the user: each names what is wrong and where.
#[derive(Debug, thiserror::Error)]
pub enum Error {
    #[error("config error: {0}")]
    Config(String),
    #[error("config error: {field} = {value}: {message}")]
    Field {
        field: String,
        value: String,
        message: String,
    },
    #[error("I/O error: {0}")]
    Io(String),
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

impl Error {
    pub fn field(field: &str, value: impl Display, message: &str) -> Error {
        Error::Field {
            field: field.to_string(),
            value: value.to_string(),
            message: message.to_string(),
        }
    }
}

impl From<hdf5::Error> for Error {
    fn from(e: hdf5::Error) -> Self {
        Error::Io(e.to_string())
    }
}

impl From<std::io::Error> for Error {
    fn from(e: std::io::Error) -> Self {
        Error::Io(e.to_string())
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
