//! Verification and benchmark cases that are not rock scenes: bodies built directly as
//! particle sets (the colliding rubber rings and the cantilever plate of Gray, Monaghan &
//! Swift 2001).

use super::Simulation;
use crate::config::{Boundary, KernelKind, RunConfig};
use crate::generation::Layout;
use crate::geometry::Point;
use crate::materials::{Elastic, Material};
use crate::parallel::Comm;
use crate::Result;

/// Rubber of the rings benchmark: E = 1e7 Pa, ν = 0.3975, ρ = 1 kg/m³.
pub fn rubber() -> Elastic {
    let (e, nu) = (1e7, 0.3975);
    Elastic {
        name: "rubber".into(),
        rho0: 1.0,
        bulk: e / (3.0 * (1.0 - 2.0 * nu)),
        shear: e / (2.0 * (1.0 + nu)),
    }
}

/// Run parameters shared by the cases (Gray et al.: h = 1.5 dx, cubic spline, α = 1, β = 1).
pub fn case_run(end_time: f64, h_over_dx: f64, artificial_stress: f64) -> RunConfig {
    RunConfig {
        end_time,
        output_interval: end_time,
        cfl: 0.3,
        kernel: KernelKind::CubicSpline,
        h_over_dx,
        av_alpha: 1.0,
        av_beta: 1.0,
        artificial_stress,
        xsph: 0.0,
        kernel_correction: false,
        boundaries: Vec::<Boundary>::new(),
        gauges: Vec::new(),
        rebalance_threshold: 0.1,
        min_dt_fraction: 0.1,
    }
}

/// Square-lattice particles of spacing `dx` inside `inside`, over the box [lo, hi], with ids in
/// lattice order; this rank keeps every `size`-th (the solver balances them into strips).
fn lattice_body(
    comm: &dyn Comm,
    dx: f64,
    lo: Point,
    hi: Point,
    rho: f64,
    first_id: u64,
    inside: impl Fn(Point) -> bool,
    layout: &mut Layout,
) -> u64 {
    let nx = ((hi[0] - lo[0]) / dx).round() as usize;
    let ny = ((hi[1] - lo[1]) / dx).round() as usize;
    let mut id = first_id;
    for j in 0..ny {
        for i in 0..nx {
            let p = [lo[0] + (i as f64 + 0.5) * dx, lo[1] + (j as f64 + 0.5) * dx];
            if !inside(p) {
                continue;
            }
            if id as usize % comm.size() == comm.rank() {
                layout.id.push(id);
                layout.x.push(p);
                layout.region.push(0);
                layout.material.push(0);
                layout.volume.push(dx * dx);
                layout.mass.push(rho * dx * dx);
                layout.spacing.push(dx);
            }
            id += 1;
        }
    }
    id
}

/// The two rings: inner radius 3 cm, outer 4 cm, centres 2 × (4 cm + dx) apart on the x axis,
/// approaching each other at `speed` each. Ids of the left ring come first.
pub struct Rings {
    pub layout: Layout,
    /// Ids below this are the left ring.
    pub split_id: u64,
    pub speed: f64,
    pub centre: f64,
}

pub fn rings(comm: &dyn Comm, dx: f64) -> Rings {
    let (r_in, r_out) = (0.03, 0.04);
    let centre = r_out + dx;
    let mut layout = Layout {
        materials: vec!["rubber".into()],
        ..Default::default()
    };
    let ring = |c: f64| move |p: Point| (r_in..=r_out).contains(&(p[0] - c).hypot(p[1]));
    let split = lattice_body(
        comm,
        dx,
        [-centre - r_out, -r_out],
        [-centre + r_out, r_out],
        1.0,
        0,
        ring(-centre),
        &mut layout,
    );
    lattice_body(
        comm,
        dx,
        [centre - r_out, -r_out],
        [centre + r_out, r_out],
        1.0,
        split,
        ring(centre),
        &mut layout,
    );
    let c0 = (rubber().bulk / 1.0).sqrt();
    Rings {
        layout,
        split_id: split,
        speed: 0.059 * c0,
        centre,
    }
}

/// A rings simulation ready to run (each ring moving towards the other).
pub fn rings_simulation<'c>(
    comm: &'c dyn Comm,
    dx: f64,
    end_time: f64,
    artificial_stress: f64,
) -> Result<(Simulation<'c>, Rings)> {
    let r = rings(comm, dx);
    let materials: Vec<Box<dyn Material>> = vec![Box::new(rubber())];
    let mut sim = Simulation::from_parts(
        comm,
        case_run(end_time, 1.5, artificial_stress),
        materials,
        &r.layout,
        &[None],
    )?;
    let (split, v) = (r.split_id, r.speed);
    sim.set_velocity(|id, _| if id < split { [v, 0.0] } else { [-v, 0.0] });
    Ok((sim, r))
}

/// Size of the largest group of particles linked by gaps below `link` (a body that tore or
/// clumped falls apart into several groups).
pub fn largest_cluster(x: &[Point], link: f64) -> usize {
    let n = x.len();
    let ids: Vec<u64> = (0..n as u64).collect();
    let nl = crate::neighbours::NeighbourList::build(x, &ids, n, link);
    let mut seen = vec![false; n];
    let mut best = 0;
    for s in 0..n {
        if seen[s] {
            continue;
        }
        let mut stack = vec![s];
        seen[s] = true;
        let mut size = 0;
        while let Some(i) = stack.pop() {
            size += 1;
            for &j in nl.of(i) {
                let j = j as usize;
                if !seen[j] {
                    seen[j] = true;
                    stack.push(j);
                }
            }
        }
        best = best.max(size);
    }
    best
}
