//! 1-D detonation (set up in src/verify/detonation.rs): the front travels at D within 1.5 % at
//! 1 mm and 1 % below, closer as dx shrinks; the peak pressure approaches P_CJ monotonically as
//! dx shrinks (within 4 % at 0.25 mm); kinetic + internal energy is conserved within 1 % (at
//! cfl 0.3), at three spacings. Tolerances: the time-converged (cfl 0.1) errors are 1.13 %,
//! 0.69 %, 0.39 % (front) and 3.8 % (peak at 0.25 mm), src/verify/detonation.rs.

use blastsph::parallel::Serial;
use blastsph::verify::detonation::{detonate, emulsion, SPACINGS};
use blastsph::verify::Options;

#[test]
fn planar_detonation_front_speed_peak_pressure_and_energy() {
    let jwl = emulsion();
    let (d, p_cj) = (jwl.detonation_velocity, jwl.cj.p);
    let (mut errors, mut front_errors) = (Vec::new(), Vec::new());
    for dx in SPACINGS {
        let o = detonate(&Serial, dx, &Options::default()).unwrap();
        let speed_err = (o.front_speed - d) / d;
        let p_err = (o.peak_pressure - p_cj) / p_cj;
        println!(
            "dx = {:.2} mm: front {:.1} m/s ({:+.2} % of D), mean peak p {:.3} GPa ({:+.1} % of P_CJ = {:.3} GPa), \
             max |ΔE|/E {:.2e}, {} particles, {} steps, {:.2} s",
            dx * 1e3,
            o.front_speed,
            100.0 * speed_err,
            o.peak_pressure * 1e-9,
            100.0 * p_err,
            p_cj * 1e-9,
            o.energy_drift,
            o.cost.particles,
            o.cost.steps,
            o.cost.wall_s
        );
        let front_tol = if dx > 0.75e-3 { 0.015 } else { 0.01 };
        assert!(
            speed_err.abs() < front_tol,
            "dx {dx}: front speed {} vs D {d}",
            o.front_speed
        );
        assert!(
            o.energy_drift < 0.01,
            "dx {dx}: energy drift {}",
            o.energy_drift
        );
        errors.push(p_err.abs());
        front_errors.push(speed_err.abs());
    }
    assert!(
        errors[0] > errors[1] && errors[1] > errors[2],
        "peak-pressure errors {errors:?}"
    );
    assert!(errors[2] < 0.04, "peak-pressure errors {errors:?}");
    assert!(
        front_errors[0] > front_errors[1] && front_errors[1] > front_errors[2],
        "front-speed errors {front_errors:?}"
    );
}
