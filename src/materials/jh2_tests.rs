//! JH-2 material-point checks against eqs. 10–17 along prescribed strain paths.

use super::point_driver::{no_hole, PointDriver};
use super::registry_tests::default_table;
use super::*;
use crate::config::MaterialTable;

/// Kuru granite with the hydro tensile reading, which the eq. 10–17 checks here were written
/// for (the default table's flaw model is checked at the end of this file).
fn granite(overrides: &str) -> Jh2 {
    Jh2::from_table("granite", &reading("hydro", overrides)).unwrap()
}

/// The default granite table with another tensile-failure reading (flaw keys dropped).
fn reading(kind: &str, overrides: &str) -> MaterialTable {
    let mut t = with_tensile_failure(&default_table("granite", ""), kind);
    let extra: toml::Table = toml::from_str(overrides).unwrap();
    for (k, v) in extra {
        t.insert(k, v);
    }
    t
}

fn rel(a: f64, b: f64) -> f64 {
    ((a - b) / b).abs()
}

/// Kuru granite: eq. 16 residual, derived P_HEL and σ_HEL (eq. 17), and the paper's values.
#[test]
fn hel_state_satisfies_eqs_16_17() {
    let m = granite("");
    let d = m.derived_hel;
    let (k1, g) = (47.2e9, 24.9e9);
    let residual = k1 * d.mu + 4.0 / 3.0 * g * d.mu / (1.0 + d.mu) - 4.5e9;
    assert!(residual.abs() < 1e-6 * 4.5e9, "residual {residual}");
    assert!(rel(d.pressure, k1 * d.mu) < 1e-12);
    assert!(rel(d.sigma, 1.5 * (4.5e9 - d.pressure)) < 1e-12);
    // The paper's §4.1 values agree within the 2 % the constructor enforces.
    assert!(rel(0.057, d.mu) < 0.02 && rel(2.67e9, d.pressure) < 0.02);
    assert!(rel(2.74e9, d.sigma) < 0.02);
}

#[test]
fn inconsistent_hel_values_are_errors() {
    let t = default_table("granite", "p_hel = \"3 GPa\"");
    let msg = Jh2::from_table("granite", &t).err().unwrap().to_string();
    assert!(
        msg.contains("materials.granite.p_hel") && msg.contains("3000000000"),
        "{msg}"
    );
    let t = default_table("granite", "mu_hel = 0.07");
    assert!(Jh2::from_table("granite", &t).is_err());
}

/// Kuru's A (1 + T*)^N ≠ 1 is reported: the uniaxial-strain path does not yield at the HEL.
#[test]
fn inconsistent_intact_strength_is_warned() {
    let m = granite("");
    let at_hel = 1.44 * (1.0 + 48e6 / m.hel.pressure).powf(0.78);
    let w = m.warnings();
    assert_eq!(w.len(), 1, "{w:?}");
    assert!(w[0].contains(&format!("{at_hel:.3}")), "{}", w[0]);
    let consistent = granite(&format!(
        "a = {}",
        1.0 / (1.0 + 48e6 / m.hel.pressure).powf(0.78)
    ));
    assert!(consistent.warnings().is_empty());
}

/// Equibiaxial compression then expansion: pressure is K1 μ + K2 μ² + K3 μ³ (compression) and
/// K1 μ (tension), whatever the deviatoric response (β = 0: no bulking).
#[test]
fn volumetric_path_follows_the_eos() {
    let m = granite("k2 = \"-30 GPa\"\nk3 = \"200 GPa\"\nbeta = 0.0");
    let mut drv = PointDriver::new(&m, &no_hole([0.0; 2]));
    let check = |drv: &PointDriver| {
        let mu = drv.state.rho / 2773.0 - 1.0;
        let expect = if mu > 0.0 {
            47.2e9 * mu - 30e9 * mu * mu + 200e9 * mu.powi(3)
        } else {
            47.2e9 * mu
        };
        assert!((drv.state.p - expect).abs() < 1e-9 * 47.2e9, "mu {mu}");
    };
    for _ in 0..100 {
        drv.step([-500.0, -500.0, 0.0], 1e-6);
        check(&drv);
    }
    assert!(drv.state.rho / 2773.0 - 1.0 > 0.1);
    for _ in 0..100 {
        drv.step([499.5, 499.5, 0.0], 1e-6);
        check(&drv);
    }
}

