//! Cantilever plate probe (Gray, Monaghan & Swift 2001 setup of `verify::plate`) with knobs,
//! for the numbers in docs/verification.md: prints the period from the tip's zero crossings.
//! `cargo run --profile test --example plate_probe -- across=8 vf=0.01 eps=0.3 periods=1.2`
//! Knobs (key=value): across (particles across H), periods (run length in T_theory), vf (tip
//! speed / c0), hdx, wend=1 (Wendland), corr=1 (kernel correction), eps (artificial stress),
//! alpha, beta (viscosity), cfl, clamp (depth of the fixed block behind x = 0, in h),
//! vx=1 (add the mode's rotation to the initial velocity), dump=FILE (tip history), state=FILE (final particles: x y vx vy sxx syy sxy p rho).
use blastsph::config::{BoundaryKind, Side};
use blastsph::kernel::KernelKind;
use blastsph::parallel::Serial;
use blastsph::solver::Simulation;
use blastsph::verify::plate;
use blastsph::verify::setup::{boundary, elastic, run_config, timed_run, LayoutBuilder};
use blastsph::verify::Options;
use std::collections::HashMap;

fn main() {
    let kv: HashMap<String, String> = std::env::args()
        .skip(1)
        .map(|a| {
            let (k, v) = a.split_once('=').unwrap();
            (k.to_string(), v.to_string())
        })
        .collect();
    let get = |k: &str, d: f64| kv.get(k).map(|v| v.parse().unwrap()).unwrap_or(d);
    let (e, nu, rho, l, hh) = (2e6, 0.3975, 1000.0, 0.2, 0.02);
    let across = get("across", 4.0) as usize;
    let periods = get("periods", 1.5);
    let opts = Options {
        h_over_dx: get("hdx", 1.2),
        kernel_correction: get("corr", 0.0) > 0.0,
        kernel: if get("wend", 0.0) > 0.0 {
            KernelKind::WendlandC2
        } else {
            KernelKind::CubicSpline
        },
        ..Default::default()
    };
    let dx = hh / across as f64;
    let h = opts.h_over_dx * dx;
    let clamp_h = get("clamp", 2.0);
    let clamp = (clamp_h * h / dx).ceil() + 1.0;
    let mut b = LayoutBuilder::new(&["plate"], dx);
    b.fill([-clamp * dx, 0.0], [l, hh], 0, 0, rho, |_| true);
    let tt = plate::theory_period();
    let bc = vec![boundary(Side::Left, BoundaryKind::Fixed, -2.0 * h)];
    let mut run = run_config(periods * tt, bc, &opts);
    run.sph.av_alpha = get("alpha", 1.0);
    run.sph.av_beta = get("beta", 2.0);
    run.sph.artificial_stress = get("eps", 0.0);
    run.cfl = get("cfl", 0.3);
    let mut sim = Simulation::from_parts(
        &Serial,
        run,
        vec![elastic("plate", e, nu, rho)],
        &b.layout,
        &[None],
    )
    .unwrap();
    let c0 = (e / (3.0 * (1.0 - 2.0 * nu)) / rho).sqrt();
    let tip_speed = get("vf", 0.01) * c0;
    let kl: f64 = 1.875104068711961;
    let k = kl / l;
    let a = (kl.cos() + kl.cosh()) / (kl.sin() + kl.sinh());
    let f = |x: f64| ((k * x).cos() - (k * x).cosh()) - a * ((k * x).sin() - (k * x).sinh());
    let df = |x: f64| k * (-(k * x).sin() - (k * x).sinh() - a * ((k * x).cos() - (k * x).cosh()));
    let rot = get("vx", 0.0);
    sim.set_velocity(|_, x| {
        if x[0] > 0.0 {
            [
                -rot * (x[1] - 0.5 * hh) * tip_speed * df(x[0]) / f(l),
                tip_speed * f(x[0]) / f(l),
            ]
        } else {
            [0.0, 0.0]
        }
    });
    let tip: Vec<u64> = b
        .layout
        .id
        .iter()
        .zip(&b.layout.x)
        .filter(|(_, x)| x[0] > l - dx)
        .map(|(&id, _)| id)
        .collect();
    let mut hist = Vec::new();
    let w = timed_run(&mut sim, |s, _| {
        let st = s.state();
        let (mut sum, mut n) = (0.0, 0.0);
        for i in 0..st.owned {
            if tip.binary_search(&st.id[i]).is_ok() {
                sum += st.x[i][1] - 0.5 * hh;
                n += 1.0;
            }
        }
        hist.push((s.time, sum / n));
    })
    .unwrap();
    let mut cross = Vec::new();
    for w in hist.windows(2) {
        let ((t0, a), (t1, b)) = (w[0], w[1]);
        if (a > 0.0) != (b > 0.0) {
            cross.push(t0 + (t1 - t0) * a / (a - b));
        }
    }
    let amp = hist.iter().map(|p| p.1.abs()).fold(0.0, f64::max);
    let period = if cross.len() >= 2 {
        2.0 * (cross[cross.len() - 1] - cross[0]) / (cross.len() - 1) as f64
    } else if cross.len() == 1 {
        2.0 * cross[0]
    } else {
        f64::NAN
    };
    println!(
        "{:?} T={:.4} T/Tth={:.4} crossings={:?} amp={:.4} steps={} wall={:.1}",
        kv,
        period,
        period / tt,
        cross
            .iter()
            .map(|c| (c * 1e4).round() / 1e4)
            .collect::<Vec<_>>(),
        amp,
        w.cost.steps,
        w.cost.wall_s
    );
    if let Some(p) = kv.get("state") {
        let st = sim.gather_sorted();
        let s: String = (0..st.owned)
            .map(|i| {
                format!(
                    "{} {} {} {} {} {} {} {} {}\n",
                    st.x[i][0],
                    st.x[i][1],
                    st.v[i][0],
                    st.v[i][1],
                    st.s[i][0],
                    st.s[i][1],
                    st.s[i][2],
                    st.p[i],
                    st.rho[i]
                )
            })
            .collect();
        std::fs::write(p, s).unwrap();
    }
    if let Some(p) = kv.get("dump") {
        let s: String = hist
            .iter()
            .step_by(10)
            .map(|(t, y)| format!("{t} {y}\n"))
            .collect();
        std::fs::write(p, s).unwrap();
    }
}
