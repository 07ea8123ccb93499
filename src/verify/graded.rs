//! The plane P-wave of `pwave` crossing resolution changes: a uniaxial-strain bar whose left
//! part has spacing dx and whose right part is coarser, either in one 2:1 jump or graded
//! 1:2:4:8 (2 and 4 dx segments of 8 spacings each, 8 dx to the end). The two halves of
//! the fine part move towards each other at ±v0/2 about x = `MID`; the right-going front
//! crosses the jump at `JUMP` and runs on into the coarse part.
//!
//! Measured, against the same bar at the uniform spacing dx (the reference: the change of
//! resolution is all that differs):
//! * reflected amplitude: the mean σ_xx over the fine part the reflected wave has swept,
//!   minus the uniform bar's mean over the same particles' span, over ρ c_p v0/2;
//! * transmitted speed: the right-going front's mean speed, against c_p, beside the uniform
//!   bar's error at the coarsest spacing (the front ends in coarse particles);
//! * interface noise: the largest deviation of a column's σ_xx from the uniform bar's within
//!   10 spacings of a resolution change (and 10 h behind the front, past its smear), over
//!   ρ c_p v0/2;
//! * transmitted amplitude: the mean σ_xx behind the front in the coarsest segment, from 10
//!   spacings (and 3 h) past its start over the half of the span to the front away from
//!   the front (its smear), over ρ c_p v0/2 (not measured where that span is empty).
//!
//! Bounds (verify::tolerances): reflected amplitude ≤ 1 % (2:1) and ≤ 3 % (8:1), issue 13's
//! acceptance targets for graded resolution; the transmitted speed within the uniform bar's
//! error at the coarsest spacing plus that at dx (each resolution smears the front once); the
//! interface noise and the transmitted amplitude within the uniform P-wave's amplitude bound:
//! a graded bar is meant to be as accurate as the uniform one everywhere. The interface noise
//! is a known open failure at the coarser levels (the table says why).

use super::pwave::{speed, G, K, RHO, V0};
use super::setup::{lateral_symmetry, relax_transitions, run_config, segmented_bar, timed_run};
use super::tolerances::tolerance;
use super::{record, relative, Cost, Measure, Options, Record};
use crate::layout::Layout;
use crate::materials::Elastic;
use crate::parallel::Comm;
use crate::solver::state::State;
use crate::solver::Simulation;
use crate::Result;

/// Collision point and the first resolution change.
const MID: f64 = 0.06;
const JUMP: f64 = 0.1;
/// Bar length: a whole number of spacings of every segment at every level.
const LENGTH: f64 = 0.244;
/// Run time (as a distance at c_p): the front has run 100 mm, the reflected wave 60 mm back
/// from the jump; the left-going front's reflection off the free end at x = 0 has come back
/// to x = 40 mm, where the swept part begins.
const RUN: f64 = 0.1;

/// Fine spacing of each level.
pub const SPACINGS: [f64; 3] = [1e-3, 0.5e-3, 0.25e-3];

/// How the bar coarsens right of the jump.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Grading {
    Uniform,
    /// One jump to 2 dx.
    Jump2,
    /// 2, 4 and 8 dx, each 8 of its spacings long before the next (8 dx to the end).
    Graded8,
}

impl Grading {
    /// Segments right of the jump as (start, spacing).
    fn segments(self, dx: f64) -> Vec<(f64, f64)> {
        match self {
            Grading::Uniform => vec![(0.0, dx)],
            Grading::Jump2 => vec![(0.0, dx), (JUMP, 2.0 * dx)],
            Grading::Graded8 => {
                let mut x = JUMP;
                let mut out = vec![(0.0, dx)];
                for k in 1..=3 {
                    let s = dx * f64::from(1 << k);
                    out.push((x, s));
                    x += 8.0 * s;
                }
                out
            }
        }
    }

    fn coarsest(self) -> f64 {
        match self {
            Grading::Uniform => 1.0,
            Grading::Jump2 => 2.0,
            Grading::Graded8 => 8.0,
        }
    }
}

