//! Elastic verification of the solver core: energy conservation, neighbour loop vs all
//! pairs, absorbing boundary reflection. The plane P-wave's speed and amplitude are
//! `verify::pwave`, checked at levels 0 and 1 by tests/verify_quick.rs against
//! verify::tolerances.

use blastsph::config::{Boundary, BoundaryKind, RunConfig, Side};
use blastsph::layout::Layout;
use blastsph::materials::{Elastic, Material};
use blastsph::neighbours::NeighbourList;
use blastsph::parallel::Serial;
use blastsph::solver::{physics, physics::PairParams, Simulation};
use blastsph::verify::setup::{self, lateral_symmetry, LayoutBuilder};
use blastsph::verify::Options;

const RHO: f64 = 2773.0;
const K: f64 = 47.2e9;
const G: f64 = 24.9e9;

fn granite() -> Box<dyn Material> {
    Box::new(Elastic {
        name: "elastic_granite".into(),
        rho0: RHO,
        bulk: K,
        shear: G,
    })
}

fn p_wave_speed() -> f64 {
    ((K + 4.0 * G / 3.0) / RHO).sqrt()
}

/// Square lattice of `nx` × `ny` particles of spacing `dx`, lower-left cell at the origin.
fn strip(nx: usize, ny: usize, dx: f64) -> Layout {
    let mut b = LayoutBuilder::new(&["elastic_granite"], dx);
    b.fill(
        [0.0, 0.0],
        [nx as f64 * dx, ny as f64 * dx],
        0,
        0,
        RHO,
        |_| true,
    );
    b.layout
}

/// The suite's run table (cubic, h = 1.2 dx, α = 1, β = 2).
fn run_config(end_time: f64, boundaries: Vec<Boundary>) -> RunConfig {
    setup::run_config(end_time, boundaries, &Options::default())
}

#[test]
fn total_energy_is_conserved_over_a_bar_vibration() {
    // The first longitudinal mode of a free-free bar, v = v0 cos(π x / L): kinetic energy turns
    // into strain energy and back (period 2L/c_p). Over three quarters of a period the total
    // must stay within 0.1 % of the initial kinetic energy ¼ ρ A L v0².
    let (nx, ny, dx) = (100, 4, 1e-3);
    let length = nx as f64 * dx;
    let comm = Serial;
    let mut sim = Simulation::from_parts(
        &comm,
        run_config(
            1.5 * length / p_wave_speed(),
            lateral_symmetry(ny as f64 * dx),
        ),
        vec![granite()],
        &strip(nx, ny, dx),
        &[None],
    )
    .unwrap();
    let v0 = 1.0;
    sim.set_velocity(|_, x| [v0 * (std::f64::consts::PI * x[0] / length).cos(), 0.0]);
    let mut series = Vec::new();
    sim.run_to_end(|_, t| series.push(*t)).unwrap();
    let e0 = 0.25 * RHO * length * ny as f64 * dx * v0 * v0;
    let drift = series
        .iter()
        .map(|t| (t.kinetic + t.internal - e0).abs() / e0)
        .fold(0.0, f64::max);
    let converted = series
        .iter()
        .map(|t| 1.0 - t.kinetic / e0)
        .fold(0.0, f64::max);
    eprintln!(
        "energy: {} steps, max drift {drift:.2e}, largest share turned into strain energy {converted:.3}",
        series.len()
    );
    assert!(converted > 0.95, "the bar did not vibrate: {converted}");
    assert!(drift < 1e-3, "energy drift {drift}");
    let p = series
        .iter()
        .map(|t| t.momentum[0].abs())
        .fold(0.0, f64::max);
    assert!(
        p < 1e-9 * RHO * length * ny as f64 * dx * v0,
        "momentum {p}"
    );
}

