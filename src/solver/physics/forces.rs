//! The force pair sums: accelerations, viscous heating and XSPH corrections of every owned
//! particle.

use super::pair_pass::masked_pass;
use super::{interface_share, PairParams};
use crate::geometry::Point;
use crate::kernel::Kernel;
use crate::neighbours::NeighbourList;
use crate::solver::state::State;
use rayon::prelude::*;

#[derive(Clone, Copy, Debug, Default)]
pub struct ForcesOut {
    pub acc: [f64; 2],
    /// Heating rate (specific) of the viscosity and the artificial stress.
    pub de_visc: f64,
    /// XSPH velocity correction for the position update.
    pub xsph_dv: [f64; 2],
    /// ∇·v at x^n from v^(n−½) (plain SPH, Σ_b V_b (v_b − v_a) · ∇_a W), summed only for the
    /// fluids whose h follows their density (`PairParams::fluid_materials`): it bounds the
    /// step so that h can follow the density (`integrate::stable_dt`); zero elsewhere.
    pub div_v: f64,
}

/// In-plane Cauchy stress (xx, xy, yy) and the artificial stress (xx, xy, yy).
fn stress_terms(st: &State, prm: &PairParams, i: usize) -> ([f64; 3], [f64; 3]) {
    let s = st.s[i];
    let p = st.p[i];
    let sig = [s[0] - p, s[2], s[1] - p];
    if prm.sph.artificial_stress == 0.0 || st.failed[i] {
        return (sig, [0.0; 3]);
    }
    // Principal stresses; a repulsive correction opposes each tensile one (Gray et al. 2001).
    // The principal angle θ enters only through cos 2θ and sin 2θ, taken from the Mohr circle
    // (centre, radius) rather than by atan2 and sin_cos.
    let centre = 0.5 * (sig[0] + sig[2]);
    let half_diff = 0.5 * (sig[0] - sig[2]);
    let radius = (half_diff * half_diff + sig[1] * sig[1]).sqrt();
    let (cos2, sin2) = if radius > 0.0 {
        (half_diff / radius, sig[1] / radius)
    } else {
        (1.0, 0.0)
    };
    let (c2, s2, sc) = (0.5 * (1.0 + cos2), 0.5 * (1.0 - cos2), 0.5 * sin2);
    let p1 = centre + radius;
    let p2 = centre - radius;
    let eps = prm.sph.artificial_stress;
    let r1 = if p1 > 0.0 { -eps * p1 } else { 0.0 };
    let r2 = if p2 > 0.0 { -eps * p2 } else { 0.0 };
    (sig, [r1 * c2 + r2 * s2, (r1 - r2) * sc, r1 * s2 + r2 * c2])
}

/// Accelerations, viscous heating and XSPH corrections of the owned particles:
/// dv_i/dt = Σ_j m_j/(ρ_i ρ_j) [σ_i + σ_j + f_ij⁴ (R_i + R_j) − q_ij I] · ∇_i W_ij (with
/// 2 σ* for σ_i + σ_j between materials, see [`interface_share`]), the partner
/// of the volume-weighted velocity gradient (momentum and energy conserving), with the
/// Monaghan viscous pressure q_ij = ρ̄ (−α c̄ μ + β μ²) on approaching pairs.
pub fn forces(st: &State, nl: &NeighbourList, prm: &PairParams) -> Vec<ForcesOut> {
    forces_of(st, nl, prm, None)
}

/// [`forces`] of the owned particles `active` marks (by local index; all with `None`); the
/// others get zero sums. A pair adds to each of its marked particles the terms it adds with
/// every particle marked, in the same order: the marked particles' sums keep their bits
/// (multi-rate stepping, `solver::multirate`).
pub fn forces_of(
    st: &State,
    nl: &NeighbourList,
    prm: &PairParams,
    active: Option<&[bool]>,
) -> Vec<ForcesOut> {
    let pts = force_points(st, nl, prm);
    let first = |a: usize| {
        let own = Kernel::new(prm.sph.kernel, pts[a].h);
        (own, 1.0 / own.w(pts[a].h / prm.sph.h_over_dx))
    };
    let mut out: Vec<ForcesOut> = masked_pass(
        prm.isa,
        nl,
        st.owned,
        active,
        first,
        #[inline(always)]
        |&(own, own_inv_w_dp), a, b, acc_a, acc_b| {
            force_pair(st, nl, &pts, prm, &own, own_inv_w_dp, a, b, acc_a, acc_b)
        },
    );
    if prm.sph.xsph > 0.0 {
        for o in &mut out {
            o.xsph_dv = o.xsph_dv.map(|a| a * prm.sph.xsph);
        }
    }
    out
}