/// The bar: square-lattice segments of cell-centred particles, each `rows` × (its spacing /
/// the coarsest) high, so that all segments share the height.
fn bar(grading: Grading, dx: f64, height: f64) -> Layout {
    let segs = grading.segments(dx);
    let bounded: Vec<(f64, f64, f64)> = segs
        .iter()
        .enumerate()
        .map(|(k, &(start, s))| (start, segs.get(k + 1).map_or(LENGTH, |n| n.0), s))
        .collect();
    segmented_bar("elastic_granite", &bounded, height, RHO)
}

/// What one bar run measured.
#[derive(Clone, Debug)]
pub struct Crossing {
    /// Front position (right-going, where v_x falls through −v0/4).
    pub front: f64,
    pub time: f64,
    /// (x, σ_xx) of every particle, x-sorted.
    pub profile: Vec<(f64, f64)>,
    /// Kinetic + internal energy at the first and the last step.
    pub energy: (f64, f64),
    pub cost: Cost,
}

impl Crossing {
    /// Mean σ_xx over x in [a, b].
    pub fn mean_stress(&self, a: f64, b: f64) -> f64 {
        let v: Vec<f64> = self
            .profile
            .iter()
            .filter(|p| p.0 >= a && p.0 <= b)
            .map(|p| p.1)
            .collect();
        v.iter().sum::<f64>() / v.len().max(1) as f64
    }

    pub fn speed(&self) -> f64 {
        (self.front - MID) / self.time
    }
}

/// Column means (x, v_x, σ_xx) of the gathered state: particles within a quarter of the fine
/// spacing `dx` in x form a column (a column moves far less than that in the run).
fn columns(st: &State, dx: f64) -> Vec<(f64, f64, f64)> {
    let mut cols: std::collections::BTreeMap<i64, (f64, f64, f64, usize)> = Default::default();
    for i in 0..st.owned {
        let x = st.x[i][0];
        let e = cols
            .entry((x / (0.25 * dx)).round() as i64)
            .or_insert((0.0, 0.0, 0.0, 0));
        e.0 += x;
        e.1 += st.v[i][0];
        e.2 += st.s[i][0] - st.p[i];
        e.3 += 1;
    }
    let mut out: Vec<(f64, f64, f64)> = cols
        .values()
        .map(|c| (c.0 / c.3 as f64, c.1 / c.3 as f64, c.2 / c.3 as f64))
        .collect();
    out.sort_by(|a, b| a.0.total_cmp(&b.0));
    out
}

/// Run the bar with `grading` at fine spacing `dx`, its points beside each change relaxed by
/// the generator's `transition::relax` when `relaxed`, with multi-rate stepping up to
/// `time_levels` (0: single rate).
pub fn crossing(
    comm: &dyn Comm,
    grading: Grading,
    dx: f64,
    relaxed: bool,
    time_levels: u8,
    opts: &Options,
) -> Result<Crossing> {
    // Four rows of the coarsest spacing (Graded8 at 1 mm: 32 mm high, 32 fine rows).
    let height = 4.0 * 8.0 * dx;
    let mut layout = bar(grading, dx, height);
    let boundaries = lateral_symmetry(height);
    if relaxed {
        relax_transitions(&mut layout, &boundaries, RHO, opts);
    }
    let mine = share(layout, comm);
    let granite = Box::new(Elastic {
        name: "elastic_granite".into(),
        rho0: RHO,
        bulk: K,
        shear: G,
    });
    let c = speed();
    let mut run = run_config(RUN / c, boundaries, opts);
    run.time_levels = time_levels;
    let mut sim = Simulation::from_parts(comm, run, vec![granite], &mine, &[None])?;
    sim.set_velocity(|_, x| [if x[0] < MID { 0.5 * V0 } else { -0.5 * V0 }, 0.0]);
    let watch = timed_run(&mut sim, |_, _| {})?;
    let cols = columns(&sim.gather_sorted(), dx);
    // Kinetic + internal energy at the first and the last step.
    let energy = |t: &crate::solver::Totals| t.kinetic + t.internal;
    let energy = (
        energy(&watch.totals[0]),
        energy(watch.totals.last().unwrap()),
    );
    let threshold = -0.25 * V0;
    let mut front = MID;
    for w in cols.windows(2) {
        let (a, b) = (w[0].1, w[1].1);
        if w[0].0 > MID && a > threshold && b <= threshold {
            let t = (threshold - a) / (b - a);
            front = w[0].0 + t * (w[1].0 - w[0].0);
        }
    }
    Ok(Crossing {
        front,
        time: sim.time,
        profile: cols.iter().map(|c| (c.0, c.2)).collect(),
        energy,
        cost: watch.cost,
    })
}