/// Pure dilatation (density prescribed, no deviator): p = K1 μ down to −T, then the particle
/// breaks (hydro failure) and carries no tension.
#[test]
fn hydrostatic_tension_fails_at_minus_t() {
    let m = granite("");
    let mut drv = PointDriver::new(&m, &no_hole([0.0; 2]));
    let dmu = 1e-6;
    let mu_fail = -48e6 / 47.2e9;
    for i in 1..2000 {
        let mu = -(i as f64) * dmu;
        drv.state.rho = 2773.0 * (1.0 + mu);
        drv.step([0.0; 3], 1e-9);
        if mu >= mu_fail {
            assert!(!m.is_failed(&drv.history), "failed early at mu {mu}");
            assert!((drv.state.p - 47.2e9 * mu).abs() < 1e-6 * 48e6);
        } else {
            assert!(m.is_failed(&drv.history), "not failed at mu {mu}");
            assert_eq!(drv.state.p, 0.0);
            let h = Jh2State::from_history(&drv.history);
            assert_eq!(h.damage, 1.0);
            assert_eq!(BreakCause::of(h.crack), Some(BreakCause::Tension));
        }
    }
}

/// Uniaxial tensile strain: elastic until q = 2G |ln(1+μ)| meets the intact surface (which
/// vanishes as P* + T* → 0), so the particle yields at an analytic p_y > −T and breaks between
/// p_y and −T; after that it carries no tension and no shear.
#[test]
fn uniaxial_tension_breaks_between_yield_and_minus_t() {
    let m = granite("");
    let t_star = 48e6 / m.hel.pressure;
    let excess = |mu: f64| {
        2.0 * 24.9e9 * (1.0 + mu).ln().abs()
            - m.hel.sigma * 1.44 * (47.2e9 * mu / m.hel.pressure + t_star).max(0.0).powf(0.78)
    };
    let (mut lo, mut hi): (f64, f64) = (-48e6 / 47.2e9, 0.0);
    for _ in 0..100 {
        let mid = 0.5 * (lo + hi);
        if excess(mid) > 0.0 {
            lo = mid
        } else {
            hi = mid
        }
    }
    let p_yield = 47.2e9 * hi;
    let mut drv = PointDriver::new(&m, &no_hole([0.0; 2]));
    let mut p_break = None;
    for _ in 0..4000 {
        let p_before = drv.state.p;
        drv.step([0.5, 0.0, 0.0], 1e-6);
        let h = Jh2State::from_history(&drv.history);
        if h.plastic_strain == 0.0 {
            assert!(drv.state.p > p_yield - 47.2e9 * 0.5e-6, "elastic below p_y");
        }
        if h.is_crack() && p_break.is_none() {
            p_break = Some(47.2e9 * (drv.state.rho / 2773.0 - 1.0));
            assert!(p_before <= p_yield + 47.2e9 * 0.5e-6);
        }
    }
    let p_break = p_break.expect("never broke");
    assert!(
        p_break >= -48e6 - 47.2e9 * 0.5e-6 && p_break <= p_yield,
        "{p_break} vs {p_yield}"
    );
    assert!(p_yield > -48e6 && p_yield < -0.5 * 48e6);
    assert_eq!(drv.state.p, 0.0);
    assert!(von_mises(&drv.state.s) < 1e-6);
}

