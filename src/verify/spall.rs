//! 1-D plate-impact spall: a granite flyer of thickness L_f strikes a granite target of
//! thickness L_t = 2 L_f at V, in a strip with symmetry planes on both sides (uniaxial strain,
//! so the problem is 1-D in x). Elastic wave answer (equal impedances; Kanel, Razorenov &
//! Fortov, Shock-Wave Phenomena and the Properties of Condensed Matter, 2004, §2.1; Antoun et
//! al., Spall Fracture, 2003, ch. 2): the impact sends a compressive pulse σ0 = ρ c_l V / 2 of
//! length 2 L_f into the target; its reflection from the rear face meets the release from
//! the flyer's rear face at depth L_f from the target's rear face, where the tension first
//! reaches σ0. The rear (free) surface moves at 2 × V/2 = V while the pulse reflects; after a
//! spall it pulls back by Δu_fs to the velocity at which the spall signal (the compression
//! wave from the new surface) arrives, and the spall strength is σ_sp = ½ ρ c_l Δu_fs
//! (the acoustic formula, Kanel et al. 2004 eq. 2.1; Antoun et al. 2003 eq. 2.30).
//!
//! Checks: (a) the peak-damage depth against L_f; (b) the free surface's plateau against V;
//! (c) the largest tension reached at the spall plane and (d) the pull-back spall strength,
//! each against the strength the flaw model implies at the strain rate measured at the spall
//! plane ([`model_strength`], an integration of the model's activation and growth laws for one
//! particle, independent of the SPH solver).

use super::setup::{lateral_symmetry, material_table, run_config, timed_run, LayoutBuilder};
use super::tolerances::tolerance;
use super::{record, relative, Measure, Options, Record};
use crate::config::MaterialTable;
use crate::materials::{FlawState, Jh2, Jh2State};
use crate::parallel::Comm;
use crate::solver::Simulation;
use crate::Result;

/// Flyer thickness; the target is twice as thick.
pub const FLYER: f64 = 0.01;
pub const TARGET: f64 = 2.0 * FLYER;
/// Particle rows across the strip (symmetry planes on both sides: any count is 1-D).
const ROWS: usize = 8;
/// Impact speed: σ0 = ρ c_l V / 2 = 1.2 GPa, 0.30 of the uniaxial-strain yield of the Kuru
/// granite (σ_x = 4.0 GPa, `Jh2::uniaxial_strain_yield`), so the pulse is elastic; with
/// k2 = k3 = 0 the EOS is linear and the pulse does not steepen. It is well above the flaw
/// model's strength at the rates reached (≈ 0.4–0.8 GPa), so the target spalls at every level.
pub const SPEED: f64 = 100.0;
/// Spacing at each level.
pub const SPACING: [f64; 4] = [0.5e-3, 0.25e-3, 0.125e-3, 0.0625e-3];

/// What one impact run measured.
#[derive(Clone, Debug)]
pub struct SpallRun {
    pub dx: f64,
    /// Impact speed.
    pub speed: f64,
    /// Depth of the peak tensile damage below the target's rear face (initial positions).
    pub spall_depth: f64,
    /// Largest column-mean damage.
    pub peak_damage: f64,
    /// Free-surface plateau (mean over the middle half of the plateau window) and minimum.
    pub u_plateau: f64,
    pub u_max: f64,
    pub u_min: f64,
    /// ½ ρ c_l (u_max − u_min).
    pub pullback_strength: f64,
    /// Rise width of the pulse: c_l × the free surface's 10–90 % rise time.
    pub rise_width: f64,
    /// Strain rate as tension builds at the spall plane (σ̇_x / M, from 0 to half the weakest
    /// flaw's median activation stress).
    pub strain_rate: f64,
    pub history: Vec<(f64, f64)>,
    /// Column-mean σ_x at the spall plane over time.
    pub spall_stress: Vec<(f64, f64)>,
    /// Largest column-mean σ_x reached at the spall plane.
    pub peak_tension: f64,
    /// Column-mean damage by depth below the rear face.
    pub damage: Vec<(f64, f64)>,
    pub cost: super::Cost,
}

/// The granite table (default: flaws), or with another tensile-failure reading.
pub fn granite() -> MaterialTable {
    material_table("granite")
}

fn jh2(table: &MaterialTable) -> Result<Jh2> {
    Jh2::from_table("granite", table)
}

/// Longitudinal speed and M = K + 4G/3 of the intact rock.
fn wave(j: &Jh2) -> (f64, f64) {
    let m = j.k1 + 4.0 / 3.0 * j.shear;
    ((m / j.rho0).sqrt(), m)
}

