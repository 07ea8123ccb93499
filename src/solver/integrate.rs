//! Central-difference (leapfrog) time integration with one force evaluation per step:
//! a^n from σ^n at x^n; v^(n+1/2) = v^(n−1/2) + ½(dt^(n−1) + dt^n) a^n; x^(n+1) = x^n + dt^n
//! v^(n+1/2); then the kinematics at x^(n+1) advance ρ, e and s to n+1.

use super::physics::{ForcesOut, KinematicsOut};
use super::state::State;
use crate::config::FluidH;
use crate::materials::{Material, PointState, StrainRate};
use rayon::prelude::*;

/// Largest stable step of the owned particles (before the global minimum):
/// cfl · min(h / (c + |v|), sqrt(h / |a|)); for a fluid whose h follows its density
/// (`fluid_h`) also `H_STEP` / |∇·v| (expansion only when h only grows), so that h can keep
/// h ρ^½ within its per-step limit `H_RATE`: a limit on the change of ln h per step, as SWIFT's
/// time step for its `SPH:max_volume_change` (docs/solver.md, "Fluid smoothing length").
pub fn stable_dt(
    st: &State,
    f: &[ForcesOut],
    acc: &[[f64; 2]],
    cfl: f64,
    fluid_h: Option<FluidH>,
) -> (f64, usize) {
    (0..st.owned)
        .into_par_iter()
        .map(|i| (particle_dt(st, f, acc, cfl, fluid_h, i), i))
        .reduce(
            || (f64::INFINITY, usize::MAX),
            |a, b| if b.0 < a.0 { b } else { a },
        )
}

/// The stable step of every owned particle (multi-rate stepping gives each its own level).
pub fn particle_dts(
    st: &State,
    f: &[ForcesOut],
    acc: &[[f64; 2]],
    cfl: f64,
    fluid_h: Option<FluidH>,
) -> Vec<f64> {
    (0..st.owned)
        .into_par_iter()
        .map(|i| particle_dt(st, f, acc, cfl, fluid_h, i))
        .collect()
}

/// The stable step of owned particle `i` (see [`stable_dt`]).
#[inline]
fn particle_dt(
    st: &State,
    f: &[ForcesOut],
    acc: &[[f64; 2]],
    cfl: f64,
    fluid_h: Option<FluidH>,
    i: usize,
) -> f64 {
    // |v| and |a| by sqrt: hypot's overflow guard costs a libm call per particle.
    let (v, a) = (st.v[i], acc[i]);
    let v = (v[0] * v[0] + v[1] * v[1]).sqrt();
    let a = (a[0] * a[0] + a[1] * a[1]).sqrt();
    let h = st.h[i];
    let mut dt = h / (st.c[i] + v);
    if a > 0.0 {
        dt = dt.min((h / a).sqrt());
    }
    dt *= cfl;
    // A particle at the cap cannot follow its density any further: the limit would
    // only shorten the step (on the 11 mm notched charge at 0.5 mm the centre's
    // products reach the cap at 14 µs and the step then fell 10 × in 40 steps).
    if let Some(FluidH { grow_only, .. }) = fluid_h.filter(|c| h < c.h_max) {
        let div = f[i].div_v;
        let rate = if grow_only { div.max(0.0) } else { div.abs() };
        if rate > 0.0 {
            dt = dt.min(H_STEP / rate);
        }
    }
    dt
}

/// Kick and drift of the owned particles; the viscous heating of the forces stage goes into
/// the energy here. Fixed particles keep zero velocity.
pub fn kick_drift(
    st: &mut State,
    f: &[ForcesOut],
    acc: &[[f64; 2]],
    dt_kick: f64,
    dt: f64,
    fixed: impl Fn(&State, usize) -> bool,
) {
    for i in 0..st.owned {
        // A fixed layer keeps its velocity: zero, or a grip speed a case prescribed.
        if !fixed(st, i) {
            st.v[i][0] += dt_kick * acc[i][0];
            st.v[i][1] += dt_kick * acc[i][1];
        }
        st.e[i] += dt * f[i].de_visc;
        st.x[i][0] += dt * (st.v[i][0] + f[i].xsph_dv[0]);
        st.x[i][1] += dt * (st.v[i][1] + f[i].xsph_dv[1]);
    }
}

/// Largest change of a fluid particle's h in one step (a factor): LAMMPS SMD's
/// `adjust_radius` factor.
const H_RATE: f64 = 1.02;

/// The largest dt |∇·v| the step limit of a density-following fluid allows: half of
/// 2 ln `H_RATE`, where h ρ^½ kept would need h to change by `H_RATE` (d ln h = ½ ∇·v dt in
/// 2-D). The half is a margin for ∇·v changing between x^n, where the limit sees it, and the
/// mid step, where the update uses it: on configs/tiny.toml (air gap) to 20 µs, with the
/// whole 2 ln `H_RATE` 43 of its 292 fluid particles end with h ρ^½ more than 2 % off (up to
/// 28 %, the compressed air), with the half none (0.9964–1.0002; 248 and 354 steps).
const H_STEP: f64 = 0.019_802_627_296_179_73; // ln 1.02