/// The force terms of the pair (a, b) from each side (acceleration, viscous heating, XSPH),
/// added to the sums it is given; b's terms are a's with a and b exchanged.
#[allow(clippy::too_many_arguments)]
// Inlined at both call sites of `pair_pass` (see `kinematic_pair`).
#[inline(always)]
fn force_pair(
    st: &State,
    nl: &NeighbourList,
    pts: &[ForcePoint],
    prm: &PairParams,
    own: &Kernel,
    own_inv_w_dp: f64,
    a: usize,
    b: usize,
    acc_a: Option<&mut ForcesOut>,
    acc_b: Option<&mut ForcesOut>,
) {
    let (p, q) = (&pts[a], &pts[b]);
    let d = [p.x[0] - q.x[0], p.x[1] - q.x[1]];
    let r2 = d[0] * d[0] + d[1] * d[1];
    let same = q.h == p.h;
    let k = if same {
        *own
    } else {
        Kernel::pair(prm.sph.kernel, p.h, q.h)
    };
    let hij = k.h;
    if r2 >= k.support2() {
        return;
    }
    let (w, gr) = k.w_and_grad_over_r(r2.sqrt());
    let g = [gr * d[0], gr * d[1]];
    // m_b/(ρ_a ρ_b) as V_b/ρ_a, and its partner V_a/ρ_b.
    let pair_a = q.volume * p.inv_rho;
    let pair_b = p.volume * q.inv_rho;
    let (ai, aj) = (p.sig, q.sig);
    let cross = q.material != p.material;
    // σ_a + σ_b, or 2 σ* between materials: the partner of the kinematics' 2 w_b
    // (v_b − v_a), so the pair's work is the stress power of the two particles. Each side
    // weighs (own, other) stress by 2 (w_other, 1 − w_other), w_other its interface share
    // of the other particle.
    let (mut t_a, mut t_b, w_other_a, w_other_b) = if cross {
        let (za, zb) = (p.rho * p.c, q.rho * q.c);
        let (share_a, share_b) = (interface_share(za, zb), interface_share(zb, za));
        (
            weighted_sum(2.0 * share_a, ai, 2.0 * (1.0 - share_a), aj),
            weighted_sum(2.0 * share_b, aj, 2.0 * (1.0 - share_b), ai),
            2.0 * share_a,
            2.0 * share_b,
        )
    } else {
        let t = [ai[0] + aj[0], ai[1] + aj[1], ai[2] + aj[2]];
        (t, t, 1.0, 1.0)
    };
    let vij = [p.v[0] - q.v[0], p.v[1] - q.v[1]];
    // The pair's work against the artificial stress, v_ab · (f (R_a + R_b) · g) (the same
    // bits from b's side: both factors change sign).
    let mut art_work = None;
    // Most pairs have no tensile particle: their correction is zero and is skipped (adding
    // zeros would not change a sum).
    if prm.sph.artificial_stress > 0.0 && (p.tensile || q.tensile) {
        let inv_w_dp = if same {
            own_inv_w_dp
        } else {
            1.0 / k.w(hij / prm.sph.h_over_dx)
        };
        let f = (w * inv_w_dp).powi(4);
        let (ri, rj) = (p.art, q.art);
        let fr = [
            f * (ri[0] + rj[0]),
            f * (ri[1] + rj[1]),
            f * (ri[2] + rj[2]),
        ];
        for c in 0..3 {
            t_a[c] += fr[c];
        }
        if cross {
            for c in 0..3 {
                t_b[c] += fr[c];
            }
        }
        let rg = [fr[0] * g[0] + fr[1] * g[1], fr[1] * g[0] + fr[2] * g[1]];
        art_work = Some(vij[0] * rg[0] + vij[1] * rg[1]);
    }
    // v_ab · g, for the viscous heat and the fluids' divergence.
    let vg = vij[0] * g[0] + vij[1] * g[1];
    let vr = vij[0] * d[0] + vij[1] * d[1];
    let (pi, approaching) = if vr < 0.0 {
        let mu = hij * vr / (r2 + 0.01 * hij * hij);
        let cbar = 0.5 * (p.c + q.c);
        // Between materials the harmonic mean, which follows the lighter one: the
        // arithmetic mean gave air beside products 500 × its own density.
        let rhobar = if cross {
            2.0 * p.rho * q.rho / (p.rho + q.rho)
        } else {
            0.5 * (p.rho + q.rho)
        };
        let pi = rhobar * (-prm.sph.av_alpha * cbar * mu + prm.sph.av_beta * mu * mu);
        (pi, true)
    } else {
        (0.0, false)
    };
    let xsph = prm.sph.xsph > 0.0;
    // Both sides' term is −V_other v_ab · g (b's gradient and relative velocity both change
    // sign).
    let (div_a, div_b) = (prm.is_fluid(p.material), prm.is_fluid(q.material));
    let tg_a = stress_dot(t_a, pi, g);
    // Within a material both sides have the same stress sum.
    let tg_b = if cross { stress_dot(t_b, pi, g) } else { tg_a };
    if let Some(o) = acc_a {
        let tg = tg_a;
        o.acc[0] += pair_a * tg[0];
        o.acc[1] += pair_a * tg[1];
        // The artificial stress's energy partner (Monaghan 2000): its work is heat, shared
        // as the viscous heat; without it the correction made energy (+7 % for blocks
        // meeting at 2 × 2000 m/s).
        if let Some(aw) = art_work {
            o.de_visc -= 0.5 * w_other_a * pair_a * aw;
        }
        // The viscous heat is shared as the interface motion: w_b to a (½ within a
        // material), so air beside rock takes the heat of their collision.
        if approaching {
            o.de_visc += 0.5 * w_other_a * pair_a * pi * vg;
        }
        if div_a {
            o.div_v -= q.volume * vg;
        }
        if xsph {
            let wr = st.mass[nl.sequence[b] as usize] * w / (0.5 * (p.rho + q.rho));
            o.xsph_dv[0] -= wr * vij[0];
            o.xsph_dv[1] -= wr * vij[1];
        }
    }
    if let Some(o) = acc_b {
        // b's gradient is −g and its relative velocity −vij.
        let tg = tg_b;
        o.acc[0] += pair_b * -tg[0];
        o.acc[1] += pair_b * -tg[1];
        if let Some(aw) = art_work {
            o.de_visc -= 0.5 * w_other_b * pair_b * aw;
        }
        if approaching {
            o.de_visc += 0.5 * w_other_b * pair_b * pi * vg;
        }
        if div_b {
            o.div_v -= p.volume * vg;
        }
        if xsph {
            let wr = st.mass[nl.sequence[a] as usize] * w / (0.5 * (q.rho + p.rho));
            o.xsph_dv[0] -= wr * -vij[0];
            o.xsph_dv[1] -= wr * -vij[1];
        }
    }
}