/// Median of the Gamma(j, 1) distribution: the j-th arrival of a unit Poisson process
/// (Choi 1994, Proc. AMS 120, 245: j − 1/3 + 8/(405 j) + 184/(25515 j²); ln 2 at j = 1 to 0.1 %).
fn gamma_median(j: u32) -> f64 {
    let j = f64::from(j);
    j - 1.0 / 3.0 + 8.0 / (405.0 * j) + 184.0 / (25515.0 * j * j)
}

/// Median activation stress E ε_1 of the weakest flaw of a particle of spacing dx.
pub fn first_flaw_stress(j: &Jh2, dx: f64) -> f64 {
    let f = j.flaws().expect("the flaw model");
    f.young * (gamma_median(1) / (f.k * dx.powi(3))).powf(1.0 / f.m)
}

/// The longitudinal stress a particle of spacing dx carries at most when pulled in uniaxial
/// strain at the constant rate `rate` from rest: the flaw model's laws (docs/materials.md,
/// "Tensile failure") integrated for the median particle, independently of the solver.
/// Thresholds: kV ε_j^m = median of Gamma(j, 1), V = dx³. Undamaged stress σ_x = K ε + s_x,
/// s_x = 2/3 q with q = 2 G ε capped at JH-2's p = 0 strength σ_HEL A T*^N (1 + C ln ε̇*)(1 − D);
/// flaws activate at ε_j ≤ σ_x / E; while σ_x / E ≥ ε_1, D^{1/3} grows at c_g / (2 R_s),
/// R_s = dx / √π, capped at n_active / n_flaws; the carried stress is K ε (1 − D) + s_x.
pub fn model_strength(j: &Jh2, dx: f64, rate: f64) -> f64 {
    let f = j.flaws().expect("the flaw model");
    let kv = f.k * dx.powi(3);
    let thresholds: Vec<f64> = (1..=f.flaws_per_particle)
        .map(|n| (gamma_median(n) / kv).powf(1.0 / f.m))
        .collect();
    let t_break = 2.0 * dx / std::f64::consts::PI.sqrt() / f.crack_speed;
    // ε̇_eq = √(2/3 ė:ė) = 2/3 ε̇ for the deviatoric rate of uniaxial strain.
    let rate_factor = 1.0 + j.c * (2.0 / 3.0 * rate / j.eps0).max(1.0).ln();
    let y0 = j.hel.sigma * j.a * (j.t / j.hel.pressure).powf(j.n) * rate_factor;
    let (_, m_mod) = wave(j);
    // Steps: 2000 per break time, and the time to reach the last threshold in 2000 steps.
    let t_last = thresholds[thresholds.len() - 1] * f.young / (m_mod * rate);
    let dt = (t_break.min(t_last)) / 2000.0;
    let (mut q, mut d, mut peak, mut t) = (0.0f64, 0.0f64, 0.0f64, 0.0);
    while d < 1.0 && t < 100.0 * (t_last + t_break) {
        t += dt;
        let eps = rate * t;
        q = (q + 2.0 * j.shear * rate * dt).min(y0 * (1.0 - d));
        let undamaged = j.k1 * eps + 2.0 / 3.0 * q;
        let strain = undamaged / f.young;
        let active = thresholds.iter().filter(|&&e| e <= strain).count();
        if active > 0 && strain >= thresholds[0] {
            let root = d.cbrt() + dt / t_break;
            d = (root * root * root).min(active as f64 / thresholds.len() as f64);
        }
        let carried = j.k1 * eps * (1.0 - d) + 2.0 / 3.0 * q.min(y0 * (1.0 - d));
        peak = peak.max(carried);
    }
    peak
}

