//! The tolerance table of verify::tolerances and the perturbations tried against it, as the
//! markdown docs/verification.md shows.

use super::tolerances::{bounds, tolerance, Open, Source, Tol, OPEN_MARGIN};
use super::Options;

/// Per problem family, the one-line code change tried to show that its bounds can fail, and
/// what it did (`blastsph verify --only FAMILY --levels 0,1` on the changed build; energy,
/// rings and figures tried 2026-12-20, the others 2026-12-21).
pub static PERTURBATIONS: &[(&str, &str)] = &[
    (
        "P-wave",
        "materials/elastic.rs, `2.0 * self.shear` → `2.06 * self.shear` in the deviatoric \
         update (G 3 % stiff): the amplitude exceeds 5e-3 for three option sets at level 0 \
         (5.9e-3 … 7.7e-3) and the corrected one at level 1 (5.6e-3); the speed order of \
         cubic h/dx = 1.5 over levels 0→1 falls to −3.6 (minimum 0.5).",
    ),
    (
        "cantilever plate",
        "materials/elastic.rs, `2.0 * self.shear` → `1.6 * self.shear` (G 20 % soft): the \
         period error exceeds 1.5 h/H at level 1 for three option sets (cubic 0.281 > 0.225) \
         and at level 0 for cubic h/dx = 1.5.",
    ),
    (
        "energy",
        "solver/integrate.rs, the trapezoidal stress-power correction `ps.e += 0.5 * dt * \
         (power_new / ps.rho - power / *rho)` commented out: every elastic-bar record fails \
         (4.96e-2 > 3e-3 at level 0) and the observed order falls to 0.98 < 1.5.",
    ),
    (
        "detonation",
        "materials/jwl.rs, lighting time `r / self.detonation_velocity` → \
         `r / (0.99 * self.detonation_velocity)`: the front speed and lag fail at levels 0 and 1 \
         (lag 1.07e-2 > 7.4e-3 at level 1). materials/cj.rs, `0.5 * (1.0 - v)` → \
         `0.499 * (1.0 - v)` in the Hugoniot: tests/detonation.rs finds D_CJ 4923.32 against \
         the independent 4923.82 m/s (1e-4 > 1e-7).",
    ),
    (
        "cavity",
        "the plate's change (G 20 % soft): the displacement fails for both layouts at levels 0 \
         and 1 (adaptive 0.398 > 0.2 at level 0; lattice 0.528, beyond its open note's \
         0.294); the stress error (the Lamé stresses do not depend on G) moves by < 0.005. \
         Unperturbed, the lattice fails its restored pre-regression bounds (the open \
         regression) within the note's extent.",
    ),
    (
        "JH-2 paths",
        "materials/jh2.rs, the K3 μ³ term dropped from the compression EOS: the hydrostatic \
         compression error is 2.4e-3 > 1e-12 at every level.",
    ),
    (
        "rings",
        "solver/physics/forces.rs, `let eps = prm.artificial_stress` → `0.0 * …`: the rings \
         with artificial stress no longer bounce intact (error infinite at levels 0 and 1).",
    ),
    (
        "fracture: spall",
        "materials/fracture.rs, `let strain = sigma1 / self.young` → `sigma1 / (0.8 * \
         self.young)` (flaws activate at 20 % lower stress): the pull-back error at level 1 is \
         0.553, beyond its open note's 0.475; the peak tension's error rises from 2.3 / 4.6 % \
         to 9.7 / 11.8 % at levels 0 / 1 and stays within its 15 % (the growth time adds a \
         stress that the change does not lower). The Brazilian disc's and the crack speed's \
         bounds are shown to fail in CI itself: tests/fracture_problems.rs, the disc against \
         the centre yield of a granite with T = 96 MPa (error > 0.15); tests/fracture_speed.rs, \
         the hydro reading of the granite outruns c_R.",
    ),
    (
        "graded P-wave",
        "solver/physics/kinematics.rs, `if correct || pts[..].mixed` → `if correct` (no \
         renormalised strain rate for mixed-h particles): the 2:1 interface noise fails at \
         levels 0 and 1 (1.05e-2, beyond its open note's 6.8e-3; 7.7e-3 > 5e-3 where it \
         passes), the 8:1 at level 0 (1.13e-2, beyond 1.03e-2).",
    ),
    (
        "graded energy",
        "solver/physics/forces.rs, the pair kernel of two smoothing lengths `Kernel::pair(prm.kernel, \
         p.h, q.h)` → `Kernel::new(prm.kernel, 0.55 * (p.h + q.h))` (the forces' h 10 % \
         longer than the kinematics' between mixed-h particles): the graded bar's drift is \
         12–72 × the uniform bar's at levels 0 and 1 (bound 2 ×), and the graded P-wave's \
         interface noise 9–16 %, beyond every open note's extent.",
    ),
    (
        "figures",
        "postprocess/stress_field.py, `/ 1e6` → `/ 1.01e6` on the equivalent stress: \
         test_summary's figure test fails; plot_verification.py drawing the tolerance instead \
         of the error: test_plot_verification fails.",
    ),
];

