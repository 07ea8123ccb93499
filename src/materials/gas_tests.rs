//! Ideal gas and linear polynomial EOS.

use super::point_driver::{no_hole, PointDriver};
use super::registry_tests::default_table;
use super::*;

fn rel(a: f64, b: f64) -> f64 {
    ((a - b) / b).abs()
}

/// e0 from the configured pressure; compression through the driver's energy equation
/// (de = −p dv with the reported, gauge, pressure) stays on the adiabat of the absolute
/// pressure p_abs ρ^−γ = const (to the step error), at rest the gauge pressure is 0, and
/// `gauge = false` reports the absolute pressure on the same adiabat.
#[test]
fn ideal_gas_follows_its_adiabat() {
    for (gauge, ambient) in [("", 0.1e6), ("gauge = false", 0.0)] {
        let m = IdealGas::from_table("air", &default_table("air", gauge)).unwrap();
        let mut drv = PointDriver::new(&m, &no_hole([0.0; 2]));
        drv.step([0.0; 3], 1e-9);
        assert!((drv.state.p + ambient - 0.1e6).abs() < 1e-12 * 0.1e6);
        let absolute = |p: f64| p + ambient;
        let k0 = absolute(drv.state.p) / drv.state.rho.powf(1.4);
        for _ in 0..10000 {
            drv.step([-50.0, -50.0, 0.0], 1e-6);
        }
        assert!(drv.state.rho > 2.5 * 1.225);
        let p_abs = absolute(drv.state.p);
        assert!(rel(p_abs / drv.state.rho.powf(1.4), k0) < 1e-3, "{gauge}");
        assert!(rel(drv.state.c, (1.4 * p_abs / drv.state.rho).sqrt()) < 1e-12);
        assert_eq!(drv.state.s, [0.0; 4]);
    }
}

/// With C4 = C5 = γ − 1 the linear polynomial is the ideal gas (pressure and sound speed);
/// the cubic part and the tension cut-off follow the formula.
#[test]
fn linear_polynomial_matches_ideal_gas_and_formula() {
    let t: MaterialTable = toml::from_str(
        "model = \"linear_polynomial\"\ndensity = \"1.225 kg/m^3\"\nc4 = 0.4\nc5 = 0.4\ne0 = \"0.25 MPa\"",
    )
    .unwrap();
    let poly = LinearPolynomial::from_table("air", &t).unwrap();
    let gas = IdealGas::from_table("air", &default_table("air", "gauge = false")).unwrap();
    assert!(rel(poly.initial_energy(), gas.initial_energy()) < 1e-12);
    for (rho, e) in [(1.225, 2e5), (3.0, 5e5), (0.5, 1e5)] {
        assert!(rel(poly.pressure(rho, e), gas.pressure(rho, e)) < 1e-12);
        assert!(rel(poly.sound_speed(rho, e), gas.sound_speed(rho, e)) < 1e-12);
    }
    let t: MaterialTable = toml::from_str(
        "density = \"1000 kg/m^3\"\nc0 = \"1 MPa\"\nc1 = \"2 GPa\"\nc2 = \"3 GPa\"\nc3 = \"4 GPa\"\nmin_pressure = \"-5 MPa\"",
    )
    .unwrap();
    let water = LinearPolynomial::from_table("water", &t).unwrap();
    let mu: f64 = 0.1;
    let expect = 1e6 + 2e9 * mu + 3e9 * mu * mu + 4e9 * mu.powi(3);
    assert!(rel(water.pressure(1100.0, 0.0), expect) < 1e-12);
    assert!(
        rel(
            water.pressure(999.0, 0.0),
            1e6 + 2e9 * -0.001 + 4e9 * (-0.001f64).powi(3)
        ) < 1e-12
    );
    assert_eq!(water.pressure(900.0, 0.0), -5e6);
}
