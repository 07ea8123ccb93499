//! Colliding rubber rings (Gray, Monaghan & Swift 2001): E = 1e7 Pa, ν = 0.3975, ρ = 1 kg/m³,
//! radii 3 and 4 cm, h = 1.5 dx, each ring moving at 0.059 c0 towards the other. With the
//! artificial stress (ε = 0.3, n = 4) the rings bounce off intact; without it the tensile
//! instability tears them apart. The two rings are two materials with the same constants, so
//! that interpenetration can be counted.
//!
//! Fragmentation, measured: particles of a ring linked when closer than 1.5 dx; the share of
//! particles outside the largest linked cluster of their ring is the broken-off share.

use super::setup::{elastic, interpenetrated, run_config, timed_run, LayoutBuilder};
use super::tolerances::tolerance;
use super::{record, Measure, Options, Record};
use crate::config::RunConfig;
use crate::layout::Layout;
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

/// The two rings at spacing `dx`: square-lattice particles between the radii, centres
/// 2 (R_OUT + dx) apart on the x axis (a gap of 2 dx), the left ring material 0 and the right
/// one material 1; this rank's share of them (see [`LayoutBuilder::share`]).
pub struct Rings {
    pub layout: Layout,
    /// The speed of each ring towards the other.
    pub speed: f64,
    /// The suite's end time: closing the gap, about two contact times (~ 2 R_OUT / v · 0.6),
    /// then apart again.
    pub end_time: f64,
}

pub fn rings(comm: &dyn Comm, dx: f64) -> Rings {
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
    Rings {
        layout: b.share(comm),
        speed: v,
        end_time: (gap / (2.0 * v)) + 1.6 * R_OUT / v,
    }
}

/// A rings simulation to `end_time` with artificial stress ε = `artificial_stress` (h = 1.5
/// dx), each ring moving towards the other.
pub fn rings_simulation<'c>(
    comm: &'c dyn Comm,
    dx: f64,
    end_time: f64,
    artificial_stress: f64,
) -> Result<(Simulation<'c>, Rings)> {
    let mut run = run_config(end_time, Vec::new(), &options());
    run.sph.artificial_stress = artificial_stress;
    colliding(comm, run, rings(comm, dx))
}

/// The two rings of `r` under `run`, each moving towards the other at `r.speed`.
fn colliding<'c>(comm: &'c dyn Comm, run: RunConfig, r: Rings) -> Result<(Simulation<'c>, Rings)> {
    let mats = vec![
        elastic("ring_left", E, NU, RHO),
        elastic("ring_right", E, NU, RHO),
    ];
    let mut sim = Simulation::from_parts(comm, run, mats, &r.layout, &[None, None])?;
    let v = r.speed;
    sim.set_velocity(|_, x| [if x[0] < 0.0 { v } else { -v }, 0.0]);
    Ok((sim, r))
}

/// The rings as PySPH 1.0b2's example sets them up (pysph/examples/solid_mech/rings.py), for
/// the side-by-side comparison of `./run peers`: the same material and ring speed (0.059 c0),
/// ring centres at x = ∓[`PEER_CENTRE`] whatever the spacing (a 2 mm gap between the outer
/// radii), lattice nodes at the centre plus (i dx, j dx) with R_IN² ≤ r² < R_OUT² (numpy's
/// `mgrid` over [−R_OUT, R_OUT)), h = 1.5 dx, cubic spline, and its `ElasticSolidsScheme`
/// defaults: viscosity α = β = 1, artificial stress ε = 0.3 (n = 4), XSPH ε = 0.5. What
/// differs is the time integration: blastsph's leapfrog at its CFL step, PySPH's predictor–
/// corrector at dt = 1e-8 s. The left ring is material 0, the right one material 1 (equal
/// constants, so their pairs are ordinary SPH pairs).
pub fn peer_rings(comm: &dyn Comm, dx: f64) -> Rings {
    let mut b = LayoutBuilder::new(&["ring_left", "ring_right"], dx);
    // numpy's count for mgrid[-R_OUT:R_OUT:dx]: ceil((stop − start) / step).
    let n = ((R_OUT - -R_OUT) / dx).ceil() as i64;
    for (m, c) in [(0u16, -PEER_CENTRE), (1u16, PEER_CENTRE)] {
        for i in 0..n {
            for j in 0..n {
                let (px, py) = (-R_OUT + i as f64 * dx, -R_OUT + j as f64 * dx);
                let d = px * px + py * py;
                if (R_IN * R_IN..R_OUT * R_OUT).contains(&d) {
                    b.push([c + px, py], m, m, RHO);
                }
            }
        }
    }
    let v = 0.059 * c0();
    Rings {
        layout: b.share(comm),
        speed: v,
        end_time: 180e-6,
    }
}

/// Ring centres of PySPH's example: x = ∓0.041 m.
pub const PEER_CENTRE: f64 = 0.041;

