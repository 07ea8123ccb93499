//! Crack-tip speed in dynamic tension: an edge-notched granite plate W × H (plane strain) pulled
//! apart by grips at its top and bottom that move at ±V from the start. The tension reaches
//! the notch tip by waves, a crack leaves the notch and runs across the plate. Linear elastic
//! fracture mechanics bounds a running crack's speed by the Rayleigh speed c_R (Freund,
//! Dynamic Fracture Mechanics, 1990, §5.3; measured terminal speeds in brittle solids are
//! ≈ 0.4–0.6 c_R). The check: the crack tip's speed, measured over windows in which a tip at
//! c_R would cross `WINDOW` spacings, never exceeds c_R.
//!
//! The rock is the default granite with its configured tensile failure. The same plate with
//! the hydro reading (a particle breaks the moment p < −T) runs faster than c_R: the test
//! `tests/fracture_speed.rs` shows the check failing on it.

use super::setup::{boundary, material_table, run_config, timed_run, LayoutBuilder};
use super::tolerances::tolerance;
use super::{record, Measure, Options, Record};
use crate::config::{BoundaryKind, MaterialTable, Side};
use crate::geometry::Point;
use crate::materials::{from_table, rayleigh_speed, with_tensile_failure, Jh2State};
use crate::parallel::Comm;
use crate::solver::Simulation;
use crate::Result;
use std::collections::HashMap;

const W: f64 = 0.08;
const H: f64 = 0.04;
/// Notch length from the left edge, along y = H/2.
const NOTCH: f64 = 0.01;
/// Grip speed: each grip's first wave carries ρ c_l V ≈ 15 MPa, so the notch-tip tension
/// builds over several wave transits instead of arriving as one shock.
const GRIP_SPEED: f64 = 1.0;
const END_TIME: f64 = 80e-6;
/// Spacing at each level.
pub const SPACING: [f64; 3] = [1e-3, 0.5e-3, 0.25e-3];
/// Speed window: the time a tip at c_R takes to cross this many spacings.
const WINDOW: f64 = 10.0;

fn granite(tensile_failure: Option<&str>) -> MaterialTable {
    let t = material_table("granite");
    match tensile_failure {
        Some(kind) => with_tensile_failure(&t, kind),
        None => t,
    }
}

/// A notched-plate run: the tip of the crack connected to the notch over time.
pub struct TipRun {
    /// (time, tip x) samples.
    pub history: Vec<(f64, f64)>,
    pub cost: super::Cost,
    /// The rock's Rayleigh speed.
    pub rayleigh: f64,
}

/// The measured crack-speed check of one run.
pub struct SpeedCheck {
    /// Max tip speed over c_R; infinite when the crack ran less than W/4.
    pub ratio: f64,
    pub speed: f64,
    pub rayleigh: f64,
    pub cost: super::Cost,
}

pub fn tip_history(
    comm: &dyn Comm,
    dx: f64,
    table: &MaterialTable,
    opts: &Options,
) -> Result<TipRun> {
    let rock = from_table("granite", table)?;
    let rho = rock.rho0();
    let c_l = rock.sound_speed(rho, 0.0);
    let c_s = rock.shear_wave_speed(rho, 0.0);
    let c_r = rayleigh_speed(c_l, c_s);
    let mut b = LayoutBuilder::new(&["granite"], dx);
    let half_gap = dx; // the notch: two rows removed
    b.fill([0.0, 0.0], [W, H], 0, 0, rho, |x| {
        !(x[0] < NOTCH && (x[1] - 0.5 * H).abs() < half_gap)
    });
    let h = opts.h_over_dx * dx;
    let grips = vec![
        boundary(Side::Bottom, BoundaryKind::Fixed, 0.0),
        boundary(Side::Top, BoundaryKind::Fixed, H),
    ];
    let run = run_config(END_TIME, grips, opts);
    let mut sim = Simulation::from_parts(comm, run, vec![rock], &b.layout, &[None])?;
    sim.set_grip_velocity(|_, x| {
        [
            0.0,
            if x[1] > 0.5 * H {
                GRIP_SPEED
            } else {
                -GRIP_SPEED
            },
        ]
    });
    // Sampled each time a tip at c_R would have crossed one spacing.
    let sample = dx / c_r;
    let mut next = 0.0;
    let mut history = Vec::new();
    let watch = timed_run(&mut sim, |s, _| {
        if s.time + 1e-15 < next {
            return;
        }
        next += sample;
        let all = s.gather_sorted();
        let broken: Vec<Point> = (0..all.owned)
            .filter(|&i| Jh2State::from_history(&all.history[i]).is_crack())
            .map(|i| all.x[i])
            .filter(|x| x[1] > 2.0 * h && x[1] < H - 2.0 * h)
            .collect();
        history.push((s.time, connected_tip(&broken, dx)));
    })?;
    Ok(TipRun {
        history,
        cost: watch.cost,
        rayleigh: c_r,
    })
}