/// Uniaxial compressive strain: elastic (q = 2G ln(1+μ), the hypoelastic integral) until the
/// intact surface, then on it (damage suppressed by a huge D1, β = 0). Kuru's A (1 + T*)^N =
/// 1.46 puts the surface above the whole path (checked to μ = 0.1); with A scaled to make
/// σi*(1) = 1 the path yields near μ_HEL.
#[test]
fn uniaxial_strain_is_elastic_then_on_the_surface() {
    let kuru = granite("");
    assert!(kuru.uniaxial_strain_yield().is_none());
    for consistent in [false, true] {
        // The consistent variant normalises by the derived HEL state (eqs. 16-17).
        let d = kuru.derived_hel;
        let a = if consistent {
            let t_star = 48e6 / d.pressure;
            format!(
                "a = {}\np_hel = {}\nsigma_hel = {}\nmu_hel = {}\n",
                1.0 / (1.0 + t_star).powf(0.78),
                d.pressure,
                d.sigma,
                d.mu
            )
        } else {
            String::new()
        };
        let m = granite(&format!("{a}d1 = 1e9\nbeta = 0.0"));
        let t_star = 48e6 / m.hel.pressure;
        let rate: f64 = 1.5; // eq. rate 2/3 · 1.5 = eps0: no rate effect
        let yield_q =
            |mu: f64| m.hel.sigma * m.a * (47.2e9 * mu / m.hel.pressure + t_star).powf(0.78);
        let (mut lo, mut hi): (f64, f64) = (1e-6, 0.1);
        for _ in 0..100 {
            let mid = 0.5 * (lo + hi);
            if 2.0 * 24.9e9 * (1.0 + mid).ln() < yield_q(mid) {
                lo = mid
            } else {
                hi = mid
            }
        }
        let mu_yield = lo;
        let dt = 2e-6;
        let mut drv = PointDriver::new(&m, &no_hole([0.0; 2]));
        let mut mu_onset = None;
        while drv.state.rho / 2773.0 - 1.0 < 0.1 {
            drv.step([-rate, 0.0, 0.0], dt);
            let mu = drv.state.rho / 2773.0 - 1.0;
            let q = von_mises(&drv.state.s);
            let ep = Jh2State::from_history(&drv.history).plastic_strain;
            if ep == 0.0 {
                assert!(rel(q, 2.0 * 24.9e9 * (1.0 + mu).ln()) < 1e-9);
            } else {
                mu_onset.get_or_insert(mu);
                assert!(rel(q, yield_q(mu)) < 1e-6, "off the surface at mu {mu}");
            }
        }
        match mu_onset {
            None => assert!(!consistent && mu_yield > 0.0999, "Kuru yielded"),
            Some(onset) => {
                assert!(consistent);
                assert!(
                    (onset - mu_yield).abs() <= rate * dt * 1.1,
                    "{onset} vs {mu_yield}"
                );
                // With eq. 16's strain measure μ/(1+μ) the path meets the surface at μ_HEL; the
                // hypoelastic path accumulates 2G ln(1+μ) instead and, being nearly tangent to
                // the surface, meets it ~12 % earlier in μ (see docs/materials.md).
                let (mu_eq16, sx) = m.uniaxial_strain_yield().unwrap();
                assert!(rel(mu_eq16, d.mu) < 1e-6, "{mu_eq16} vs {}", d.mu);
                assert!(rel(sx, 4.5e9) < 1e-6);
                assert!(onset < d.mu && onset > 0.85 * d.mu, "{onset} vs {}", d.mu);
                eprintln!(
                    "hypoelastic uniaxial-strain yield: mu = {onset:.5}, sigma_x = {:.4} GPa",
                    (47.2e9 * onset + 2.0 / 3.0 * 2.0 * 24.9e9 * (1.0 + onset).ln()) * 1e-9
                );
            }
        }
    }
}

/// Start at P* = p_star (density set), no bulking, and shear at equivalent rate `eq_rate`.
fn sheared(m: &Jh2, p_star: f64, eq_rate: f64, steps: usize, dt: f64) -> (PointDriver<'_>, f64) {
    let mu = p_star * m.hel.pressure / m.k1;
    let mut drv = PointDriver::new(m, &no_hole([0.0; 2])).at_density(m.rho0 * (1.0 + mu));
    let dxy = eq_rate * 3f64.sqrt() / 2.0;
    let mut first_yield = None;
    for _ in 0..steps {
        drv.step([0.0, 0.0, dxy], dt);
        if first_yield.is_none() && Jh2State::from_history(&drv.history).plastic_strain > 0.0 {
            first_yield = Some(von_mises(&drv.state.s));
        }
    }
    (drv, first_yield.unwrap_or(f64::NAN))
}

/// Kuru softens from σi* to σf* over εpF ≈ 0.003 while the elastic strain is ≈ 0.03: under
/// strain control that snaps back (D jumps to 1 within a step or two). For the damage-law checks
/// a mildly softening variant (B = 1.4, softening slope below 3G) keeps D between 0 and 1.
const MILD: &str = "b = 1.4\nsfmax = 10.0\n";

