//! Verification and benchmark cases that are not rock scenes: bodies built directly as
//! particle sets (the colliding rubber rings and the cantilever plate of Gray, Monaghan &
//! Swift 2001).

use super::state::State;
use super::Simulation;
use crate::config::{Boundary, BoundaryKind, KernelKind, RunConfig, Side};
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
    (lo, hi): (Point, Point),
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
        ([-centre - r_out, -r_out], [-centre + r_out, r_out]),
        1.0,
        0,
        ring(-centre),
        &mut layout,
    );
    lattice_body(
        comm,
        dx,
        ([centre - r_out, -r_out], [centre + r_out, r_out]),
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

/// How a rings run ended.
#[derive(Clone, Copy, Debug)]
pub struct RingsOutcome {
    /// Mean x velocity of the left ring over its initial speed (negative = bounced back).
    pub rebound: f64,
    /// Largest linked group (gaps below 1.5 dx) of each ring over its particle count.
    pub intact: [f64; 2],
}

/// The outcome of the rings simulation `sim` of `rings` at spacing `dx` (collective).
pub fn rings_outcome(sim: &Simulation, rings: &Rings, dx: f64) -> RingsOutcome {
    let st = sim.gather_sorted();
    let left: Vec<usize> = (0..st.owned)
        .filter(|&i| st.id[i] < rings.split_id)
        .collect();
    let right: Vec<usize> = (0..st.owned)
        .filter(|&i| st.id[i] >= rings.split_id)
        .collect();
    let vx = left.iter().map(|&i| st.v[i][0]).sum::<f64>() / left.len() as f64;
    let intact = |set: &[usize]| {
        let x: Vec<Point> = set.iter().map(|&i| st.x[i]).collect();
        largest_cluster(&x, 1.5 * dx) as f64 / set.len() as f64
    };
    RingsOutcome {
        rebound: vx / rings.speed,
        intact: [intact(&left), intact(&right)],
    }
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

/// Linear-elastic granite (K = 47.2 GPa, G = 24.9 GPa, ρ = 2773 kg/m³, as `elastic_granite`).
pub fn elastic_granite() -> Elastic {
    Elastic {
        name: "elastic_granite".into(),
        rho0: 2773.0,
        bulk: 47.2e9,
        shear: 24.9e9,
    }
}

/// Result of the plane P-wave case against its analytic values.
#[derive(Clone, Copy, Debug)]
pub struct PWave {
    pub front_speed: f64,
    pub analytic_speed: f64,
    /// Mean σ_xx behind the front and ρ c_p Δv.
    pub stress: f64,
    pub analytic_stress: f64,
    pub particles: u64,
    pub steps: u64,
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

/// Two halves of a 160 mm granite bar (6 particles wide, symmetry planes on the long sides:
/// uniaxial strain) moving at ±1 m/s launch compressive plane waves from the centre; behind
/// each front the bar rests at σ_xx = −ρ c_p · 1 m/s. Measured after the fronts have run 30 %
/// of the bar length.
pub fn p_wave(comm: &dyn Comm, dx: f64) -> Result<PWave> {
    p_wave_with(comm, dx, 1.0)
}

/// Symmetry planes at y = 0 and y = width: a strip becomes a uniaxial-strain bar.
pub fn lateral_symmetry(width: f64) -> Vec<Boundary> {
    let plane = |side, position| Boundary {
        side,
        kind: BoundaryKind::Symmetry,
        position,
    };
    vec![plane(Side::Bottom, 0.0), plane(Side::Top, width)]
}

/// The P-wave case with artificial viscosity α (β = 2α).
pub fn p_wave_with(comm: &dyn Comm, dx: f64, av_alpha: f64) -> Result<PWave> {
    let g = elastic_granite();
    let c = ((g.bulk + 4.0 / 3.0 * g.shear) / g.rho0).sqrt();
    let (nx, ny) = ((0.16 / dx).round() as usize, 6);
    let (length, width) = (nx as f64 * dx, ny as f64 * dx);
    let mut layout = Layout {
        materials: vec![g.name.clone()],
        ..Default::default()
    };
    lattice_body(
        comm,
        dx,
        ([0.0, 0.0], [length, width]),
        g.rho0,
        0,
        |_| true,
        &mut layout,
    );
    let mut run = case_run(0.3 * length / c, 1.2, 0.0);
    run.av_alpha = av_alpha;
    run.av_beta = 2.0 * av_alpha;
    run.boundaries = lateral_symmetry(width);
    let rho0 = g.rho0;
    let mut sim = Simulation::from_parts(comm, run, vec![Box::new(g)], &layout, &[None])?;
    let mid = 0.5 * length;
    sim.set_velocity(|_, x| [if x[0] < mid { 1.0 } else { -1.0 }, 0.0]);
    sim.run_to_end(|_, _| {})?;
    // Right-going front on the middle row: where v_x falls through −1/2 m/s.
    let (half, stress) = p_wave_front(&sim.gather_sorted(), nx, ny / 2, mid, -0.5);
    Ok(PWave {
        front_speed: half / sim.time,
        analytic_speed: c,
        stress,
        analytic_stress: -rho0 * c,
        particles: sim.particles(),
        steps: sim.step,
    })
}

/// Result of the cantilever plate case.
#[derive(Clone, Copy, Debug)]
pub struct Plate {
    pub period: f64,
    pub analytic_period: f64,
    pub particles: u64,
    pub steps: u64,
}

/// Cantilever plate (Gray, Monaghan & Swift 2001): length L = 0.2 m, thickness H = 0.02 m,
/// E = 2 MPa, ν = 0.3975, ρ = 1000 kg/m³, clamped over 3 dx behind x = 0, started in its first
/// bending mode with tip speed `tip_speed`. The period (from the tip's velocity zero
/// crossings) against thin-plate theory ω² = E H² k⁴ / (12 ρ (1 − ν²)), k L = 1.875.
pub fn plate(
    comm: &dyn Comm,
    dx: f64,
    tip_speed: f64,
    periods: f64,
    kernel_correction: bool,
) -> Result<Plate> {
    use crate::config::{BoundaryKind, Side};
    let (l, h, e, nu, rho): (f64, f64, f64, f64, f64) = (0.2, 0.02, 2e6, 0.3975, 1000.0);
    let k = 1.875 / l;
    let omega = (e * h * h * k.powi(4) / (12.0 * rho * (1.0 - nu * nu))).sqrt();
    let analytic_period = std::f64::consts::TAU / omega;
    let clamp = 3.0 * dx;
    let mut layout = Layout {
        materials: vec!["plate".into()],
        ..Default::default()
    };
    lattice_body(
        comm,
        dx,
        ([-clamp, -0.5 * h], [l, 0.5 * h]),
        rho,
        0,
        |_| true,
        &mut layout,
    );
    let material = Elastic {
        name: "plate".into(),
        rho0: rho,
        bulk: e / (3.0 * (1.0 - 2.0 * nu)),
        shear: e / (2.0 * (1.0 + nu)),
    };
    let mut run = case_run(periods * analytic_period, 1.5, 0.3);
    run.kernel_correction = kernel_correction;
    // The fixed layer reaches 2h = 3 dx from the clamp's back: exactly the clamp.
    run.boundaries = vec![Boundary {
        side: Side::Left,
        kind: BoundaryKind::Fixed,
        position: -clamp,
    }];
    let mut sim = Simulation::from_parts(comm, run, vec![Box::new(material)], &layout, &[None])?;
    let kl = 1.875f64;
    let shape = |x: f64| {
        let a = (kl.cos() + kl.cosh()) / (kl.sin() + kl.sinh());
        let kx = k * x;
        (kx.cos() - kx.cosh()) - a * (kx.sin() - kx.sinh())
    };
    let tip = shape(l);
    sim.set_velocity(|_, x| {
        if x[0] > 0.0 {
            [0.0, tip_speed * shape(x[0]) / tip]
        } else {
            [0.0, 0.0]
        }
    });
    // The tip particle: largest x on the mid-line (ids are in lattice order on every rank).
    let nx = ((l + clamp) / dx).round() as u64;
    let ny = (h / dx).round() as u64;
    let tip_id = (ny / 2) * nx + nx - 1;
    let mut crossings = Vec::new();
    let mut last = tip_speed.signum();
    while sim.time < sim.run.end_time {
        sim.step()?;
        let st = &sim.state;
        let local: Vec<f64> = (0..st.owned)
            .filter(|&i| st.id[i] == tip_id)
            .map(|i| st.v[i][1])
            .collect();
        let v = comm.all_gather_f64(&local).concat()[0];
        if v != 0.0 && v.signum() != last {
            crossings.push(sim.time);
            last = v.signum();
        }
    }
    // Successive zero crossings of the velocity are half a period apart.
    let period = if crossings.len() >= 2 {
        2.0 * (crossings[crossings.len() - 1] - crossings[0]) / (crossings.len() - 1) as f64
    } else {
        f64::NAN
    };
    Ok(Plate {
        period,
        analytic_period,
        particles: sim.particles(),
        steps: sim.step,
    })
}