/// Every `size`-th particle by id on each rank (the solver balances them into strips).
fn share(l: Layout, comm: &dyn Comm) -> Layout {
    let (rank, size) = (comm.rank() as u64, comm.size() as u64);
    let keep: Vec<usize> = (0..l.len()).filter(|&i| l.id[i] % size == rank).collect();
    let pick = |v: &[f64]| keep.iter().map(|&i| v[i]).collect::<Vec<f64>>();
    Layout {
        id: keep.iter().map(|&i| l.id[i]).collect(),
        x: keep.iter().map(|&i| l.x[i]).collect(),
        region: keep.iter().map(|&i| l.region[i]).collect(),
        material: keep.iter().map(|&i| l.material[i]).collect(),
        volume: pick(&l.volume),
        mass: pick(&l.mass),
        spacing: pick(&l.spacing),
        materials: l.materials.clone(),
    }
}

/// The graded-bar measures of one grading against the uniform bars.
pub struct GradedMeasures {
    pub reflected: f64,
    /// Largest |σ_xx − uniform bar's| / (ρ c_p v0/2) of a column within 10 of its spacings
    /// of a resolution change and 10 h behind the front (the stress noise a change leaves
    /// where it sits).
    pub interface_noise: f64,
    pub speed_error: f64,
    pub speed_bound: f64,
    /// None when the coarsest segment behind the front is shorter than 6 h.
    pub transmitted: Option<f64>,
    /// Relative energy change over the run, graded bar's minus the uniform bar's at dx (the
    /// leapfrog's start-up change is common to both).
    pub energy_change: f64,
    pub cost: Cost,
}

/// The uniform bars a graded bar is measured against: at its fine spacing and its coarsest.
pub struct UniformBars {
    pub fine: Crossing,
    pub coarse: Crossing,
}

pub fn uniform_bars(
    comm: &dyn Comm,
    grading: Grading,
    dx: f64,
    opts: &Options,
) -> Result<UniformBars> {
    Ok(UniformBars {
        fine: crossing(comm, Grading::Uniform, dx, true, 0, opts)?,
        coarse: crossing(
            comm,
            Grading::Uniform,
            grading.coarsest() * dx,
            true,
            0,
            opts,
        )?,
    })
}

pub fn measure(
    comm: &dyn Comm,
    grading: Grading,
    dx: f64,
    relaxed: bool,
    opts: &Options,
) -> Result<GradedMeasures> {
    let bars = uniform_bars(comm, grading, dx, opts)?;
    let g = crossing(comm, grading, dx, relaxed, 0, opts)?;
    Ok(measures_of(grading, dx, &bars, &g, opts))
}

