//! Where a rings step goes: the neighbour build, the two pair loops and a whole step, in ns per
//! particle (best of 5 repetitions), on the rings state after 20 steps.
//! `RAYON_NUM_THREADS=1 target/release/examples/rings_loops [DX]`; `BLASTSPH_ISA=baseline`
//! compares the instruction sets.
use blastsph::isa::Isa;
use blastsph::neighbours::NeighbourList;
use blastsph::parallel::Serial;
use blastsph::solver::physics::{self, PairParams};
use blastsph::verify::rings::rings_simulation;
use std::time::Instant;

/// Best seconds per call of `f` over 5 rounds of `reps` calls.
fn best(reps: usize, mut f: impl FnMut()) -> f64 {
    let mut b = f64::INFINITY;
    for _ in 0..5 {
        let t = Instant::now();
        for _ in 0..reps {
            f();
        }
        b = b.min(t.elapsed().as_secs_f64() / reps as f64);
    }
    b
}

fn main() {
    let dx: f64 = std::env::args()
        .nth(1)
        .map_or(0.5e-3, |s| s.parse().expect("dx in m"));
    blastsph::solver::run::init_threads(None, None);
    let (mut sim, _) = rings_simulation(&Serial, dx, 1.0, 0.3).expect("rings");
    for _ in 0..20 {
        sim.step().expect("step");
    }
    let nl = sim.neighbours().clone();
    let st = sim.state().clone();
    let prm = PairParams::from_run(&sim.run);
    let n = st.owned as f64;
    // The lists' radius: support 2h (h = 1.5 dx) plus the 10 % skin.
    let radius = 2.0 * 1.5 * dx * 1.1;
    let build = best(20, || {
        std::hint::black_box(NeighbourList::build(&st.x, &st.id, st.owned, radius));
    });
    let kinematics = best(50, || {
        std::hint::black_box(physics::kinematics(&st, &nl, &prm));
    });
    let forces = best(50, || {
        std::hint::black_box(physics::forces(&st, &nl, &prm));
    });
    let step = best(2, || {
        for _ in 0..30 {
            sim.step().expect("step");
        }
    }) / 30.0;
    let ns = |s: f64| s * 1e9 / n;
    println!(
        "rings dx {dx} m, {} particles, {:?}, {} threads: ns per particle: neighbour build {:.1}, kinematics {:.1}, forces {:.1}, whole step {:.1} ({:.1} listed neighbours per particle)",
        st.owned,
        Isa::best(),
        rayon::current_num_threads(),
        ns(build),
        ns(kinematics),
        ns(forces),
        ns(step),
        nl.list.len() as f64 / n
    );
}
