//! The vibrating bar of `energy` on a graded layout: the same free-free bar (first
//! longitudinal mode v = v0 cos(π x / L), three quarters of a period, the same fine spacing
//! dx per level) with its middle part, x in [32, 68] mm, at 2 dx. Its points beside the two
//! changes of spacing are relaxed by the generator's `transition::relax` (positions and
//! volumes, masses at the reference density), as `graded` lays its bars.
//!
//! Why the middle: the free ends stay at dx, so their surface layer is the uniform bar's and
//! only the changes of spacing differ; the layout is symmetric about L/2 like the mode; the
//! changes sit where the strain is 0.84 of its peak and the velocity 0.54 of v0, and the
//! coarse part carries 65 % of the strain energy. The ends of the coarse part are whole
//! numbers of 2 dx at every level (4 mm at level 0).
//!
//! Measured: the drift max |E(t) − E0| / E_kin0 over the run (E = kinetic + internal; E0 the
//! discrete initial kinetic energy Σ ½ m v², equal to ¼ ρ A L v0² on the uniform lattice) of
//! the graded bar and of the uniform bar at dx, and the same for the graded bar as laid (the
//! nested lattices without the relaxation). Bound (`verify::tolerances`, "graded energy,
//! elastic bar 2:1"): graded drift ≤ 2 × uniform drift at each level, issue 13's acceptance
//! target; the record's error is the ratio.

use super::energy::{G, K, LENGTH, RHO, ROWS, SPACINGS, V0};
use super::setup::{
    lateral_symmetry, relax_transitions, run_config, segmented_bar, timed_run, LayoutBuilder,
};
use super::{record, Cost, Measure, Options, Record};
use crate::generation::transition::TransitionReport;
use crate::layout::Layout;
use crate::materials::Elastic;
use crate::parallel::Comm;
use crate::solver::Simulation;
use crate::Result;

/// The coarse middle part.
pub const COARSE: (f64, f64) = (0.032, 0.068);

/// Which layout of the bar.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Bar {
    /// dx everywhere (the `energy` bar).
    Uniform,
    /// 2 dx in the middle, the nested lattices as laid.
    AsLaid,
    /// 2 dx in the middle, relaxed beside the changes.
    Relaxed,
}

/// Segments (start, end, spacing) along x.
fn segments(bar: Bar, dx: f64) -> Vec<(f64, f64, f64)> {
    match bar {
        Bar::Uniform => vec![(0.0, LENGTH, dx)],
        Bar::AsLaid | Bar::Relaxed => vec![
            (0.0, COARSE.0, dx),
            (COARSE.0, COARSE.1, 2.0 * dx),
            (COARSE.1, LENGTH, dx),
        ],
    }
}

/// Height of the bar at fine spacing dx: `ROWS` rows of dx, `ROWS / 2` of 2 dx.
fn height(dx: f64) -> f64 {
    ROWS as f64 * dx
}

/// Square-lattice segments of cell-centred particles, all of the bar's height.
fn layout(bar: Bar, dx: f64) -> Layout {
    segmented_bar("elastic_granite", &segments(bar, dx), height(dx), RHO)
}

/// What one bar run measured.
#[derive(Clone, Copy, Debug)]
pub struct Drift {
    /// max |E(t) − E0| / E_kin0 over the run.
    pub drift: f64,
    /// Σ ½ m v² at the start.
    pub kinetic0: f64,
    /// The relaxation's report (default for the uniform and as-laid bars).
    pub relaxation: TransitionReport,
    pub cost: Cost,
}

/// Run `bar` at fine spacing `dx` for three quarters of a period.
pub fn drift(comm: &dyn Comm, bar: Bar, dx: f64, opts: &Options) -> Result<Drift> {
    let mut l = layout(bar, dx);
    let boundaries = lateral_symmetry(height(dx));
    let mut relaxation = TransitionReport::default();
    if bar == Bar::Relaxed {
        relaxation = relax_transitions(&mut l, &boundaries, RHO, opts);
    }
    let mut b = LayoutBuilder::new(&["elastic_granite"], dx);
    b.layout = l;
    let mine = b.share(comm);
    let granite = Box::new(Elastic {
        name: "elastic_granite".into(),
        rho0: RHO,
        bulk: K,
        shear: G,
    });
    let c_p = ((K + 4.0 * G / 3.0) / RHO).sqrt();
    let run = run_config(1.5 * LENGTH / c_p, boundaries, opts);
    let mut sim = Simulation::from_parts(comm, run, vec![granite], &mine, &[None])?;
    sim.set_velocity(|_, x| [V0 * (std::f64::consts::PI * x[0] / LENGTH).cos(), 0.0]);
    // The gathered state is id-sorted: the same sum on every rank count.
    let st = sim.gather_sorted();
    let kinetic0: f64 = (0..st.owned)
        .map(|i| 0.5 * st.mass[i] * (st.v[i][0].powi(2) + st.v[i][1].powi(2)))
        .sum();
    let watch = timed_run(&mut sim, |_, _| {})?;
    let drift = watch
        .totals
        .iter()
        .map(|t| (t.kinetic + t.internal - kinetic0).abs() / kinetic0)
        .fold(0.0, f64::max);
    Ok(Drift {
        drift,
        kinetic0,
        relaxation,
        cost: watch.cost,
    })
}