/// Continuity, energy, Jaumann rotation and the material update over `dt`, ending at `time`.
/// With `fluid_h`, a fluid particle's smoothing length follows its density: h ρ^(1/2) is
/// kept (2-D: the support holds the same mass as the particle's neighbours spread out), up to
/// the cap, where the density stops falling with it (the floor below); with `grow_only` it
/// never shrinks (a compressed fluid keeps its h) and has no floor. With `only`, the owned
/// particles it marks alone advance (multi-rate: those whose step ends at `time`).
pub fn advance_materials(
    st: &mut State,
    k: &[KinematicsOut],
    materials: &[Box<dyn Material>],
    dt: f64,
    time: f64,
    fluid_h: Option<FluidH>,
    only: Option<&[bool]>,
) {
    let n = st.owned;
    // In place, field by field: no per-particle record is collected and copied back.
    let fields = (
        &mut st.rho[..n],
        &mut st.e[..n],
        &mut st.s[..n],
        &mut st.p[..n],
        &mut st.c[..n],
        &mut st.history[..n],
        &mut st.failed[..n],
        &mut st.h[..n],
        &st.material[..n],
        &k[..n],
        0..n,
    );
    fields
        .into_par_iter()
        .for_each(|(rho, e, s, p, c, history, failed, h, &material, k, i)| {
            if only.is_some_and(|m| !m[i]) {
                return;
            }
            let l = k.grad_v;
            // σ : L with σ = −p I + s (D_zz = 0 in plane strain).
            let power = (s[0] - *p) * l[0] + (s[1] - *p) * l[3] + s[2] * (l[1] + l[2]);
            let lr = k.rate_grad_v;
            let w = 0.5 * (lr[1] - lr[2]);
            let rate = StrainRate {
                d: [lr[0], lr[3], 0.5 * (lr[1] + lr[2])],
                w,
                dt,
            };
            let rotated = [
                s[0] + dt * 2.0 * w * s[2],
                s[1] - dt * 2.0 * w * s[2],
                s[2] + dt * w * (s[1] - s[0]),
                s[3],
            ];
            let material = &materials[material as usize];
            let div = l[0] + l[3];
            let follow = fluid_h.is_some() && material.is_fluid();
            let mut rho_new = if follow {
                // A fluid whose h follows its density integrates ln ρ: the products at the
                // centre of a charge rarefy towards vacuum, and ρ (1 − dt ∇·v) crossed zero.
                *rho * (-dt * div).exp()
            } else {
                *rho * (1.0 - dt * div)
            };
            if let (true, Some(FluidH { h_max, grow_only })) = (follow, fluid_h) {
                // h ρ^(1/2) constant, at most 2 % change per step (LAMMPS SMD's
                // adjust_radius factor 1.02): a gas particle that gains neighbours as its h grows
                // must not see its divergence, and so its h, run away within a step. The step
                // limit (`stable_dt`) keeps the change within it below the cap.
                let shrink = if grow_only { 1.0 } else { 1.0 / H_RATE };
                let ratio = (0.5 * dt * div).exp().clamp(shrink, H_RATE);
                let grown = *h * ratio;
                if grown >= h_max && !grow_only {
                    // At the cap the density the particle can resolve ends: the one whose
                    // h ρ^½ (this step's) puts h at the cap. Below it the equation of state
                    // would see a density no neighbour sum supports, and p/ρ² diverged
                    // (docs/solver.md, "Fluid smoothing length"). A grow-only h keeps no
                    // h ρ^½ (it does not shrink under compression), so it has no floor.
                    let floor = (h.min(h_max) / h_max).powi(2) * *rho;
                    rho_new = rho_new.max(floor);
                }
                *h = grown.min(h_max);
            }
            let mut ps = PointState {
                rho: rho_new,
                e: *e + dt * power / *rho,
                s: rotated,
                p: *p,
                c: *c,
                time,
            };
            material.update(&rate, &mut ps, history);
            // Trapezoidal stress power: the step's work uses the mean of old and new stress,
            // each over the density it acts with in the momentum equation (ρ^(n+1) for the
            // new stress: with ρ^n for both, the expanding products gained energy at first
            // order in dt).
            let power_new =
                (ps.s[0] - ps.p) * l[0] + (ps.s[1] - ps.p) * l[3] + ps.s[2] * (l[1] + l[2]);
            ps.e += 0.5 * dt * (power_new / ps.rho - power / *rho);
            *failed = material.is_failed(history);
            *rho = ps.rho;
            *e = ps.e;
            *s = ps.s;
            *p = ps.p;
            *c = ps.c;
        });
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::materials::IdealGas;

    /// One gas particle expanding at a uniform ∇·v = `div` for `steps` steps of `dt`:
    /// the (h, ρ) after each step.
    fn expand(div: f64, dt: f64, steps: usize, fluid_h: FluidH) -> Vec<(f64, f64)> {
        let gas: Vec<Box<dyn Material>> = vec![Box::new(IdealGas {
            name: "gas".into(),
            rho0: 1.2,
            gamma: 1.4,
            e0: 2.1e5,
            ambient: 0.0,
        })];
        let mut st = State::default();
        st.push_partial(0, [0.0; 2], [0.0; 2], 1.2e-6, 1.2, 1.2e-3);
        st.owned = 1;
        st.e[0] = 2.1e5;
        let grad = [0.5 * div, 0.0, 0.0, 0.5 * div];
        let k = [KinematicsOut {
            grad_v: grad,
            rate_grad_v: grad,
        }];
        (0..steps)
            .map(|n| {
                advance_materials(
                    &mut st,
                    &k,
                    &gas,
                    dt,
                    (n + 1) as f64 * dt,
                    Some(fluid_h),
                    None,
                );
                (st.h[0], st.rho[0])
            })
            .collect()
    }

    /// Within the step limit (`stable_dt`'s dt ∇·v ≤ ln 1.02) h ρ^½ stays as it started to
    /// round-off; at the cap h stops and the density with it (the floor); beyond the limit the
    /// 2 % clamp holds h back, the lag the step limit exists to prevent.
    #[test]
    fn h_follows_the_density_to_the_cap_and_the_density_stops_there() {
        let cap = FluidH {
            h_max: 8.0 * 1.2e-3,
            grow_only: false,
        };
        let kept = 1.2e-3 * 1.2f64.sqrt();
        let div = 1e5;
        let dt = H_STEP / div;
        let path = expand(div, dt, 400, cap);
        // ln 8 / (½ ln 1.02) = 210 steps to the cap.
        let at_cap = path.iter().position(|&(h, _)| h == cap.h_max).unwrap();
        assert!(
            (205..=212).contains(&at_cap),
            "cap reached at step {at_cap}"
        );
        for &(h, rho) in &path[..at_cap] {
            assert!(
                (h * rho.sqrt() / kept - 1.0).abs() < 1e-12,
                "h {h}, rho {rho}"
            );
        }
        // The step that reaches the cap floors the density at (h/h_max)² of its start: h ρ^½
        // stays kept to round-off, and nothing changes after it.
        let floor = path[at_cap].1;
        assert!((cap.h_max * floor.sqrt() / kept - 1.0).abs() < 1e-12);
        assert!(path[at_cap..]
            .iter()
            .all(|&(h, rho)| h == cap.h_max && rho == floor));
        // Without the floor the density would have gone on falling (grow-only h has none).
        let grow = expand(
            div,
            dt,
            400,
            FluidH {
                grow_only: true,
                ..cap
            },
        );
        assert_eq!(grow[at_cap].0, cap.h_max);
        assert!(
            grow[399].1 < 0.1 * floor,
            "grow-only density {}",
            grow[399].1
        );
        // Four times the step limit: the clamp binds and h ρ^½ falls behind.
        let (h, rho) = expand(div, 4.0 * dt, 20, cap)[19];
        assert!(h * rho.sqrt() / kept < 0.85, "h {h}, rho {rho}");
    }

    /// The step limit: ln 1.02 / |∇·v| for a fluid below its cap, expansion only with
    /// `grow_only`, none at the cap or without `fluid_h`.
    #[test]
    fn the_step_keeps_a_fluid_within_what_its_h_may_follow() {
        let mut st = State::default();
        st.push_partial(0, [0.0; 2], [0.0; 2], 1.0, 1.0, 1e-3);
        st.owned = 1;
        st.c[0] = 1.0;
        let acc = [[0.0; 2]];
        let cfl_dt = 0.3 * 1e-3;
        let dt = |div: f64, h_max: f64, grow_only: bool, on: bool| {
            let f = [ForcesOut {
                div_v: div,
                ..Default::default()
            }];
            let fluid_h = on.then_some(FluidH { h_max, grow_only });
            stable_dt(&st, &f, &acc, 0.3, fluid_h).0
        };
        assert_eq!(dt(100.0, 1.0, false, true), H_STEP / 100.0);
        assert_eq!(dt(-100.0, 1.0, false, true), H_STEP / 100.0);
        assert_eq!(dt(-100.0, 1.0, true, true), cfl_dt);
        assert_eq!(dt(100.0, 1.0, true, true), H_STEP / 100.0);
        assert_eq!(dt(100.0, 1e-3, false, true), cfl_dt, "at the cap");
        assert_eq!(dt(100.0, 1.0, false, false), cfl_dt, "fixed h");
        assert_eq!(dt(1e-3, 1.0, false, true), cfl_dt, "a slow expansion");
    }
}