/// The tip of the crack that leaves the notch: the largest x among broken particles linked
/// (within 1.5 dx) to one at the notch tip; the notch tip itself when none is broken there.
/// Broken particles not linked to the notch (nucleated ahead of the crack) do not count.
pub fn connected_tip(broken: &[Point], dx: f64) -> f64 {
    let link = 1.5 * dx;
    let cell = |x: &Point| ((x[0] / link).floor() as i64, (x[1] / link).floor() as i64);
    let mut grid: HashMap<(i64, i64), Vec<usize>> = HashMap::new();
    for (k, x) in broken.iter().enumerate() {
        grid.entry(cell(x)).or_default().push(k);
    }
    let mut seen = vec![false; broken.len()];
    let mut stack: Vec<usize> = (0..broken.len())
        .filter(|&k| broken[k][0] < NOTCH + 2.0 * dx && (broken[k][1] - 0.5 * H).abs() < 3.0 * dx)
        .collect();
    for &k in &stack {
        seen[k] = true;
    }
    let mut tip = NOTCH;
    while let Some(k) = stack.pop() {
        let x = broken[k];
        tip = tip.max(x[0]);
        let (cx, cy) = cell(&x);
        for gx in cx - 1..=cx + 1 {
            for gy in cy - 1..=cy + 1 {
                for &j in grid.get(&(gx, gy)).map_or(&[][..], |v| &v[..]) {
                    let d = [broken[j][0] - x[0], broken[j][1] - x[1]];
                    if !seen[j] && d[0] * d[0] + d[1] * d[1] <= link * link {
                        seen[j] = true;
                        stack.push(j);
                    }
                }
            }
        }
    }
    tip
}

/// Largest tip speed over windows of length `window` (s): max (x(t + window) − x(t)) / window.
pub fn max_speed(history: &[(f64, f64)], window: f64) -> f64 {
    let mut best = 0.0f64;
    let mut j = 0;
    for (k, &(t0, x0)) in history.iter().enumerate() {
        j = j.max(k);
        while j < history.len() && history[j].0 < t0 + window {
            j += 1;
        }
        if j == history.len() {
            break;
        }
        let (t1, x1) = history[j];
        best = best.max((x1 - x0) / (t1 - t0));
    }
    best
}

/// The crack-speed check at one spacing with one granite table. The ratio is infinite when the
/// crack ran less than W/4 (a crack that never ran would pass a speed bound trivially).
pub fn speed_ratio(
    comm: &dyn Comm,
    dx: f64,
    table: &MaterialTable,
    opts: &Options,
) -> Result<SpeedCheck> {
    let run = tip_history(comm, dx, table, opts)?;
    let speed = max_speed(&run.history, WINDOW * dx / run.rayleigh);
    let run_length = run.history.last().map_or(NOTCH, |h| h.1) - NOTCH;
    let ratio = if run_length >= 0.25 * W {
        speed / run.rayleigh
    } else {
        f64::INFINITY
    };
    Ok(SpeedCheck {
        ratio,
        speed,
        rayleigh: run.rayleigh,
        cost: run.cost,
    })
}

/// The granite table with another tensile failure reading (for the comparison in the tests).
pub fn granite_with(tensile_failure: &str) -> MaterialTable {
    granite(Some(tensile_failure))
}

pub fn run(comm: &dyn Comm, level: usize, opts: &Options) -> Result<Vec<Record>> {
    let dx = SPACING[level];
    let check = speed_ratio(comm, dx, &granite(None), opts)?;
    Ok(vec![record(
        Measure {
            problem: "crack tip speed, notched plate",
            norm: "max tip speed / c_R (crack >= W/4)",
            value: check.speed,
            reference: check.rayleigh,
            error: check.ratio,
            // LEFM: a running crack cannot outrun c_R (verify::tolerances).
            tolerance: tolerance("crack tip speed, notched plate", level, opts),
        },
        level,
        dx,
        check.cost,
        opts,
    )])
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn window_speed_of_a_steady_tip() {
        let h: Vec<(f64, f64)> = (0..100)
            .map(|k| (k as f64 * 1e-7, 0.01 + k as f64 * 1e-4))
            .collect();
        let v = max_speed(&h, 1e-6);
        assert!((v - 1000.0).abs() < 1e-6, "{v}");
    }
}
