//! The bounds of the fracture problems (plate-impact spall, Brazilian disc, crack speed) and
//! of the graded P-wave bars. Their setups and references: the problems' modules and the
//! notes under their tables in docs/verification.md.

use super::{Bound, Open, Source, Tol};
use crate::verify::Options;

/// The date the measured values of this file were measured.
const ON: &str = "2026-12-21";

/// The spall problem has a fourth level (`--levels 3`).
fn pullback_rule(_: usize, _: &Options) -> f64 {
    0.25
}

fn plateau_rule(level: usize, _: &Options) -> f64 {
    [4.1e-3, 1.2e-3, 2.2e-4, 6.6e-5][level]
}

fn spall_peak_rule(_: usize, _: &Options) -> f64 {
    0.15
}

/// The uniform P-wave's amplitude bound at the same fine spacing.
fn amplitude_rule(level: usize, opts: &Options) -> f64 {
    super::tolerance("P-wave amplitude", level, opts)
}

const GRADED_TO_UNIFORM: &str = "the uniform P-wave's amplitude bound at the same fine spacing \
(\"P-wave amplitude\"): issue 13's aim, a graded bar as accurate as the uniform one everywhere";

const GRADED_SPEED: &str = "the uniform bar's speed error at the coarsest spacing plus its \
error at dx, measured in the same run (each resolution smears the front once)";

const NOISE_OPEN: &str = "with the generator's relaxation beside each change (positions and \
volumes, s = 0) and the renormalised strain rate of mixed-h particles the noise falls with dx \
(2:1: 0.55 / 0.42 / 0.31 %, 8:1: 0.83 / 2.3 / 0.32 % at 1 / 0.5 / 0.25 mm, docs/solver.md \
\"Graded resolution\") and passes at the finest level";