/// Run the impact at spacing dx with the given granite table.
pub fn impact(
    comm: &dyn Comm,
    dx: f64,
    table: &MaterialTable,
    speed: f64,
    opts: &Options,
) -> Result<SpallRun> {
    let rock = jh2(table)?;
    let (c_l, m_mod) = wave(&rock);
    let rho = rock.rho0;
    let width = ROWS as f64 * dx;
    let mut b = LayoutBuilder::new(&["granite"], dx);
    // Target first: id = row × columns + column, column 0 at the impact face.
    let columns = (TARGET / dx).round() as usize;
    b.fill([0.0, 0.0], [TARGET, width], 0, 0, rho, |_| true);
    let target = b.layout.len();
    b.fill([-FLYER, 0.0], [0.0, width], 0, 1, rho, |_| true);
    let end = (TARGET + 4.5 * FLYER) / c_l;
    let run = run_config(end, lateral_symmetry(width), opts);
    let material = crate::materials::from_table("granite", table)?;
    let mut sim = Simulation::from_parts(comm, run, vec![material], &b.layout, &[None, None])?;
    sim.set_velocity(|_, x| [if x[0] < 0.0 { speed } else { 0.0 }, 0.0]);
    let rear: Vec<usize> = (0..ROWS).map(|r| r * columns + columns - 1).collect();
    let mut history = Vec::new();
    // Column-mean σ_x of the target over time.
    let mut sigma: Vec<Vec<f64>> = Vec::new();
    let mut damage = vec![0.0; columns];
    let watch = timed_run(&mut sim, |s, _| {
        let all = s.gather_sorted();
        let u = rear.iter().map(|&i| all.v[i][0]).sum::<f64>() / ROWS as f64;
        history.push((s.time, u));
        let mut col = vec![0.0; columns];
        for i in 0..target {
            col[i % columns] += (all.s[i][0] - all.p[i]) / ROWS as f64;
        }
        sigma.push(col);
        if s.time >= end - 1e-15 {
            for (i, h) in all.history[..target].iter().enumerate() {
                let d = Jh2State::from_history(h)
                    .damage
                    .max(FlawState::from_history(h).tensile_damage);
                damage[i % columns] += d / ROWS as f64;
            }
        }
    })?;
    let depth = |c: usize| TARGET - (c as f64 + 0.5) * dx;
    let (spall_col, peak_damage) = peak_column(&damage);
    let spall_depth = depth(spall_col);
    // The free surface: plateau, rise, pull-back.
    let arrival = TARGET / c_l;
    let plateau_end = arrival + 2.0 * FLYER / c_l;
    let in_window = |a: f64, b: f64| {
        history
            .iter()
            .filter(move |h| h.0 >= a && h.0 <= b)
            .map(|h| h.1)
    };
    let quarter = 0.5 * FLYER / c_l;
    let mid: Vec<f64> = in_window(arrival + quarter, plateau_end - quarter).collect();
    let u_plateau = mid.iter().sum::<f64>() / mid.len().max(1) as f64;
    let u_max = in_window(arrival, plateau_end).fold(0.0, f64::max);
    let cross = |level: f64| {
        history
            .iter()
            .find(|h| h.1 >= level)
            .map_or(f64::NAN, |h| h.0)
    };
    let rise_width = c_l * (cross(0.9 * u_plateau) - cross(0.1 * u_plateau));
    // The pull-back: the first minimum after the free surface leaves its plateau, within one
    // spall-layer round trip (2 L_f / c_l) of leaving it.
    let drop = history
        .iter()
        .find(|h| h.0 > arrival + quarter && h.1 < 0.95 * u_plateau)
        .map_or(plateau_end, |h| h.0);
    let u_min = in_window(drop, drop + 1.5 * FLYER / c_l).fold(f64::INFINITY, f64::min);
    let pullback_strength = 0.5 * rho * c_l * (u_max - u_min);
    // The rate at which tension builds at the spall plane, before the flaws act.
    let series: Vec<(f64, f64)> = history
        .iter()
        .zip(&sigma)
        .map(|(h, col)| (h.0, col[spall_col]))
        .collect();
    let peak_tension = series.iter().map(|s| s.1).fold(f64::MIN, f64::max);
    // Half the default flaws' first activation stress, or half the peak where the run's
    // rock breaks below it (another reading).
    let level = (0.5 * first_flaw_stress(&rock_flaws(table)?, dx)).min(0.5 * peak_tension);
    let strain_rate = rise_rate(&series, level) / m_mod;
    Ok(SpallRun {
        dx,
        speed,
        spall_depth,
        peak_damage,
        u_plateau,
        u_max,
        u_min,
        pullback_strength,
        rise_width,
        strain_rate,
        history,
        spall_stress: series,
        peak_tension,
        damage: damage
            .iter()
            .enumerate()
            .map(|(c, &d)| (depth(c), d))
            .collect(),
        cost: watch.cost,
    })
}

/// The default granite (its flaw model) when `table` has another reading: the strain rate is
/// measured up to half the default model's first activation stress either way.
fn rock_flaws(table: &MaterialTable) -> Result<Jh2> {
    let own = jh2(table)?;
    if own.flaws().is_some() {
        Ok(own)
    } else {
        jh2(&granite())
    }
}

