//! Colliding rubber rings (Gray, Monaghan & Swift 2001): E = 1e7 Pa, ν = 0.3975, ρ = 1 kg/m³,
//! radii 3 and 4 cm, h = 1.5 dx, each ring moving at 0.059 c0 towards the other. With the
//! artificial stress (ε = 0.3, n = 4) the rings bounce off intact; without it the tensile
//! instability tears them apart. The two rings are two materials with the same constants, so
//! that interpenetration can be counted.
//!
//! Fragmentation, measured: particles of a ring linked when closer than 1.5 dx; the share of
//! particles outside the largest linked cluster of their ring is the broken-off share.

use super::setup::{elastic, interpenetrated, run_config, timed_run, LayoutBuilder};
use super::{record, Measure, Options, Record};
use crate::neighbours::NeighbourList;
use crate::parallel::Comm;
use crate::solver::Simulation;
use crate::Result;

const E: f64 = 1e7;
const NU: f64 = 0.3975;
const RHO: f64 = 1.0;
const R_IN: f64 = 0.03;
const R_OUT: f64 = 0.04;
pub const SPACINGS: [f64; 3] = [2e-3, 1e-3, 0.5e-3];

/// Bulk sound speed c0 = √(K/ρ).
pub fn c0() -> f64 {
    (E / (3.0 * (1.0 - 2.0 * NU)) / RHO).sqrt()
}

/// What a ring collision ended with.
pub struct Outcome {
    pub broken_share: f64,
    /// Mean x-velocity of the left ring at the end over its initial speed (negative: bounced).
    pub rebound: f64,
    pub interpenetrated: usize,
    pub dt_ratio: f64,
    pub energy_error: f64,
    pub cost: super::Cost,
}

pub fn collide(comm: &dyn Comm, dx: f64, artificial_stress: f64) -> Result<Outcome> {
    let opts = Options {
        h_over_dx: 1.5,
        ..Options::default()
    };
    let gap = 2.0 * dx;
    let xc = R_OUT + 0.5 * gap;
    let mut b = LayoutBuilder::new(&["ring_left", "ring_right"], dx);
    for (m, c) in [(0u16, -xc), (1u16, xc)] {
        let lo = [c - R_OUT, -R_OUT];
        let hi = [c + R_OUT, R_OUT];
        b.fill(lo, hi, m, m, RHO, |p| {
            let r = (p[0] - c).hypot(p[1]);
            (R_IN..R_OUT).contains(&r)
        });
    }
    let v = 0.059 * c0();
    // Closing the gap, about two contact times (~ 2 R_OUT / v · 0.6), then apart again.
    let end = (gap / (2.0 * v)) + 1.6 * R_OUT / v;
    let mut run = run_config(end, Vec::new(), &opts);
    run.artificial_stress = artificial_stress;
    let mats = vec![
        elastic("ring_left", E, NU, RHO),
        elastic("ring_right", E, NU, RHO),
    ];
    let layout = b.layout;
    let mut sim = Simulation::from_parts(comm, run, mats, &layout, &[None, None])?;
    sim.set_velocity(|_, x| [if x[0] < 0.0 { v } else { -v }, 0.0]);
    let watch = timed_run(&mut sim, |_, _| {})?;
    let kinetic0 = 0.5 * RHO * layout.volume.iter().sum::<f64>() * v * v;
    let st = sim.gather_sorted();
    let n = st.owned;
    let list = NeighbourList::build(&st.x, &st.id, n, 1.5 * dx);
    // Union-find over same-material links.
    let mut parent: Vec<usize> = (0..n).collect();
    fn root(p: &mut [usize], mut i: usize) -> usize {
        while p[i] != i {
            p[i] = p[p[i]];
            i = p[i];
        }
        i
    }
    for i in 0..n {
        for &j in list.of(i) {
            let j = j as usize;
            if j < n && st.material[j] == st.material[i] {
                let (a, b) = (root(&mut parent, i), root(&mut parent, j));
                parent[a] = b;
            }
        }
    }
    let mut broken = 0;
    for m in 0..2u16 {
        let mut sizes = std::collections::HashMap::new();
        let members: Vec<usize> = (0..n).filter(|&i| st.material[i] == m).collect();
        for &i in &members {
            *sizes.entry(root(&mut parent, i)).or_insert(0usize) += 1;
        }
        broken += members.len() - sizes.values().copied().max().unwrap_or(0);
    }
    let left: Vec<usize> = (0..n).filter(|&i| st.material[i] == 0).collect();
    let vx = left.iter().map(|&i| st.v[i][0]).sum::<f64>() / left.len() as f64;
    Ok(Outcome {
        broken_share: broken as f64 / n as f64,
        rebound: vx / v,
        interpenetrated: interpenetrated(&sim, dx),
        dt_ratio: watch.dt_ratio,
        energy_error: watch.energy_error(kinetic0),
        cost: watch.cost,
    })
}

pub fn run(comm: &dyn Comm, level: usize) -> Result<Vec<Record>> {
    let dx = SPACINGS[level];
    let opts = Options {
        h_over_dx: 1.5,
        ..Options::default()
    };
    let with = collide(comm, dx, 0.3)?;
    let without = collide(comm, dx, 0.0)?;
    // Intact and bounced: the broken-off share, or infinite when the rings did not bounce
    // or interpenetrate.
    let ok = with.rebound < 0.0 && with.interpenetrated == 0;
    Ok(vec![
        record(
            Measure {
                problem: "rings with artificial stress: broken-off share",
                norm: "share of particles outside their ring's largest cluster (must bounce)",
                value: with.broken_share,
                reference: 0.0,
                error: if ok { with.broken_share } else { f64::INFINITY },
                tolerance: 0.01,
            },
            level,
            dx,
            with.cost,
            &opts,
        ),
        record(
            Measure {
                problem: "rings without artificial stress: intact share",
                norm: "1 - broken-off share (must fragment: below the bound)",
                value: without.broken_share,
                reference: 0.0,
                error: 1.0 - without.broken_share,
                tolerance: 0.99,
            },
            level,
            dx,
            without.cost,
            &Options {
                h_over_dx: 1.5,
                ..Options::default()
            },
        ),
    ])
}