/// The measures of the graded bar run `g` against the uniform `bars`.
pub fn measures_of(
    grading: Grading,
    dx: f64,
    bars: &UniformBars,
    g: &Crossing,
    opts: &Options,
) -> GradedMeasures {
    let (fine, coarse) = (&bars.fine, &bars.coarse);
    let c = speed();
    let sigma = RHO * c * 0.5 * V0;
    // The reflected wave has swept back (t − t_jump) c from the jump; keep 3 h clear of the
    // jump and of the reflected front's smear.
    let swept = g.time * c - (JUMP - MID);
    let margin = 3.0 * opts.h_over_dx * 2.0 * dx;
    let (a, b) = (JUMP - swept + margin, JUMP - margin);
    let reflected = (g.mean_stress(a, b) - fine.mean_stress(a, b)).abs() / sigma;
    // In the coarsest segment behind the front, 3 h clear of its start and of the front.
    let segments = grading.segments(dx);
    let last = segments.last().map_or(0.0, |s| s.0);
    let h_last = opts.h_over_dx * grading.coarsest() * dx;
    // Beyond the interface noise's reach (10 spacings, see below) as well.
    let s_last = grading.coarsest() * dx;
    // The front is smeared over ~10 h behind it: like `pwave`, keep to the half of the span
    // away from it.
    let ta = last + (3.0 * h_last).max(10.0 * s_last);
    let tb = 0.5 * (ta + g.front);
    let transmitted = (g.front > ta).then(|| relative(-g.mean_stress(ta, tb), sigma));
    let mut interface_noise: f64 = 0.0;
    for w in segments.windows(2) {
        let (x0, s_fine, s_coarse) = (w[1].0, w[0].1, w[1].1);
        for &(x, stress) in &g.profile {
            let s = if x < x0 { s_fine } else { s_coarse };
            // Behind the front's smear only (~10 h, as for the transmitted amplitude): the
            // front itself is smeared differently at each spacing.
            if (x - x0).abs() < 10.0 * s && x < g.front - 10.0 * opts.h_over_dx * s {
                let reference = fine.mean_stress(x - 0.5 * s, x + 0.5 * s);
                interface_noise = interface_noise.max((stress - reference).abs() / sigma);
            }
        }
    }
    GradedMeasures {
        reflected,
        interface_noise,
        speed_error: relative(g.speed(), c),
        speed_bound: relative(coarse.speed(), c) + relative(fine.speed(), c),
        transmitted,
        energy_change: {
            let change = |c: &Crossing| (c.energy.1 - c.energy.0) / c.energy.0;
            change(g) - change(fine)
        },
        cost: g.cost,
    }
}

/// Multi-rate (`time_levels` 3: the levels follow the spacings, 0 to 3 from the fine part out)
/// against single-rate stepping of the same graded bar: the largest difference of the
/// reflected amplitude, the transmitted speed and the transmitted amplitude (each in its own
/// normalisation).
pub fn multi_rate_difference(single: &GradedMeasures, multi: &GradedMeasures) -> f64 {
    let transmitted = match (single.transmitted, multi.transmitted) {
        (Some(a), Some(b)) => (a - b).abs(),
        _ => 0.0,
    };
    (single.reflected - multi.reflected)
        .abs()
        .max((single.speed_error - multi.speed_error).abs())
        .max(transmitted)
}

