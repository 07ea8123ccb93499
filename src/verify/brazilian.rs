//! Brazilian disc: a granite disc of diameter D = 48.7 mm (plane strain, per unit thickness)
//! squeezed along its vertical diameter by two rigid steel platens moving together at `SPEED`
//! each. The disc has flats of half-angle α = 10° where the platens sit (the flattened
//! Brazilian disc of Wang, Jia, Kou & Xie 2004, IJRMMS 41, 245: with 2α ≥ 20° the split starts
//! at the centre). Elasticity (Hertz 1883; Timoshenko & Goodier, Theory of Elasticity, §41)
//! gives a tension σ_t = 2P'/(πD) across the loaded diameter, P' the load per unit thickness;
//! spread over the arc 2α it is σ_t (sin 2α − α)/α at the centre (Hondros 1959, Aust. J. Appl.
//! Sci. 10, 243): 0.960 σ_t here. The ISRM test (ISRM suggested methods, 1978) reads the tensile
//! strength as 2P_max/(πDt).
//!
//! Measured: the load across the horizontal diameter (the σ_yy integral over the two particle
//! rows that straddle it), its maximum P'_max, σ_B = (sin 2α − α)/α · 2 P'_max/(πD), and the
//! orientation of the broken particles (damage > 0.5): the principal axis of their second
//! moment, against the loaded (vertical) diameter.
//!
//! References: (1) the table's tensile strength T = 48 MPa (the target, ±20 %); (2) the
//! strength the flaw model implies for this disc ([`weibull_bracket`]): from the load at which
//! the weakest flaw of the stressed disc activates (median, the Weibull integral of the
//! elastic field) to the load at which a median particle on the loaded diameter has all its
//! flaws active.

use super::setup::{boundary, elastic, material_table, run_config, LayoutBuilder};
use super::tolerances::tolerance;
use super::{record, relative, Cost, Measure, Options, Record};
use crate::config::{BoundaryKind, MaterialTable, Side};
use crate::materials::{from_table, FlawState, Jh2, Jh2State};
use crate::parallel::Comm;
use crate::solver::Simulation;
use crate::Result;
use std::time::Instant;

/// Half-angle of the flats (Wang et al. 2004: 2α ≥ 19.5° for a central split).
const ALPHA_DEG: f64 = 10.0;
/// The flats at y = ±24 mm: a lattice line at every level (1, 0.5, 0.25 mm).
const FLAT: f64 = 0.024;
/// D = 2 × 24 mm / cos 10° = 48.74 mm (ISRM's standard is 54 mm).
pub const DIAMETER: f64 = 2.0 * FLAT / 0.984_807_753_012_208;
/// Platen speed (each): the disc splits after ≈ 105 µs, 11 wave transits D/c_l (9.1 µs); the
/// first wave carries ρ c_l V = 30 MPa. The rate effect is measured at half this speed
/// (docs/verification.md, "Brazilian disc").
pub const SPEED: f64 = 2.0;
/// Spacing at each level.
pub const SPACING: [f64; 3] = [1e-3, 0.5e-3, 0.25e-3];
/// The run stops this long after the load fell below half its maximum (the split crosses the
/// disc at ≈ c_g in ≈ 10 µs).
const AFTER_DROP: f64 = 20e-6;
/// Longest run: the split is expected within ≈ 200 µs at SPEED.
const MAX_TIME: f64 = 600e-6;
/// Steel platens: E = 200 GPa, ν = 0.3, ρ = 7850 kg/m³ (handbook values; ISRM's jaws are steel).
const STEEL: (f64, f64, f64) = (200e9, 0.3, 7850.0);

/// What one disc run measured.
#[derive(Clone, Debug)]
pub struct DiscRun {
    pub dx: f64,
    /// (time, mid-plane load per unit thickness, load across y = R/2).
    pub load: Vec<(f64, f64, f64)>,
    pub p_max: f64,
    /// The load across y = R/2 over the mid-plane load when the latter first reaches
    /// 0.8 P'_max (1 when quasi-static).
    pub balance: f64,
    /// σ_B = k 2 P'_max / (π D).
    pub sigma_b: f64,
    /// Angle of the broken particles' principal axis from the loaded diameter (degrees).
    pub split_angle: f64,
    pub broken: usize,
    pub cost: Cost,
}

fn alpha() -> f64 {
    ALPHA_DEG.to_radians()
}

