//! Cylindrical cavity under a pressure pulse: a disc of elastic granite (outer radius b, free)
//! with a hole of radius a filled with a gas whose pressure is prescribed: raised smoothly
//! (1 − cos ramp over 10 b/c_p, a slow pulse front that excites little ringing), then held.
//! At late time the rock is at the static Lamé thick-cylinder state (plane strain):
//! σ_rr = A − B/r², σ_θθ = A + B/r², u_r = ((1 − 2ν) A r + B/r) / 2G with
//! A = p a²/(b² − a²), B = p a² b²/(b² − a²). Measured over the annulus 1.5 a < r < 2.5 a,
//! averaged over the last 3 b/c_p of the hold: the annulus means of stress and displacement.
//! The rock comes from the generator (lattice or adaptive layout) cut to the disc.

use super::setup::{material, LayoutBuilder};
use super::{record, relative, Cost, Measure, Options, Record};
use crate::config::{Config, LayoutMethod, MaterialTable};
use crate::generation::generate;
use crate::layout::Layout;
use crate::materials::from_table;
use crate::parallel::Comm;
use crate::solver::Simulation;
use crate::Result;
use std::path::Path;
use std::time::Instant;

const A: f64 = 0.01;
const B: f64 = 0.05;
const P: f64 = 10e6;
// A dense gas, 28 times lighter than the rock: across the impedance-weighted interface of
// solver::physics the gas pressure is the wall traction whatever the density ratio.
const RHO_GAS: f64 = 100.0;
const GAMMA: f64 = 1.4;
/// Ramp and hold durations in b/c_p; the means are over the last HOLD.
const RAMP: f64 = 10.0;
const HOLD: f64 = 3.0;
pub const SPACINGS: [f64; 3] = [2e-3, 1e-3, 0.5e-3];

fn scene(dx: f64, adaptive: bool) -> String {
    let method = if adaptive { "adaptive" } else { "lattice" };
    format!(
        r#"[scene]
name = "cavity"
[domain]
lo = ["{lo} m", "{lo} m"]
hi = ["{hi} m", "{hi} m"]
[particles]
spacing = "{dx} m"
method = "{method}"
lattice = "square"
[fill]
rock = "elastic_granite"
[[holes]]
centre = ["0 m", "0 m"]
diameter = "{d} m"
charge = "empty"
[materials.elastic_granite]
model = "elastic"
density = "2773 kg/m^3"
bulk_modulus = "47.2 GPa"
shear_modulus = "24.9 GPa"
"#,
        lo = -B - 2.0 * dx,
        hi = B + 2.0 * dx,
        d = 2.0 * A
    )
}

/// The rock disc from the generator plus the gas inside the hole (on rank 0).
fn layout(comm: &dyn Comm, dx: f64, adaptive: bool) -> Result<Layout> {
    let config = Config::from_text(&scene(dx, adaptive), Path::new("cavity.toml"))?;
    let method = if adaptive {
        LayoutMethod::Adaptive
    } else {
        LayoutMethod::Lattice
    };
    let (rock, _) = generate(comm, &config, method)?;
    let mut l = Layout {
        materials: vec![rock.materials[0].clone(), "cavity_gas".into()],
        ..Default::default()
    };
    let mut max_id = 0u64;
    for i in 0..rock.len() {
        max_id = max_id.max(rock.id[i]);
        if rock.x[i][0].hypot(rock.x[i][1]) < B {
            push_particle(&mut l, &rock, i, rock.id[i], 0);
        }
    }
    let first = comm.max_f64(max_id as f64) as u64 + 1;
    if comm.rank() == 0 {
        let mut gas = LayoutBuilder::new(&["cavity_gas"], dx);
        gas.fill([-A, -A], [A, A], 1, 1, RHO_GAS, |p| p[0].hypot(p[1]) < A);
        let g = gas.layout;
        for i in 0..g.len() {
            push_particle(&mut l, &g, i, first + g.id[i], 1);
        }
    }
    Ok(l)
}

/// Append particle `i` of `from` to `to` with global id `id`, as region and material `index`.
fn push_particle(to: &mut Layout, from: &Layout, i: usize, id: u64, index: u16) {
    to.id.push(id);
    to.x.push(from.x[i]);
    to.region.push(index);
    to.material.push(index);
    to.volume.push(from.volume[i]);
    to.mass.push(from.mass[i]);
    to.spacing.push(from.spacing[i]);
}

fn gas_table() -> MaterialTable {
    toml::from_str(&format!(
        "model = \"ideal_gas\"\ndensity = \"{RHO_GAS} kg/m^3\"\ngamma = {GAMMA}\npressure = \"0 Pa\"\n"
    ))
    .expect("gas table")
}

/// Lamé thick cylinder: (σ_rr, σ_θθ, u_r) at r.
pub fn lame(r: f64) -> (f64, f64, f64) {
    let (k, g) = (47.2e9, 24.9e9);
    let nu = (3.0 * k - 2.0 * g) / (2.0 * (3.0 * k + g));
    let a = P * A * A / (B * B - A * A);
    let b = a * B * B;
    (
        a - b / (r * r),
        a + b / (r * r),
        ((1.0 - 2.0 * nu) * a * r + b / r) / (2.0 * g),
    )
}