/// Steps of shear at `eq_rate` to the intact elastic limit at P*, plus `extra`.
fn steps_past_yield(m: &Jh2, p_star: f64, eq_rate: f64, dt: f64, extra: usize) -> usize {
    let q = m.strength(p_star * m.hel.pressure, 0.0, m.rate_factor(eq_rate));
    (q / (3.0 * m.shear) / (eq_rate * dt)) as usize + extra
}

/// Constant-pressure plastic path: D = εp / (D1 (P* + T*)^D2) (eqs. 13–14), with εp from the
/// total equivalent strain minus the elastic part q / 3G.
#[test]
fn damage_accumulates_as_eqs_13_14() {
    let m = granite(&format!("{MILD}beta = 0.0"));
    let p_star = 0.5;
    let ef = 0.005 * (p_star + 48e6 / m.hel.pressure).powf(0.70);
    let (eq_rate, dt) = (100.0, 1e-6);
    let steps = steps_past_yield(&m, p_star, eq_rate, dt, 8);
    let (drv, _) = sheared(&m, p_star, eq_rate, steps, dt);
    let h = Jh2State::from_history(&drv.history);
    let eps_total = eq_rate * dt * steps as f64;
    let eps_p = eps_total - von_mises(&drv.state.s) / (3.0 * m.shear);
    assert!(rel(drv.state.p, p_star * m.hel.pressure) < 1e-12);
    assert!(h.damage > 0.2 && h.damage < 1.0, "D = {}", h.damage);
    assert!(rel(h.plastic_strain, eps_p) < 1e-9);
    assert!(
        rel(h.damage, eps_p / ef) < 1e-9,
        "{} vs {}",
        h.damage,
        eps_p / ef
    );
}

/// First yield in shear at P* = 0.5: σ_HEL A (P* + T*)^N (1 + C ln(ε̇/ε̇0)) (eq. 11), and no
/// weakening below the reference rate.
#[test]
fn strength_scales_with_rate_as_eq_11() {
    let m = granite("beta = 0.0");
    let p_star = 0.5;
    let base = m.hel.sigma * 1.44 * (p_star + 48e6 / m.hel.pressure).powf(0.78);
    for eq_rate in [0.01, 1.0, 1e2, 1e4] {
        let dt = 0.04 / eq_rate / 4000.0;
        let (_, q_yield) = sheared(&m, p_star, eq_rate, 4000, dt);
        let expect = base * (1.0 + 0.005 * eq_rate.max(1.0).ln());
        assert!(
            rel(q_yield, expect) < 1e-9,
            "rate {eq_rate}: {q_yield} vs {expect}"
        );
    }
}

/// Fully damaged (D = 1) strength σ_HEL B P*^M (eq. 12), capped at σ_HEL sfmax.
#[test]
fn fractured_strength_follows_eq_12_and_the_cap() {
    let m = granite("beta = 0.0\nfs = 0");
    for (p_star, expect_star) in [(0.1, 0.48 * 0.1f64.powf(0.78)), (1.0, 0.20)] {
        let (drv, _) = sheared(&m, p_star, 1.0, 4000, 2e-5);
        let h = Jh2State::from_history(&drv.history);
        assert_eq!(h.damage, 1.0);
        assert!(m.is_failed(&drv.history));
        // Broken by the damage law under compression and shear, not by tension.
        assert_eq!(BreakCause::of(h.crack), Some(BreakCause::Damage));
        let q = von_mises(&drv.state.s);
        assert!(rel(q, m.hel.sigma * expect_star) < 1e-9, "P* {p_star}: {q}");
    }
}

