//! The bounds of the core problems: P-wave, plate, energy, the graded bar's energy,
//! detonation, cavity, JH-2 paths, rings.

use super::{Bound, Open, Order, Source, Tol, MEASURED_ON};
use crate::verify::Options;

fn plate_rule(level: usize, opts: &Options) -> f64 {
    1.5 * opts.h_over_dx / crate::verify::plate::ACROSS[level] as f64
}

/// When the detonation's records with the density-following fluid h were measured.
const FLUID_H_ON: &str = "2026-12-21";
/// The detonation's level-2 notes are the density-following h's: fixed and grow-only h pass
/// there (docs/solver.md, "Fluid smoothing length"), so they are not covered.
const FIXED_AND_EXPAND_H: &[&str] = &["fixed-h", "expand-h"];

const DETONATION_LAG: [f64; 3] = [0.0147, 0.0074, 0.0037];

fn detonation_front_rule(level: usize, _: &Options) -> f64 {
    crate::verify::detonation::table_shortfall() + DETONATION_LAG[level]
}

fn jh2_rule(level: usize, _: &Options) -> f64 {
    2.5 / crate::verify::jh2_paths::INCREMENTS[level] as f64
}

const FIRST_ORDER_SPH: &str = "first order in h: the kernel is truncated within 2h of a \
surface or a front (Monaghan 2005, Rep. Prog. Phys. 68, §3)";

/// First order, for the reason of [`FIRST_ORDER_SPH`].
const FIRST_ORDER: Option<Order> = Some(Order {
    theory: 1.0,
    source: FIRST_ORDER_SPH,
    open: None,
});

/// The bounds of the core problems.
pub static CORE: &[Bound] = &[
    Bound {
        problem: "P-wave speed",
        tolerance: Tol::Levels([0.028, 0.02, 0.016]),
        source: Source::Measured {
            measured: "2.01e-2, 1.41e-2, 1.21e-2 (worst option set at levels 0, 1; defaults at 2)",
            margin: "×1.4 / ×1.4 / ×1.3",
            on: MEASURED_ON,
        },
        order: Some(Order {
            theory: 1.0,
            source: "front crossing biased by a fraction of the front width ~ h",
            open: Some(Open {
                options: Some("h/dx=1.2"),
                except: &[],
                reason: "the speed error at h/dx = 1.2 does not fall at first order (0.51 over \
                         levels 0→1, 0.22 over 1→2): a part of it does not shrink with dx; \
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
            on: MEASURED_ON,
        },
        order: Some(Order {
            theory: 1.0,
            source: "σ = ρ c v behind the front (momentum balance across it); its error is \
                     the front's, first order in h",
            open: Some(Open {
                options: None,
                except: &[],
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
        order: FIRST_ORDER,
        open: None,
    },
    Bound {
        problem: "cantilever plate period, extrapolated",
        tolerance: Tol::Levels([0.05, 0.05, 0.05]),
        source: Source::Measured {
            measured: "2.7e-2 (= e_fine (2 − 2^p) at the observed order p = 0.79, plus the \
                       thin-plate theory's neglect of shear, ~1 % at H/L = 0.1)",
            margin: "×1.85",
            on: MEASURED_ON,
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
            on: MEASURED_ON,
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
            on: MEASURED_ON,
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
            on: MEASURED_ON,
        },
        order: Some(Order {
            theory: 1.0,
            source: "the peak lags the burn front by a part of the burn ramp, ~ h",
            open: Some(Open {
                options: None,
                except: &["expand-h"],
                reason: "with the density-following fluid h (the default) the lag falls at \
                         order 2.34 from 1 to 0.5 mm (0.51 %, 0.10 %), then the front runs \
                         0.54 % ahead of the burn at 0.25 mm; with fixed h it falls at order \
                         1.18, then 0.46 (1.05 %, 0.46 %, 0.34 %)",
                measured: &[f64::NAN, f64::NAN, 2.927],
                on: FLUID_H_ON,
            }),
        }),
        open: Some(Open {
            options: None,
            except: FIXED_AND_EXPAND_H,
            reason: "with the density-following fluid h (the default) the front runs 0.54 % \
                     ahead of the burn at 0.25 mm while the peak overshoots P_CJ (\"detonation \
                     peak pressure\"); fixed h lags 0.34 % there (docs/solver.md, \"Fluid \
                     smoothing length\")",
            measured: &[f64::NAN, f64::NAN, 5.391e-3],
            on: FLUID_H_ON,
        }),
    },
    Bound {
        problem: "detonation peak pressure",
        tolerance: Tol::Levels([0.21, 0.105, 0.052]),
        source: Source::Measured {
            measured: "0.139 at level 0",
            margin: "×1.5, then halved per halving of dx (first order)",
            on: MEASURED_ON,
        },
        order: Some(Order {
            theory: 1.0,
            source: "the von Neumann spike is smeared over the burn ramp, ~ h",
            open: Some(Open {
                options: None,
                except: FIXED_AND_EXPAND_H,
                reason: "with the density-following fluid h (the default) the peak's error \
                         falls from 12.0 % to 2.5 % (1 to 0.5 mm), then it overshoots P_CJ by \
                         7.3 % at 0.25 mm; fixed h converges from below (13.9, 7.6, 3.2 %)",
                measured: &[f64::NAN, f64::NAN, 2.063],
                on: FLUID_H_ON,
            }),
        }),
        open: Some(Open {
            options: None,
            except: FIXED_AND_EXPAND_H,
            reason: "with the density-following fluid h (the default) the peak overshoots \
                     P_CJ by 7.3 % at 0.25 mm (7.66 GPa; 6.29 and 6.97 GPa at 1 and 0.5 mm); \
                     fixed h is 3.2 % below it there. The h of the compressed products \
                     shrinks by (ρ0/ρ_CJ)^½ across the burn ramp, and the pair terms carry no \
                     grad-h correction (docs/solver.md, \"Fluid smoothing length\")",
            measured: &[f64::NAN, f64::NAN, 7.262e-2],
            on: FLUID_H_ON,
        }),
    },
    Bound {
        problem: "energy, detonation-driven",
        tolerance: Tol::Levels([5e-3, 5e-3, 5e-3]),
        source: Source::Measured {
            measured: "2.52e-3, 2.72e-3, 2.97e-3 (density-following fluid h; fixed h: \
                       3.33e-3, 3.68e-3, 3.73e-3)",
            margin: "×1.34 on fixed h's at level 2",
            on: FLUID_H_ON,
        },
        order: Some(Order {
            theory: 2.0,
            source: "second-order time integration at fixed cfl (dt ∝ dx), as the elastic bar",
            open: Some(Open {
                options: None,
                except: &[],
                reason: "the drift does not converge (2.52e-3, 2.72e-3, 2.97e-3 at 1, 0.5, \
                         0.25 mm with the density-following fluid h; 3.33e-3, 3.68e-3, 3.73e-3 \
                         with fixed h) while the elastic bar's falls at order 2.1 and 1.5 with \
                         the same integrator; cause not identified",
                measured: &[f64::NAN, 1.641, 1.628],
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
            on: MEASURED_ON,
        },
        order: FIRST_ORDER,
        open: Some(Open {
            options: Some("lattice"),
            except: &[],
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
            on: MEASURED_ON,
        },
        order: FIRST_ORDER,
        open: Some(Open {
            options: Some("lattice"),
            except: &[],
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
            on: MEASURED_ON,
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
];
