//! End-to-end throughput (particle-steps per second) of an elastic and a blasting scene at
//! given sizes, on however many ranks the command runs, with peak memory per particle; and
//! plain timing loops over the kernels of a step (`--micro`).

use super::setup::{material, scene_variant, set, void_gap_no_gauges, LayoutBuilder};
use super::Options;
use crate::config::{Config, LayoutMethod};
use crate::generation::generate;
use crate::layout::Layout;
use crate::neighbours::NeighbourList;
use crate::parallel::{Comm, HaloPlan, Strips};
use crate::solver::physics::{self, PairParams};
use crate::solver::Simulation;
use crate::Result;
use std::path::Path;
use std::time::Instant;

/// One benchmark row.
#[derive(Clone, Debug, serde::Serialize)]
pub struct Row {
    pub name: String,
    pub particles: u64,
    pub ranks: usize,
    pub threads: usize,
    pub steps: u64,
    pub wall_s: f64,
    pub particle_steps_per_s: f64,
    /// Peak resident memory of all ranks above their resident memory before the first scene
    /// (the `baseline`), over the particles. Sizes run in ascending order, so the peak is the
    /// one of the largest scene so far.
    pub bytes_per_particle: f64,
    /// Largest share of the timed wall time a rank spent in halo exchanges and migration.
    pub exchange_share: f64,
    /// Point-to-point messages and bytes the busiest rank sent per timed step.
    pub messages_per_step: f64,
    pub bytes_per_step: f64,
}

pub use crate::solver::run::{current_rss, peak_rss};

/// What the timed steps measured: wall seconds (slowest rank), the largest share of them a
/// rank spent in exchanges, and the most messages and bytes a rank sent per step.
struct Timed {
    wall: f64,
    exchange_share: f64,
    messages_per_step: f64,
    bytes_per_step: f64,
}

fn time_steps(sim: &mut Simulation, steps: u64) -> Result<Timed> {
    // One step first: it builds relations and settles the allocations.
    sim.step()?;
    sim.comm.barrier();
    let start = Instant::now();
    let (exchange, traffic) = (sim.exchange_seconds, sim.comm.traffic());
    for _ in 0..steps {
        sim.step()?;
    }
    let wall = sim.comm.max_f64(start.elapsed().as_secs_f64());
    let sent = sim.comm.traffic();
    let per_step = |a: u64, b: u64| sim.comm.max_f64((a - b) as f64 / steps as f64);
    Ok(Timed {
        wall,
        exchange_share: sim.comm.max_f64((sim.exchange_seconds - exchange) / wall),
        messages_per_step: per_step(sent.messages, traffic.messages),
        bytes_per_step: per_step(sent.bytes, traffic.bytes),
    })
}

fn row(
    comm: &dyn Comm,
    name: &str,
    particles: u64,
    steps: u64,
    timed: Timed,
    baseline: u64,
) -> Row {
    let rss = comm.sum_u64(&[peak_rss().saturating_sub(baseline)])[0];
    Row {
        exchange_share: timed.exchange_share,
        messages_per_step: timed.messages_per_step,
        bytes_per_step: timed.bytes_per_step,
        name: name.into(),
        particles,
        ranks: comm.size(),
        threads: rayon::current_num_threads(),
        steps,
        wall_s: timed.wall,
        particle_steps_per_s: particles as f64 * steps as f64 / timed.wall,
        bytes_per_particle: rss as f64 / particles as f64,
    }
}

/// A square granite block of about `n` particles (1 mm spacing), strips along x, a smooth
/// velocity field so that every term is exercised.
pub fn elastic(comm: &dyn Comm, n: usize, steps: u64, baseline: u64) -> Result<Row> {
    let side = (n as f64).sqrt().round() as usize;
    let dx = 1e-3;
    let width = side as f64 * dx;
    let strips = Strips::balanced(
        &(0..side).map(|i| (i as f64 + 0.5) * dx).collect::<Vec<_>>(),
        comm.size(),
    );
    let mut b = LayoutBuilder::new(&["elastic_granite"], dx);
    b.fill([0.0, 0.0], [width, width], 0, 0, 2773.0, |p| {
        strips.owner(p[0]) == comm.rank()
    });
    // Global ids: the builder counts per rank, so offset by the lattice index instead.
    for (id, x) in b.layout.id.iter_mut().zip(&b.layout.x) {
        let (i, j) = ((x[0] / dx) as u64, (x[1] / dx) as u64);
        *id = j * side as u64 + i;
    }
    let mut sim = granite_simulation(comm, &b.layout)?;
    sim.set_velocity(|_, x| {
        let k = std::f64::consts::PI / width;
        [(k * x[0]).sin() * (k * x[1]).cos(), 0.0]
    });
    let particles = sim.particles();
    let timed = time_steps(&mut sim, steps)?;
    Ok(row(
        comm,
        "elastic block",
        particles,
        steps,
        timed,
        baseline,
    ))
}