/// Bulking (β = 1) raises the pressure as damage grows (and with it the strength, so the same
/// path damages less than without bulking).
#[test]
fn bulking_raises_pressure_with_damage() {
    let m = granite(MILD);
    let steps = steps_past_yield(&m, 0.5, 100.0, 1e-6, 8);
    let (drv, _) = sheared(&m, 0.5, 100.0, steps, 1e-6);
    let h = Jh2State::from_history(&drv.history);
    let no_bulking = granite(&format!("{MILD}beta = 0.0"));
    let (ref_drv, _) = sheared(&no_bulking, 0.5, 100.0, steps, 1e-6);
    let h_ref = Jh2State::from_history(&ref_drv.history);
    assert!(
        h.damage > 0.0 && h.damage < h_ref.damage,
        "{} vs {}",
        h.damage,
        h_ref.damage
    );
    assert!(h.bulking_pressure > 0.0);
    assert!(rel(drv.state.p, 0.5 * m.hel.pressure + h.bulking_pressure) < 1e-12);
}

/// Poisson's ratio 1/4 (c_l = √3 c_s): c_R = 0.9194 c_s (Achenbach 1973, §5.11; the root
/// ξ² = 2 − 2/√3 of the Rayleigh equation). Kuru granite (ν = 0.276): Viktorov's fit
/// c_R / c_s ≈ (0.862 + 1.14 ν) / (1 + ν), good to 0.5 % for 0 ≤ ν ≤ 0.5.
#[test]
fn rayleigh_speed_matches_the_closed_form() {
    let exact = (2.0 - 2.0 / 3f64.sqrt()).sqrt();
    assert!((rayleigh_speed(3f64.sqrt(), 1.0) - exact).abs() < 1e-12);
    let (k, g, rho): (f64, f64, f64) = (47.2e9, 24.9e9, 2773.0);
    let c_r = rayleigh_speed(((k + 4.0 / 3.0 * g) / rho).sqrt(), (g / rho).sqrt());
    let nu = (3.0 * k - 2.0 * g) / (2.0 * (3.0 * k + g));
    let viktorov = (0.862 + 1.14 * nu) / (1.0 + nu) * (g / rho).sqrt();
    assert!(
        (c_r / viktorov - 1.0).abs() < 0.005,
        "{c_r} against {viktorov}"
    );
}

/// MAT_110's reading: under growing tension the pressure never goes below −T (1 − D) and it
/// reaches that floor (efmin 0.01 so that D grows gradually); with FS < 0 the particle erodes
/// once the trial pressure passes −T.
#[test]
fn pressure_floor_holds_minus_t_and_fs_negative_erodes() {
    let table = reading("pressure_floor", "beta = 0.0\nefmin = 0.01");
    let m = Jh2::from_table("granite", &table).unwrap();
    let mut drv = PointDriver::new(&m, &no_hole([0.0; 2]));
    let mut lowest = 0.0f64;
    for _ in 0..200 {
        drv.step([1.0, 1.0, 0.0], 1e-5); // equibiaxial expansion: μ → −4e-3, K1 μ ≈ −190 MPa
        let h = Jh2State::from_history(&drv.history);
        assert!(
            drv.state.p >= -48e6 * (1.0 - h.damage) * (1.0 + 1e-12),
            "p = {}",
            drv.state.p
        );
        lowest = lowest.min(drv.state.p);
    }
    assert!(lowest < -0.9 * 48e6, "never reached the floor: {lowest}");
    assert!(!Jh2State::from_history(&drv.history).is_crack());
    // The same path with FS < 0: eroded (the FS < 0 rule, not damage, since the path above
    // does not reach D = 1).
    let eroding = Jh2::from_table(
        "granite",
        &reading("pressure_floor", "beta = 0.0\nefmin = 0.01\nfs = -1.0"),
    )
    .unwrap();
    let mut drv = PointDriver::new(&eroding, &no_hole([0.0; 2]));
    for _ in 0..200 {
        drv.step([1.0, 1.0, 0.0], 1e-5);
    }
    let h = Jh2State::from_history(&drv.history);
    assert_eq!(BreakCause::of(h.crack), Some(BreakCause::Tension));
    assert_eq!(drv.state.p, 0.0);
}