/// wa a + wb b for stress triples (xx, xy, yy).
#[inline]
fn weighted_sum(wa: f64, a: [f64; 3], wb: f64, b: [f64; 3]) -> [f64; 3] {
    [
        wa * a[0] + wb * b[0],
        wa * a[1] + wb * b[1],
        wa * a[2] + wb * b[2],
    ]
}

/// (t − π I) · g for a symmetric tensor t = (xx, xy, yy).
#[inline]
fn stress_dot(t: [f64; 3], pi: f64, g: [f64; 2]) -> [f64; 2] {
    [
        (t[0] - pi) * g[0] + t[1] * g[1],
        t[1] * g[0] + (t[2] - pi) * g[1],
    ]
}

/// What the forces loop reads of one entry, packed into two cache lines (see
/// [`KinematicPoint`]); the stress terms are computed once per entry, not once per pair.
#[derive(Clone, Copy, Debug, Default)]
#[repr(align(64))]
struct ForcePoint {
    x: Point,
    v: Point,
    volume: f64,
    rho: f64,
    inv_rho: f64,
    c: f64,
    h: f64,
    /// In-plane Cauchy stress (xx, xy, yy).
    sig: [f64; 3],
    /// Artificial stress (xx, xy, yy).
    art: [f64; 3],
    /// Whether `art` is not zero (a principal stress is tensile).
    tensile: bool,
    material: u16,
}

/// The points of every local entry, by position in `nl`.
fn force_points(st: &State, nl: &NeighbourList, prm: &PairParams) -> Vec<ForcePoint> {
    nl.sequence
        .par_iter()
        .map(|&i| i as usize)
        .map(|i| {
            let (sig, art) = stress_terms(st, prm, i);
            ForcePoint {
                x: st.x[i],
                v: st.v[i],
                volume: st.mass[i] / st.rho[i],
                rho: st.rho[i],
                inv_rho: 1.0 / st.rho[i],
                c: st.c[i],
                h: st.h[i],
                sig,
                art,
                tensile: art != [0.0; 3],
                material: st.material[i],
            }
        })
        .collect()
}
