//! Energy bookkeeping of a scene by material: kinetic and internal energy per material and
//! the total against E0, every `every` steps, serial.
//! `cargo run --release --example energy_probe -- CONFIG END_TIME EVERY [CFL [EPS [ALPHA]]]`
//! (β = 2α), e.g. `-- configs/tiny.toml 0.7e-3 200`.
use blastsph::config::{Config, LayoutMethod};
use blastsph::generation::generate;
use blastsph::parallel::Serial;
use blastsph::solver::Simulation;

fn main() {
    let args: Vec<String> = std::env::args().skip(1).collect();
    let mut config = Config::load(std::path::Path::new(&args[0])).unwrap();
    config.run.end_time = args[1].parse().unwrap();
    let every: u64 = args[2].parse().unwrap();
    if let Some(cfl) = args.get(3) {
        config.run.cfl = cfl.parse().unwrap();
    }
    if let Some(eps) = args.get(4) {
        config.run.sph.artificial_stress = eps.parse().unwrap();
    }
    if let Some(a) = args.get(5) {
        config.run.sph.av_alpha = a.parse().unwrap();
        config.run.sph.av_beta = 2.0 * config.run.sph.av_alpha;
    }
    let (layout, _) = generate(&Serial, &config, LayoutMethod::Adaptive).unwrap();
    let mut sim = Simulation::new(&Serial, &config, layout).unwrap();
    let names: Vec<String> = sim.materials.iter().map(|m| m.name().to_string()).collect();
    println!("materials {names:?}");
    let mut e0 = None;
    let mut per0: Option<Vec<f64>> = None;
    sim.run_to_end(|s, t| {
        let total = t.kinetic + t.internal;
        let e0 = *e0.get_or_insert(total);
        if t.step % every != 0 {
            return;
        }
        let st = s.state();
        let mut ke = vec![0.0; names.len()];
        let mut ie = vec![0.0; names.len()];
        for i in 0..st.owned {
            let m = st.material[i] as usize;
            ke[m] += 0.5 * st.mass[i] * (st.v[i][0].powi(2) + st.v[i][1].powi(2));
            ie[m] += st.mass[i] * st.e[i];
        }
        let per: Vec<f64> = ke.iter().zip(&ie).map(|(a, b)| a + b).collect();
        let base = per0.get_or_insert(per.clone());
        let parts: Vec<String> = (0..names.len())
            .map(|m| {
                format!(
                    "{} KE {:.3e} IE {:.3e} d {:+.3e}",
                    names[m],
                    ke[m] / e0,
                    ie[m] / e0,
                    (per[m] - base[m]) / e0
                )
            })
            .collect();
        println!(
            "step {:5} t {:.3e} dE/E0 {:+.4e} | {}",
            t.step,
            t.time,
            (total - e0) / e0,
            parts.join(" | ")
        );
    })
    .unwrap();
}