/// The single-hole shaped charge (configs/single_hole.toml, void gap, lattice layout) in a
/// 186 mm block, the spacing chosen for about `n` particles (2 mm at 10k).
pub fn blasting(comm: &dyn Comm, n: usize, steps: u64, baseline: u64) -> Result<Row> {
    let dx = 2e-3 * (1e4 / n as f64).sqrt();
    let half = 0.5 * (n as f64 / 1.1547).sqrt() * dx;
    let config = scene_variant("single_hole", |doc| {
        let corner = |s: f64| {
            let c = format!("{} m", s * half);
            toml::Value::try_from([c.clone(), c]).expect("corner")
        };
        set(doc, "domain", "lo", corner(-1.0));
        set(doc, "domain", "hi", corner(1.0));
        set(doc, "particles", "spacing", format!("{dx} m"));
        set(doc, "particles", "method", "lattice");
        void_gap_no_gauges(doc);
    })?;
    let (layout, _) = generate(comm, &config, LayoutMethod::Lattice)?;
    let mut sim = Simulation::new(comm, &config, layout)?;
    let particles = sim.particles();
    let timed = time_steps(&mut sim, steps)?;
    Ok(row(
        comm,
        "single-hole blast",
        particles,
        steps,
        timed,
        baseline,
    ))
}

/// A micro-benchmark: mean seconds per call and the per-particle cost.
#[derive(Clone, Debug, serde::Serialize)]
pub struct Micro {
    pub name: String,
    pub particles: usize,
    pub seconds_per_call: f64,
    pub ns_per_particle: f64,
}

/// Mean time of a local kernel: repeated for at least 0.5 s.
fn timed(name: &str, particles: usize, mut f: impl FnMut()) -> Micro {
    f();
    let mut calls = 0u32;
    let start = Instant::now();
    while calls < 3 || start.elapsed().as_secs_f64() < 0.5 {
        f();
        calls += 1;
    }
    micro_row(
        name,
        particles,
        start.elapsed().as_secs_f64() / calls as f64,
    )
}

/// Mean time of a collective: the same number of calls on every rank, slowest rank's time.
fn timed_collective(
    comm: &dyn Comm,
    name: &str,
    particles: usize,
    calls: u32,
    mut f: impl FnMut(),
) -> Micro {
    f();
    comm.barrier();
    let start = Instant::now();
    for _ in 0..calls {
        f();
    }
    let s = comm.max_f64(start.elapsed().as_secs_f64()) / calls as f64;
    micro_row(name, particles, s)
}

fn micro_row(name: &str, particles: usize, s: f64) -> Micro {
    Micro {
        name: name.into(),
        particles,
        seconds_per_call: s,
        ns_per_particle: s * 1e9 / particles as f64,
    }
}

/// A run of the elastic granite `layout` with no boundaries and the default options.
fn granite_simulation<'c>(comm: &'c dyn Comm, layout: &Layout) -> Result<Simulation<'c>> {
    let run = super::setup::run_config(1.0, Vec::new(), &Options::default());
    Simulation::from_parts(
        comm,
        run,
        vec![material("elastic_granite")],
        layout,
        &[None],
    )
}