/// Hondros's centre factor (sin 2α − α)/α.
pub fn hondros_factor(alpha: f64) -> f64 {
    ((2.0 * alpha).sin() - alpha) / alpha
}

/// Run the disc at spacing dx, platen speed `speed`, with the given granite table.
pub fn squeeze(
    comm: &dyn Comm,
    dx: f64,
    table: &MaterialTable,
    speed: f64,
    opts: &Options,
) -> Result<DiscRun> {
    let r = 0.5 * DIAMETER;
    let rho = from_table("granite", table)?.rho0();
    let h = opts.h_over_dx * dx;
    // Platens 2h thick (the fixed layer's depth), as wide as the flats; columns symmetric
    // about x = 0.
    let y_flat = FLAT;
    let half_chord = (r * r - y_flat * y_flat).sqrt();
    let rows = (2.0 * h / dx).ceil();
    let top = y_flat + rows * dx;
    let xs = (r / dx).ceil() * dx;
    let mut b = LayoutBuilder::new(&["granite", "platen"], dx);
    b.fill([-xs, -y_flat], [xs, y_flat], 0, 0, rho, |x| {
        x[0] * x[0] + x[1] * x[1] <= r * r
    });
    let disc = b.layout.len();
    b.fill([-xs, y_flat], [xs, top], 1, 1, STEEL.2, |x| {
        x[0].abs() <= half_chord
    });
    b.fill([-xs, -top], [xs, -y_flat], 1, 1, STEEL.2, |x| {
        x[0].abs() <= half_chord
    });
    let grips = vec![
        boundary(Side::Bottom, BoundaryKind::Fixed, -y_flat - 2.0 * h),
        boundary(Side::Top, BoundaryKind::Fixed, y_flat + 2.0 * h),
    ];
    let run = run_config(MAX_TIME, grips, opts);
    let materials = vec![
        from_table("granite", table)?,
        elastic("platen", STEEL.0, STEEL.1, STEEL.2),
    ];
    let mut sim = Simulation::from_parts(comm, run, materials, &b.layout, &[None, None])?;
    sim.set_grip_velocity(|_, x| [0.0, if x[1] > 0.0 { -speed } else { speed }]);
    // Rows straddling y = 0 and y = R/2 (by initial position; ids are layout indices).
    let x0 = b.layout.x[..disc].to_vec();
    let near = |y: f64| -> Vec<usize> {
        (0..disc)
            .filter(|&i| (x0[i][1] - y).abs() < 0.5 * dx + 1e-12 * dx)
            .collect()
    };
    let y_quarter = ((0.5 * r / dx).floor() + 0.5) * dx;
    let (mid, quarter): (Vec<usize>, Vec<usize>) = (
        (0..disc).filter(|&i| x0[i][1].abs() < dx).collect(),
        near(y_quarter),
    );
    let particles = sim.particles();
    let start = Instant::now();
    let first_step = sim.step;
    let sample = 10;
    let mut load = Vec::new();
    let (mut p_max, mut balance, mut dropped_at) = (0.0f64, f64::NAN, f64::INFINITY);
    while sim.time < MAX_TIME && sim.time < dropped_at + AFTER_DROP {
        sim.step()?;
        if (sim.step - first_step) % sample != 0 {
            continue;
        }
        let all = sim.gather_sorted();
        let across = |rows: &[usize], per_row: f64| {
            -rows.iter().map(|&i| all.s[i][1] - all.p[i]).sum::<f64>() * dx / per_row
        };
        let p_mid = across(&mid, 2.0);
        let p_quarter = across(&quarter, 1.0);
        load.push((sim.time, p_mid, p_quarter));
        if p_mid > p_max {
            p_max = p_mid;
        } else if p_mid < 0.5 * p_max && dropped_at.is_infinite() {
            dropped_at = sim.time;
        }
    }
    let wall = sim.comm.max_f64(start.elapsed().as_secs_f64());
    // Quasi-static balance: the two cuts carry the same load; read where the load first
    // reaches 0.8 P'_max (at the maximum the split has begun).
    if let Some(l) = load.iter().find(|l| l.1 >= 0.8 * p_max) {
        balance = l.2 / l.1;
    }
    let all = sim.gather_sorted();
    let broken: Vec<[f64; 2]> = (0..disc)
        .filter(|&i| {
            let h = &all.history[i];
            Jh2State::from_history(h)
                .damage
                .max(FlawState::from_history(h).tensile_damage)
                > 0.5
        })
        .map(|i| x0[i])
        .collect();
    Ok(DiscRun {
        dx,
        load,
        p_max,
        balance,
        sigma_b: hondros_factor(alpha()) * 2.0 * p_max / (std::f64::consts::PI * DIAMETER),
        split_angle: axis_from_vertical(&broken),
        broken: broken.len(),
        cost: Cost {
            particles,
            steps: sim.step - first_step,
            wall_s: wall,
            ranks: sim.comm.size(),
        },
    })
}

