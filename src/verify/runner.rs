//! The suite: every problem at its levels (only the coarsest with `quick`), and the option
//! variants (kernel, h/dx, kernel correction, layout, fixed and grow-only fluid h) on the
//! problems they apply to.

use super::orders::order_records;
use super::{
    brazilian, cavity, detonation, energy, fracture, graded, graded_energy, jh2_paths, plate,
    pwave, rings, spall, Options, Record,
};
use crate::config::FluidHMode;
use crate::kernel::KernelKind;
use crate::parallel::Comm;
use crate::Result;

/// How much of the suite to run.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Depth {
    /// The coarsest level of every problem and every option variant at it.
    Quick,
    /// Every level of every problem with the default options, the variants at the two coarser
    /// levels (the finest costs most), and the long elastic run.
    Full,
}

/// Option variants compared against the defaults.
pub fn variants() -> Vec<Options> {
    let d = Options::default();
    vec![
        // Wendland C2 at h/dx = 1.5: at the default 1.2 its lattice sums fall short (the
        // gradient moment Σ V (x_j − x_i) ⊗ ∇W is 0.964 I on a square lattice, 0.997 I at
        // 1.5), which slows the P-wave by ~4 % at every dx (`blastsph verify --only pwave`
        // runs both); the cubic spline's moment is 0.991 I at 1.2.
        Options {
            kernel: KernelKind::WendlandC2,
            h_over_dx: 1.5,
            ..d
        },
        Options {
            h_over_dx: 1.5,
            ..d
        },
        Options {
            kernel_correction: true,
            ..d
        },
    ]
}

type Problem = fn(&dyn Comm, usize, &Options) -> Result<Vec<Record>>;

/// Problems with a spacing, and whether the kernel/h/correction variants apply.
fn problems() -> Vec<(&'static str, Problem, bool)> {
    vec![
        ("pwave", pwave::run as Problem, true),
        ("graded", graded::run, false),
        ("graded_energy", graded_energy::run, false),
        ("plate", plate::run, true),
        ("energy", energy::run, true),
        ("detonation", detonation::run, false),
        ("cavity", cavity::run, false),
        ("rings", |c, l, _| rings::run(c, l), false),
        ("fracture", fracture::run, false),
        ("spall", spall::run, false),
        ("brazilian", brazilian::run, false),
    ]
}

/// Run the suite; `progress` sees each record as it is made.
pub fn run_suite(
    comm: &dyn Comm,
    depth: Depth,
    only: Option<&str>,
    levels: Option<&[usize]>,
    mut progress: impl FnMut(&Record),
) -> Result<Vec<Record>> {
    let levels: &[usize] = match (levels, depth) {
        (Some(l), _) => l,
        (None, Depth::Quick) => &[0],
        (None, Depth::Full) => &[0, 1, 2],
    };
    let mut out = Vec::new();
    let mut keep = |recs: Vec<Record>, out: &mut Vec<Record>| {
        for r in recs {
            progress(&r);
            out.push(r);
        }
    };
    let wanted = |name: &str| only.is_none_or(|o| o.split(',').any(|w| w.trim() == name));
    if wanted("jh2") {
        for &l in levels {
            keep(jh2_paths::run(l)?, &mut out);
        }
    }
    for (name, run, varies) in problems() {
        if !wanted(name) {
            continue;
        }
        for &l in levels {
            keep(run(comm, l, &Options::default())?, &mut out);
            if varies && (depth == Depth::Quick || l < 2) {
                for v in variants() {
                    keep(run(comm, l, &v)?, &mut out);
                }
            }
            if name == "cavity" && (depth == Depth::Quick || l < 2) {
                let adaptive = Options {
                    adaptive: true,
                    ..Options::default()
                };
                keep(run(comm, l, &adaptive)?, &mut out);
            }
            // The problems with a fluid, with its h fixed (the detonation at every level: its
            // finest costs 5 s).
            if name == "detonation" || (name == "cavity" && (depth == Depth::Quick || l < 2)) {
                let fluid = Options {
                    fluid_h: FluidHMode::Fixed,
                    ..Options::default()
                };
                keep(run(comm, l, &fluid)?, &mut out);
            }
            if name == "detonation" {
                let expand = Options {
                    fluid_h: FluidHMode::Expand,
                    ..Options::default()
                };
                keep(run(comm, l, &expand)?, &mut out);
            }
        }
    }
    if depth == Depth::Full && wanted("long") {
        let tol = super::tolerances::tolerance("energy, long elastic run", 0, &Options::default());
        keep(vec![energy::long_record(comm, 100_000, tol)?], &mut out);
    }
    let orders = order_records(&out);
    keep(orders, &mut out);
    Ok(out)
}