/// Annulus means at one step: time, (σ_rr, σ_θθ, u_r) measured and the Lamé values.
pub type Sample = (f64, [f64; 3], [f64; 3]);

/// Step the cavity to 13 b/c_p (the pressure ramped over the first 10); the annulus means of
/// every step, and the cost.
pub fn trace(comm: &dyn Comm, dx: f64, opts: &Options) -> Result<(Vec<Sample>, Cost)> {
    let layout = layout(comm, dx, opts.adaptive)?;
    let rock = material("elastic_granite");
    let gas = from_table("cavity_gas", &gas_table())?;
    let (ramp, end) = (RAMP * transit(), (RAMP + HOLD) * transit());
    let run = super::setup::fluid_h(super::setup::run_config(end, Vec::new(), opts), dx, opts);
    let mut sim = Simulation::from_parts(comm, run, vec![rock, gas], &layout, &[None, None])?;
    let start0: std::collections::HashMap<u64, [f64; 2]> = layout
        .id
        .iter()
        .zip(&layout.x)
        .map(|(&id, &x)| (id, x))
        .collect();
    let particles = sim.particles();
    let start = Instant::now();
    let mut samples = Vec::new();
    while sim.time < end {
        // The prescribed gas pressure, through its energy (p = (γ − 1) ρ e).
        let ramped = (std::f64::consts::PI * (sim.time / ramp).min(1.0)).cos();
        let pressure = P * 0.5 * (1.0 - ramped);
        sim.set_energy(1, |rho| pressure / ((GAMMA - 1.0) * rho));
        sim.step()?;
        let st = sim.state();
        let mut local = [0.0; 7];
        for i in 0..st.owned {
            let x = st.x[i];
            let x0 = start0[&st.id[i]];
            let r0 = x0[0].hypot(x0[1]);
            if st.material[i] != 0 || !(1.5 * A..2.5 * A).contains(&r0) {
                continue;
            }
            let (c, s) = (x0[0] / r0, x0[1] / r0);
            let sig = [st.s[i][0] - st.p[i], st.s[i][1] - st.p[i], st.s[i][2]];
            let (rr, tt, ur) = lame(r0);
            let q = pressure / P;
            local[0] += c * c * sig[0] + s * s * sig[1] + 2.0 * c * s * sig[2];
            local[1] += s * s * sig[0] + c * c * sig[1] - 2.0 * c * s * sig[2];
            local[2] += (x[0] - x0[0]) * c + (x[1] - x0[1]) * s;
            local[3] += q * rr;
            local[4] += q * tt;
            local[5] += q * ur;
            local[6] += 1.0;
        }
        let g: Vec<f64> = local.iter().map(|v| comm.sum_f64(&[*v])).collect();
        let n = g[6].max(1.0);
        samples.push((
            sim.time,
            [g[0] / n, g[1] / n, g[2] / n],
            [g[3] / n, g[4] / n, g[5] / n],
        ));
    }
    let cost = Cost {
        particles,
        steps: sim.step,
        wall_s: comm.max_f64(start.elapsed().as_secs_f64()),
        ranks: comm.size(),
    };
    Ok((samples, cost))
}

fn transit() -> f64 {
    B / ((47.2e9 + 4.0 / 3.0 * 24.9e9) / 2773.0f64).sqrt()
}

pub fn run(comm: &dyn Comm, level: usize, opts: &Options) -> Result<Vec<Record>> {
    let dx = SPACINGS[level];
    let (samples, cost) = trace(comm, dx, opts)?;
    // Time means over the last 3 b/c_p.
    let end = samples.last().map_or(0.0, |s| s.0);
    let late: Vec<&Sample> = samples
        .iter()
        .filter(|s| s.0 >= end - HOLD * transit())
        .collect();
    let mean = |k: usize, measured: bool| {
        late.iter()
            .map(|s| if measured { s.1[k] } else { s.2[k] })
            .sum::<f64>()
            / late.len() as f64
    };
    let stress_err =
        relative(mean(0, true), mean(0, false)).max(relative(mean(1, true), mean(1, false)));
    // First order in dx / a; the bounds and the open regression: verify::tolerances.
    let tol = |problem| super::tolerances::tolerance(problem, level, opts);
    Ok(vec![
        record(
            Measure {
                problem: "cavity Lamé stress",
                norm: "max over σ_rr, σ_θθ of |mean - Lamé| / |Lamé|, annulus 1.5a<r<2.5a, last 3 b/c_p",
                value: mean(1, true),
                reference: mean(1, false),
                error: stress_err,
                tolerance: tol("cavity Lamé stress"),
            },
            level,
            dx,
            cost,
            opts,
        ),
        record(
            Measure {
                problem: "cavity Lamé displacement",
                norm: "|mean u_r - Lamé| / Lamé, annulus 1.5a<r<2.5a, last 3 b/c_p",
                value: mean(2, true),
                reference: mean(2, false),
                error: relative(mean(2, true), mean(2, false)),
                tolerance: tol("cavity Lamé displacement"),
            },
            level,
            dx,
            cost,
            opts,
        ),
    ])
}
