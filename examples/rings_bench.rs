//! Rings benchmark (Gray et al. 2001) at a given spacing: particle-steps per second.
//! `mpirun -n 2 target/release/examples/rings_bench DX END_TIME [EPSILON]`, e.g. 0.5e-3 2e-4 0.3
use blastsph::parallel::{Comm, MpiComm, Serial};
use blastsph::solver::cases::{largest_cluster, rings_simulation};

fn bench(comm: &dyn Comm, dx: f64, end_time: f64, artificial_stress: f64) {
    let (mut sim, rings) = rings_simulation(comm, dx, end_time, artificial_stress).expect("rings");
    let summary = blastsph::solver::run::run(&mut sim, None, true).expect("run");
    // Outcome: mean x velocity of the left ring over its initial speed, and the largest
    // linked group (gaps < 1.5 dx) of each ring over its particle count.
    let st = sim.gather_sorted();
    let left: Vec<usize> = (0..st.owned)
        .filter(|&i| st.id[i] < rings.split_id)
        .collect();
    let right: Vec<usize> = (0..st.owned)
        .filter(|&i| st.id[i] >= rings.split_id)
        .collect();
    let rebound = left.iter().map(|&i| st.v[i][0]).sum::<f64>() / left.len() as f64 / rings.speed;
    let intact = |set: &[usize]| {
        let x: Vec<[f64; 2]> = set.iter().map(|&i| st.x[i]).collect();
        largest_cluster(&x, 1.5 * dx) as f64 / set.len() as f64
    };
    if comm.rank() == 0 {
        println!(
            "rings dx {dx} m, artificial stress {artificial_stress}, t = {:.3e} s: rebound {rebound:.3}, intact {:.4} / {:.4}",
            sim.time,
            intact(&left),
            intact(&right)
        );
        println!(
            "rings dx {dx} m: {} particles, {} steps, {:.2} s, {:.3e} particle-steps/s on {} ranks x {} threads",
            summary.particles,
            summary.steps,
            summary.seconds,
            summary.rate,
            comm.size(),
            rayon::current_num_threads()
        );
    }
}

fn main() {
    let mut args = std::env::args().skip(1);
    let dx: f64 = args.next().map_or(0.5e-3, |s| s.parse().expect("dx in m"));
    let end_time: f64 = args
        .next()
        .map_or(2e-4, |s| s.parse().expect("end time in s"));
    let eps: f64 = args
        .next()
        .map_or(0.3, |s| s.parse().expect("artificial stress"));
    let comm = MpiComm::init().expect("MPI");
    if comm.size() == 1 {
        bench(&Serial, dx, end_time, eps);
    } else {
        bench(&comm, dx, end_time, eps);
    }
}