fn source_text(s: &Source) -> String {
    match s {
        Source::Analytic(t) => format!("analytic: {t}"),
        Source::Published(t) => format!("published: {t}"),
        Source::Target(t) => format!("target: {t}"),
        Source::Measured {
            measured,
            margin,
            on,
        } => format!("measured {on}: {measured}; margin {margin}"),
    }
}

/// Where an open note applies and how far: the measured value per level (the worst option
/// set it covers), of which a failure up to OPEN_MARGIN × is the known one.
fn extent(o: &Open, what: &str) -> String {
    let levels: Vec<String> = o
        .measured
        .iter()
        .map(|m| {
            if m.is_nan() {
                "—".to_string()
            } else {
                format!("{m:.3}")
            }
        })
        .collect();
    format!(
        " ({}measured {} {what} {} at levels {}; a failure up to ×{OPEN_MARGIN} of it is this one)",
        o.options
            .map_or(String::new(), |s| format!("options with \"{s}\", "))
            + &if o.except.is_empty() {
                String::new()
            } else {
                format!("not those with \"{}\", ", o.except.join("\" or \""))
            },
        o.on,
        levels.join(" / "),
        (0..o.measured.len())
            .map(|l| l.to_string())
            .collect::<Vec<_>>()
            .join(", ")
    )
}

/// The perturbations as markdown.
pub fn perturbations_markdown() -> String {
    let mut s = String::from(
        "## Bounds that can fail: the perturbation tried per problem family\n\n\
         Each change was made alone (or with changes that touch no other family's problem), \
         built, run and reverted.\n\n",
    );
    for (family, text) in PERTURBATIONS {
        s.push_str(&format!("- **{family}**: {text}\n"));
    }
    s
}

/// The table as markdown: bound at each level (default options), source, minimum order.
pub fn markdown() -> String {
    let d = Options::default();
    let mut s = String::from(
        "## Tolerances\n\nFrom `src/verify/tolerances/` (core problems, then fracture and graded). Bounds at levels 0 / 1 / 2 with the \
         default options. Minimum order: the observed order over the finest two levels run \
         (p = ln(e_coarse/e_fine)/ln(dx_coarse/dx_fine)) must reach the theory's order less \
         0.5. Open: a known failure, failed by `blastsph verify` and reported, not failed, by CI \
         within its measured extent (beyond it CI fails it too).\n\n\
         | problem | bound | source | order: theory (minimum), source | open |\n|---|---|---|---|---|\n",
    );
    for b in bounds() {
        let levels: Vec<String> = match b.tolerance {
            Tol::Run(rule) => vec![format!("from the run: {rule}")],
            _ => (0..3)
                .map(|l| format!("{:.3e}", tolerance(b.problem, l, &d)))
                .collect(),
        };
        let order = b.order.as_ref().map_or("—".to_string(), |o| {
            format!("{} ({}), {}", o.theory, o.minimum(), o.source)
        });
        let mut open = Vec::new();
        if let Some(o) = &b.open {
            open.push(format!("bound{}: {}", extent(o, "error"), o.reason));
        }
        if let Some(o) = b.order.as_ref().and_then(|o| o.open.as_ref()) {
            open.push(format!("order{}: {}", extent(o, "minimum − p"), o.reason));
        }
        s.push_str(&format!(
            "| {} | {} | {} | {} | {} |\n",
            b.problem,
            levels.join(" / "),
            source_text(&b.source),
            order,
            if open.is_empty() {
                "—".to_string()
            } else {
                open.join("; ")
            }
        ));
    }
    s
}
