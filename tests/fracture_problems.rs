//! The fracture verification problems `verify::spall` (plate-impact spall) and
//! `verify::brazilian` (Brazilian disc) at levels 0 and 1, with settings that must fail: the
//! hydro reading of the granite spalls far below the flaw model's strength, and the disc's
//! strength against a wrong material's reference.

use blastsph::materials::Jh2;
use blastsph::parallel::Serial;
use blastsph::verify::brazilian::{self, centre_yield, squeeze};
use blastsph::verify::fracture::granite_with;
use blastsph::verify::spall::{self, impact};
use blastsph::verify::{Options, Record};

fn show(recs: &[Record]) {
    for r in recs {
        eprintln!(
            "{}: value {:.4e}, reference {:.4e}, error {:.3e} (tolerance {:.2e}) {}",
            r.problem,
            r.value,
            r.reference,
            r.error,
            r.tolerance,
            if r.passed() { "ok" } else { "FAIL" }
        );
    }
}

fn find<'a>(recs: &'a [Record], start: &str) -> &'a Record {
    recs.iter()
        .find(|r| r.problem.starts_with(start))
        .unwrap_or_else(|| panic!("no record {start}"))
}

#[test]
fn spall_plane_and_peak_tension_of_the_default_granite_at_levels_0_and_1() {
    let opts = Options::default();
    for level in [0, 1] {
        let run = impact(
            &Serial,
            spall::SPACING[level],
            &spall::granite(),
            spall::SPEED,
            &opts,
        )
        .unwrap();
        let recs = spall::records(&run, level, &opts).unwrap();
        show(&recs);
        eprintln!(
            "level {level}: u_max {:.2} u_min {:.2} m/s, rise width {:.2e} m, rate {:.3e} /s",
            run.u_max, run.u_min, run.rise_width, run.strain_rate
        );
        for name in [
            "spall plane depth",
            "spall free-surface plateau",
            "spall peak tension",
        ] {
            let r = find(&recs, name);
            assert!(
                r.passed(),
                "{name}, level {level}: {:.3e} > {:.1e}",
                r.error,
                r.tolerance
            );
        }
        // The pull-back reads low at every level: a known failure (verify::tolerances), taken
        // as that only within its measured extent.
        let r = find(&recs, "spall strength from pull-back");
        assert!(
            !r.unexpected_failure(),
            "pull-back, level {level}: {:.3e} beyond the known {:.3e}",
            r.error,
            r.open_up_to
        );
    }
}

#[test]
fn hydro_granite_spalls_below_the_flaw_model_strength() {
    let opts = Options::default();
    let hydro = granite_with("hydro");
    let run = impact(&Serial, spall::SPACING[0], &hydro, spall::SPEED, &opts).unwrap();
    let recs = spall::records(&run, 0, &opts).unwrap();
    show(&recs);
    // Hydro: JH-2's surface (intercept −T) and p < −T break the rock at σ_x ≈ 55 MPa
    // (measured), far below the flaws' ≈ 300 MPa.
    let peak = find(&recs, "spall peak tension");
    assert!(
        !peak.passed(),
        "hydro peak tension {:.3e} passes",
        peak.value
    );
    assert!(!find(&recs, "spall strength from pull-back").passed());
}

#[test]
fn brazilian_disc_splits_along_the_loaded_diameter_at_levels_0_and_1() {
    let opts = Options::default();
    for level in [0, 1] {
        let run = squeeze(
            &Serial,
            brazilian::SPACING[level],
            &brazilian::granite(),
            brazilian::SPEED,
            &opts,
        )
        .unwrap();
        let recs = brazilian::records(&run, level, &opts).unwrap();
        show(&recs);
        eprintln!(
            "level {level}: P'_max {:.4e} N/m, balance {:.3}, {} broken",
            run.p_max, run.balance, run.broken
        );
        for name in [
            "Brazilian disc split orientation",
            "Brazilian disc tensile strength vs JH-2",
            "Brazilian disc tensile strength vs flaw-model",
        ] {
            let r = find(&recs, name);
            assert!(
                r.passed(),
                "{name}, level {level}: {:.3e} > {:.1e}",
                r.error,
                r.tolerance
            );
        }
        // Quasi-static: the cuts at y = 0 and y = R/2 carry the same load within 5 %.
        assert!((run.balance - 1.0).abs() < 0.05, "balance {}", run.balance);
        // The table's T is not the disc's strength: the JH-2 surface yields the centre first,
        // at ≈ 2.5 T (docs/verification.md, "Brazilian disc"): the tolerance table's known
        // failure, within its measured extent. Should this ever pass, the docs are out of date.
        let r = find(&recs, "Brazilian disc tensile strength vs T");
        assert!(
            r.known_failure(),
            "vs T, level {level}: {:.3e} (known up to {:.3e})",
            r.error,
            r.open_up_to
        );

        // A wrong reference fails: the centre-yield load of a granite with twice the HTL.
        let mut table = brazilian::granite();
        table.insert("t".into(), "96 MPa".into());
        let wrong = centre_yield(&Jh2::from_table("granite", &table).unwrap());
        let error = (run.sigma_b - wrong).abs() / wrong;
        eprintln!("against T = 96 MPa's centre yield {wrong:.4e}: error {error:.3}");
        assert!(error > 0.15, "a wrong reference passes: {error:.3}");
    }
}