#[test]
fn neighbour_loop_equals_all_pairs_sums() {
    // After a few steps of a jittered, vibrating strip (lists reused within their skin), the
    // pair sums over the solver's lists equal bit for bit those over lists made by testing
    // every pair at exactly the kernel support.
    let comm = Serial;
    let dx = 1e-3;
    let mut layout = strip(40, 12, dx);
    for (k, x) in layout.x.iter_mut().enumerate() {
        x[0] += 0.2 * dx * (((k * 7919) % 97) as f64 / 97.0 - 0.5);
        x[1] += 0.2 * dx * (((k * 104729) % 89) as f64 / 89.0 - 0.5);
    }
    let mut run = run_config(1.0, lateral_symmetry(12.0 * dx));
    run.sph.artificial_stress = 0.3;
    let params = PairParams::from_run(&run);
    let mut sim = Simulation::from_parts(&comm, run, vec![granite()], &layout, &[None]).unwrap();
    sim.set_velocity(|id, _| [((id * 31) % 17) as f64 - 8.0, ((id * 7) % 5) as f64 - 2.0]);
    for _ in 0..5 {
        sim.step().unwrap();
    }
    let nl = sim.neighbours().clone();
    let st = sim.state();
    assert!(
        st.len() > st.owned,
        "the symmetry ghosts are part of the search"
    );
    let brute = NeighbourList::brute_force(&st.x, &st.id, st.owned, 2.0 * 1.2 * dx);
    assert!(
        nl.list.len() > brute.list.len(),
        "the solver's lists carry a skin"
    );
    let a = physics::forces(st, &nl, &params);
    let b = physics::forces(st, &brute, &params);
    let ka = physics::kinematics(st, &nl, &params);
    let kb = physics::kinematics(st, &brute, &params);
    for i in 0..st.owned {
        assert_eq!(
            a[i].acc.map(f64::to_bits),
            b[i].acc.map(f64::to_bits),
            "acc {i}"
        );
        assert_eq!(
            a[i].de_visc.to_bits(),
            b[i].de_visc.to_bits(),
            "heating {i}"
        );
        assert_eq!(
            ka[i].grad_v.map(f64::to_bits),
            kb[i].grad_v.map(f64::to_bits),
            "L {i}"
        );
    }
    assert!(a.iter().any(|f| f.acc[0] != 0.0));
}

/// A right-going plane pulse v = f(x − x0), with the uniaxial-strain state that travels with
/// it (ε_xx = −v/c_p), hits the right edge; returns reflected over incident velocity amplitude.
fn reflection(kind: BoundaryKind) -> f64 {
    let (nx, ny, dx) = (200, 4, 1e-3);
    let length = nx as f64 * dx;
    let c = p_wave_speed();
    let width = 30.0 * dx;
    let x0 = 0.5 * length;
    let mut boundaries = lateral_symmetry(ny as f64 * dx);
    boundaries.push(Boundary {
        side: Side::Right,
        kind,
        position: length,
    });
    // Out to the edge (0.5 L) and back by 0.3 L.
    let t_end = 0.8 * length / c;
    // Light viscosity: the smooth pulse needs none, and it would damp the incident wave.
    let mut run = run_config(t_end, boundaries);
    run.sph.av_alpha = 0.1;
    run.sph.av_beta = 0.0;
    let comm = Serial;
    let mut sim =
        Simulation::from_parts(&comm, run, vec![granite()], &strip(nx, ny, dx), &[None]).unwrap();
    let amp = 1.0;
    let pulse = |x: f64| {
        let u = (x - x0) / width;
        if u.abs() < 0.5 {
            amp * (std::f64::consts::PI * u).cos().powi(2)
        } else {
            0.0
        }
    };
    sim.set_velocity(|_, x| [pulse(x[0]), 0.0]);
    sim.set_stress(|_, x| {
        let eps = -pulse(x[0]) / c;
        let rho = RHO / (1.0 + eps);
        let s = [
            4.0 / 3.0 * G * eps,
            -2.0 / 3.0 * G * eps,
            0.0,
            -2.0 / 3.0 * G * eps,
        ];
        (rho, K * (rho / RHO - 1.0), s)
    });
    sim.run_to_end(|_, _| {}).unwrap();
    let st = sim.gather_sorted();
    let back = (0..st.owned)
        .filter(|&i| st.x[i][0] < 0.9 * length)
        .map(|i| st.v[i][0].abs())
        .fold(0.0, f64::max);
    back / amp
}

#[test]
fn absorbing_edge_reflects_at_most_ten_percent_of_a_p_wave() {
    let free = reflection(BoundaryKind::Free);
    let absorbing = reflection(BoundaryKind::Absorbing);
    eprintln!("reflection: free edge {free:.3}, absorbing edge {absorbing:.3}");
    assert!(free > 0.8, "a free edge should reflect the pulse: {free}");
    assert!(absorbing <= 0.1, "absorbing edge reflects {absorbing}");
}

#[test]
fn a_breakdown_is_returned_as_data() {
    // A dt floor above the first dt: the first step stops with the breakdown record of the
    // particle that limits dt.
    let dx = 1e-3;
    let comm = Serial;
    let mut run = run_config(1e-3, lateral_symmetry(4.0 * dx));
    run.min_dt_fraction = 2.0;
    let mut sim =
        Simulation::from_parts(&comm, run, vec![granite()], &strip(10, 4, dx), &[None]).unwrap();
    match sim.step() {
        Err(blastsph::Error::Breakdown(b)) => {
            assert!(b.reason.contains("time step"), "{b}");
            assert_eq!(b.material, "elastic_granite");
            assert!(b.id < 40 && b.position[0] > 0.0, "{b}");
        }
        other => panic!("expected a breakdown, got {other:?}"),
    }
}
