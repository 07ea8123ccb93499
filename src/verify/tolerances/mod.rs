//! The bound of every record of `blastsph verify` and the minimum observed order of
//! convergence where theory gives one, each with its source: an analytic error estimate, a
//! published figure, a project target (the issue that sets it), or a measured value with its
//! margin and the date it was measured. [`core`]: JH-2 paths, P-wave, plate, energy (with the
//! graded bar's), detonation, cavity, rings; [`fracture_graded`]: spall, Brazilian disc, crack
//! speed, graded P-wave. docs/verification.md renders the table (`verify::tolerance_docs`).
//!
//! A bound that a record exceeds for a known, unfixed reason carries an [`Open`] note: the
//! record still fails in `blastsph verify` (and in docs/verification.md); the CI tests
//! (tests/verify_quick.rs and the others) report it without failing while its error stays
//! within [`OPEN_MARGIN`] × the failing value measured at its level, and fail it beyond that
//! (a known failure that grows is a new one).

mod core;
mod fracture_graded;

use super::Options;

/// The date the measured values of the core problems' bounds were measured.
pub const MEASURED_ON: &str = "2026-12-20";

/// Where a bound comes from.
pub enum Source {
    /// An analytic error estimate (the text derives it).
    Analytic(&'static str),
    /// A published figure (the text cites it).
    Published(&'static str),
    /// An acceptance target of the project (the text names the issue that sets it).
    Target(&'static str),
    /// A measured value, the margin added to it and the date it was measured.
    Measured {
        measured: &'static str,
        margin: &'static str,
        on: &'static str,
    },
}

/// The bound per level, a rule of the level and the options, or a rule of the run's own
/// measurements (the text states it; the problem's module computes it).
pub enum Tol {
    Levels([f64; 3]),
    Rule(fn(usize, &Options) -> f64),
    Run(&'static str),
}

/// A known failure: the records (of every option set, or of those whose label contains
/// `options`, less those whose label contains one of `except`) that exceed the bound, why,
/// and the error measured at levels 0, 1, … (on `on`; the worst option set the note covers;
/// NaN where not run).
pub struct Open {
    pub options: Option<&'static str>,
    pub except: &'static [&'static str],
    pub reason: &'static str,
    pub measured: &'static [f64],
    pub on: &'static str,
}

/// A record under an [`Open`] note is taken for that known failure while its error is at most
/// this multiple of the measured value at its level (a stated margin, not a measurement); a
/// level where the measured value passes (or is negative: an order that is reached) takes no
/// failure at all.
pub const OPEN_MARGIN: f64 = 1.25;

impl Open {
    /// The largest error at `level` taken for this known failure (NaN: none).
    pub fn up_to(&self, level: usize) -> f64 {
        self.measured
            .get(level)
            .map_or(f64::NAN, |m| OPEN_MARGIN * m)
    }
}

/// The theoretical order of the error in dx and its source; the observed order over the
/// finest two levels must reach `theory − ORDER_ALLOWANCE`.
pub struct Order {
    pub theory: f64,
    pub source: &'static str,
    pub open: Option<Open>,
}

/// The finest two levels need not be asymptotic: the observed order may fall half an order
/// short of the theory (a stated allowance, not a measurement).
pub const ORDER_ALLOWANCE: f64 = 0.5;

impl Order {
    pub fn minimum(&self) -> f64 {
        self.theory - ORDER_ALLOWANCE
    }
}

pub struct Bound {
    pub problem: &'static str,
    pub tolerance: Tol,
    pub source: Source,
    pub order: Option<Order>,
    pub open: Option<Open>,
}

/// Every bound of the table: the core problems', then the fracture and graded problems'.
pub fn bounds() -> impl Iterator<Item = &'static Bound> {
    core::CORE
        .iter()
        .chain(fracture_graded::FRACTURE_GRADED.iter())
}

/// The table entry of a problem.
pub fn bound(problem: &str) -> Option<&'static Bound> {
    bounds().find(|b| b.problem == problem)
}

/// The bound of a problem at a level; panics for a problem missing from the table or whose
/// bound comes from the run ([`Tol::Run`]).
pub fn tolerance(problem: &str, level: usize, opts: &Options) -> f64 {
    let b = bound(problem).unwrap_or_else(|| panic!("{problem}: no bound in verify::tolerances"));
    match b.tolerance {
        Tol::Levels(l) => l[level],
        Tol::Rule(f) => f(level, opts),
        Tol::Run(rule) => panic!("{problem}: the bound comes from the run ({rule})"),
    }
}

fn applies(open: &'static Option<Open>, options: &str) -> Option<&'static Open> {
    open.as_ref()
        .filter(|o| o.options.is_none_or(|s| options.contains(s)))
        .filter(|o| !o.except.iter().any(|s| options.contains(s)))
}

/// The known failure of the records of `problem` with `options`, if there is one.
pub fn open_value(problem: &str, options: &str) -> Option<&'static Open> {
    bound(problem).and_then(|b| applies(&b.open, options))
}

/// The known failure of the observed order of `problem` with `options`, if there is one.
pub fn open_order(problem: &str, options: &str) -> Option<&'static Open> {
    bound(problem)
        .and_then(|b| b.order.as_ref())
        .and_then(|o| applies(&o.open, options))
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::config::FluidHMode;

