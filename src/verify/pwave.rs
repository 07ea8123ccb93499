//! Plane P-wave in a uniaxial-strain bar: two halves moving towards each other at ±v0/2
//! launch compressive fronts from the centre; behind each the bar rests with
//! σ_xx = −ρ c_p v0/2, and the fronts travel at c_p = √((K + 4G/3)/ρ).
//! Front: where v_x crosses −v0/4 (right-going); amplitude: mean σ_xx over the middle half of
//! the compressed zone.

use super::setup::{lateral_symmetry, run_config, timed_run, LayoutBuilder};
use super::tolerances::tolerance;
use super::{record, relative, Measure, Options, Record};
use crate::materials::Elastic;
use crate::parallel::Comm;
use crate::solver::state::State;
use crate::solver::Simulation;
use crate::Result;

/// The bar's elastic granite (density, bulk and shear moduli) and the closing speed; the
/// graded bars (`verify::graded`) use the same.
pub(super) const RHO: f64 = 2773.0;
pub(super) const K: f64 = 47.2e9;
pub(super) const G: f64 = 24.9e9;
const LENGTH: f64 = 0.16;
const ROWS: usize = 6;
pub(super) const V0: f64 = 2.0;

/// Spacings of the levels.
pub const SPACINGS: [f64; 3] = [2e-3, 1e-3, 0.5e-3];

pub fn speed() -> f64 {
    ((K + 4.0 * G / 3.0) / RHO).sqrt()
}

/// Result of the plane P-wave case against its analytic values.
#[derive(Clone, Copy, Debug)]
pub struct PWave {
    pub front_speed: f64,
    pub analytic_speed: f64,
    /// Mean σ_xx behind the front, and ρ c_p v0/2.
    pub stress: f64,
    pub analytic_stress: f64,
    pub cost: super::Cost,
}

/// The P-wave case at spacing `dx` with the artificial viscosity α = `av_alpha` (β = 2α;
/// the suite's α = 1), measured after the fronts have run 30 % of the bar length.
pub fn p_wave(comm: &dyn Comm, dx: f64, opts: &Options, av_alpha: f64) -> Result<PWave> {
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
    let mut run = run_config(0.3 * LENGTH / c, lateral_symmetry(ROWS as f64 * dx), opts);
    run.sph.av_alpha = av_alpha;
    run.sph.av_beta = 2.0 * av_alpha;
    let mut sim = Simulation::from_parts(comm, run, vec![granite], &b.share(comm), &[None])?;
    let mid = 0.5 * LENGTH;
    sim.set_velocity(|_, x| [if x[0] < mid { 0.5 * V0 } else { -0.5 * V0 }, 0.0]);
    let watch = timed_run(&mut sim, |_, _| {})?;
    // Right-going front on the middle row.
    let (half, stress) = p_wave_front(&sim.gather_sorted(), nx, ROWS / 2, mid, -0.25 * V0);
    Ok(PWave {
        front_speed: half / sim.time,
        analytic_speed: c,
        stress,
        analytic_stress: -RHO * c * 0.5 * V0,
        cost: watch.cost,
    })
}

/// The plane P-wave launched at x = `mid` in the lattice bar `st` (gathered, `nx` particles
/// per row in x order): on row `row`, the distance the right-going front has run (where v_x
/// falls through `threshold`) and the mean σ_xx over the middle half of the compressed zone.
pub fn p_wave_front(st: &State, nx: usize, row: usize, mid: f64, threshold: f64) -> (f64, f64) {
    let line: Vec<usize> = (0..nx).map(|i| row * nx + i).collect();
    let mut front = mid;
    for w in line.windows(2).skip(nx / 2) {
        let (a, b) = (st.v[w[0]][0], st.v[w[1]][0]);
        if a > threshold && b <= threshold {
            let t = (threshold - a) / (b - a);
            front = st.x[w[0]][0] + t * (st.x[w[1]][0] - st.x[w[0]][0]);
        }
    }
    let half = front - mid;
    let plateau: Vec<f64> = line
        .iter()
        .filter(|&&i| {
            let d = (st.x[i][0] - mid).abs();
            d > 0.25 * half && d < 0.75 * half
        })
        .map(|&i| st.s[i][0] - st.p[i])
        .collect();
    (
        half,
        plateau.iter().sum::<f64>() / plateau.len().max(1) as f64,
    )
}

pub fn run(comm: &dyn Comm, level: usize, opts: &Options) -> Result<Vec<Record>> {
    let dx = SPACINGS[level];
    let w = p_wave(comm, dx, opts, 1.0)?;
    let (c, sigma, stress) = (w.analytic_speed, w.analytic_stress, w.stress);
    let measured_speed = w.front_speed;
    Ok(vec![
        record(
            Measure {
                problem: "P-wave speed",
                norm: "|c - c_p| / c_p",
                value: measured_speed,
                reference: c,
                error: relative(measured_speed, c),
                tolerance: tolerance("P-wave speed", level, opts),
            },
            level,
            dx,
            w.cost,
            opts,
        ),
        record(
            Measure {
                problem: "P-wave amplitude",
                norm: "|σ_xx - (-ρ c_p v0/2)| / (ρ c_p v0/2), plateau mean",
                value: stress,
                reference: sigma,
                error: relative(stress, sigma),
                tolerance: tolerance("P-wave amplitude", level, opts),
            },
            level,
            dx,
            w.cost,
            opts,
        ),
    ])
}