pub fn run(comm: &dyn Comm, level: usize, opts: &Options) -> Result<Vec<Record>> {
    let dx = SPACINGS[level];
    let mut out = Vec::new();
    for (grading, name) in [
        (Grading::Jump2, "graded P-wave 2:1"),
        (Grading::Graded8, "graded P-wave 8:1"),
    ] {
        let bars = uniform_bars(comm, grading, dx, opts)?;
        let single = crossing(comm, grading, dx, true, 0, opts)?;
        let m = measures_of(grading, dx, &bars, &single, opts);
        let problem = |what: &str| format!("{name} {what}");
        let bound = |what: &str| tolerance(&problem(what), level, opts);
        let rec = |what: &str, norm: &str, value: f64, error: f64, tolerance: f64| {
            let p = problem(what);
            record(
                Measure {
                    problem: &p,
                    norm,
                    value,
                    reference: 0.0,
                    error,
                    tolerance,
                },
                level,
                dx,
                m.cost,
                opts,
            )
        };
        out.push(rec(
            "reflection",
            "|mean σ_xx - uniform bar's| / (ρ c_p v0/2), swept fine part",
            m.reflected,
            m.reflected,
            bound("reflection"),
        ));
        out.push(rec(
            "transmitted speed",
            "|c - c_p| / c_p, within the uniform bars' errors at dx and the coarsest",
            m.speed_error,
            m.speed_error,
            m.speed_bound,
        ));
        out.push(rec(
            "interface noise",
            "max |σ_xx - uniform bar's| / (ρ c_p v0/2), columns within 10 spacings of a change",
            m.interface_noise,
            m.interface_noise,
            bound("interface noise"),
        ));
        if grading == Grading::Graded8 {
            let multi = crossing(comm, grading, dx, true, 3, opts)?;
            let mr = measures_of(grading, dx, &bars, &multi, opts);
            let difference = multi_rate_difference(&m, &mr);
            let p = problem("multi-rate");
            out.push(record(
                Measure {
                    problem: &p,
                    norm: "largest |multi-rate - single-rate| of the reflection, transmitted \
                           speed and transmitted amplitude above",
                    value: difference,
                    reference: 0.0,
                    error: difference,
                    tolerance: bound("multi-rate"),
                },
                level,
                dx,
                mr.cost,
                opts,
            ));
        }
        let Some(transmitted) = m.transmitted else {
            continue;
        };
        out.push(rec(
            "transmitted amplitude",
            "|σ_xx - (-ρ c_p v0/2)| / (ρ c_p v0/2), coarsest segment behind the front",
            transmitted,
            transmitted,
            bound("transmitted amplitude"),
        ));
    }
    Ok(out)
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The coarsest level against its bounds: the reflected wave and the transmitted speed
    /// pass; the 2:1 interface noise is within 1 % (measured 0.55 % on 2026-12-21, margin
    /// ×1.9) and at least 10 × below the unrelaxed bar's (25.6 %), and the relaxation and the
    /// renormalised strain rate change the energy balance by < 1e-4 of the uniform bar's
    /// (measured 2.3e-5).
    #[test]
    fn coarsest_level_passes_and_the_relaxation_removes_the_interface_noise() {
        let comm = crate::parallel::Serial;
        let opts = Options::default();
        let recs = run(&comm, 0, &opts).unwrap();
        let get = |name: &str| recs.iter().find(|r| r.problem == name).unwrap();
        for g in ["2:1", "8:1"] {
            let r = get(&format!("graded P-wave {g} reflection"));
            assert!(r.passed(), "{}: {} > {}", r.problem, r.error, r.tolerance);
            let r = get(&format!("graded P-wave {g} transmitted speed"));
            assert!(r.passed(), "{}: {} > {}", r.problem, r.error, r.tolerance);
        }
        let relaxed = measure(&comm, Grading::Jump2, SPACINGS[0], true, &opts).unwrap();
        let plain = measure(&comm, Grading::Jump2, SPACINGS[0], false, &opts).unwrap();
        assert!(
            relaxed.interface_noise < 1e-2,
            "{}",
            relaxed.interface_noise
        );
        assert!(
            plain.interface_noise > 10.0 * relaxed.interface_noise,
            "{} against {}",
            plain.interface_noise,
            relaxed.interface_noise
        );
        assert!(
            relaxed.energy_change.abs() < 1e-4,
            "{}",
            relaxed.energy_change
        );
    }

    #[test]
    fn bars_have_the_height_and_mass_of_the_uniform_bar() {
        let dx = 1e-3;
        let h = 32e-3;
        let mass = |l: &Layout| l.mass.iter().sum::<f64>();
        let u = bar(Grading::Uniform, dx, h);
        for g in [Grading::Jump2, Grading::Graded8] {
            let l = bar(g, dx, h);
            assert!((mass(&l) / mass(&u) - 1.0).abs() < 1e-12, "{g:?}");
            assert!(l.len() < u.len());
            // Every segment's top row is half its spacing below the top.
            for s in [dx, 2.0 * dx] {
                let top = (0..l.len())
                    .filter(|&i| l.spacing[i] == s)
                    .map(|i| l.x[i][1])
                    .fold(0.0, f64::max);
                assert!((top + 0.5 * s - h).abs() < 1e-12, "{g:?} {s}");
            }
        }
    }
}
