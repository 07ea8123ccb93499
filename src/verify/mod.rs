//! Verification problems with analytic or independently derived references, run at several
//! resolutions and options, each reporting its error together with its cost: what
//! `blastsph verify` runs and tabulates (docs/verification.md).
//!
//! Every problem is set up through the library's public API only (layouts, `Simulation`,
//! materials from tables); the runner in [`runner`] sweeps levels and options.

pub mod bench;
pub mod brazilian;
pub mod cavity;
pub mod cj_reference;
pub mod cli;
pub mod detonation;
pub mod energy;
pub mod fracture;
pub mod graded;
pub mod graded_energy;
pub mod hard;
pub mod host;
pub mod jh2_paths;
pub mod orders;
pub mod plate;
pub mod pwave;
pub mod report;
pub mod rings;
pub mod runner;
pub mod setup;
pub mod spall;
pub mod tolerance_docs;
pub mod tolerances;

use crate::config::FluidHMode;
use crate::kernel::KernelKind;
use serde::Serialize;

/// The numerical options a problem can be run with (compared in the tables).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Options {
    pub kernel: KernelKind,
    pub h_over_dx: f64,
    pub kernel_correction: bool,
    /// Layout by the generator's adaptive relaxation instead of a lattice.
    pub adaptive: bool,
    /// How fluid smoothing lengths vary (`run.fluid_h`; a config's default, "density", with
    /// the default cap).
    pub fluid_h: FluidHMode,
}

impl Default for Options {
    fn default() -> Self {
        Options {
            kernel: KernelKind::CubicSpline,
            h_over_dx: 1.2,
            kernel_correction: false,
            adaptive: false,
            fluid_h: FluidHMode::Density,
        }
    }
}

impl Options {
    /// A short label: "cubic h1.2" plus what differs from the defaults.
    pub fn label(&self) -> String {
        let kernel = match self.kernel {
            KernelKind::CubicSpline => "cubic",
            KernelKind::WendlandC2 => "wendland",
        };
        let mut s = format!("{kernel} h/dx={}", self.h_over_dx);
        if self.kernel_correction {
            s.push_str(" corrected");
        }
        match self.fluid_h {
            FluidHMode::Density => {}
            FluidHMode::Fixed => s.push_str(" fixed-h"),
            FluidHMode::Expand => s.push_str(" expand-h"),
        }
        s.push_str(if self.adaptive {
            " adaptive"
        } else {
            " lattice"
        });
        s
    }
}

/// One measured quantity of one run.
#[derive(Clone, Debug, Serialize)]
pub struct Record {
    pub problem: String,
    /// Resolution level: 0 is the coarsest.
    pub level: usize,
    /// Particle spacing (or, for material points, the strain increment).
    pub resolution: f64,
    /// How the error is measured.
    pub norm: String,
    pub error: f64,
    /// The bound the error must stay within at this level.
    pub tolerance: f64,
    pub value: f64,
    pub reference: f64,
    pub wall_s: f64,
    pub particle_steps_per_s: f64,
    pub particles: u64,
    pub steps: u64,
    pub ranks: usize,
    pub options: String,
    /// Why this record is a known failure (verify::tolerances), when it is one.
    pub open: Option<String>,
    /// The largest error taken for that known failure (NaN: none; `tolerances::Open::up_to`).
    pub open_up_to: f64,
}

impl Record {
    pub fn passed(&self) -> bool {
        self.error.is_finite() && self.error <= self.tolerance
    }

    /// Failed, and a known open failure within its measured extent.
    pub fn known_failure(&self) -> bool {
        !self.passed() && self.open.is_some() && self.error <= self.open_up_to
    }

    /// Failed and not a known open failure (or beyond its measured extent): what CI rejects.
    pub fn unexpected_failure(&self) -> bool {
        !self.passed() && !self.known_failure()
    }

    /// Mark the record a known failure (`reason`) up to `up_to`.
    pub fn set_open(&mut self, reason: &str, up_to: f64) {
        self.open = Some(reason.to_string());
        self.open_up_to = up_to;
    }
}

/// A record for unit tests: the given problem, level, resolution and error,
/// tolerance 1, unit cost, the cubic lattice options.
#[cfg(test)]
pub(crate) fn test_record(problem: &str, level: usize, resolution: f64, error: f64) -> Record {
    Record {
        problem: problem.into(),
        level,
        resolution,
        norm: String::new(),
        error,
        tolerance: 1.0,
        value: 0.0,
        reference: 0.0,
        wall_s: 1.0,
        particle_steps_per_s: 1.0,
        particles: 1,
        steps: 1,
        ranks: 1,
        options: "cubic h/dx=1.2 lattice".into(),
        open: None,
        open_up_to: f64::NAN,
    }
}

/// Cost of a run: particles, steps, wall time, ranks.
#[derive(Clone, Copy, Debug, Default)]
pub struct Cost {
    pub particles: u64,
    /// Time steps; with multi-rate stepping the base steps, so that [`Cost::rate`] is the
    /// particle-steps per second a single-rate run of the same steps would need.
    pub steps: u64,
    pub wall_s: f64,
    pub ranks: usize,
}

impl Cost {
    pub fn rate(&self) -> f64 {
        self.particles as f64 * self.steps as f64 / self.wall_s.max(1e-9)
    }
}

/// A measured value against its reference with the norm's relative error.
pub struct Measure<'a> {
    pub problem: &'a str,
    pub norm: &'a str,
    pub value: f64,
    pub reference: f64,
    pub error: f64,
    pub tolerance: f64,
}

pub fn record(m: Measure, level: usize, resolution: f64, cost: Cost, opts: &Options) -> Record {
    let options = opts.label();
    let open = tolerances::open_value(m.problem, &options);
    Record {
        open: open.map(|o| o.reason.to_string()),
        open_up_to: open.map_or(f64::NAN, |o| o.up_to(level)),
        problem: m.problem.to_string(),
        level,
        resolution,
        norm: m.norm.to_string(),
        error: m.error,
        tolerance: m.tolerance,
        value: m.value,
        reference: m.reference,
        wall_s: cost.wall_s,
        particle_steps_per_s: cost.rate(),
        particles: cost.particles,
        steps: cost.steps,
        ranks: cost.ranks,
        options,
    }
}

/// |value − reference| / |reference|.
pub fn relative(value: f64, reference: f64) -> f64 {
    (value - reference).abs() / reference.abs()
}