/// Angle (degrees, 0–90) between the principal axis of the points' second moment about their
/// centroid and the y axis; 90 for fewer than two points.
pub fn axis_from_vertical(points: &[[f64; 2]]) -> f64 {
    if points.len() < 2 {
        return 90.0;
    }
    let n = points.len() as f64;
    let (mx, my) = points
        .iter()
        .fold((0.0, 0.0), |a, p| (a.0 + p[0] / n, a.1 + p[1] / n));
    let (mut sxx, mut syy, mut sxy) = (0.0, 0.0, 0.0);
    for p in points {
        let (dx, dy) = (p[0] - mx, p[1] - my);
        sxx += dx * dx;
        syy += dy * dy;
        sxy += dx * dy;
    }
    // Major axis angle from x: ½ atan2(2 sxy, sxx − syy).
    let from_x = 0.5 * (2.0 * sxy).atan2(sxx - syy);
    (90.0 - from_x.to_degrees().abs()).abs()
}

/// σ1 / σ_t of the elastic disc under diametral point loads at (0, ±R) (Flamant solutions
/// superposed with a uniform tension σ_t = 2P'/(πD): Timoshenko & Goodier §41), at (x, y).
pub fn point_load_sigma1(x: f64, y: f64, r: f64) -> f64 {
    let d = 2.0 * r;
    // In units of σ_t = 2P'/(πD): the Flamant prefactor 2P'/π is σ_t D.
    let (a, b) = (r - y, r + y);
    let (r1, r2) = (x * x + a * a, x * x + b * b);
    let sxx = -d * (a * x * x / (r1 * r1) + b * x * x / (r2 * r2)) + 1.0;
    let syy = -d * (a.powi(3) / (r1 * r1) + b.powi(3) / (r2 * r2)) + 1.0;
    let sxy = d * (a * a * x / (r1 * r1) - b * b * x / (r2 * r2));
    0.5 * (sxx + syy) + (0.25 * (sxx - syy).powi(2) + sxy * sxy).sqrt()
}

/// The flaw model's strength bracket for the disc at spacing dx (σ_t at the loads named in the
/// module notes): (first activation, all flaws of a median particle). The particles' Weibull
/// volume is dx³ each, so the 2-D disc is a slab dx thick: the weakest flaw of the disc
/// activates (median) when k dx ∫ (σ1/E)^m dA = ln 2, the integral over the tensioned disc
/// within the flats (|y| ≤ R cos α) on a grid of D/400.
pub fn weibull_bracket(rock: &Jh2, dx: f64) -> (f64, f64) {
    let f = rock.flaws().expect("the flaw model");
    let r = 0.5 * DIAMETER;
    let n = 400;
    let cell = DIAMETER / n as f64;
    let y_max = FLAT;
    let mut area = 0.0;
    for i in 0..n {
        for j in 0..n {
            let (x, y) = (-r + (i as f64 + 0.5) * cell, -r + (j as f64 + 0.5) * cell);
            if x * x + y * y <= r * r && y.abs() <= y_max {
                area += point_load_sigma1(x, y, r).max(0.0).powf(f.m) * cell * cell;
            }
        }
    }
    let first = f.young * (2f64.ln() / (f.k * dx * area)).powf(1.0 / f.m);
    // Median of the n-th flaw threshold: Gamma(n, 1) median (Choi 1994), as in `spall`.
    let nf = f64::from(f.flaws_per_particle);
    let g = nf - 1.0 / 3.0 + 8.0 / (405.0 * nf) + 184.0 / (25515.0 * nf * nf);
    let all = f.young * (g / (f.k * dx.powi(3))).powf(1.0 / f.m);
    (first, all)
}