/// Column of the damage peak: the centre of the run of columns around the largest mean damage
/// that stay within 10 % of it (a fully broken plane several columns wide has no single peak).
pub fn peak_column(damage: &[f64]) -> (usize, f64) {
    let (k, &top) = damage
        .iter()
        .enumerate()
        .max_by(|a, b| a.1.total_cmp(b.1))
        .expect("columns");
    let near = |c: usize| damage[c] >= 0.9 * top;
    let mut lo = k;
    while lo > 0 && near(lo - 1) {
        lo -= 1;
    }
    let mut hi = k;
    while hi + 1 < damage.len() && near(hi + 1) {
        hi += 1;
    }
    ((lo + hi) / 2, top)
}

/// Mean rate at which σ(t) rises from its last zero crossing (compression → tension) before it
/// first reaches `level` up to that time.
pub fn rise_rate(series: &[(f64, f64)], level: f64) -> f64 {
    let Some(k) = series.iter().position(|s| s.1 >= level) else {
        return f64::NAN;
    };
    let Some(z) = series[..k].iter().rposition(|s| s.1 <= 0.0) else {
        return f64::NAN;
    };
    let (t0, s0) = series[z];
    let (t1, s1) = series[z + 1];
    let t_zero = t0 + (t1 - t0) * (-s0) / (s1 - s0);
    let (tk, sk) = series[k];
    sk / (tk - t_zero)
}

/// The three records of one level from a run of the default granite.
pub fn records(run: &SpallRun, level: usize, opts: &Options) -> Result<Vec<Record>> {
    let rock = jh2(&granite())?;
    let dx = run.dx;
    let reference = model_strength(&rock, dx, run.strain_rate);
    // (a) The spall plane: at L_f for a symmetric pulse; the tolerance adds the half-width of
    // the zone where tension reaches the first flaws while the centre reaches the strength
    // (w/2), the row-to-row Weibull scatter of the flaws within it (w/2), the column spacing
    // (dx/2) and the impact face smeared over a kernel (h = 1.2 dx): w + 2 dx (rounded up).
    let depth_tol = run.rise_width + 2.0 * dx;
    let rise = |v: f64| if v.is_finite() { v } else { 0.0 };
    let rec = |m: Measure| record(m, level, dx, run.cost, opts);
    Ok(vec![
        rec(Measure {
            problem: "spall plane depth, plate impact",
            norm: "|depth of peak damage - L_f| (m); tolerance w + 2 dx, w the pulse rise width",
            value: run.spall_depth,
            reference: FLYER,
            error: if run.peak_damage >= 0.5 {
                (run.spall_depth - FLYER).abs()
            } else {
                f64::INFINITY
            },
            // verify::tolerances: w + 2 dx (from the run).
            tolerance: rise(depth_tol),
        }),
        rec(Measure {
            problem: "spall free-surface plateau, plate impact",
            norm: "|u_fs plateau - V| / V",
            value: run.u_plateau,
            reference: run.speed,
            error: relative(run.u_plateau, run.speed),
            tolerance: tolerance("spall free-surface plateau, plate impact", level, opts),
        }),
        rec(Measure {
            problem: "spall peak tension at the spall plane, plate impact",
            norm: "|max column-mean sigma_x at the spall plane - flaw-model strength| / that",
            value: run.peak_tension,
            reference,
            error: relative(run.peak_tension, reference),
            // The spall column is the weakest of the ≈ w/dx columns in the tensile zone
            // (verify::tolerances: 3σ of a row mean of 8 particles).
            tolerance: tolerance(
                "spall peak tension at the spall plane, plate impact",
                level,
                opts,
            ),
        }),
        rec(Measure {
            problem: "spall strength from pull-back, plate impact",
            norm: "|1/2 rho c_l du_fs - flaw-model strength at the measured rate| / that",
            value: run.pullback_strength,
            reference,
            error: relative(run.pullback_strength, reference),
            tolerance: tolerance("spall strength from pull-back, plate impact", level, opts),
        }),
    ])
}