/// Neighbour build, the two pair loops, halo pack/exchange, material updates (elastic, JH-2)
/// and one adaptive generator iteration, each on about `n` particles.
pub fn micro(comm: &dyn Comm, n: usize) -> Result<Vec<Micro>> {
    let side = (n as f64).sqrt().round() as usize;
    let dx = 1e-3;
    let mut b = LayoutBuilder::new(&["elastic_granite"], dx);
    let w = side as f64 * dx;
    b.fill([0.0, 0.0], [w, w], 0, 0, 2773.0, |_| true);
    let mut sim = granite_simulation(comm, &b.layout)?;
    let prm = PairParams::from_run(&sim.run);
    sim.set_velocity(|_, x| [x[1], -x[0]]);
    sim.step()?;
    let nl = sim.neighbours().clone();
    let st = sim.state().clone();
    let count = st.owned;
    let radius = 2.0 * 1.2 * dx;
    let mut out = vec![
        timed("neighbour build (cell list)", count, || {
            std::hint::black_box(NeighbourList::build(&st.x, &st.id, count, radius));
        }),
        timed("pair loop: kinematics", count, || {
            std::hint::black_box(physics::kinematics(&st, &nl, &prm));
        }),
        timed("pair loop: forces", count, || {
            std::hint::black_box(physics::forces(&st, &nl, &prm));
        }),
    ];
    let strips = Strips::balanced(&st.x[..count].iter().map(|x| x[0]).collect::<Vec<_>>(), 2);
    out.push(timed(
        "halo plan + pack (2 strips, 11 fields)",
        count,
        || {
            let plan = HaloPlan::build(&strips, 0, st.x[..count].iter().map(|x| x[0]), radius);
            let mut buf = Vec::new();
            for &i in &plan.send[1] {
                buf.extend_from_slice(&[
                    st.x[i][0], st.x[i][1], st.v[i][0], st.v[i][1], st.rho[i], st.p[i],
                ]);
                buf.extend_from_slice(&st.s[i]);
                buf.push(st.mass[i]);
            }
            std::hint::black_box(buf);
        },
    ));
    if comm.size() > 1 {
        // Each rank keeps its own strip of the block and exchanges the strip edges.
        let all = Strips::balanced(
            &st.x[..count].iter().map(|x| x[0]).collect::<Vec<_>>(),
            comm.size(),
        );
        let own: Vec<usize> = (0..count)
            .filter(|&i| all.owner(st.x[i][0]) == comm.rank())
            .collect();
        let plan = HaloPlan::build(&all, comm.rank(), own.iter().map(|&i| st.x[i][0]), radius);
        out.push(timed_collective(
            comm,
            "halo exchange over MPI (11 fields)",
            own.len(),
            50,
            || {
                std::hint::black_box(plan.exchange(comm, 11, |k, b| {
                    let i = own[k];
                    b.extend_from_slice(&[
                        st.x[i][0], st.x[i][1], st.v[i][0], st.v[i][1], st.rho[i], st.p[i],
                    ]);
                    b.extend_from_slice(&st.s[i]);
                    b.push(st.mass[i]);
                }));
            },
        ));
    }
    for name in ["elastic_granite", "granite"] {
        let m = material(name);
        let rate = crate::materials::StrainRate {
            d: [-1e3, 2e2, 5e1],
            w: 10.0,
            dt: 1e-7,
        };
        let ctx = crate::materials::InitContext {
            id: 0,
            volume: 1e-6,
            position: [0.0; 2],
            hole: None,
            smoothing_length: 1.2e-3,
        };
        let mut states = vec![
            crate::materials::PointState {
                rho: m.rho0() * 1.001,
                c: m.sound_speed(m.rho0(), 0.0),
                ..Default::default()
            };
            count
        ];
        let mut hist = vec![m.init_history(&ctx); count];
        out.push(timed(&format!("material update: {name}"), count, || {
            for (s, h) in states.iter_mut().zip(hist.iter_mut()) {
                m.update(&rate, s, h);
            }
        }));
    }
    // One generator iteration: the adaptive relaxation of the tiny scene, capped at 1.
    let path = Path::new(env!("CARGO_MANIFEST_DIR")).join("configs/tiny.toml");
    let mut config = Config::load(&path)?;
    config.scene.particles.max_iterations = 1;
    let (layout, _) = generate(comm, &config, LayoutMethod::Adaptive)?;
    let cfg = &config;
    out.push(timed_collective(
        comm,
        "generator: adaptive layout with 1 iteration (tiny.toml)",
        layout.len(),
        3,
        || {
            std::hint::black_box(
                generate(comm, cfg, LayoutMethod::Adaptive)
                    .map(|g| g.0.len())
                    .unwrap_or(0),
            );
        },
    ));
    Ok(out)
}

/// The left ring's mean x velocity over the ring speed at a simulated time.
#[derive(Clone, Copy, Debug, serde::Serialize)]
pub struct RingsSample {
    pub time_s: f64,
    pub left_vx_over_v0: f64,
}

/// A timed run of the rings as PySPH's example sets them up ([`super::rings::peer_simulation`]).
#[derive(Clone, Debug, serde::Serialize)]
pub struct RingsRun {
    pub spacing_m: f64,
    pub particles: u64,
    pub ranks: usize,
    pub threads: usize,
    pub steps: u64,
    /// The simulated time reached (the last sample time).
    pub end_time_s: f64,
    /// Wall seconds of the stepping from t = 0 to the end time (slowest rank; the layout and
    /// set-up before the first step, and the samples, excluded).
    pub wall_s: f64,
    pub particle_steps_per_s: f64,
    /// The first (CFL) time step.
    pub first_dt_s: f64,
    pub samples: Vec<RingsSample>,
}

/// The rings of PySPH's example at spacing `dx`, stepped to the last of the times `at`
/// (steps land on each), sampling the left ring's mean vx/v0 at each.
pub fn rings(comm: &dyn Comm, dx: f64, at: &[f64]) -> Result<RingsRun> {
    let mut at = at.to_vec();
    at.sort_by(f64::total_cmp);
    let end = *at
        .last()
        .ok_or_else(|| crate::Error::Run("rings: no sample time".into()))?;
    let (mut sim, rings) = super::rings::peer_simulation(comm, dx, end)?;
    let particles = sim.particles();
    comm.barrier();
    let mut wall = 0.0;
    let mut samples = Vec::with_capacity(at.len());
    for &t in &at {
        sim.run.end_time = t;
        let start = Instant::now();
        sim.run_to_end(|_, _| {})?;
        wall += start.elapsed().as_secs_f64();
        samples.push(RingsSample {
            time_s: sim.time,
            left_vx_over_v0: super::rings::left_ring_vx(&sim, rings.speed),
        });
    }
    let wall = comm.max_f64(wall);
    Ok(RingsRun {
        spacing_m: dx,
        particles,
        ranks: comm.size(),
        threads: rayon::current_num_threads(),
        steps: sim.step,
        end_time_s: sim.time,
        wall_s: wall,
        particle_steps_per_s: particles as f64 * sim.step as f64 / wall.max(1e-12),
        first_dt_s: sim.dt_first,
        samples,
    })
}
