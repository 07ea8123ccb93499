//! Plane P-wave in a uniaxial-strain bar: two halves moving towards each other at ±v0/2
//! launch compressive fronts from the centre; behind each the bar rests with
//! σ_xx = −ρ c_p v0/2, and the fronts travel at c_p = √((K + 4G/3)/ρ).
//! Front: where v_x crosses −v0/4 (right-going); amplitude: mean σ_xx over the middle half of
//! the compressed zone.

use super::setup::{lateral_symmetry, run_config, timed_run, LayoutBuilder};
use super::{record, relative, Measure, Options, Record};
use crate::materials::Elastic;
use crate::parallel::Comm;
use crate::solver::cases::p_wave_front;
use crate::solver::Simulation;
use crate::Result;

const RHO: f64 = 2773.0;
const K: f64 = 47.2e9;
const G: f64 = 24.9e9;
const LENGTH: f64 = 0.16;
const ROWS: usize = 6;
const V0: f64 = 2.0;

/// Spacings of the levels.
pub const SPACINGS: [f64; 3] = [2e-3, 1e-3, 0.5e-3];

pub fn speed() -> f64 {
    ((K + 4.0 * G / 3.0) / RHO).sqrt()
}

pub fn run(comm: &dyn Comm, level: usize, opts: &Options) -> Result<Vec<Record>> {
    let dx = SPACINGS[level];
    let nx = (LENGTH / dx).round() as usize;
    let mut b = LayoutBuilder::new(&["elastic_granite"], dx);
    b.fill([0.0, 0.0], [LENGTH, ROWS as f64 * dx], 0, 0, RHO, |_| true);
    let c = speed();
    let granite = Box::new(Elastic {
        name: "elastic_granite".into(),
        rho0: RHO,
        bulk: K,
        shear: G,
    });
    let run = run_config(0.3 * LENGTH / c, lateral_symmetry(ROWS as f64 * dx), opts);
    let mut sim = Simulation::from_parts(comm, run, vec![granite], &b.layout, &[None])?;
    let mid = 0.5 * LENGTH;
    sim.set_velocity(|_, x| [if x[0] < mid { 0.5 * V0 } else { -0.5 * V0 }, 0.0]);
    let watch = timed_run(&mut sim, |_, _| {})?;
    let (half, stress) = p_wave_front(&sim.gather_sorted(), nx, ROWS / 2, mid, -0.25 * V0);
    let measured_speed = half / sim.time;
    let sigma = -RHO * c * 0.5 * V0;
    // Tolerances: the front is smeared over ~3 h, which biases the crossing by a fraction of
    // dx per run (first order in dx); the plateau is flat to within the viscosity's ringing.
    let tol = [0.05, 0.03, 0.02][level];
    Ok(vec![
        record(
            Measure {
                problem: "P-wave speed",
                norm: "|c - c_p| / c_p",
                value: measured_speed,
                reference: c,
                error: relative(measured_speed, c),
                tolerance: tol,
            },
            level,
            dx,
            watch.cost,
            opts,
        ),
        record(
            Measure {
                problem: "P-wave amplitude",
                norm: "|σ_xx - (-ρ c_p v0/2)| / (ρ c_p v0/2), plateau mean",
                value: stress,
                reference: sigma,
                error: relative(stress, sigma),
                tolerance: tol,
            },
            level,
            dx,
            watch.cost,
            opts,
        ),
    ])
}
