//! 1-D detonation (src/verify/detonation.rs) at its three levels against the bounds and
//! minimum orders of verify::tolerances, and the CJ state of `materials::cj` (what the JWL
//! model reports and warns with) against `verify::cj_reference`, a solver that shares no code
//! with it.

use blastsph::parallel::Serial;
use blastsph::verify::cj_reference;
use blastsph::verify::detonation::{jwl_params, reference, table_emulsion};
use blastsph::verify::runner::{run_suite, Depth};

#[test]
fn cj_state_of_the_model_matches_the_independent_solver() {
    let jwl = table_emulsion();
    let cj = reference();
    let rel = |a: f64, b: f64| (a - b).abs() / b.abs();
    println!(
        "D_CJ {:.2} m/s (model {:.2}), P_CJ {:.4} GPa (model {:.4}), V_CJ {:.5} (model {:.5})",
        cj.d,
        jwl.cj.d,
        cj.p * 1e-9,
        jwl.cj.p * 1e-9,
        cj.v,
        jwl.cj.v
    );
    // Both converge their root to ≪ 1e-9 in V; 1e-7 leaves room for the scans' brackets.
    assert!(rel(jwl.cj.d, cj.d) < 1e-7, "D_CJ");
    assert!(rel(jwl.cj.p, cj.p) < 1e-6, "P_CJ");
    assert!(rel(jwl.cj.v, cj.v) < 1e-6, "V_CJ");
    // The independent solver's Hugoniot passes through the CJ point it reports.
    let p = cj_reference::hugoniot_pressure(&jwl_params(&jwl), cj.v).unwrap();
    assert!(rel(p, cj.p) < 1e-12);
    // configs/materials.toml states D_CJ = 4924 m/s and P_CJ = 7.14 GPa for this JWL.
    assert!((cj.d - 4924.0).abs() < 0.5 && (cj.p - 7.14e9).abs() < 0.005e9);
}

#[test]
fn planar_detonation_at_three_levels_within_bounds_and_orders() {
    let records = run_suite(&Serial, Depth::Full, Some("detonation"), None, |r| {
        println!(
            "{} level {}: value {:.4e}, error {:.3e} (bound {:.1e}){}",
            r.problem,
            r.level,
            r.value,
            r.error,
            r.tolerance,
            if r.known_failure() { " [open]" } else { "" }
        )
    })
    .unwrap();
    // 3 levels × 4 quantities with the default (density-following) fluid h, with fixed h and
    // with grow-only h, and the orders of the lag, the peak and the energy for each.
    assert_eq!(records.len(), 3 * 3 * 4 + 3 * 3);
    let bad: Vec<String> = records
        .iter()
        .filter(|r| r.unexpected_failure())
        .map(|r| {
            format!(
                "{} level {}: {:.3e} > {:.1e}",
                r.problem, r.level, r.error, r.tolerance
            )
        })
        .collect();
    assert!(bad.is_empty(), "{bad:#?}");
}
