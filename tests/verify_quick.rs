//! The quick verification suite (`blastsph verify --quick`): the coarsest level of every
//! problem and option variant, each error checked against the tolerance the problem states.
//! One test per problem so that a failure names it.

use blastsph::parallel::Serial;
use blastsph::verify::runner::{run_suite, Depth};

fn check(problem: &str) {
    let records = run_suite(&Serial, Depth::Quick, Some(problem), None, |_| {}).unwrap();
    assert!(!records.is_empty(), "{problem}: no records");
    for r in &records {
        eprintln!(
            "{} [{}]: error {:.3e} (tolerance {:.1e}), {:.2} s",
            r.problem, r.options, r.error, r.tolerance, r.wall_s
        );
    }
    let failed: Vec<String> = records
        .iter()
        .filter(|r| !r.passed())
        .map(|r| {
            format!(
                "{} [{}]: {:.3e} > {:.1e}",
                r.problem, r.options, r.error, r.tolerance
            )
        })
        .collect();
    assert!(failed.is_empty(), "outside tolerance: {failed:#?}");
}

#[test]
fn jh2_material_point_paths() {
    check("jh2");
}

#[test]
fn plane_p_wave() {
    check("pwave");
}

#[test]
fn elastic_energy() {
    check("energy");
}

#[test]
fn one_d_detonation() {
    check("detonation");
}

#[test]
fn cavity_lame_limit() {
    check("cavity");
}

#[test]
fn colliding_rings_intact_with_artificial_stress_fragmented_without() {
    check("rings");
}

#[test]
fn cantilever_plate_period() {
    check("plate");
}
