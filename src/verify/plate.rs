//! Oscillating cantilever plate (Gray, Monaghan & Swift 2001): a plate L = 0.2 m long and
//! H = 0.02 m thick, clamped at x < 0, E = 2e6 Pa, ν = 0.3975, ρ = 1000 kg/m³, started in its
//! first bending mode with tip speed `TIP_SPEED` c0. Thin-plate (plane-strain) theory:
//! ω² = E H² k⁴ / (12 ρ (1 − ν²)), k L = 1.875104. Measured period: twice the time at which
//! the tip's mean deflection first returns through zero.
//!
//! The theory is linear, so the plate starts at a small tip speed, 0.001 c0
//! (tip amplitude 1.4 % of L). At 0.01 c0 (amplitude 14 % of L, surface strain 2.4 %) and
//! without artificial stress the plate softens with amplitude, the more the finer it is
//! (tensile instability in the stretched surface layer: T = 1.33 T_theory at 8 particles
//! across, > 1.6 at 16); artificial stress ε = 0.3 removes that (1.16 at 16) at the price of
//! a softer response to tension. See docs/verification.md, "cantilever plate".

use super::setup::{boundary, elastic, run_config, timed_run, LayoutBuilder};
use super::tolerances::tolerance;
use super::{record, relative, Measure, Options, Record};
use crate::config::{BoundaryKind, Side};
use crate::parallel::Comm;
use crate::solver::Simulation;
use crate::Result;

const E: f64 = 2e6;
const NU: f64 = 0.3975;
const RHO: f64 = 1000.0;
const L: f64 = 0.2;
const H: f64 = 0.02;
const KL: f64 = 1.875104068711961;
/// Particles across the thickness at each level.
pub const ACROSS: [usize; 3] = [4, 8, 16];
/// Initial tip speed over c0 = sqrt(K/ρ) (Gray et al.'s V_f).
pub const TIP_SPEED: f64 = 0.001;
/// Run length in theoretical periods: a period up to 1.7 T_theory is still detected.
const PERIODS: f64 = 0.85;

pub fn theory_period() -> f64 {
    let k = KL / L;
    let omega = (E * H * H * k.powi(4) / (12.0 * RHO * (1.0 - NU * NU))).sqrt();
    2.0 * std::f64::consts::PI / omega
}

/// First bending mode of a clamped-free beam, normalised to 1 at the tip.
fn mode(x: f64) -> f64 {
    let k = KL / L;
    let a = (KL.cos() + KL.cosh()) / (KL.sin() + KL.sinh());
    let f = |x: f64| ((k * x).cos() - (k * x).cosh()) - a * ((k * x).sin() - (k * x).sinh());
    f(x) / f(L)
}

/// The tip's mean deflection over time, to `periods` theoretical periods, and the cost.
pub fn tip_history(
    comm: &dyn Comm,
    across: usize,
    periods: f64,
    opts: &Options,
) -> Result<(Vec<(f64, f64)>, super::Cost)> {
    let dx = H / across as f64;
    let h = opts.h_over_dx * dx;
    let clamp = (2.0 * h / dx).ceil() + 1.0;
    let mut b = LayoutBuilder::new(&["plate"], dx);
    b.fill([-clamp * dx, 0.0], [L, H], 0, 0, RHO, |_| true);
    // The tip particles of every rank (the solver moves particles between ranks).
    let tip: Vec<u64> = b
        .layout
        .id
        .iter()
        .zip(&b.layout.x)
        .filter(|(_, x)| x[0] > L - dx)
        .map(|(&id, _)| id)
        .collect();
    let layout = b.share(comm);
    let t_theory = theory_period();
    // Fixed where x < 0: a fixed layer is 2h deep from its side.
    let bc = vec![boundary(Side::Left, BoundaryKind::Fixed, -2.0 * h)];
    let run = run_config(periods * t_theory, bc, opts);
    let mut sim = Simulation::from_parts(
        comm,
        run,
        vec![elastic("plate", E, NU, RHO)],
        &layout,
        &[None],
    )?;
    let c0 = (E / (3.0 * (1.0 - 2.0 * NU)) / RHO).sqrt();
    let tip_speed = TIP_SPEED * c0;
    sim.set_velocity(|_, x| {
        [
            0.0,
            if x[0] > 0.0 {
                tip_speed * mode(x[0])
            } else {
                0.0
            },
        ]
    });
    let y0 = 0.5 * H;
    let mut history = Vec::new();
    let watch = timed_run(&mut sim, |s, _| {
        let st = s.state();
        let (mut sum, mut count) = (0.0, 0u64);
        for i in 0..st.owned {
            if tip.binary_search(&st.id[i]).is_ok() {
                sum += st.x[i][1] - y0;
                count += 1;
            }
        }
        let sum = s.comm.sum_f64(&[sum]);
        let count = s.comm.sum_u64(&[count])[0];
        history.push((s.time, sum / count as f64));
    })?;
    Ok((history, watch.cost))
}

