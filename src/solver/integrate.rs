//! Central-difference (leapfrog) time integration with one force evaluation per step:
//! a^n from σ^n at x^n; v^(n+1/2) = v^(n−1/2) + ½(dt^(n−1) + dt^n) a^n; x^(n+1) = x^n + dt^n
//! v^(n+1/2); then the kinematics at x^(n+1) advance ρ, e and s to n+1.

use super::physics::{ForcesOut, KinematicsOut};
use super::state::State;
use crate::config::FluidH;
use crate::materials::{Material, PointState, StrainRate};
use rayon::prelude::*;

/// Largest stable step of the owned particles (before the global minimum):
/// cfl · min(h / (c + |v|), sqrt(h / |a|)).
pub fn stable_dt(st: &State, acc: &[[f64; 2]], cfl: f64) -> (f64, usize) {
    (0..st.owned)
        .into_par_iter()
        .map(|i| {
            // |v| and |a| by sqrt: hypot's overflow guard costs a libm call per particle.
            let (v, a) = (st.v[i], acc[i]);
            let v = (v[0] * v[0] + v[1] * v[1]).sqrt();
            let a = (a[0] * a[0] + a[1] * a[1]).sqrt();
            let h = st.h[i];
            let mut dt = h / (st.c[i] + v);
            if a > 0.0 {
                dt = dt.min((h / a).sqrt());
            }
            (cfl * dt, i)
        })
        .reduce(
            || (f64::INFINITY, usize::MAX),
            |a, b| if b.0 < a.0 { b } else { a },
        )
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

/// Largest change of a fluid particle's h in one step (a factor).
const H_RATE: f64 = 1.02;

/// Continuity, energy, Jaumann rotation and the material update over `dt`, ending at `time`.
/// With `fluid_h`, a fluid particle's smoothing length follows its density: h ρ^(1/2) is
/// kept (2-D: the support holds the same mass as the particle's neighbours spread out), up to
/// the cap; with `grow_only` it never shrinks (a compressed fluid keeps its h).
pub fn advance_materials(
    st: &mut State,
    k: &[KinematicsOut],
    materials: &[Box<dyn Material>],
    dt: f64,
    time: f64,
    fluid_h: Option<FluidH>,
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
    );
    fields
        .into_par_iter()
        .for_each(|(rho, e, s, p, c, history, failed, h, &material, k)| {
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
            let mut ps = PointState {
                // A fluid whose h follows its density integrates ln ρ: the products at the
                // centre of a charge rarefy towards vacuum, and ρ (1 − dt ∇·v) crossed zero.
                rho: if follow {
                    *rho * (-dt * div).exp()
                } else {
                    *rho * (1.0 - dt * div)
                },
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
            if let (true, Some(FluidH { h_max, grow_only })) = (follow, fluid_h) {
                // h ρ^(1/2) constant, at most 2 % change per step (LAMMPS SMD's
                // adjust_radius factor 1.02): a gas particle that gains neighbours as its h grows
                // must not see its divergence, and so its h, run away within a step.
                let shrink = if grow_only { 1.0 } else { 1.0 / H_RATE };
                let ratio = (0.5 * dt * div).exp().clamp(shrink, H_RATE);
                *h = (*h * ratio).min(h_max);
            }
            *rho = ps.rho;
            *e = ps.e;
            *s = ps.s;
            *p = ps.p;
            *c = ps.c;
        });
}
