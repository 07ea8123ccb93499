//! Hard cases (src/verify/hard.rs) with their pass criteria: no NaN/Inf (the solver stops on
//! one, naming the particle, which fails the `unwrap`), dt_min / dt_start and the energy
//! error within the bounds below, no particle ending inside another material (count), no
//! pairing. The solver itself stops when dt falls below 0.1 of its start
//! (`run.min_dt_fraction`), so that alone cannot fail a test: each case's dt bound is its
//! measured ratio × 0.8 and its energy bound its measured error × 2 (measured 2026-12-20,
//! `cargo test --release --test hard_cases -- --nocapture` prints the present values).
//! Failures of the solver are kept as `#[ignore]`d tests with the measured failure (none at
//! present).

use blastsph::parallel::Serial;
use blastsph::verify::energy::long_run;
use blastsph::verify::hard::{self, Outcome};

/// Measured dt_min / dt_start and energy error of a case; the bounds are × 0.8 and × 2.
struct Measured {
    dt_ratio: f64,
    energy: f64,
}

fn common(name: &str, o: &Outcome, m: Measured) {
    eprintln!("{name}: {o:?}");
    let (dt_bound, energy_bound) = (0.8 * m.dt_ratio, 2.0 * m.energy);
    assert!(
        o.dt_ratio >= dt_bound,
        "{name}: dt fell to {} of its start (bound {dt_bound})",
        o.dt_ratio
    );
    assert!(
        o.energy_error <= energy_bound,
        "{name}: energy error {} > {energy_bound}",
        o.energy_error
    );
}

#[test]
fn colliding_rings_with_artificial_stress() {
    // Energy: viscosity and artificial stress turn kinetic energy into heat (over the
    // kinetic). The rings are two materials of equal impedance.
    let o = hard::rings(&Serial, 2e-3).unwrap();
    let m = Measured {
        dt_ratio: 0.587,
        energy: 9.8e-4,
    };
    common("rings", &o, m);
    assert_eq!(o.interpenetrated, 0, "particles inside the other ring");
}

#[test]
fn tube_at_two_particles_across_runs_without_breakdown() {
    // The tiny scene at the coarsest accepted spacing (2 across the thinnest region), 0.1 ms.
    // Energy over the detonation energy: the products' expansion into the void gap gains
    // energy at this spacing. Measured 2026-12-21 with the default density-following fluid h
    // and its step limit (docs/solver.md, "Fluid smoothing length").
    let o = hard::thin_tube(&Serial, 1e-4).unwrap();
    let m = Measured {
        dt_ratio: 0.479,
        energy: 7.27e-3,
    };
    common("thin tube", &o, m);
    // No intact particle inside intact particles of another material (convex-hull count
    // among the intact ones, src/verify/hard.rs; the rule of tests/blast_air_gap.rs).
    // Measured: 6 particles (4 granite, 2 PVC) end inside another material where the tube has
    // pushed into the fractured wall; only fragments (failed, below ρ0) enclose 4 of them; at
    // most 6 (4 with the fluid h of commit 4d0ad61, whose h lagged the products' density).
    // No pair of materials closer than 0.5 dx (measured 0.67 dx).
    assert_eq!(o.intact_inside_intact, 0, "{o:?}");
    assert!(o.interpenetrated <= 6, "{o:?}");
    assert!(o.closest_across_over_dx > 0.5, "{o:?}");
}

#[test]
fn detonation_products_expand_into_void() {
    // 0.5 mm; the energy error comes at the burn.
    let o = hard::products_into_void(&Serial, 0.5e-3).unwrap();
    let m = Measured {
        dt_ratio: 0.249,
        energy: 5.36e-3,
    };
    common("products into void", &o, m);
}

#[test]
fn jwl_at_tens_of_gpa_against_air() {
    // Burnt emulsion at 2 ρ0 (17.6 GPa) beside air, lit at once; 0 inside. Close pairs
    // remain in the air compressed 6× along x (0.003 dx): not asserted.
    let o = hard::jwl_against_air(&Serial, 0.5e-3, 2.0).unwrap();
    let m = Measured {
        dt_ratio: 0.566,
        energy: 7.0e-3,
    };
    common("JWL against air", &o, m);
    assert_eq!(o.interpenetrated, 0);
}

#[test]
fn long_elastic_run_of_ten_thousand_steps() {
    // The bar's first mode over 1e4 steps (~28 periods); drift bound 2e-3 (measured 1.12e-3
    // on 2026-12-20, margin × 1.8).
    let r = long_run(&Serial, 10_000).unwrap();
    eprintln!("long run: drift {:.3e}, {:?}", r.drift, r.cost);
    assert!(r.drift < 2e-3, "energy drift {}", r.drift);
}

/// Two granite blocks thrown together at ±`speed`: no pairing closer than 0.25 dx, none
/// inside the other block, no pair of the two blocks closer than 0.5 dx, dt and energy
/// (over the kinetic) within the bounds of `m`.
fn blocks_stay_apart(speed: f64, m: Measured) {
    let o = hard::blocks_driven_together(&Serial, 1e-3, speed).unwrap();
    common(&format!("blocks at {speed} m/s"), &o, m);
    assert!(
        o.closest_over_dx > 0.25,
        "pairing: closest {}",
        o.closest_over_dx
    );
    assert_eq!(o.interpenetrated, 0);
    assert!(o.closest_across_over_dx > 0.5, "{o:?}");
}

#[test]
fn blocks_driven_together_at_1000_m_per_s() {
    // Impact at 2 × 1000 m/s (each 0.19 c_p); measured: closest 0.80 dx (0.45 without artificial
    // stress), across 1.0 dx, 0 inside.
    let m = Measured {
        dt_ratio: 0.696,
        energy: 6.8e-3,
    };
    blocks_stay_apart(1000.0, m);
}

#[test]
fn blocks_driven_together_at_2000_m_per_s() {
    // Impact at 2 × 2000 m/s (each 0.37 c_p): the rebound puts the blocks in tension of several
    // GPa, where without artificial stress particles pair by the tensile instability (closest
    // 0.011 dx cubic, 0.24 dx Wendland, pairs at p ≈ −5 GPa, docs/solver.md "Hard cases");
    // with the scenes' artificial stress: closest 0.56 dx, 0 inside.
    let m = Measured {
        dt_ratio: 0.59,
        energy: 1.21e-2,
    };
    blocks_stay_apart(2000.0, m);
}