/// The three bars at one level.
pub struct Drifts {
    pub uniform: Drift,
    pub as_laid: Drift,
    pub relaxed: Drift,
}

pub fn drifts(comm: &dyn Comm, dx: f64, opts: &Options) -> Result<Drifts> {
    Ok(Drifts {
        uniform: drift(comm, Bar::Uniform, dx, opts)?,
        as_laid: drift(comm, Bar::AsLaid, dx, opts)?,
        relaxed: drift(comm, Bar::Relaxed, dx, opts)?,
    })
}

/// Problem name of the relaxed and the as-laid record.
pub const RELAXED: &str = "graded energy, elastic bar 2:1";
pub const AS_LAID: &str = "graded energy, elastic bar 2:1 as laid";

pub fn run(comm: &dyn Comm, level: usize, opts: &Options) -> Result<Vec<Record>> {
    let dx = SPACINGS[level];
    let d = drifts(comm, dx, opts)?;
    let rec = |problem: &str, g: &Drift| {
        let ratio = g.drift / d.uniform.drift;
        record(
            Measure {
                problem,
                norm: "max |E - E_0| / E_kin0 over 3/4 period, graded bar's over the uniform \
                       bar's at dx (value: graded, reference: uniform)",
                value: g.drift,
                reference: d.uniform.drift,
                error: ratio,
                tolerance: super::tolerances::tolerance(problem, level, opts),
            },
            level,
            dx,
            g.cost,
            opts,
        )
    };
    Ok(vec![rec(RELAXED, &d.relaxed), rec(AS_LAID, &d.as_laid)])
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Level 0 (2 mm): the relaxation converged (60 points moved, h |s| 0.095 → 8e-10) and
    /// the relaxed bar's drift is within 2× the uniform bar's (measured 1.84e-3 against
    /// 1.26e-3, ratio 1.46) and within 10 % of the as-laid bar's (measured 1.79e-3, 2.6 %
    /// apart: the relaxation does not change the drift).
    #[test]
    fn graded_bar_drift_is_within_twice_the_uniform_bars_at_level_0() {
        let comm = crate::parallel::Serial;
        let opts = Options::default();
        let d = drifts(&comm, SPACINGS[0], &opts).unwrap();
        let r = &d.relaxed.relaxation;
        assert!(
            r.mobile > 0 && r.residual_before > 0.05 && r.residual_after < 1e-8,
            "{r:?}"
        );
        let ratio = d.relaxed.drift / d.uniform.drift;
        assert!(
            ratio <= 2.0,
            "{} against {}",
            d.relaxed.drift,
            d.uniform.drift
        );
        let apart = (d.relaxed.drift / d.as_laid.drift - 1.0).abs();
        assert!(
            apart < 0.1,
            "{} against {}",
            d.relaxed.drift,
            d.as_laid.drift
        );
        let recs = run(&comm, 0, &opts).unwrap();
        assert_eq!(recs.len(), 2);
        assert!(recs.iter().all(|r| r.passed()), "{recs:#?}");
    }

    #[test]
    fn graded_bar_has_the_uniform_bars_mass_and_whole_coarse_cells() {
        for &dx in &SPACINGS {
            let mass = |l: &Layout| l.mass.iter().sum::<f64>();
            let (u, g) = (layout(Bar::Uniform, dx), layout(Bar::AsLaid, dx));
            assert!((mass(&g) / mass(&u) - 1.0).abs() < 1e-12, "{dx}");
            let coarse = (0..g.len()).filter(|&i| g.spacing[i] > dx).count();
            let expected = ((COARSE.1 - COARSE.0) / (2.0 * dx)) * (ROWS / 2) as f64;
            assert_eq!(coarse as f64, expected, "{dx}");
            // The coarse part's cells end on its bounds.
            let right = (0..g.len())
                .filter(|&i| g.spacing[i] > dx)
                .map(|i| g.x[i][0])
                .fold(0.0, f64::max);
            assert!((right + dx - COARSE.1).abs() < 1e-12, "{dx}: {right}");
        }
    }
}
