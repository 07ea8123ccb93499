//! Observed order of convergence as a record of its own: for every problem with a theoretical
//! order in verify::tolerances and every option set run at two or more levels, the order over
//! the finest two, p = ln(e_coarse/e_fine) / ln(dx_coarse/dx_fine), against the stated
//! minimum. The record's error is minimum − p (it passes at ≤ 0).

use super::{tolerances, Record};
use std::collections::BTreeMap;

/// Suffix of an order record's problem name.
pub const SUFFIX: &str = ": observed order";

/// The order over two records of one option set, `coarse` at the larger spacing; NaN when
/// either error is zero or not finite.
pub fn two_level_order(coarse: &Record, fine: &Record) -> f64 {
    let ok = |e: f64| e > 0.0 && e.is_finite();
    if !ok(coarse.error) || !ok(fine.error) {
        return f64::NAN;
    }
    (coarse.error / fine.error).ln() / (coarse.resolution / fine.resolution).ln()
}

/// The order records of `records` (those of one or more problems, any levels).
pub fn order_records(records: &[Record]) -> Vec<Record> {
    let mut groups: BTreeMap<(&str, &str), Vec<&Record>> = BTreeMap::new();
    for r in records {
        groups
            .entry((r.problem.as_str(), r.options.as_str()))
            .or_default()
            .push(r);
    }
    let mut out = Vec::new();
    for ((problem, options), mut rs) in groups {
        let Some(order) = tolerances::bound(problem).and_then(|b| b.order.as_ref()) else {
            continue;
        };
        if rs.len() < 2 {
            continue;
        }
        rs.sort_by_key(|r| r.level);
        let (coarse, fine) = (rs[rs.len() - 2], rs[rs.len() - 1]);
        let p = two_level_order(coarse, fine);
        let minimum = order.minimum();
        let open = tolerances::open_order(problem, options);
        out.push(Record {
            problem: format!("{problem}{SUFFIX}"),
            level: fine.level,
            resolution: fine.resolution,
            norm: format!(
                "minimum − p, p over the finest two levels run, the level column the finer \
                 (theory {}, minimum {minimum}; passes at ≤ 0)",
                order.theory
            ),
            error: if p.is_nan() {
                f64::INFINITY
            } else {
                minimum - p
            },
            tolerance: 0.0,
            value: p,
            reference: minimum,
            wall_s: coarse.wall_s + fine.wall_s,
            particle_steps_per_s: fine.particle_steps_per_s,
            particles: fine.particles,
            steps: fine.steps,
            ranks: fine.ranks,
            options: options.to_string(),
            open: open.map(|o| o.reason.to_string()),
            open_up_to: open.map_or(f64::NAN, |o| o.up_to(fine.level)),
        });
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::verify::test_record as rec;

    #[test]
    fn second_order_passes_and_first_order_fails_a_second_order_minimum() {
        let e = "energy, elastic bar";
        let second = [rec(e, 0, 2e-3, 4e-4), rec(e, 1, 1e-3, 1e-4)];
        let o = order_records(&second);
        assert_eq!(o.len(), 1);
        assert!((o[0].value - 2.0).abs() < 1e-12 && o[0].passed());
        let first = [rec(e, 0, 2e-3, 4e-4), rec(e, 1, 1e-3, 2e-4)];
        let o = order_records(&first);
        assert!((o[0].value - 1.0).abs() < 1e-12 && !o[0].passed());
        assert!(o[0].unexpected_failure());
    }

    #[test]
    fn only_the_finest_two_levels_count_and_problems_without_theory_are_skipped() {
        let p = "cantilever plate period";
        // Levels 0→1 at order 3, 1→2 at order 0.25: the record reads 0.25 and fails.
        let rs = [
            rec(p, 0, 4e-3, 0.8),
            rec(p, 2, 1e-3, 0.1 / 2f64.powf(0.25)),
            rec(p, 1, 2e-3, 0.1),
            rec(
                "rings with artificial stress: broken-off share",
                0,
                2e-3,
                0.1,
            ),
            rec(
                "rings with artificial stress: broken-off share",
                1,
                1e-3,
                0.01,
            ),
        ];
        let o = order_records(&rs);
        assert_eq!(o.len(), 1);
        assert!(
            (o[0].value - 0.25).abs() < 1e-12 && !o[0].passed(),
            "{}",
            o[0].value
        );
        // A zero error gives no order: an infinite error, not a pass.
        let z = [rec(p, 0, 2e-3, 0.0), rec(p, 1, 1e-3, 0.1)];
        assert!(!order_records(&z)[0].passed());
    }
}