    #[test]
    fn every_bound_is_non_negative_and_does_not_grow_with_refinement() {
        let d = Options::default();
        let mut names = std::collections::BTreeSet::new();
        for b in bounds() {
            assert!(names.insert(b.problem), "{} twice", b.problem);
            if matches!(b.tolerance, Tol::Run(_)) {
                continue;
            }
            let t: Vec<f64> = (0..3).map(|l| tolerance(b.problem, l, &d)).collect();
            assert!(t.iter().all(|&x| x >= 0.0), "{}: {t:?}", b.problem);
            assert!(t[1] <= t[0] && t[2] <= t[1], "{}: {t:?}", b.problem);
        }
    }

    #[test]
    fn open_notes_select_by_options() {
        let lattice = Options::default().label();
        let adaptive = Options {
            adaptive: true,
            ..Options::default()
        }
        .label();
        assert!(open_value("cavity Lamé stress", &lattice).is_some());
        assert!(open_value("cavity Lamé stress", &adaptive).is_none());
        assert!(open_value("P-wave speed", &lattice).is_none());
        assert!(open_order("P-wave speed", &lattice).is_some());
        let wider = Options {
            h_over_dx: 1.5,
            ..Options::default()
        };
        assert!(open_order("P-wave speed", &wider.label()).is_none());
        // The detonation's level-2 notes are the density-following h's alone.
        let fixed = Options {
            fluid_h: FluidHMode::Fixed,
            ..Options::default()
        }
        .label();
        let expand = Options {
            fluid_h: FluidHMode::Expand,
            ..Options::default()
        }
        .label();
        assert!(open_value("detonation peak pressure", &lattice).is_some());
        assert!(open_value("detonation peak pressure", &fixed).is_none());
        assert!(open_value("detonation peak pressure", &expand).is_none());
        let lag = "detonation front lag behind the burn";
        assert!(open_order(lag, &fixed).is_some() && open_order(lag, &expand).is_none());
    }

    #[test]
    fn a_known_failure_is_taken_only_up_to_its_margin() {
        let o = open_value("cavity Lamé stress", &Options::default().label()).unwrap();
        assert_eq!(o.up_to(0), OPEN_MARGIN * 0.2246);
        // An order reached at level 1 (a negative shortfall) takes no failure there.
        let speed = open_order("P-wave speed", &Options::default().label()).unwrap();
        assert!(speed.up_to(1) < 0.0 && speed.up_to(2) > 0.0);
        assert!(speed.up_to(0).is_nan() && speed.up_to(3).is_nan());
    }
}
