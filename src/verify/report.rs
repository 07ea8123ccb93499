//! docs/verification.md: a table per problem (error, norm, cost) with the observed order of
//! convergence, and the records as JSON for postprocess/plot_verification.py.

use super::Record;
use std::collections::BTreeMap;
use std::fmt::Write;

/// Observed order between successive levels of one option set: log(e_k/e_k+1)/log(dx_k/dx_k+1),
/// from the least-squares slope of log error against log resolution.
pub fn observed_order(records: &[&Record]) -> Option<f64> {
    let pts: Vec<(f64, f64)> = records
        .iter()
        .filter(|r| r.error > 0.0 && r.error.is_finite() && r.resolution > 0.0)
        .map(|r| (r.resolution.ln(), r.error.ln()))
        .collect();
    if pts.len() < 2 {
        return None;
    }
    let n = pts.len() as f64;
    let (mx, my) = pts
        .iter()
        .fold((0.0, 0.0), |(a, b), p| (a + p.0 / n, b + p.1 / n));
    let (num, den) = pts.iter().fold((0.0, 0.0), |(a, b), p| {
        (a + (p.0 - mx) * (p.1 - my), b + (p.0 - mx) * (p.0 - mx))
    });
    (den > 0.0).then(|| num / den)
}

/// The setup, reference and bound source printed under a problem's heading, for the problems
/// whose bounds need more than the norm line (the others are described in their modules).
pub fn notes(problem: &str) -> Option<&'static str> {
    super::spall::NOTES
        .iter()
        .chain(super::brazilian::NOTES.iter())
        .find(|(title, _)| *title == problem)
        .map(|(_, text)| *text)
}

/// What CI runs of the suite, and within which budget.
const CI_LEVELS: &str = "CI (`./run test`, budget ≤ 15 min on 2 cores): tests/verify_quick.rs \
runs levels 0 and 1 of the JH-2 paths, P-wave, energy, detonation and rings with every \
option variant and of the graded P-wave (with its multi-rate run) and energy bars, and \
asserts each bound and each observed order over the two levels; the plate and the cavity at \
level 0 only (their level 1 took 21 s and 35 s of one run, so their orders are asserted \
here); tests/detonation.rs runs the \
detonation's three levels and checks `materials::cj` against `verify::cj_reference`; \
tests/fracture_problems.rs runs the spall problem and the Brazilian disc at levels 0 and 1, \
tests/fracture_speed.rs the crack speed at level 1. Level 2 and the long elastic run run \
only here. A record marked open in the \
tolerance table fails here; CI reports it without failing while its error is within the open \
note's 1.25 × the failing value measured at its level, and fails it beyond that. \
`cargo test --release -- --include-ignored` runs too: the `mpi_child` tests return at once \
outside mpirun.\n\n";

