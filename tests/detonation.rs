//! 1-D detonation: a long emulsion strip (symmetry planes top and bottom, free ends) lit along
//! its left edge. The programmed burn drives the front at the configured D; the pressure peak
//! behind it should travel at D and approach the CJ pressure the JWL implies as dx shrinks;
//! kinetic + internal energy (the detonation energy is internal from the start) is conserved
//! within 2 % (at cfl 0.3). Front: least-squares slope of the pressure-peak position over
//! 30–85 % of the run; peak: the mean of the per-step maximum pressure over the same window.

use blastsph::config::{
    Boundary, BoundaryKind, ChargeKind, Hole, KernelKind, MaterialTable, RunConfig, Side,
};
use blastsph::generation::Layout;
use blastsph::materials::{from_table, Jwl};
use blastsph::parallel::Serial;
use blastsph::solver::Simulation;
use std::time::Instant;

const MATERIALS: &str = include_str!("../configs/materials.toml");
const LENGTH: f64 = 0.1;
const ROWS: usize = 4;

fn emulsion_table() -> MaterialTable {
    let all: toml::Table = toml::from_str(MATERIALS).unwrap();
    all["emulsion"].as_table().unwrap().clone()
}

fn strip(dx: f64, rho0: f64) -> Layout {
    let nx = (LENGTH / dx).round() as usize;
    let mut l = Layout {
        materials: vec!["emulsion".into()],
        ..Default::default()
    };
    for j in 0..ROWS {
        for i in 0..nx {
            l.id.push((j * nx + i) as u64);
            l.x.push([(i as f64 + 0.5) * dx, (j as f64 + 0.5) * dx]);
            l.region.push(0);
            l.material.push(0);
            l.volume.push(dx * dx);
            l.mass.push(rho0 * dx * dx);
            l.spacing.push(dx);
        }
    }
    l
}

fn run_config(end_time: f64, width: f64) -> RunConfig {
    let sym = |side, position| Boundary {
        side,
        kind: BoundaryKind::Symmetry,
        position,
    };
    RunConfig {
        end_time,
        output_interval: end_time,
        cfl: 0.3,
        kernel: KernelKind::CubicSpline,
        h_over_dx: 1.2,
        av_alpha: 1.0,
        av_beta: 2.0,
        artificial_stress: 0.0,
        xsph: 0.0,
        kernel_correction: false,
        boundaries: vec![sym(Side::Bottom, 0.0), sym(Side::Top, width)],
        gauges: Vec::new(),
        rebalance_threshold: 0.1,
        min_dt_fraction: 0.1,
    }
}

struct Outcome {
    front_speed: f64,
    peak_pressure: f64,
    energy_drift: f64,
    particles: usize,
    steps: u64,
    seconds: f64,
}

fn detonate(dx: f64) -> Outcome {
    let table = emulsion_table();
    let jwl = Jwl::from_table("emulsion", &table).unwrap();
    let d = jwl.detonation_velocity;
    let width = ROWS as f64 * dx;
    // A line of detonation points on the left edge: t_l = x / D, a planar front.
    let hole = Hole {
        centre: [0.0, 0.5 * width],
        radius: width,
        charge: ChargeKind::Plain,
        direction: 0.0,
        delay: 0.0,
        detonation_points: (0..ROWS).map(|j| [0.0, (j as f64 + 0.5) * dx]).collect(),
    };
    let t_end = 0.9 * LENGTH / d;
    let layout = strip(dx, jwl.rho0);
    let comm = Serial;
    let mut sim = Simulation::from_parts(
        &comm,
        run_config(t_end, width),
        vec![from_table("emulsion", &table).unwrap()],
        &layout,
        &[Some(hole)],
    )
    .unwrap();
    let start = Instant::now();
    let mut track: Vec<(f64, f64, f64)> = Vec::new();
    let mut energy: Vec<f64> = Vec::new();
    let window = (0.3 * LENGTH / d, 0.85 * LENGTH / d);
    sim.run_to_end(|s, totals| {
        energy.push(totals.kinetic + totals.internal);
        if s.time < window.0 || s.time > window.1 {
            return;
        }
        let st = &s.state;
        let (mut best, mut at) = (f64::NEG_INFINITY, 0.0);
        for i in 0..st.owned {
            if st.p[i] > best {
                best = st.p[i];
                at = st.x[i][0];
            }
        }
        track.push((s.time, at, best));
    })
    .unwrap();
    let seconds = start.elapsed().as_secs_f64();
    // Least-squares slope of the peak position over time.
    let n = track.len() as f64;
    let (mt, mx) = track
        .iter()
        .fold((0.0, 0.0), |(a, b), &(t, x, _)| (a + t / n, b + x / n));
    let (num, den) = track.iter().fold((0.0, 0.0), |(a, b), &(t, x, _)| {
        (a + (t - mt) * (x - mx), b + (t - mt) * (t - mt))
    });
    let peak = track.iter().map(|r| r.2).sum::<f64>() / n;
    let e0 = energy[0];
    let drift = energy
        .iter()
        .map(|e| ((e - e0) / e0).abs())
        .fold(0.0, f64::max);
    Outcome {
        front_speed: num / den,
        peak_pressure: peak,
        energy_drift: drift,
        particles: layout.len(),
        steps: sim.step,
        seconds,
    }
}

#[test]
fn planar_detonation_front_speed_peak_pressure_and_energy() {
    let table = emulsion_table();
    let jwl = Jwl::from_table("emulsion", &table).unwrap();
    let (d, p_cj) = (jwl.detonation_velocity, jwl.cj.p);
    let mut errors = Vec::new();
    for dx in [1e-3, 0.5e-3, 0.25e-3] {
        let o = detonate(dx);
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
            o.particles,
            o.steps,
            o.seconds
        );
        assert!(
            speed_err.abs() < 0.01,
            "dx {dx}: front speed {} vs D {d}",
            o.front_speed
        );
        // Stated bound at cfl = 0.3 (first order in dt: the burn raises p within ~3 steps).
        assert!(
            o.energy_drift < 0.02,
            "dx {dx}: energy drift {}",
            o.energy_drift
        );
        errors.push(p_err.abs());
    }
    // The peak approaches P_CJ with refinement.
    // The peak approaches P_CJ with refinement (monotonically), within 3 % at the finest.
    assert!(
        errors[0] > errors[1] && errors[1] > errors[2],
        "peak-pressure errors {errors:?}"
    );
    assert!(errors[2] < 0.03, "peak-pressure errors {errors:?}");
}
