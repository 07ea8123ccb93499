//! The CI level of the verification suite: levels 0 and 1 of every problem that fits the
//! `./run test` budget (≤ 15 min on 2 cores, on a host that runs the suite 2.5 × slower than
//! this one's quiet hours as well), with every option variant; the cavity and the plate at
//! level 0 only (their level 1 took 35 s and 21 s of the 435 s that `blastsph verify --quick
//! --levels 0,1` took on 2026-12-21; `blastsph verify` asserts their orders), each error checked against its bound in verify::tolerances and the observed order
//! over the two levels against its stated minimum. A record marked open there (a known,
//! stated failure) is printed, not failed, while its error is within the note's margin over
//! the measured failing value; beyond it, it fails. `blastsph verify` reports it as failed. One test
//! per problem so that a failure names it. The fracture problems run in
//! tests/fracture_problems.rs.

use blastsph::parallel::Serial;
use blastsph::verify::runner::{run_suite, Depth};

fn check(problem: &str) {
    check_levels(problem, &[0, 1]);
}

fn check_levels(problem: &str, levels: &[usize]) {
    let records = run_suite(&Serial, Depth::Quick, Some(problem), Some(levels), |_| {}).unwrap();
    assert!(!records.is_empty(), "{problem}: no records");
    for r in &records {
        eprintln!(
            "{} [{}] level {}: error {:.3e} (tolerance {:.1e}), {:.2} s{}",
            r.problem,
            r.options,
            r.level,
            r.error,
            r.tolerance,
            r.wall_s,
            match &r.open {
                Some(o) if r.known_failure() => format!(" — known open failure: {o}"),
                Some(_) if !r.passed() => format!(
                    " — beyond its open note's measured extent ({:.2e})",
                    r.open_up_to
                ),
                _ => String::new(),
            }
        );
    }
    let failed: Vec<String> = records
        .iter()
        .filter(|r| r.unexpected_failure())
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
fn graded_bar_energy_within_twice_the_uniform_bars() {
    check("graded_energy");
}

#[test]
fn one_d_detonation() {
    check("detonation");
}

#[test]
fn cavity_lame_limit() {
    check_levels("cavity", &[0]);
}

#[test]
fn colliding_rings_intact_with_artificial_stress_fragmented_without() {
    check("rings");
}

#[test]
fn cantilever_plate_period() {
    check_levels("plate", &[0]);
}

#[test]
fn graded_p_wave_across_2_to_1_and_8_to_1_changes() {
    check("graded");
}
