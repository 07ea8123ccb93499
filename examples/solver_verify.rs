//! Finer-resolution verification numbers for docs/solver.md: the plane P-wave at three
//! spacings and the cantilever plate period. `cargo run --release --example solver_verify`
use blastsph::parallel::Serial;
use blastsph::solver::cases::{p_wave_with, plate};
use std::time::Instant;

fn main() {
    let what = std::env::args().nth(1).unwrap_or_else(|| "all".into());
    if what == "all" || what == "pwave" {
        println!("| dx (mm) | α | particles | steps | speed err | amplitude err | wall (s) |");
        println!("|---|---|---|---|---|---|---|");
        for (dx, alpha) in [1e-3, 0.5e-3, 0.25e-3]
            .iter()
            .flat_map(|&d| [(d, 1.0), (d, 0.2)])
        {
            let t = Instant::now();
            let w = p_wave_with(&Serial, dx, alpha).expect("p-wave");
            println!(
                "| {} | {alpha} | {} | {} | {:.4} | {:.4} | {:.2} |",
                dx * 1e3,
                w.particles,
                w.steps,
                (w.front_speed - w.analytic_speed).abs() / w.analytic_speed,
                (w.stress - w.analytic_stress).abs() / w.analytic_stress.abs(),
                t.elapsed().as_secs_f64()
            );
        }
    }
    if what == "all" || what == "plate" {
        println!(
            "| dx (mm) | correction | particles | steps | period (s) | theory (s) | rel. err | wall (s) |"
        );
        println!("|---|---|---|---|---|---|---|---|");
        let levels: Vec<f64> = std::env::args()
            .skip(2)
            .map(|s| s.parse().expect("dx in m"))
            .collect();
        let levels = if levels.is_empty() {
            vec![4e-3, 2e-3]
        } else {
            levels
        };
        for (dx, correction) in levels.iter().flat_map(|&d| [(d, false), (d, true)]) {
            let t = Instant::now();
            let p = plate(&Serial, dx, 0.5, 1.5, correction).expect("plate");
            println!(
                "| {} | {} | {} | {} | {:.4} | {:.4} | {:.4} | {:.1} |",
                dx * 1e3,
                if correction { "on" } else { "off" },
                p.particles,
                p.steps,
                p.period,
                p.analytic_period,
                (p.period - p.analytic_period) / p.analytic_period,
                t.elapsed().as_secs_f64()
            );
        }
    }
}