/// σ_B at which the elastic centre state of the flattened disc first reaches JH-2's intact
/// strength surface (shear failure, either tensile reading): σ_xx = k_t σ_n, σ_yy = −k_c σ_n
/// (Hondros 1959: k_t = (sin 2α − α)/α, k_c = (sin 2α + α)/α, σ_n = 2P'/(πD)), plane strain
/// σ_zz = ν (σ_xx + σ_yy); von Mises q = σ_HEL A (P* + T*)^N at the reference rate, by
/// bisection. Returned as σ_B = k_t σ_n.
pub fn centre_yield(rock: &Jh2) -> f64 {
    let a = alpha();
    let (kt, kc) = (hondros_factor(a), ((2.0 * a).sin() + a) / a);
    let nu = (3.0 * rock.k1 - 2.0 * rock.shear) / (2.0 * (3.0 * rock.k1 + rock.shear));
    let excess = |s: f64| {
        let (sx, sy) = (kt * s, -kc * s);
        let sz = nu * (sx + sy);
        let p = -(sx + sy + sz) / 3.0;
        let q = (0.5 * ((sx - sy).powi(2) + (sy - sz).powi(2) + (sz - sx).powi(2))).sqrt();
        q - rock.strength(p, 0.0, 1.0)
    };
    let (mut lo, mut hi) = (0.0, 10.0 * rock.hel.sigma);
    for _ in 0..200 {
        let mid = 0.5 * (lo + hi);
        if excess(mid) < 0.0 {
            lo = mid;
        } else {
            hi = mid;
        }
    }
    kt * 0.5 * (lo + hi)
}

/// Setup, reference and the source of each bound, printed under each table of
/// docs/verification.md (`report::notes`).
pub const NOTES: [(&str, &str); 4] = [
    (
        "Brazilian disc tensile strength vs T",
        "A granite disc D = 48.74 mm with flats of half-angle 10° (Wang et al. 2004, IJRMMS 41, \
         245) between steel platens 2h thick moving together at 2 m/s each: the split comes \
         after ≈ 105 µs, 11 wave transits D/c_l; at 1 m/s (22 transits) σ_B changes by 0.7 % \
         (level 0), so the load is quasi-static, and the loads across y = 0 and y = R/2 agree \
         within 2 % before the split (level 0). Load P': the σ_yy integral over the two particle rows \
         astride y = 0. σ_B = (sin 2α − α)/α · 2P'_max/(πD) (ISRM 1978; Hondros 1959 for the \
         spread load: 0.960). Reference: the table's T = 48 MPa, tolerance the issue's 20 %. \
         It fails at every level: the disc splits at σ_B ≈ 2.7 T, and the hydro reading \
         (no flaws) gives the same load within 3 %. The split is set by JH-2's shear surface, \
         not by the tensile model: the centre's state (σ_xx = 0.96 σ_n, σ_yy = −2.96 σ_n, \
         p = 0.85 σ_xx, q = 3.5 σ_xx) reaches A (P* + T*)^N σ_HEL at σ_B = 119 MPa \
         (next table), before the flaws break it.",
    ),
    (
        "Brazilian disc tensile strength vs flaw-model bracket",
        "The strength the flaw model gives this disc: each particle's Weibull volume is dx³, so \
         the 2-D disc is a slab dx thick. Lower end: the load at which the weakest flaw of the \
         disc activates (median), k dx ∫(σ1/E)^m dA = ln 2 over the elastic point-load field \
         (Timoshenko & Goodier §41) within the flats: 86, 92, 100 MPa at 1, 0.5, 0.25 mm \
         (σ ∝ (k V_eff)^{-1/m}, V_eff ≈ 300 mm² × dx: the Weibull size effect). Upper end: a \
         median particle with all 10 flaws active, E (Gamma(10) median/k dx³)^{1/m}. Error 0 \
         inside, else the distance from the nearer end over it.",
    ),
    (
        "Brazilian disc tensile strength vs JH-2 centre yield",
        "`brazilian::centre_yield`: σ_B at which the elastic centre state of the flattened disc \
         (Hondros 1959: σ_xx = (sin 2α − α)/α σ_n, σ_yy = −(sin 2α + α)/α σ_n, \
         σ_zz = ν (σ_xx + σ_yy), σ_n = 2P'/(πD)) reaches JH-2's intact surface at the reference \
         rate. The split comes later than that yield: the centre's damage needs εpF ≈ 7·10⁻⁴ \
         of plastic strain to reach 1 and the yielded zone must spread; the rate factor adds \
         ≤ 3 %. Bound: the measured error with a margin (the tolerance table). A table with T = 96 MPa moves this reference by more than 15 % \
         (tests/fracture_problems.rs).",
    ),
    (
        "Brazilian disc split orientation",
        "Principal axis of the second moment of the broken particles (max(D, D_t) > 0.5, initial \
         positions) against the loaded diameter; at least D/dx broken particles, else infinite. \
         Bound ±10° (the issue's).",
    ),
];