/// Setup, reference and the source of each bound, printed under each table of
/// docs/verification.md (`report::notes`).
pub const NOTES: [(&str, &str); 4] = [
    (
        "spall plane depth, plate impact",
        "A granite flyer L_f = 10 mm thick strikes a 20 mm granite target at V = 100 m/s; 8 \
         particle rows between symmetry planes (uniaxial strain, 1-D in x). The pulse \
         σ0 = ρ c_l V/2 = 0.75 GPa is 0.19 of the uniaxial-strain yield (4.0 GPa) and the EOS is \
         linear (k2 = k3 = 0): elastic. Elastic answer (Kanel, Razorenov & Fortov 2004, §2.1; \
         Antoun et al., Spall Fracture, 2003, ch. 2): tension first appears L_f below the rear \
         face. Value: depth of the column with the largest mean damage (centre of the run within \
         10 % of it). Tolerance w + 2 dx, w the pulse's rise width (c_l × the free surface's \
         10–90 % rise time): the zone where tension reaches the first flaws while the centre \
         reaches the strength (w/2), the Weibull scatter between the columns in it (w/2), the \
         column spacing (dx/2) and the impact face smeared over a kernel (h = 1.2 dx).",
    ),
    (
        "spall free-surface plateau, plate impact",
        "Equal impedances: the rear face moves at 2 × V/2 = V while the pulse reflects. Mean \
         over the middle half of the plateau window L_t/c_l … (L_t + 2 L_f)/c_l. Bound: the \
         measured error × 1.5 (the tolerance table); the error falls at about second order.",
    ),
    (
        "spall peak tension at the spall plane, plate impact",
        "Largest column-mean σ_x at the spall plane against `spall::model_strength`: the flaw \
         model's activation and growth laws integrated for the median particle (thresholds \
         kV ε_j^m = median of Gamma(j, 1), V = dx³), independently of the solver, at the strain \
         rate measured in the run as tension builds (σ̇_x/M up to half the weakest flaw's \
         activation stress). The model's strength is rate- and size-dependent: it starts from \
         the weakest flaw's median activation stress E (ln 2/kV)^{1/m} (198, 250, 314 MPa at \
         0.5, 0.25, 0.125 mm: σ ∝ V^{-1/m}, the Weibull size effect; T = 48 MPa is the \
         strength of a 6.18·10⁻⁵ m³ disc) and adds the stress raised during the growth time \
         2 R_s/c_g. Tolerance 15 %: 3σ of a row mean of 8 particles (Weibull CoV 0.135 at \
         m = 9, over √8), the spall column being the weakest of the 10–30 in the tensile zone.",
    ),
    (
        "spall strength from pull-back, plate impact",
        "σ_sp = ½ ρ c_l Δu_fs (Kanel et al. 2004, eq. 2.1; Antoun et al. 2003), Δu_fs = u_max \
         − the first minimum within 1.5 L_f/c_l after the free surface leaves its plateau, \
         against the same model strength. Tolerance 25 %: the acoustic formula is exact for an \
         elastic pulse with sharp fronts (its corrections are for elastic-plastic release), plus \
         the spall column's scatter (15 %). It fails at every level: the pull-back reads 0.47, \
         0.62, 0.72 of the strength that the stress at the spall plane itself reaches to within \
         6 %. The formula assumes one spall plane and sharp fronts; here the pulse's rise is the \
         scheme's (w = 10.6, 15, 21 dx: it grows as √dx over the 20 mm path, from the \
         artificial viscosity) and the broken zone is about w wide. Its side nearer the free \
         surface is pulled by the tail's ramp alone (half the centre's rate), breaks first and \
         sends a smeared spall signal that fills the pull-back minimum. At 0.0625 mm \
         (`--levels 3`) the error is 0.34. A pulse with a resolved physical rise (≫ w) is what \
         would let the pull-back read the model's strength.",
    ),
];

pub fn run(comm: &dyn Comm, level: usize, opts: &Options) -> Result<Vec<Record>> {
    let r = impact(comm, SPACING[level], &granite(), SPEED, opts)?;
    records(&r, level, opts)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn gamma_medians() {
        assert!((gamma_median(1) - 2f64.ln()).abs() < 1e-3);
        // Gamma(10, 1) median 9.6687 (tables).
        assert!((gamma_median(10) - 9.6687).abs() < 1e-3);
    }

    #[test]
    fn rise_rate_of_a_ramp() {
        let s: Vec<(f64, f64)> = (0..100)
            .map(|k| (k as f64, -50.0 + 2.0 * k as f64))
            .collect();
        assert!((rise_rate(&s, 30.0) - 2.0).abs() < 1e-12);
    }

    #[test]
    fn model_strength_lies_between_first_activation_and_the_rate_bound() {
        let rock = jh2(&granite()).unwrap();
        let dx = 0.5e-3;
        let first = first_flaw_stress(&rock, dx);
        let slow = model_strength(&rock, dx, 1.0);
        let fast = model_strength(&rock, dx, 1e4);
        // Quasi-static: the first flaws break the particle near their activation stress.
        assert!(
            slow >= 0.99 * first && slow < 1.4 * first,
            "{slow} vs {first}"
        );
        assert!(fast > slow, "{fast} vs {slow}");
    }
}