pub fn markdown(records: &[Record], command: &str) -> String {
    let mut s = String::new();
    let failed = records.iter().filter(|r| !r.passed()).count();
    let open = records.iter().filter(|r| r.known_failure()).count();
    let _ = writeln!(
        s,
        "# Verification: error against cost\n\nProduced by `{command}` ({} records, {} outside their tolerance, {open} of them known open failures). \
         Each problem is described in its module under src/verify/; the error norm is in each table. \
         Cost: wall time of the run (one rank unless stated), particle-steps per second = particles × steps / wall. \
         Order: least-squares slope of log error against log spacing over the levels of one option set \
         (positive: the error falls as dx shrinks). Plots of error against cost, per problem and per family (all.png): \
         `postprocess/plot_verification.py` on the JSON written beside this file (`--plots DIR`); \
         docs/verification_plots/ holds the core problems', its fracture/ and graded/ the other families'.\n",
        records.len(),
        failed
    );
    s.push_str(CI_LEVELS);
    if failed > 0 {
        let _ = writeln!(s, "Outside their tolerance:\n");
        for r in records.iter().filter(|r| !r.passed()) {
            let _ = writeln!(
                s,
                "- {} [{}], level {}: error {:.3e} > {:.1e}{}",
                r.problem,
                r.options,
                r.level,
                r.error,
                r.tolerance,
                match &r.open {
                    Some(o) if r.known_failure() => format!(" (open: {o})"),
                    Some(_) => format!(
                        " (beyond its open note's {:.2e}: not the known failure)",
                        r.open_up_to
                    ),
                    None => String::new(),
                }
            );
        }
        s.push('\n');
    }
    s.push_str(&super::tolerance_docs::markdown());
    s.push('\n');
    s.push_str(&super::tolerance_docs::perturbations_markdown());
    s.push('\n');
    let mut by_problem: BTreeMap<&str, Vec<&Record>> = BTreeMap::new();
    for r in records {
        by_problem.entry(&r.problem).or_default().push(r);
    }
    for (problem, recs) in by_problem {
        let _ = writeln!(s, "## {problem}\n\nNorm: {}\n", recs[0].norm);
        if let Some(text) = notes(problem) {
            let _ = writeln!(s, "{text}\n");
        }
        let _ = writeln!(
            s,
            "| options | level | dx | value | reference | error | tolerance | pass | wall s | particle-steps/s | particles | steps | ranks |"
        );
        let _ = writeln!(s, "|---|---|---|---|---|---|---|---|---|---|---|---|---|");
        for r in &recs {
            let _ = writeln!(
                s,
                "| {} | {} | {:.3e} | {:.4e} | {:.4e} | {:.3e} | {:.1e} | {} | {:.2} | {:.3e} | {} | {} | {} |",
                r.options,
                r.level,
                r.resolution,
                r.value,
                r.reference,
                r.error,
                r.tolerance,
                if r.passed() {
                    "yes"
                } else if r.known_failure() {
                    "**no** (open)"
                } else {
                    "**no**"
                },
                r.wall_s,
                r.particle_steps_per_s,
                r.particles,
                r.steps,
                r.ranks
            );
        }
        let mut by_options: BTreeMap<&str, Vec<&Record>> = BTreeMap::new();
        for r in &recs {
            by_options.entry(&r.options).or_default().push(r);
        }
        let orders: Vec<String> = by_options
            .iter()
            .filter_map(|(o, rs)| observed_order(rs).map(|k| format!("{o}: {k:.2}")))
            .collect();
        if !orders.is_empty() && !problem.ends_with(super::orders::SUFFIX) {
            let _ = writeln!(
                s,
                "\nObserved order (least-squares over all levels): {}",
                orders.join("; ")
            );
        }
        s.push('\n');
    }
    s
}

#[cfg(test)]
mod tests {
    use super::*;

    fn rec(resolution: f64, error: f64) -> Record {
        crate::verify::test_record("p", 0, resolution, error)
    }

    #[test]
    fn observed_order_of_a_second_order_sequence() {
        let rs: Vec<Record> = [1e-3, 0.5e-3, 0.25e-3]
            .iter()
            .map(|&dx| rec(dx, 3.0 * dx * dx))
            .collect();
        let refs: Vec<&Record> = rs.iter().collect();
        let k = observed_order(&refs).unwrap();
        assert!((k - 2.0).abs() < 1e-9, "{k}");
        // A zero error cannot enter a log fit: one usable point gives no order.
        let two = [rec(1e-3, 0.0), rec(0.5e-3, 1e-3)];
        assert!(observed_order(&two.iter().collect::<Vec<_>>()).is_none());
    }

    #[test]
    fn markdown_lists_records_outside_tolerance() {
        let mut bad = rec(1e-3, 2.0);
        bad.problem = "bad".into();
        let md = markdown(&[rec(1e-3, 0.1), bad], "blastsph verify");
        assert!(md.contains("1 outside their tolerance"));
        assert!(md.contains("- bad [cubic h/dx=1.2 lattice], level 0: error 2.000e0 > 1.0e0"));
        assert!(md.contains("## bad") && md.contains("## p"));
    }

    #[test]
    fn an_open_failure_beyond_its_measured_extent_is_unexpected() {
        let mut r = rec(1e-3, 2.0);
        r.set_open("known", 2.5);
        assert!(r.known_failure() && !r.unexpected_failure());
        r.error = 3.0;
        assert!(!r.known_failure() && r.unexpected_failure());
        r.error = f64::INFINITY;
        assert!(r.unexpected_failure());
        // No extent (NaN): every failure is unexpected; a pass is never a failure.
        r.set_open("known", f64::NAN);
        r.error = 1.5;
        assert!(r.unexpected_failure());
        r.error = 0.5;
        assert!(!r.unexpected_failure() && !r.known_failure());
        r.error = 3.0;
        let md = markdown(&[r], "blastsph verify");
        assert!(md.contains("0 of them known open failures"), "{md}");
        assert!(md.contains("not the known failure"));
    }
}