/// Flaw keys only with the flaw reading; c_g above c_R and a missing Weibull density are errors
/// that name the field.
#[test]
fn flaw_parameters_are_checked() {
    let t = reading("hydro", "weibull_m = 9.0");
    let msg = Jh2::from_table("granite", &t).err().unwrap().to_string();
    assert!(
        msg.contains("materials.granite.weibull_m") && msg.contains("flaws"),
        "{msg}"
    );
    let t = default_table("granite", "crack_speed_ratio = 0.6");
    let msg = Jh2::from_table("granite", &t).err().unwrap().to_string();
    assert!(
        msg.contains("crack_speed_ratio") && msg.contains("0.514"),
        "{msg}"
    );
    let mut t = default_table("granite", "");
    t.remove("flaw_reference_volume");
    let msg = Jh2::from_table("granite", &t).err().unwrap().to_string();
    assert!(msg.contains("materials.granite.weibull_k"), "{msg}");
    let t = default_table("granite", "tensile_failure = \"brittle\"");
    let msg = Jh2::from_table("granite", &t).err().unwrap().to_string();
    assert!(
        msg.contains("tensile_failure") && msg.contains("pressure_floor"),
        "{msg}"
    );
}

/// The flaw reading at a material point in uniaxial strain (tension along x): elastic (no
/// damage, the full elastic stress) until σ1 = E ε reaches the particle's weakest flaw, then
/// broken after at least 2 R_s / c_g, carrying no tension afterwards.
#[test]
fn flaws_keep_rock_elastic_until_the_weakest_flaw_then_break_at_the_crack_speed() {
    let m = Jh2::from_table("granite", &default_table("granite", "")).unwrap();
    let model = m.flaws().unwrap().clone();
    let ctx = InitContext {
        id: 12345,
        volume: 4e-6,
        ..no_hole([0.0; 2])
    };
    let mut drv = PointDriver::new(&m, &ctx);
    let first = FlawState::from_history(&drv.history).next_threshold;
    let dt = 1e-8;
    let rate = 100.0; // 1/s along x: σ1 grows by ≈ 0.9 MPa per µs
    let mut activated_at = None;
    let mut broken_at = None;
    let mut t = 0.0;
    while broken_at.is_none() && t < 0.2 {
        drv.step([rate, 0.0, 0.0], dt);
        t += dt;
        let f = FlawState::from_history(&drv.history);
        let sigma1 = max_principal(drv.state.p, &drv.state.s);
        if f.active == 0 {
            assert_eq!(f.tensile_damage, 0.0);
            // Elastic uniaxial strain: σxx = (K + 4G/3) ε (small strain).
            let elastic = (47.2e9 + 4.0 / 3.0 * 24.9e9) * (drv.state.rho / 2773.0 - 1.0).abs();
            assert!(
                (sigma1 - elastic).abs() < 1e-2 * elastic.max(1e6),
                "{sigma1} vs {elastic}"
            );
        } else if activated_at.is_none() {
            activated_at = Some(t);
            // The strain at activation is the weakest flaw's, to one step's increment.
            assert!((sigma1 / model.young - first).abs() < 0.01 * first);
        }
        if Jh2State::from_history(&drv.history).is_crack() {
            broken_at = Some(t);
        }
    }
    let (on, off) = (
        activated_at.expect("no flaw activated"),
        broken_at.expect("never broke"),
    );
    let f = FlawState::from_history(&drv.history);
    let cause = BreakCause::of(Jh2State::from_history(&drv.history).crack);
    assert_eq!(cause, Some(BreakCause::Tension));
    assert!(
        off - on >= model.break_time(&f) - dt,
        "broke {:.3e} s after activation",
        off - on
    );
    assert!(drv.state.p >= 0.0);
}

/// FS > 0 erodes on the plastic strain: with a damage law too slow to reach D = 1 first
/// (efmin = 1), the sheared particle breaks when εp reaches FS, and its crack records the
/// erosion.
#[test]
fn positive_fs_erodes_on_plastic_strain_and_records_the_cause() {
    let m = granite(&format!("{MILD}beta = 0.0\nefmin = 1.0\nfs = 0.002"));
    let (drv, _) = sheared(&m, 0.5, 100.0, 4000, 1e-6);
    let h = Jh2State::from_history(&drv.history);
    assert!(h.plastic_strain >= 0.002, "εp = {}", h.plastic_strain);
    assert_eq!(BreakCause::of(h.crack), Some(BreakCause::Erosion));
    // D is set to 1 by the break, though the damage law alone stayed far below it.
    assert_eq!(h.damage, 1.0);
}
