//! Plastic kinematic PVC in pure shear (D_xy only: plane strain and volume preserving), where
//! the analytic answers are τ_y = σ_Y / √3 and, with ε_eq = γ / √3 (γ = 2 ε_xy), a plastic
//! slope dτ/dγ = G H / (3G + H) for a hardening modulus H (eq. 19's β Ep, or (1 − β) Ep).

use super::point_driver::{no_hole, PointDriver};
use super::registry_tests::default_table;
use super::*;

fn pvc(overrides: &str) -> PlasticKinematic {
    PlasticKinematic::from_table("pvc", &default_table("pvc", overrides)).unwrap()
}

fn rel(a: f64, b: f64) -> f64 {
    ((a - b) / b).abs()
}

/// Shear at engineering rate γ̇; returns (γ, τ) after every step.
fn shear_path(m: &PlasticKinematic, gamma_rate: f64, dt: f64, steps: usize) -> Vec<(f64, f64)> {
    let mut drv = PointDriver::new(m, &no_hole([0.0; 2]));
    (1..=steps)
        .map(|i| {
            drv.step([0.0, 0.0, 0.5 * gamma_rate], dt);
            (gamma_rate * dt * i as f64, drv.state.s[2])
        })
        .collect()
}

#[test]
fn yields_at_sigma0_over_root3_and_hardens_at_the_shear_tangent() {
    for beta in [1.0, 0.0] {
        let m = pvc(&format!("tangent_modulus = \"1 GPa\"\nbeta = {beta}"));
        let (g, e) = (3.2e9, 8.448e9);
        let hard = e * 1e9 / (e - 1e9);
        let tau_y = 61.7e6 / 3f64.sqrt();
        let path = shear_path(&m, 1.0, 1e-5, 6000);
        for &(gamma, tau) in &path {
            if gamma < tau_y / g * 0.999 {
                assert!(rel(tau, g * gamma) < 1e-9);
            }
        }
        let slope_expect = g * hard / (3.0 * g + hard);
        let (g1, t1) = path[4000];
        let (g2, t2) = path[5999];
        assert!(rel((t2 - t1) / (g2 - g1), slope_expect) < 1e-6);
        // Extrapolate the plastic line back to the elastic line: they meet at τ_y.
        let gamma_meet = (t1 - slope_expect * g1) / (g - slope_expect);
        assert!(rel(g * gamma_meet, tau_y) < 1e-6, "beta {beta}");
    }
}

/// Reversal after loading to εp: kinematic (β = 0) re-yields after a drop of 2 σ0/√3
/// (Bauschinger), isotropic (β = 1) after a drop of 2 (σ0 + Ep εp)/√3.
#[test]
fn reverse_yield_shows_mixed_hardening() {
    for beta in [0.0, 1.0] {
        let m = pvc(&format!("tangent_modulus = \"1 GPa\"\nbeta = {beta}"));
        let mut drv = PointDriver::new(&m, &no_hole([0.0; 2]));
        for _ in 0..5000 {
            drv.step([0.0, 0.0, 0.5], 1e-5);
        }
        let tau_peak = drv.state.s[2];
        let ep = KinematicState::from_history(&drv.history).plastic_strain;
        let mut tau_rev = f64::NAN;
        for _ in 0..100_000 {
            drv.step([0.0, 0.0, -0.5], 1e-6);
            if KinematicState::from_history(&drv.history).plastic_strain > ep * (1.0 + 1e-12) {
                tau_rev = drv.state.s[2];
                break;
            }
        }
        let hard = m.hardening;
        let drop = 2.0 * (61.7e6 + beta * hard * ep) / 3f64.sqrt();
        // Within one elastic step of the exact drop.
        assert!(
            (tau_peak - tau_rev - drop).abs() < 3.2e9 * 1e-6 * 1.01,
            "beta {beta}"
        );
    }
}

/// Cowper–Symonds: τ_y = σ0 (1 + (ε̇/C)^(1/P)) / √3 with ε̇ = γ̇ / √3; off without C, P.
#[test]
fn yield_scales_by_cowper_symonds() {
    let m = pvc("cs_c = \"1e3 1/s\"\ncs_p = 4.0");
    for gamma_rate in [1.0, 1e3, 1e5] {
        let dt = 0.05 / gamma_rate / 5000.0;
        let path = shear_path(&m, gamma_rate, dt, 5000);
        let factor = 1.0 + (gamma_rate / 3f64.sqrt() / 1e3).powf(0.25);
        let tau_max = path.last().unwrap().1;
        assert!(
            rel(tau_max, 61.7e6 * factor / 3f64.sqrt()) < 1e-9,
            "rate {gamma_rate}"
        );
    }
    let off = pvc("");
    let tau = shear_path(&off, 1e5, 1e-10, 5000).last().unwrap().1;
    assert!(rel(tau, 61.7e6 / 3f64.sqrt()) < 1e-9);
}

#[test]
fn failure_strain_removes_shear_and_tension() {
    let m = pvc("failure_strain = 0.05");
    let mut drv = PointDriver::new(&m, &no_hole([0.0; 2]));
    for _ in 0..10000 {
        drv.step([0.0, 0.0, 0.5], 1e-5);
    }
    assert!(m.is_failed(&drv.history));
    assert_eq!(drv.state.s, [0.0; 4]);
    drv.state.rho = 0.99 * 1430.0;
    drv.step([0.0; 3], 1e-9);
    assert_eq!(drv.state.p, 0.0);
}

/// Pressure K μ with K from the configured G, ν (Table 3's E is rejected with them).
#[test]
fn pressure_is_linear_in_mu() {
    let m = pvc("");
    let k = 2.0 * 3.2e9 * 1.32 / (3.0 * (1.0 - 0.64));
    let mut drv = PointDriver::new(&m, &no_hole([0.0; 2])).at_density(1430.0 * 1.01);
    drv.step([0.0; 3], 1e-9);
    assert!(rel(drv.state.p, k * 0.01) < 1e-9);
    let t = default_table("pvc", "youngs_modulus = \"43 GPa\"");
    assert!(PlasticKinematic::from_table("pvc", &t).is_err());
}
