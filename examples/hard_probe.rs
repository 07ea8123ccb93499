//! Diagnostic probe of the hard cases: prints, every `every` steps, the closest pair, the
//! densest particle and the energies.
//! `cargo run --release --example hard_probe -- case=blocks speed=2000 wend=0 every=10`
//! (case=jwl: the JWL-against-air case; knobs hdx, wend, eps, alpha, beta, comp; TRACE=id,id
//! prints those particles).
use blastsph::kernel::KernelKind;
use blastsph::parallel::Serial;
use blastsph::solver::Simulation;
use blastsph::verify::setup::{run_config, timed_run};
use blastsph::verify::Options;
use std::collections::HashMap;

fn closest(st: &blastsph::solver::state::State, n: usize) -> (f64, usize, usize) {
    let mut best = (f64::INFINITY, 0, 0);
    for i in 0..n {
        for j in i + 1..n {
            let d = (st.x[i][0] - st.x[j][0]).hypot(st.x[i][1] - st.x[j][1]);
            if d < best.0 {
                best = (d, i, j);
            }
        }
    }
    best
}

fn main() {
    let kv: HashMap<String, String> = std::env::args()
        .skip(1)
        .map(|a| {
            let (k, v) = a.split_once('=').unwrap();
            (k.to_string(), v.to_string())
        })
        .collect();
    let get = |k: &str, d: f64| kv.get(k).map(|v| v.parse().unwrap()).unwrap_or(d);
    let opts = Options {
        h_over_dx: get("hdx", 1.2),
        kernel: if get("wend", 0.0) > 0.0 {
            KernelKind::WendlandC2
        } else {
            KernelKind::CubicSpline
        },
        ..Default::default()
    };
    let every = get("every", 10.0) as u64;
    if kv.get("case").map(|s| s.as_str()) == Some("jwl") {
        return jwl(&opts, every, get("eps", 0.0), get("comp", 2.0));
    }
    let dx = 1e-3;
    let speed = get("speed", 2000.0);
    let (layout, mats, end_time) = blastsph::verify::hard::blocks_scene(dx, speed);
    let rho = 2773.0;
    let mut run = run_config(end_time, Vec::new(), &opts);
    run.sph.av_alpha = get("alpha", 1.0);
    run.sph.av_beta = get("beta", 2.0);
    run.sph.artificial_stress = get("eps", 0.0);
    let mut sim = Simulation::from_parts(&Serial, run, mats, &layout, &[None, None]).unwrap();
    sim.set_velocity(|_, x| [if x[0] < 0.0 { speed } else { -speed }, 0.0]);
    let watch = timed_run(&mut sim, |s, t| {
        if t.step % every != 0 {
            return;
        }
        let st = s.state();
        let n = st.owned;
        let (d, i, j) = closest(st, n);
        let dense = (0..n).max_by(|&a, &b| st.rho[a].total_cmp(&st.rho[b])).unwrap();
        println!(
            "step {:4} t {:.3e} closest {:.3} dx ids {} {} at ({:.2},{:.2}) ({:.2},{:.2}) mm p {:.2e} {:.2e} | max rho/rho0 {:.3} id {} at ({:.2},{:.2}) | KE {:.4e} IE {:.4e}",
            t.step, t.time, d / dx, st.id[i], st.id[j], st.x[i][0] * 1e3, st.x[i][1] * 1e3,
            st.x[j][0] * 1e3, st.x[j][1] * 1e3, st.p[i], st.p[j],
            st.rho[dense] / rho, st.id[dense], st.x[dense][0] * 1e3, st.x[dense][1] * 1e3,
            t.kinetic, t.internal
        );
    })
    .unwrap();
    println!("steps {}", watch.cost.steps);
}

fn jwl(opts: &Options, every: u64, eps: f64, compression: f64) {
    use blastsph::verify::setup::lateral_symmetry;
    use blastsph::verify::setup::material;
    let dx = 0.5e-3;
    let (layout, hole, width) =
        blastsph::verify::hard::jwl_against_air_scene(dx, compression).unwrap();
    let mut run = run_config(1e-5, lateral_symmetry(width), opts);
    run.sph.artificial_stress = eps;
    let mut sim = Simulation::from_parts(
        &Serial,
        run,
        vec![material("emulsion"), material("air")],
        &layout,
        &[Some(hole), None],
    )
    .unwrap();
    let watch = timed_run(&mut sim, |s, t| {
        if t.step % every != 0 {
            return;
        }
        let st = s.state();
        let n = st.owned;
        let (d, i, j) = closest(st, n);
        let front = (0..n)
            .filter(|&k| st.material[k] == 0)
            .map(|k| st.x[k][0])
            .fold(f64::MIN, f64::max);
        let air_back = (0..n)
            .filter(|&k| st.material[k] == 1)
            .map(|k| st.x[k][0])
            .fold(f64::MAX, f64::min);
        if let Ok(ids) = std::env::var("TRACE") {
            for tid in ids.split(',').map(|v| v.parse::<u64>().unwrap()) {
                let k = (0..st.len()).find(|&k| st.id[k] == tid).unwrap();
                println!(
                    "   id {tid} mat {} x ({:.3},{:.3}) mm rho {:.2} p {:.3e} e {:.3e} v ({:.0},{:.0}) c {:.0}",
                    st.material[k], st.x[k][0] * 1e3, st.x[k][1] * 1e3, st.rho[k], st.p[k], st.e[k],
                    st.v[k][0], st.v[k][1], st.c[k]
                );
            }
        }
        println!(
            "step {:4} t {:.3e} closest {:.3} dx ids {} {} mat {} {} at ({:.2},{:.2}) ({:.2},{:.2}) mm p {:.2e} {:.2e} rho {:.1} {:.1} v {:.0} {:.0} | products front {:.2} air back {:.2} mm | KE {:.4e} IE {:.4e}",
            t.step, t.time, d / dx, st.id[i], st.id[j], st.material[i], st.material[j],
            st.x[i][0] * 1e3, st.x[i][1] * 1e3, st.x[j][0] * 1e3, st.x[j][1] * 1e3, st.p[i], st.p[j],
            st.rho[i], st.rho[j], st.v[i][0], st.v[j][0], front * 1e3, air_back * 1e3, t.kinetic, t.internal
        );
    })
    .unwrap();
    let st = sim.gather_sorted();
    let enc = blastsph::verify::setup::enclosing_materials(
        &st.x[..st.owned],
        &st.id[..st.owned],
        &st.material[..st.owned],
        dx,
    );
    for (k, m) in enc.iter().enumerate() {
        if *m != 0 {
            println!(
                "inside: id {} mat {} at ({:.3},{:.3}) mm rho {:.1} p {:.3e} v ({:.0},{:.0})",
                st.id[k],
                st.material[k],
                st.x[k][0] * 1e3,
                st.x[k][1] * 1e3,
                st.rho[k],
                st.p[k],
                st.v[k][0],
                st.v[k][1]
            );
        }
    }
    println!("steps {}", watch.cost.steps);
}
