//! Hard cases (src/verify/hard.rs) with their pass criteria: no NaN/Inf (the solver stops on
//! one, naming the particle, which fails the `unwrap`), dt_min / dt_start ≥ 0.1, the energy
//! error within the stated bound, no particle ending inside another material (count), no
//! pairing. Failures of the solver are kept as `#[ignore]`d tests with the measured failure.

use blastsph::parallel::Serial;
use blastsph::verify::energy::long_run;
use blastsph::verify::hard::{self, Outcome};

fn common(name: &str, o: &Outcome, energy_bound: f64) {
    eprintln!("{name}: {o:?}");
    assert!(
        o.dt_ratio >= 0.1,
        "{name}: dt fell to {} of its start",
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
    // Energy: viscosity and artificial stress turn kinetic energy into heat; bound 3 % of the
    // kinetic (measured 0.20 %; 1.4 % before the artificial stress had its energy partner;
    // 0 inside). The rings are two materials of equal impedance.
    let o = hard::rings(&Serial, 2e-3).unwrap();
    common("rings", &o, 0.03);
    assert_eq!(o.interpenetrated, 0, "particles inside the other ring");
}

#[test]
fn tube_at_two_particles_across_runs_without_breakdown() {
    // The tiny scene at the coarsest accepted spacing (2 across the thinnest region), 0.1 ms.
    // Energy over the detonation energy: the products' expansion into the void gap gains
    // ~4 % at this spacing (first order in dt, docs/materials.md); bound 10 % (measured
    // 3.9 %, dt_min/dt0 0.87).
    let o = hard::thin_tube(&Serial, 1e-4).unwrap();
    common("thin tube", &o, 0.1);
    // None inside another material (convex-hull count, src/verify/setup.rs; the former
    // majority-of-neighbours count flagged the 2-particle wall itself) and no pair of
    // materials closer than 0.5 dx (measured 0 and 0.68 dx).
    assert_eq!(o.interpenetrated, 0, "{:?}", o.inside_by_material);
    assert!(o.closest_across_over_dx > 0.5, "{o:?}");
}

#[test]
fn detonation_products_expand_into_void() {
    // 0.5 mm; energy bound 3 % (measured 2.0 %: first order in dt at the burn).
    let o = hard::products_into_void(&Serial, 0.5e-3).unwrap();
    common("products into void", &o, 0.03);
}

#[test]
#[ignore = "measured with the impedance-weighted interface: no NaN (was NaN at step 1), energy 3.7 % < 5 %, dt_min/dt0 0.60, but 1 emulsion particle ends inside the air and the products pair (closest 0.005 dx cubic, 0.027 dx Wendland)"]
fn jwl_at_tens_of_gpa_against_air() {
    let o = hard::jwl_against_air(&Serial, 0.5e-3, 2.0).unwrap();
    common("JWL against air", &o, 0.05);
    assert_eq!(o.interpenetrated, 0);
}

#[test]
fn long_elastic_run_of_ten_thousand_steps() {
    // The bar's first mode over 1e4 steps (~28 periods); drift bound 2e-3 (measured 1.1e-3).
    let r = long_run(&Serial, 10_000).unwrap();
    eprintln!("long run: drift {:.3e}, {:?}", r.drift, r.cost);
    assert!(r.drift < 2e-3, "energy drift {}", r.drift);
}

/// Two granite blocks thrown together at ±`speed`: no pairing closer than 0.25 dx, none
/// inside the other block, no pair of the two blocks closer than 0.5 dx, energy within
/// `energy_bound` of the kinetic.
fn blocks_stay_apart(speed: f64, energy_bound: f64) {
    let o = hard::blocks_driven_together(&Serial, 1e-3, speed).unwrap();
    common(&format!("blocks at {speed} m/s"), &o, energy_bound);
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
    // Impact at 2 × 1000 m/s (each 0.19 c_p); measured: closest 0.82 dx (0.45 without artificial
    // stress), across 1.0 dx, 0 inside, energy 1.8 %.
    blocks_stay_apart(1000.0, 0.03);
}

#[test]
fn blocks_driven_together_at_2000_m_per_s() {
    // Impact at 2 × 2000 m/s (each 0.37 c_p): the rebound puts the blocks in tension of several
    // GPa, where particles paired by the tensile instability (closest 0.011 dx cubic, 0.24 dx
    // Wendland, pairs at p ≈ −5 GPa) before the scenes' artificial stress was used here;
    // measured with it: closest 0.62 dx, across 0.84 dx, 0 inside, energy 3.0 %.
    blocks_stay_apart(2000.0, 0.05);
}