/// First time the deflection returns through zero after its first maximum.
fn return_time(history: &[(f64, f64)]) -> f64 {
    let mut peaked = false;
    for w in history.windows(2) {
        let ((t0, a), (t1, b)) = (w[0], w[1]);
        peaked |= b < a && a > 0.0;
        if peaked && a > 0.0 && b <= 0.0 {
            return t0 + (t1 - t0) * a / (a - b);
        }
    }
    f64::NAN
}

/// The measured period with `across` particles across the thickness (NaN when the tip never
/// returned through zero).
pub fn period(comm: &dyn Comm, across: usize, opts: &Options) -> Result<(f64, super::Cost)> {
    let (history, cost) = tip_history(comm, across, PERIODS, opts)?;
    Ok((2.0 * return_time(&history), cost))
}

fn error_of(period: f64, t_theory: f64) -> f64 {
    if period.is_finite() {
        relative(period, t_theory)
    } else {
        f64::INFINITY
    }
}

/// The period against theory; at the finest level also the Richardson extrapolation of the
/// two finest levels, which checks that the solver converges to the theory and not merely
/// stays within the first-order bound.
pub fn run(comm: &dyn Comm, level: usize, opts: &Options) -> Result<Vec<Record>> {
    let dx = H / ACROSS[level] as f64;
    let t_theory = theory_period();
    let (t, cost) = period(comm, ACROSS[level], opts)?;
    // The SPH plate is too soft by a first-order error: the kernel is truncated within 2h of
    // each free surface, where the bending stress is largest (bound: verify::tolerances).
    let mut out = vec![record(
        Measure {
            problem: "cantilever plate period",
            norm: "|T - T_thin-plate| / T_thin-plate",
            value: t,
            reference: t_theory,
            error: error_of(t, t_theory),
            tolerance: tolerance("cantilever plate period", level, opts),
        },
        level,
        dx,
        cost,
        opts,
    )];
    if level == ACROSS.len() - 1 {
        let (t_coarse, coarse) = period(comm, ACROSS[level - 1], opts)?;
        // First order (spacing halved): T_∞ ≈ 2 T − T_coarse; the observed order is below 1,
        // so this still over-estimates T_∞ a little.
        let extrapolated = 2.0 * t - t_coarse;
        // Both runs' cost, the coarse run's particle-steps counted in fine-run steps.
        let both = super::Cost {
            steps: cost.steps + coarse.steps * coarse.particles / cost.particles.max(1),
            wall_s: cost.wall_s + coarse.wall_s,
            ..cost
        };
        out.push(record(
            Measure {
                problem: "cantilever plate period, extrapolated",
                norm: "|(2 T_l - T_(l-1)) - T_thin-plate| / T_thin-plate",
                value: extrapolated,
                reference: t_theory,
                error: error_of(extrapolated, t_theory),
                tolerance: tolerance("cantilever plate period, extrapolated", level, opts),
            },
            level,
            dx,
            both,
            opts,
        ));
    }
    Ok(out)
}