/// A simulation of [`peer_rings`] to `end_time`, each ring moving towards the other.
pub fn peer_simulation<'c>(
    comm: &'c dyn Comm,
    dx: f64,
    end_time: f64,
) -> Result<(Simulation<'c>, Rings)> {
    let mut run = run_config(end_time, Vec::new(), &options());
    run.sph.av_alpha = 1.0;
    run.sph.av_beta = 1.0;
    run.sph.artificial_stress = 0.3;
    run.sph.xsph = 0.5;
    colliding(comm, run, peer_rings(comm, dx))
}

/// Mean x velocity of the left ring (material 0) over the ring speed `speed` (collective).
pub fn left_ring_vx(sim: &Simulation, speed: f64) -> f64 {
    let st = sim.state();
    let left: Vec<f64> = (0..st.owned)
        .filter(|&i| st.material[i] == 0)
        .map(|i| st.v[i][0])
        .collect();
    let count = sim.comm.sum_u64(&[left.len() as u64])[0];
    sim.comm.sum_f64(&left) / count.max(1) as f64 / speed
}

/// The run options of the rings: the suite's defaults with h = 1.5 dx (Gray et al.).
fn options() -> Options {
    Options {
        h_over_dx: 1.5,
        ..Options::default()
    }
}

/// How a rings run ended (collective).
#[derive(Clone, Copy, Debug)]
pub struct RingsOutcome {
    /// Mean x velocity of the left ring over its initial speed (negative: bounced back).
    pub rebound: f64,
    /// Each ring's largest linked group (gaps below 1.5 dx) over its particle count.
    pub intact: [f64; 2],
    /// The particles outside their ring's largest linked group over all particles.
    pub broken_share: f64,
}

pub fn rings_outcome(sim: &Simulation, rings: &Rings, dx: f64) -> RingsOutcome {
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
    let mut intact = [0.0; 2];
    for m in 0..2u16 {
        let mut sizes = std::collections::HashMap::new();
        let members: Vec<usize> = (0..n).filter(|&i| st.material[i] == m).collect();
        for &i in &members {
            *sizes.entry(root(&mut parent, i)).or_insert(0usize) += 1;
        }
        let largest = sizes.values().copied().max().unwrap_or(0);
        broken += members.len() - largest;
        intact[m as usize] = largest as f64 / members.len() as f64;
    }
    let left: Vec<usize> = (0..n).filter(|&i| st.material[i] == 0).collect();
    let vx = left.iter().map(|&i| st.v[i][0]).sum::<f64>() / left.len() as f64;
    RingsOutcome {
        rebound: vx / rings.speed,
        intact,
        broken_share: broken as f64 / n as f64,
    }
}

pub fn collide(comm: &dyn Comm, dx: f64, artificial_stress: f64) -> Result<Outcome> {
    let end = rings(comm, dx).end_time;
    let (mut sim, rings) = rings_simulation(comm, dx, end, artificial_stress)?;
    let watch = timed_run(&mut sim, |_, _| {})?;
    let v = rings.speed;
    let volume = sim.comm.sum_f64(&[rings.layout.volume.iter().sum::<f64>()]);
    let kinetic0 = 0.5 * RHO * volume * v * v;
    let outcome = rings_outcome(&sim, &rings, dx);
    Ok(Outcome {
        broken_share: outcome.broken_share,
        rebound: outcome.rebound,
        interpenetrated: interpenetrated(&sim, dx),
        dt_ratio: watch.dt_ratio,
        energy_error: watch.energy_error(kinetic0),
        cost: watch.cost,
    })
}

pub fn run(comm: &dyn Comm, level: usize) -> Result<Vec<Record>> {
    let dx = SPACINGS[level];
    let opts = options();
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
                tolerance: tolerance(
                    "rings with artificial stress: broken-off share",
                    level,
                    &opts,
                ),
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
                tolerance: tolerance(
                    "rings without artificial stress: intact share",
                    level,
                    &opts,
                ),
            },
            level,
            dx,
            without.cost,
            &opts,
        ),
    ])
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::parallel::Serial;

    #[test]
    fn the_peer_rings_are_pysphs_particles() {
        // numpy's mgrid[-0.04:0.04:dx] with 0.03² <= r² < 0.04², two rings: the counts the
        // example's own construction gives (17,592 at its 0.5 mm).
        for (dx, count) in [(0.5e-3, 17_592), (1e-3, 4_416), (0.25e-3, 70_320)] {
            let r = peer_rings(&Serial, dx);
            assert_eq!(r.layout.len(), count, "dx {dx}");
            // The left ring's rightmost particle: its centre plus the last node below R_OUT.
            let right_edge = r
                .layout
                .x
                .iter()
                .zip(&r.layout.material)
                .filter(|(_, &m)| m == 0)
                .map(|(x, _)| x[0])
                .fold(f64::MIN, f64::max);
            assert!((right_edge - (-PEER_CENTRE + R_OUT - dx)).abs() < 1e-12);
        }
        assert!((peer_rings(&Serial, 1e-3).speed / c0() - 0.059).abs() < 1e-15);
    }
}
