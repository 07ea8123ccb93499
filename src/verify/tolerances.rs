//! The bound of every record of the core problems (P-wave, plate, energy, the graded bar's
//! energy, detonation, cavity, JH-2 paths, rings) and the minimum observed order of
//! convergence, each with its source: an analytic error estimate, a published figure, a
//! project target (the issue that sets it), or a measured value with its margin and the
//! date it was measured. docs/verification.md renders this table (`verify::tolerance_docs`).
//!
//! A bound that a record exceeds for a known, unfixed reason carries an [`Open`] note: the
//! record still fails in `blastsph verify` (and in docs/verification.md); the CI tests
//! (tests/verify_quick.rs and the others) report it without failing while its error stays
//! within [`OPEN_MARGIN`] × the failing value measured at its level, and fail it beyond that
//! (a known failure that grows is a new one). The other fracture problems (spall depth,
//! plateau and peak tension, Brazilian disc, crack speed) state their bounds and sources in
//! their own modules' notes.

use super::Options;

/// The date the measured bounds below were measured.
pub const MEASURED_ON: &str = "2026-12-20";

/// Where a bound comes from.
pub enum Source {
    /// An analytic error estimate (the text derives it).
    Analytic(&'static str),
    /// A published figure (the text cites it).
    Published(&'static str),
    /// An acceptance target of the project (the text names the issue that sets it).
    Target(&'static str),
    /// A measured value (on [`MEASURED_ON`]) and the margin added to it.
    Measured {
        measured: &'static str,
        margin: &'static str,
    },
}

/// The bound per level, or a rule of the level and the options.
pub enum Tol {
    Levels([f64; 3]),
    Rule(fn(usize, &Options) -> f64),
}

/// A known failure: the records (of every option set, or of those whose label contains
/// `options`) that exceed the bound, why, and the error measured at levels 0, 1, … (on `on`;
/// the worst option set the note covers; NaN where not run).
pub struct Open {
    pub options: Option<&'static str>,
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

fn plate_rule(level: usize, opts: &Options) -> f64 {
    1.5 * opts.h_over_dx / super::plate::ACROSS[level] as f64
}

const DETONATION_LAG: [f64; 3] = [0.0147, 0.0074, 0.0037];

fn detonation_front_rule(level: usize, _: &Options) -> f64 {
    super::detonation::table_shortfall() + DETONATION_LAG[level]
}

fn jh2_rule(level: usize, _: &Options) -> f64 {
    2.5 / super::jh2_paths::INCREMENTS[level] as f64
}

/// The spall problem has a fourth level (`--levels 3`).
fn pullback_rule(_: usize, _: &Options) -> f64 {
    0.25
}

const FIRST_ORDER_SPH: &str = "first order in h: the kernel is truncated within 2h of a \
surface or a front (Monaghan 2005, Rep. Prog. Phys. 68, §3)";

pub static BOUNDS: &[Bound] = &[
    Bound {
        problem: "P-wave speed",
        tolerance: Tol::Levels([0.028, 0.02, 0.016]),
        source: Source::Measured {
            measured: "2.01e-2, 1.41e-2, 1.21e-2 (worst option set at levels 0, 1; defaults at 2)",
            margin: "×1.4 / ×1.4 / ×1.3",
        },
        order: Some(Order {
            theory: 1.0,
            source: "front crossing biased by a fraction of the front width ~ h",
            open: Some(Open {
                options: Some("h/dx=1.2"),
                reason: "the speed error at h/dx = 1.2 does not fall at first order (0.51 over \
                         levels 0→1, 0.23 over 1→2): a part of it does not shrink with dx; \
                         h/dx = 1.5 converges faster (2.8 over levels 0→1)",
                measured: &[f64::NAN, -0.010, 0.274],
                on: MEASURED_ON,
            }),
        }),
        open: None,
    },
    Bound {
        problem: "P-wave amplitude",
        tolerance: Tol::Levels([5e-3, 5e-3, 5e-3]),
        source: Source::Measured {
            measured: "≤ 2.9e-3 at every level and option set",
            margin: "×1.7",
        },
        order: Some(Order {
            theory: 1.0,
            source: "σ = ρ c v behind the front (momentum balance across it); its error is \
                     the front's, first order in h",
            open: Some(Open {
                options: None,
                reason: "the plateau error (1e-4 … 3e-3) is at the level of the ringing behind \
                         the front and does not fall monotonically with dx",
                measured: &[f64::NAN, 2.692, -2.952],
                on: MEASURED_ON,
            }),
        }),
        open: None,
    },
    Bound {
        problem: "cantilever plate period",
        tolerance: Tol::Rule(plate_rule),
        source: Source::Analytic(
            "1.5 h/H: a surface layer h/2 deep on each face carrying no bending stress (the \
             kernel truncated within 2h of a free surface) gives I ∝ (H − h)³, \
             T/T₀ − 1 ≈ 1.5 h/H",
        ),
        order: Some(Order {
            theory: 1.0,
            source: FIRST_ORDER_SPH,
            open: None,
        }),
        open: None,
    },
    Bound {
        problem: "cantilever plate period, extrapolated",
        tolerance: Tol::Levels([0.05, 0.05, 0.05]),
        source: Source::Measured {
            measured: "2.7e-2 (= e_fine (2 − 2^p) at the observed order p = 0.79, plus the \
                       thin-plate theory's neglect of shear, ~1 % at H/L = 0.1)",
            margin: "×1.85",
        },
        order: None,
        open: None,
    },
    Bound {
        problem: "energy, elastic bar",
        tolerance: Tol::Levels([3e-3, 7.5e-4, 1.9e-4]),
        source: Source::Measured {
            measured: "1.67e-3 at level 0 (worst option set)",
            margin: "×1.8, then ÷4 per halving of dx (second order)",
        },
        order: Some(Order {
            theory: 2.0,
            source: "second-order time integration at fixed cfl (dt ∝ dx)",
            open: None,
        }),
        open: None,
    },
    Bound {
        problem: "energy, long elastic run",
        tolerance: Tol::Levels([2.5e-3, 2.5e-3, 2.5e-3]),
        source: Source::Measured {
            measured: "1.13e-3 over 100 000 steps at 2 mm",
            margin: "×2.2",
        },
        order: None,
        open: None,
    },
    Bound {
        problem: "graded energy, elastic bar 2:1",
        tolerance: Tol::Levels([2.0, 2.0, 2.0]),
        source: Source::Target(
            "issue 13 (graded resolution): the energy drift of the vibrating bar on a graded \
             layout within 2× the uniform one; the error is the ratio of the two drifts",
        ),
        order: None,
        open: None,
    },
    Bound {
        problem: "graded energy, elastic bar 2:1 as laid",
        tolerance: Tol::Levels([2.0, 2.0, 2.0]),
        source: Source::Target(
            "issue 13's bound as for the relaxed bar, applied to the nested lattices as laid \
             (beside the relaxed bar's record, what the relaxation changes)",
        ),
        order: None,
        open: None,
    },
    Bound {
        problem: "detonation front speed",
        tolerance: Tol::Rule(detonation_front_rule),
        source: Source::Analytic(
            "the table's shortfall |D − D_CJ|/D_CJ = 0.49 % (the peak cannot outrun the burn; \
             D_CJ from verify::cj_reference) plus the lag bound below",
        ),
        order: None,
        open: None,
    },
    Bound {
        problem: "detonation front lag behind the burn",
        tolerance: Tol::Levels(DETONATION_LAG),
        source: Source::Measured {
            measured: "1.05e-2 at level 0",
            margin: "×1.4, then halved per halving of dx (first order)",
        },
        order: Some(Order {
            theory: 1.0,
            source: "the peak lags the burn front by a part of the burn ramp, ~ h",
            open: Some(Open {
                options: None,
                reason: "the lag falls at order 1.18 from 1 to 0.5 mm but 0.46 from 0.5 to \
                         0.25 mm (1.05 %, 0.46 %, 0.34 % at cfl 0.3; 1.13 %, 0.69 %, 0.39 % \
                         at cfl 0.1): not yet first order at the finest level",
                measured: &[f64::NAN, -0.680, 0.039],
                on: MEASURED_ON,
            }),
        }),
        open: None,
    },
    Bound {
        problem: "detonation peak pressure",
        tolerance: Tol::Levels([0.21, 0.105, 0.052]),
        source: Source::Measured {
            measured: "0.139 at level 0",
            margin: "×1.5, then halved per halving of dx (first order)",
        },
        order: Some(Order {
            theory: 1.0,
            source: "the von Neumann spike is smeared over the burn ramp, ~ h",
            open: None,
        }),
        open: None,
    },
    Bound {
        problem: "energy, detonation-driven",
        tolerance: Tol::Levels([5e-3, 5e-3, 5e-3]),
        source: Source::Measured {
            measured: "3.33e-3, 3.68e-3, 3.73e-3",
            margin: "×1.34 at level 2",
        },
        order: Some(Order {
            theory: 2.0,
            source: "second-order time integration at fixed cfl (dt ∝ dx), as the elastic bar",
            open: Some(Open {
                options: None,
                reason: "the drift does not converge (3.33e-3, 3.68e-3, 3.73e-3 at 1, 0.5, \
                         0.25 mm) while the elastic bar's falls at order 2.1 and 1.5 with the \
                         same integrator; cause not identified",
                measured: &[f64::NAN, 1.641, 1.521],
                on: MEASURED_ON,
            }),
        }),
        open: None,
    },
    Bound {
        problem: "cavity Lamé stress",
        tolerance: Tol::Levels([0.2, 0.1, 0.06]),
        source: Source::Measured {
            measured: "16 / 5 / 3 % (lattice, before the impedance-weighted interface of \
                       commit a0eb02e, 2026-12-13)",
            margin: "×1.25 / ×2 / ×2",
        },
        order: Some(Order {
            theory: 1.0,
            source: FIRST_ORDER_SPH,
            open: None,
        }),
        open: Some(Open {
            options: Some("lattice"),
            reason: "regression: since the impedance-weighted interface (a0eb02e) the lattice \
                     errors are 22 / 10 / 5 % (stress) and 23 / 11 / 6 % (displacement); the \
                     rock's wall layer meets the gas at its own velocity, so its radial strain \
                     rate is one-sided there. Not fixed.",
            measured: &[0.2246, 0.1007, 0.0525],
            on: MEASURED_ON,
        }),
    },
    Bound {
        problem: "cavity Lamé displacement",
        tolerance: Tol::Levels([0.2, 0.1, 0.06]),
        source: Source::Measured {
            measured: "as the stress (the two were bounded together)",
            margin: "as the stress",
        },
        order: Some(Order {
            theory: 1.0,
            source: FIRST_ORDER_SPH,
            open: None,
        }),
        open: Some(Open {
            options: Some("lattice"),
            reason: "regression since a0eb02e, as the cavity stress",
            measured: &[0.2350, 0.1100, 0.0624],
            on: MEASURED_ON,
        }),
    },
    Bound {
        problem: "JH-2 hydrostatic compression",
        tolerance: Tol::Levels([1e-12, 1e-12, 1e-12]),
        source: Source::Analytic(
            "round-off: P = K1 μ + K2 μ² + K3 μ³ is exact at every density; a dropped or \
             wrong term moves the error by ≥ K3 μ³ / (K1 μ_end) = 2.5e-3",
        ),
        order: None,
        open: None,
    },
    Bound {
        problem: "JH-2 hydrostatic tensile limit",
        tolerance: Tol::Rule(jh2_rule),
        source: Source::Analytic(
            "failure is detected within one increment: ΔP = 2T/n, error ≤ 2/n; bound 2.5/n",
        ),
        order: Some(Order {
            theory: 1.0,
            source: "one increment, ∝ 1/n",
            open: None,
        }),
        open: None,
    },
    Bound {
        problem: "JH-2 uniaxial-strain yield",
        tolerance: Tol::Rule(jh2_rule),
        source: Source::Analytic(
            "onset detected within one increment: Δμ ≈ 2 μ_y / n, error ≤ 2/n; bound 2.5/n. \
             No order: the error is where μ_y falls in the increment grid (a sawtooth in n); \
             the grids are nested (400 and 1600 share every 4th point), so levels 1 and 2 \
             detect the onset at the same point, 1.12e-3 past μ_y = 0.9 of an increment of 1600, 0.22 of one of 400",
        ),
        order: None,
        open: None,
    },
    Bound {
        problem: "rings with artificial stress: broken-off share",
        tolerance: Tol::Levels([1e-3, 1e-3, 1e-3]),
        source: Source::Measured {
            measured: "0, 4.6e-4, 2.3e-4 (0, 2 and 4 particles)",
            margin: "×2 at level 1",
        },
        order: None,
        open: None,
    },
    Bound {
        problem: "rings without artificial stress: intact share",
        tolerance: Tol::Levels([0.99, 0.99, 0.99]),
        source: Source::Published(
            "fragmentation without artificial stress (Gray, Monaghan & Swift 2001, §6, \
             qualitative): at least 1 % of the particles broken off",
        ),
        order: None,
        open: None,
    },
    Bound {
        problem: "spall strength from pull-back, plate impact",
        tolerance: Tol::Rule(pullback_rule),
        source: Source::Analytic(
            "the acoustic formula σ_sp = ½ ρ c_l Δu_fs is exact to a few per cent for an \
             elastic pulse with sharp fronts (Kanel, Razorenov & Fortov 2004, §2.1: its \
             corrections are for elastic-plastic release), plus the spall column's Weibull \
             scatter, 15 % (the peak tension's bound, verify::spall)",
        ),
        order: None,
        open: Some(Open {
            options: None,
            reason: "the pull-back reads 0.47, 0.62, 0.72 of the strength that the stress at \
                     the spall plane reaches to within 6 %: the pulse's rise is the scheme's \
                     (10.6, 15, 21 dx) and the broken zone about as wide, so the side nearer \
                     the free surface breaks first and fills the pull-back minimum \
                     (docs/verification.md, the spall sections)",
            measured: &[0.5281, 0.3799, 0.2813, 0.3373],
            on: "2026-12-21",
        }),
    },
];

/// The table entry of a problem (None for the fracture problems).
pub fn bound(problem: &str) -> Option<&'static Bound> {
    BOUNDS.iter().find(|b| b.problem == problem)
}

/// The bound of a problem at a level; panics for a problem missing from the table.
pub fn tolerance(problem: &str, level: usize, opts: &Options) -> f64 {
    let b = bound(problem).unwrap_or_else(|| panic!("{problem}: no bound in verify::tolerances"));
    match b.tolerance {
        Tol::Levels(l) => l[level],
        Tol::Rule(f) => f(level, opts),
    }
}

fn applies(open: &'static Option<Open>, options: &str) -> Option<&'static Open> {
    open.as_ref()
        .filter(|o| o.options.is_none_or(|s| options.contains(s)))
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

    #[test]
    fn every_bound_is_positive_and_does_not_grow_with_refinement() {
        let d = Options::default();
        for b in BOUNDS {
            let t: Vec<f64> = (0..3).map(|l| tolerance(b.problem, l, &d)).collect();
            assert!(t.iter().all(|&x| x > 0.0), "{}: {t:?}", b.problem);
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