/// The bounds of the fracture and graded problems.
pub static FRACTURE_GRADED: &[Bound] = &[
    Bound {
        problem: "spall plane depth, plate impact",
        tolerance: Tol::Run("w + 2 dx, w the pulse's rise width measured in the run"),
        source: Source::Analytic(
            "the elastic answer is L_f below the rear face (Kanel, Razorenov & Fortov 2004, \
             §2.1); the depth is uncertain by the zone where tension reaches the first flaws \
             while the centre reaches the strength (w/2), the Weibull scatter between the \
             columns in it (w/2), the column spacing (dx/2) and the impact face smeared over a \
             kernel (h = 1.2 dx)",
        ),
        order: None,
        open: None,
    },
    Bound {
        problem: "spall free-surface plateau, plate impact",
        tolerance: Tol::Rule(plateau_rule),
        source: Source::Measured {
            measured: "2.73e-3, 7.90e-4, 1.48e-4, 4.43e-5 at levels 0-3",
            margin: "×1.5",
            on: ON,
        },
        order: None,
        open: None,
    },
    Bound {
        problem: "spall peak tension at the spall plane, plate impact",
        tolerance: Tol::Rule(spall_peak_rule),
        source: Source::Analytic(
            "3σ of a row mean of 8 particles (Weibull CoV 0.135 at m = 9, over √8: 4.8 %), the \
             spall column being the weakest of the 10–30 in the tensile zone",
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
             scatter, 15 % (the peak tension's bound)",
        ),
        order: None,
        open: Some(Open {
            options: None,
            except: &[],
            reason: "the pull-back reads 0.47, 0.62, 0.72 of the strength that the stress at \
                     the spall plane reaches to within 6 %: the pulse's rise is the scheme's \
                     (10.6, 15, 21 dx) and the broken zone about as wide, so the side nearer \
                     the free surface breaks first and fills the pull-back minimum \
                     (docs/verification.md, the spall sections)",
            measured: &[0.5281, 0.3799, 0.2813, 0.3373],
            on: ON,
        }),
    },
    Bound {
        problem: "Brazilian disc tensile strength vs T",
        tolerance: Tol::Levels([0.2, 0.2, 0.2]),
        source: Source::Target(
            "issue 12 (rock fracture): the failure load within 20 % of 2P/(πDt) = σ_t",
        ),
        order: None,
        open: Some(Open {
            options: None,
            except: &[],
            reason: "the disc splits at σ_B ≈ 2.7 T, the hydro reading (no flaws) within 3 % of \
                     it: the split is set by JH-2's shear surface, which the centre's state \
                     reaches at σ_B = 119 MPa, before the flaws break it (\"Brazilian disc \
                     tensile strength vs JH-2 centre yield\")",
            measured: &[1.716, 1.620, f64::NAN],
            on: ON,
        }),
    },
    Bound {
        problem: "Brazilian disc tensile strength vs flaw-model bracket",
        tolerance: Tol::Levels([0.0, 0.0, 0.0]),
        source: Source::Analytic(
            "the flaw model's own range for this disc, from its Weibull law: the load at which \
             the disc's weakest flaw activates to that of a median particle with all its flaws \
             active (verify::brazilian); the error is the distance outside it",
        ),
        order: None,
        open: None,
    },
    Bound {
        problem: "Brazilian disc tensile strength vs JH-2 centre yield",
        tolerance: Tol::Levels([0.15, 0.08, 0.08]),
        source: Source::Measured {
            measured: "9.24e-2, 5.40e-2 at levels 0, 1 (level 2 not run: its bound level 1's)",
            margin: "×1.6 / ×1.5",
            on: ON,
        },
        order: None,
        open: None,
    },
    Bound {
        problem: "Brazilian disc split orientation",
        tolerance: Tol::Levels([10.0, 10.0, 10.0]),
        source: Source::Target(
            "issue 12: the split along the loaded diameter within ±10° (error in degrees)",
        ),
        order: None,
        open: None,
    },
    Bound {
        problem: "crack tip speed, notched plate",
        tolerance: Tol::Levels([1.0, 1.0, 1.0]),
        source: Source::Published(
            "a running crack cannot outrun the Rayleigh speed (Freund 1990, Dynamic Fracture \
             Mechanics, §5.3); the error is the tip speed over c_R",
        ),
        order: None,
        open: None,
    },
    Bound {
        problem: "graded P-wave 2:1 reflection",
        tolerance: Tol::Levels([0.01, 0.01, 0.01]),
        source: Source::Target(
            "issue 13 (graded resolution): reflected amplitude ≤ 1 % at a 2:1 jump",
        ),
        order: None,
        open: None,
    },
    Bound {
        problem: "graded P-wave 8:1 reflection",
        tolerance: Tol::Levels([0.03, 0.03, 0.03]),
        source: Source::Target("issue 13: reflected amplitude ≤ 3 % across an 8:1 grading"),
        order: None,
        open: None,
    },
    Bound {
        problem: "graded P-wave 2:1 transmitted speed",
        tolerance: Tol::Run(GRADED_SPEED),
        source: Source::Analytic(GRADED_SPEED),
        order: None,
        open: None,
    },
    Bound {
        problem: "graded P-wave 8:1 transmitted speed",
        tolerance: Tol::Run(GRADED_SPEED),
        source: Source::Analytic(GRADED_SPEED),
        order: None,
        open: None,
    },
    Bound {
        problem: "graded P-wave 2:1 interface noise",
        tolerance: Tol::Rule(amplitude_rule),
        source: Source::Target(GRADED_TO_UNIFORM),
        order: None,
        open: Some(Open {
            options: None,
            except: &[],
            reason: NOISE_OPEN,
            measured: &[5.463e-3, 4.158e-3, 3.089e-3],
            on: ON,
        }),
    },
    Bound {
        problem: "graded P-wave 8:1 interface noise",
        tolerance: Tol::Rule(amplitude_rule),
        source: Source::Target(GRADED_TO_UNIFORM),
        order: None,
        open: Some(Open {
            options: None,
            except: &[],
            reason: NOISE_OPEN,
            measured: &[8.254e-3, 2.264e-2, 3.237e-3],
            on: ON,
        }),
    },
    Bound {
        problem: "graded P-wave 8:1 multi-rate",
        tolerance: Tol::Levels([0.01, 0.01, 0.01]),
        source: Source::Target(
            "issue 13: multi-rate against single-rate stepping on the same graded layout, \
             the same answers within 1 % on the P-wave",
        ),
        order: None,
        open: None,
    },
    Bound {
        problem: "graded P-wave 2:1 transmitted amplitude",
        tolerance: Tol::Rule(amplitude_rule),
        source: Source::Target(GRADED_TO_UNIFORM),
        order: None,
        open: None,
    },
    Bound {
        problem: "graded P-wave 8:1 transmitted amplitude",
        tolerance: Tol::Rule(amplitude_rule),
        source: Source::Target(GRADED_TO_UNIFORM),
        order: None,
        open: None,
    },
];