pub fn granite() -> MaterialTable {
    material_table("granite")
}

/// The records of one level from a run of the default granite.
pub fn records(run: &DiscRun, level: usize, opts: &Options) -> Result<Vec<Record>> {
    let rock = Jh2::from_table("granite", &granite())?;
    let (first, all) = weibull_bracket(&rock, run.dx);
    let v = run.sigma_b;
    let outside = if v < first {
        (first - v) / first
    } else if v > all {
        (v - all) / all
    } else {
        0.0
    };
    let min_broken = (DIAMETER / run.dx) as usize;
    let rec = |m: Measure| record(m, level, run.dx, run.cost, opts);
    Ok(vec![
        rec(Measure {
            problem: "Brazilian disc tensile strength vs T",
            norm: "|(sin2a-a)/a 2P'_max/(pi D) - T| / T, T = 48 MPa (configs/materials.toml)",
            value: v,
            reference: rock.t,
            error: relative(v, rock.t),
            tolerance: tolerance("Brazilian disc tensile strength vs T", level, opts),
        }),
        rec(Measure {
            problem: "Brazilian disc tensile strength vs flaw-model bracket",
            norm: "distance outside [first-flaw, all-flaws] strength of the disc / nearer bound",
            value: v,
            reference: first,
            error: outside,
            tolerance: tolerance(
                "Brazilian disc tensile strength vs flaw-model bracket",
                level,
                opts,
            ),
        }),
        rec(Measure {
            problem: "Brazilian disc tensile strength vs JH-2 centre yield",
            norm: "|sigma_B - sigma_B at which the elastic centre state reaches JH-2's surface| / that",
            value: v,
            reference: centre_yield(&rock),
            error: relative(v, centre_yield(&rock)),
            // The split follows the first yield at the centre once the damage there reaches 1
            // (εpF = D1 (P* + T*)^D2 ≈ 7·10⁻⁴ of plastic strain) and the yielded zone spreads;
            // the rate factor 1 + C ln ε̇* adds ≤ 3 % at ε̇ ≤ 10² /s. Bound: verify::tolerances.
            tolerance: tolerance(
                "Brazilian disc tensile strength vs JH-2 centre yield",
                level,
                opts,
            ),
        }),
        rec(Measure {
            problem: "Brazilian disc split orientation",
            norm: "angle of the broken particles' principal axis from the loaded diameter (deg)",
            value: run.split_angle,
            reference: 0.0,
            error: if run.broken >= min_broken {
                run.split_angle
            } else {
                f64::INFINITY
            },
            tolerance: tolerance("Brazilian disc split orientation", level, opts),
        }),
    ])
}

pub fn run(comm: &dyn Comm, level: usize, opts: &Options) -> Result<Vec<Record>> {
    let r = squeeze(comm, SPACING[level], &granite(), SPEED, opts)?;
    records(&r, level, opts)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn point_load_field_is_the_classical_one() {
        let r = 0.025;
        // Centre: σ_xx = σ_t, σ_yy = −3 σ_t; along the loaded diameter σ_xx = σ_t.
        assert!((point_load_sigma1(0.0, 0.0, r) - 1.0).abs() < 1e-12);
        assert!((point_load_sigma1(0.0, 0.6 * r, r) - 1.0).abs() < 1e-9);
        // Along the horizontal diameter σ_xx = σ_t ((D² − 4x²)/(D² + 4x²))².
        let x = 0.5 * r;
        let d = 2.0 * r;
        let want = ((d * d - 4.0 * x * x) / (d * d + 4.0 * x * x)).powi(2);
        assert!((point_load_sigma1(x, 0.0, r) - want).abs() < 1e-9);
    }

    #[test]
    fn principal_axis_of_a_line() {
        let line: Vec<[f64; 2]> = (0..20)
            .map(|k| [0.001 * k as f64, 0.01 * k as f64])
            .collect();
        let a = axis_from_vertical(&line);
        assert!((a - 0.1f64.atan().to_degrees()).abs() < 1e-9, "{a}");
        assert!((hondros_factor(10f64.to_radians()) - 0.9598).abs() < 1e-3);
    }
}
