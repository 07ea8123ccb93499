//! 1-D detonation: a long emulsion strip (symmetry planes top and bottom, free ends) lit
//! along its left edge, the programmed burn at the table's D = 4900 m/s. References: D_CJ
//! and P_CJ of the emulsion's JWL from [`super::cj_reference`], a CJ solver that shares no
//! code with `materials::cj`. The pressure peak should travel at D_CJ less the table's
//! shortfall (D is 0.49 % below D_CJ, and the peak cannot outrun the burn) and approach P_CJ
//! as dx shrinks; its lag behind the burn front (against D) should fall at first order; the
//! kinetic plus internal energy (the detonation energy is internal from the start) is
//! conserved (at cfl 0.3). Front: least-squares slope of the pressure-peak position over
//! 30–85 % of the run; peak: the mean of the per-step maximum pressure over the same window.
//! Bounds: verify::tolerances.
//!
//! Lighting the burn at D_CJ instead makes the peak lag the burn more and stay further below
//! P_CJ (0.85–0.92 P_CJ over the three levels).

use super::cj_reference::{self, Cj, JwlParams};
use super::setup::{
    fluid_h, lateral_symmetry, material_table, plane_charge, run_config, timed_run, LayoutBuilder,
};
use super::tolerances::tolerance;
use super::{record, relative, Cost, Measure, Options, Record};
use crate::materials::{from_table, Jwl};
use crate::parallel::Comm;
use crate::solver::Simulation;
use crate::Result;

pub const LENGTH: f64 = 0.1;
const ROWS: usize = 4;
pub const SPACINGS: [f64; 3] = [1e-3, 0.5e-3, 0.25e-3];

/// What one detonation run measured.
pub struct Outcome {
    pub front_speed: f64,
    pub peak_pressure: f64,
    /// max |E − E0| / E0.
    pub energy_drift: f64,
    pub cost: Cost,
    pub dt_ratio: f64,
}

/// The shortfall of the table's D below the independent D_CJ, |D − D_CJ| / D_CJ.
pub fn table_shortfall() -> f64 {
    let d = table_emulsion().detonation_velocity;
    relative(d, reference().d)
}

/// The emulsion's JWL parameters as the independent CJ solver takes them.
pub fn jwl_params(jwl: &Jwl) -> JwlParams {
    JwlParams {
        a: jwl.eos.a,
        b: jwl.eos.b,
        r1: jwl.eos.r1,
        r2: jwl.eos.r2,
        omega: jwl.eos.omega,
        rho0: jwl.rho0,
        e0: jwl.e0,
    }
}

/// The emulsion of configs/materials.toml as tabulated (burn at its D = 4900 m/s).
pub fn table_emulsion() -> Jwl {
    Jwl::from_table("emulsion", &material_table("emulsion")).expect("emulsion builds")
}

/// D_CJ and P_CJ of the emulsion's JWL from the independent solver.
pub fn reference() -> Cj {
    cj_reference::solve(&jwl_params(&table_emulsion()))
}

/// The emulsion the problem runs (the table's).
pub fn emulsion() -> Jwl {
    table_emulsion()
}

pub fn detonate(comm: &dyn Comm, dx: f64, opts: &Options) -> Result<Outcome> {
    let jwl = emulsion();
    let d = jwl.detonation_velocity;
    let width = ROWS as f64 * dx;
    // A line of detonation points on the left edge: t_l = x / D, a planar front.
    let hole = plane_charge(dx, ROWS);
    let mut b = LayoutBuilder::new(&["emulsion"], dx);
    b.fill([0.0, 0.0], [LENGTH, width], 0, 0, jwl.rho0, |_| true);
    let run = fluid_h(
        run_config(0.9 * LENGTH / d, lateral_symmetry(width), opts),
        dx,
        opts,
    );
    let explosive = from_table("emulsion", &material_table("emulsion"))?;
    let mut sim = Simulation::from_parts(comm, run, vec![explosive], &b.layout, &[Some(hole)])?;
    let window = (0.3 * LENGTH / d, 0.85 * LENGTH / d);
    let mut track: Vec<(f64, f64, f64)> = Vec::new();
    let watch = timed_run(&mut sim, |s, _| {
        if s.time < window.0 || s.time > window.1 {
            return;
        }
        // The peak over all ranks: (pressure, position) of the largest.
        let st = s.state();
        let (mut best, mut at) = (f64::NEG_INFINITY, 0.0);
        for i in 0..st.owned {
            if st.p[i] > best {
                best = st.p[i];
                at = st.x[i][0];
            }
        }
        let global = s.comm.max_f64(best);
        let pos = s
            .comm
            .min_f64(if best == global { at } else { f64::INFINITY });
        track.push((s.time, pos, global));
    })?;
    let n = track.len() as f64;
    let (mt, mx) = track
        .iter()
        .fold((0.0, 0.0), |(a, b), &(t, x, _)| (a + t / n, b + x / n));
    let (num, den) = track.iter().fold((0.0, 0.0), |(a, b), &(t, x, _)| {
        (a + (t - mt) * (x - mx), b + (t - mt) * (t - mt))
    });
    let e0 = watch.totals[0].kinetic + watch.totals[0].internal;
    Ok(Outcome {
        front_speed: num / den,
        peak_pressure: track.iter().map(|r| r.2).sum::<f64>() / n,
        energy_drift: watch.energy_error(e0),
        cost: watch.cost,
        dt_ratio: watch.dt_ratio,
    })
}

pub fn run(comm: &dyn Comm, level: usize, opts: &Options) -> Result<Vec<Record>> {
    let dx = SPACINGS[level];
    let cj = reference();
    let o = detonate(comm, dx, opts)?;
    let d = emulsion().detonation_velocity;
    let measures = [
        Measure {
            problem: "detonation front speed",
            norm: "|v_front - D_CJ| / D_CJ (D_CJ: verify::cj_reference)",
            value: o.front_speed,
            reference: cj.d,
            error: relative(o.front_speed, cj.d),
            tolerance: tolerance("detonation front speed", level, opts),
        },
        Measure {
            problem: "detonation front lag behind the burn",
            norm: "|v_front - D| / D (D: the burn's, configs/materials.toml)",
            value: o.front_speed,
            reference: d,
            error: relative(o.front_speed, d),
            tolerance: tolerance("detonation front lag behind the burn", level, opts),
        },
        Measure {
            problem: "detonation peak pressure",
            norm: "|mean peak p - P_CJ| / P_CJ (P_CJ: verify::cj_reference)",
            value: o.peak_pressure,
            reference: cj.p,
            error: relative(o.peak_pressure, cj.p),
            tolerance: tolerance("detonation peak pressure", level, opts),
        },
        Measure {
            problem: "energy, detonation-driven",
            norm: "max |E - E0| / E0 (E = kinetic + internal incl. chemical)",
            value: o.energy_drift,
            reference: 0.0,
            error: o.energy_drift,
            tolerance: tolerance("energy, detonation-driven", level, opts),
        },
    ];
    Ok(measures
        .into_iter()
        .map(|m| record(m, level, dx, o.cost, opts))
        .collect())
}
