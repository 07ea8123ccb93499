//! The SPH pair sums, written once: kinematics (velocity gradient → continuity, strain rate,
//! spin, stress power) and forces (momentum with the full Cauchy stress, artificial viscosity,
//! artificial stress, XSPH, viscous heating). They read owned + halo slices and know nothing
//! of ranks; every particle sums over its neighbours in the list's (global id) order.

use super::state::State;
use crate::config::{KernelKind, RunConfig};
use crate::geometry::Point;
use crate::isa::Isa;
use crate::kernel::Kernel;
use crate::neighbours::NeighbourList;
use rayon::prelude::*;

/// Coefficients of the pair terms.
#[derive(Clone, Copy, Debug)]
pub struct PairParams {
    pub kernel: KernelKind,
    pub h_over_dx: f64,
    pub av_alpha: f64,
    pub av_beta: f64,
    /// Artificial stress ε (exponent n = 4).
    pub artificial_stress: f64,
    pub xsph: f64,
    pub kernel_correction: bool,
    /// Instruction set of the pair loops (the results do not depend on it).
    pub isa: Isa,
}

impl PairParams {
    pub fn from_run(run: &RunConfig) -> PairParams {
        PairParams {
            kernel: run.kernel,
            h_over_dx: run.h_over_dx,
            av_alpha: run.av_alpha,
            av_beta: run.av_beta,
            artificial_stress: run.artificial_stress,
            xsph: run.xsph,
            kernel_correction: run.kernel_correction,
            isa: Isa::best(),
        }
    }
}

/// Velocity gradient of one particle, L_ab = ∂v_a/∂x_b as (xx, xy, yx, yy).
pub type Gradient = [f64; 4];

#[derive(Clone, Copy, Debug, Default)]
pub struct KinematicsOut {
    /// Σ_j V_j (v_j − v_i) ⊗ ∇_i W_ij with V_j = m_j/ρ_j: with it continuity and stress power
    /// are the exact counterparts of the momentum equation (energy conserving), and volumes
    /// rather than masses weight the sum, which keeps it sane across density ratios of 10³
    /// (rock against air).
    pub grad_v: Gradient,
    /// The same gradient, renormalised when kernel correction is on (for D and W).
    pub rate_grad_v: Gradient,
}

/// The kernel of one smoothing length, prepared for pair loops: ∇W = d · grad_over_r(r) with
/// no division in the common branches (same function as [`Kernel`], reordered arithmetic).
#[derive(Clone, Copy, Debug)]
struct PairKernel {
    kind: KernelKind,
    h: f64,
    inv_h: f64,
    /// Normalisation over h² (gradient factor).
    grad_norm: f64,
    norm: f64,
    support2: f64,
}

impl PairKernel {
    fn new(kind: KernelKind, h: f64) -> PairKernel {
        // Both kernels are normalised so that W(0) is their normalisation constant.
        let norm = Kernel::new(kind, h).w(0.0);
        PairKernel {
            kind,
            h,
            inv_h: 1.0 / h,
            grad_norm: norm / (h * h),
            norm,
            support2: 4.0 * h * h,
        }
    }

    /// Kernel of the mean smoothing length of two particles.
    fn pair(kind: KernelKind, hi: f64, hj: f64) -> PairKernel {
        PairKernel::new(kind, 0.5 * (hi + hj))
    }

    /// (dW/dr) / r.
    #[inline]
    fn grad_over_r(&self, r: f64) -> f64 {
        let q = r * self.inv_h;
        match self.kind {
            KernelKind::CubicSpline => {
                if q < 1.0 {
                    self.grad_norm * (-3.0 + 2.25 * q)
                } else if q < 2.0 {
                    let t = 2.0 - q;
                    -0.75 * self.grad_norm * t * t / q
                } else {
                    0.0
                }
            }
            KernelKind::WendlandC2 => {
                if q < 2.0 {
                    let t = 1.0 - 0.5 * q;
                    -5.0 * self.grad_norm * t * t * t
                } else {
                    0.0
                }
            }
        }
    }

    /// (W, (dW/dr) / r) in one branch (the same arithmetic as [`PairKernel::w`] and
    /// [`PairKernel::grad_over_r`]).
    #[inline]
    fn w_and_grad_over_r(&self, r: f64) -> (f64, f64) {
        let q = r * self.inv_h;
        match self.kind {
            KernelKind::CubicSpline => {
                if q < 1.0 {
                    (
                        self.norm * (1.0 - 1.5 * q * q + 0.75 * q * q * q),
                        self.grad_norm * (-3.0 + 2.25 * q),
                    )
                } else if q < 2.0 {
                    let t = 2.0 - q;
                    (
                        0.25 * self.norm * t * t * t,
                        -0.75 * self.grad_norm * t * t / q,
                    )
                } else {
                    (0.0, 0.0)
                }
            }
            KernelKind::WendlandC2 => {
                if q < 2.0 {
                    let t = 1.0 - 0.5 * q;
                    (
                        self.norm * t * t * t * t * (2.0 * q + 1.0),
                        -5.0 * self.grad_norm * t * t * t,
                    )
                } else {
                    (0.0, 0.0)
                }
            }
        }
    }

    #[inline]
    fn w(&self, r: f64) -> f64 {
        let q = r * self.inv_h;
        match self.kind {
            KernelKind::CubicSpline => {
                if q < 1.0 {
                    self.norm * (1.0 - 1.5 * q * q + 0.75 * q * q * q)
                } else if q < 2.0 {
                    let t = 2.0 - q;
                    0.25 * self.norm * t * t * t
                } else {
                    0.0
                }
            }
            KernelKind::WendlandC2 => {
                if q < 2.0 {
                    let t = 1.0 - 0.5 * q;
                    self.norm * t * t * t * t * (2.0 * q + 1.0)
                } else {
                    0.0
                }
            }
        }
    }
}

/// Evaluate every pair with an owned particle once, for both of its particles, and return
/// each owned particle's sum (indexed by local index). Particles are named by their
/// positions in `nl` (see [`NeighbourList`]); `first(a)` prepares what the pairs of `a`
/// share; `pair(f, a, b, acc_a, acc_b)` adds the pair's terms to the sums it is given (`None`
/// for a particle that is not this task's). Pairs run in the order of the positions, so every
/// particle gets its terms in the id order of its partners, as a loop over its own list
/// would. A side's terms must be computed with exactly the arithmetic the particle's own loop
/// would use (a − b = −(b − a) and (−a)(−b) = ab are exact): then every particle gets the same
/// bits whichever rank evaluates its pairs. Threads take contiguous ranges of positions; a
/// range's particles first take their terms from the pairs with earlier ranges' particles
/// (those pairs are evaluated again there, a thin layer).
fn pair_pass<T, C>(
    isa: Isa,
    nl: &NeighbourList,
    owned: usize,
    first: impl Fn(usize) -> C + Sync,
    pair: impl Fn(&C, usize, usize, Option<&mut T>, Option<&mut T>) + Sync,
) -> Vec<T>
where
    T: Copy + Default + Send,
{
    let n = nl.ordered;
    let threads = rayon::current_num_threads();
    let chunk = if threads == 1 {
        n.max(1)
    } else {
        n.div_ceil(8 * threads).max(256)
    };
    let parts: Vec<(usize, Vec<T>)> = (0..n)
        .into_par_iter()
        .step_by(chunk)
        .map(|start| {
            let end = (start + chunk).min(n);
            // The range's loop compiled for the CPU's instruction set (see `isa`).
            let acc = isa.run(
                #[inline(always)]
                || range_sums(nl, owned, start..end, &first, &pair),
            );
            (start, acc)
        })
        .collect();
    let mut out = vec![T::default(); owned];
    for (start, acc) in parts {
        for (k, t) in acc.into_iter().enumerate() {
            let a = nl.sequence[start + k] as usize;
            if a < owned {
                out[a] = t;
            }
        }
    }
    out
}

/// The sums of the positions `range` of [`pair_pass`] (one task's share).
#[inline(always)]
fn range_sums<T, C>(
    nl: &NeighbourList,
    owned: usize,
    range: std::ops::Range<usize>,
    first: &impl Fn(usize) -> C,
    pair: &impl Fn(&C, usize, usize, Option<&mut T>, Option<&mut T>),
) -> Vec<T>
where
    T: Copy + Default,
{
    let (start, end) = (range.start, range.end);
    let n = nl.ordered;
    let mut acc = vec![T::default(); end - start];
    // First the pairs with earlier ranges' particles, for each particle in the
    // order of its partners (ascending positions): they precede its pairs within
    // the range.
    if start > 0 {
        for p in start..end {
            let a = nl.sequence[p] as usize;
            if a >= owned {
                continue;
            }
            for &j in nl.of(a) {
                let q = nl.position[j as usize] as usize;
                if q < start {
                    pair(&first(q), q, p, None, Some(&mut acc[p - start]));
                } else if q < n {
                    // Ordered partners follow in ascending positions: no more.
                    break;
                }
            }
        }
    }
    for p in start..end {
        let f = first(p);
        let (mine, later) = acc[p - start..].split_first_mut().unwrap();
        for &b in nl.upper_of(p) {
            // Partners come later in the order: b > p.
            let other = later.get_mut(b as usize - (p + 1));
            pair(&f, p, b as usize, Some(&mut *mine), other);
        }
    }
    acc
}

/// Velocity gradients of the owned particles. A neighbour of another material contributes
/// through the interface velocity of the pair (see [`interface_share`]): 2 w_j (v_j − v_i)
/// instead of v_j − v_i, which is the same between equal impedances and, between rock and
/// air, leaves the rock unstrained by the air (an unweighted mixed sum let air sliding along
/// a rock face strain the rock, whose stress then flung the air) while the air meets the
/// rock as a wall.
pub fn kinematics(st: &State, nl: &NeighbourList, prm: &PairParams) -> Vec<KinematicsOut> {
    kinematics_shifted(st, nl, prm, 0.0)
}

/// [`kinematics`] with every entry at x − back·v instead of x (the mid-step positions).
pub fn kinematics_shifted(
    st: &State,
    nl: &NeighbourList,
    prm: &PairParams,
    back: f64,
) -> Vec<KinematicsOut> {
    let pts = kinematic_points(st, nl, back);
    let correct = prm.kernel_correction;
    let sums: Vec<[[f64; 4]; 2]> = pair_pass(
        prm.isa,
        nl,
        st.owned,
        |a| PairKernel::new(prm.kernel, pts[a].h),
        #[inline(always)]
        |own, a, b, acc_a, acc_b| kinematic_pair(&pts, prm, own, a, b, acc_a, acc_b),
    );
    sums.into_iter()
        .map(|[grad_v, m]| KinematicsOut {
            grad_v,
            rate_grad_v: if correct {
                corrected(grad_v, m)
            } else {
                grad_v
            },
        })
        .collect()
}

/// The kinematics terms of the pair (a, b) from each side, added to its (L, M) sums:
/// V_b (v_b − v_a) ⊗ ∇_a W_ab for a (weighted by its interface share between materials),
/// V_a (v_a − v_b) ⊗ ∇_b W_ba for b, and −V (x_other − x_self) ⊗ ∇W for the renormalisation
/// matrix.
// Inlined at both call sites of `pair_pass` (the compiler would keep one out of line).
#[inline(always)]
fn kinematic_pair(
    pts: &[KinematicPoint],
    prm: &PairParams,
    own: &PairKernel,
    a: usize,
    b: usize,
    acc_a: Option<&mut [[f64; 4]; 2]>,
    acc_b: Option<&mut [[f64; 4]; 2]>,
) {
    let (pi, pj) = (&pts[a], &pts[b]);
    let d = [pi.x[0] - pj.x[0], pi.x[1] - pj.x[1]];
    let r2 = d[0] * d[0] + d[1] * d[1];
    let k = if pj.h == pi.h {
        *own
    } else {
        PairKernel::pair(prm.kernel, pi.h, pj.h)
    };
    if r2 >= k.support2 {
        return;
    }
    let gr = k.grad_over_r(r2.sqrt());
    let g = [gr * d[0], gr * d[1]];
    let dv = [pj.v[0] - pi.v[0], pj.v[1] - pi.v[1]];
    // b sees −dv and −g: its products are a's.
    let (dv_a, dv_b) = if pj.material != pi.material {
        let (wa, wb) = (
            2.0 * interface_share(pi.z, pj.z),
            2.0 * interface_share(pj.z, pi.z),
        );
        ([wa * dv[0], wa * dv[1]], [wb * dv[0], wb * dv[1]])
    } else {
        (dv, dv)
    };
    let correct = prm.kernel_correction;
    if let Some([l, m]) = acc_a {
        add_gradient_term(l, pj.volume, dv_a, g);
        if correct {
            subtract_gradient_term(m, pj.volume, d, g);
        }
    }
    if let Some([l, m]) = acc_b {
        add_gradient_term(l, pi.volume, dv_b, g);
        if correct {
            subtract_gradient_term(m, pi.volume, d, g);
        }
    }
}

/// l += V u ⊗ g as (xx, xy, yx, yy), multiplied in the order V u, then g.
#[inline]
fn add_gradient_term(l: &mut [f64; 4], volume: f64, u: [f64; 2], g: [f64; 2]) {
    l[0] += volume * u[0] * g[0];
    l[1] += volume * u[0] * g[1];
    l[2] += volume * u[1] * g[0];
    l[3] += volume * u[1] * g[1];
}

/// m −= V u ⊗ g (the renormalisation matrix).
#[inline]
fn subtract_gradient_term(m: &mut [f64; 4], volume: f64, u: [f64; 2], g: [f64; 2]) {
    m[0] -= volume * u[0] * g[0];
    m[1] -= volume * u[0] * g[1];
    m[2] -= volume * u[1] * g[0];
    m[3] -= volume * u[1] * g[1];
}

/// What the kinematics loop reads of one entry, packed together: a neighbour costs one
/// bounds check and one or two cache lines instead of a visit to seven arrays.
#[derive(Clone, Copy, Debug, Default)]
struct KinematicPoint {
    x: Point,
    v: Point,
    /// V = m/ρ (one division per particle instead of one per pair).
    volume: f64,
    h: f64,
    /// Acoustic impedance ρ c (see [`interface_share`]).
    z: f64,
    material: u16,
}

/// The points of every local entry, by position in `nl`, at x − back·v.
fn kinematic_points(st: &State, nl: &NeighbourList, back: f64) -> Vec<KinematicPoint> {
    nl.sequence
        .par_iter()
        .map(|&i| i as usize)
        .map(|i| KinematicPoint {
            x: [
                st.x[i][0] - back * st.v[i][0],
                st.x[i][1] - back * st.v[i][1],
            ],
            v: st.v[i],
            volume: st.mass[i] / st.rho[i],
            h: st.h[i],
            z: st.rho[i] * st.c[i],
            material: st.material[i],
        })
        .collect()
}

/// L M⁻¹ (exact for linear velocity fields); L unchanged where M is near singular (a
/// particle with too few neighbours to define a gradient).
fn corrected(l: Gradient, m: [f64; 4]) -> Gradient {
    let det = m[0] * m[3] - m[1] * m[2];
    if det.abs() < 0.05 {
        return l;
    }
    let inv = [m[3] / det, -m[1] / det, -m[2] / det, m[0] / det];
    [
        l[0] * inv[0] + l[1] * inv[2],
        l[0] * inv[1] + l[1] * inv[3],
        l[2] * inv[0] + l[3] * inv[2],
        l[2] * inv[1] + l[3] * inv[3],
    ]
}

#[derive(Clone, Copy, Debug, Default)]
pub struct ForcesOut {
    pub acc: [f64; 2],
    /// Heating rate (specific) of the viscosity and the artificial stress.
    pub de_visc: f64,
    /// XSPH velocity correction for the position update.
    pub xsph_dv: [f64; 2],
}

/// In-plane Cauchy stress (xx, xy, yy) and the artificial stress (xx, xy, yy).
fn stress_terms(st: &State, prm: &PairParams, i: usize) -> ([f64; 3], [f64; 3]) {
    let s = st.s[i];
    let p = st.p[i];
    let sig = [s[0] - p, s[2], s[1] - p];
    if prm.artificial_stress == 0.0 || st.failed[i] {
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
    let eps = prm.artificial_stress;
    let r1 = if p1 > 0.0 { -eps * p1 } else { 0.0 };
    let r2 = if p2 > 0.0 { -eps * p2 } else { 0.0 };
    (sig, [r1 * c2 + r2 * s2, (r1 - r2) * sc, r1 * s2 + r2 * c2])
}

/// The weight w_j = Z_j / (Z_i + Z_j) of particle j at the interface between two materials,
/// with Z = ρ c the acoustic impedance. The pair's interface velocity is the acoustic
/// (Riemann) one, v* = w_i v_i + w_j v_j, and its interface stress σ* = w_j σ_i + w_i σ_j:
/// both follow the stiffer side for velocity and the softer side for stress, as across a
/// real interface. Between equal impedances w = ½ and the pair is an ordinary SPH pair.
#[inline]
fn interface_share(zi: f64, zj: f64) -> f64 {
    if zi + zj > 0.0 {
        zj / (zi + zj)
    } else {
        0.5
    }
}

/// Accelerations, viscous heating and XSPH corrections of the owned particles:
/// dv_i/dt = Σ_j m_j/(ρ_i ρ_j) [σ_i + σ_j + f_ij⁴ (R_i + R_j) − q_ij I] · ∇_i W_ij (with
/// 2 σ* for σ_i + σ_j between materials, see [`interface_share`]), the partner
/// of the volume-weighted velocity gradient (momentum and energy conserving), with the
/// Monaghan viscous pressure q_ij = ρ̄ (−α c̄ μ + β μ²) on approaching pairs.
pub fn forces(st: &State, nl: &NeighbourList, prm: &PairParams) -> Vec<ForcesOut> {
    let pts = force_points(st, nl, prm);
    let mut out: Vec<ForcesOut> = pair_pass(
        prm.isa,
        nl,
        st.owned,
        |a| {
            let own = PairKernel::new(prm.kernel, pts[a].h);
            (own, 1.0 / own.w(pts[a].h / prm.h_over_dx))
        },
        #[inline(always)]
        |&(own, own_inv_w_dp), a, b, acc_a, acc_b| {
            force_pair(st, nl, &pts, prm, &own, own_inv_w_dp, a, b, acc_a, acc_b)
        },
    );
    if prm.xsph > 0.0 {
        for o in &mut out {
            o.xsph_dv = o.xsph_dv.map(|a| a * prm.xsph);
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
    own: &PairKernel,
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
        PairKernel::pair(prm.kernel, p.h, q.h)
    };
    let hij = k.h;
    if r2 >= k.support2 {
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
    if prm.artificial_stress > 0.0 && (p.tensile || q.tensile) {
        let inv_w_dp = if same {
            own_inv_w_dp
        } else {
            1.0 / k.w(hij / prm.h_over_dx)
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
    let vr = vij[0] * d[0] + vij[1] * d[1];
    let (pi, heat) = if vr < 0.0 {
        let mu = hij * vr / (r2 + 0.01 * hij * hij);
        let cbar = 0.5 * (p.c + q.c);
        // Between materials the harmonic mean, which follows the lighter one: the
        // arithmetic mean gave air beside products 500 × its own density.
        let rhobar = if cross {
            2.0 * p.rho * q.rho / (p.rho + q.rho)
        } else {
            0.5 * (p.rho + q.rho)
        };
        let pi = rhobar * (-prm.av_alpha * cbar * mu + prm.av_beta * mu * mu);
        (pi, Some(vij[0] * g[0] + vij[1] * g[1]))
    } else {
        (0.0, None)
    };
    let xsph = prm.xsph > 0.0;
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
        if let Some(vg) = heat {
            o.de_visc += 0.5 * w_other_a * pair_a * pi * vg;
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
        if let Some(vg) = heat {
            o.de_visc += 0.5 * w_other_b * pair_b * pi * vg;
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

#[cfg(test)]
mod tests {
    use super::*;
    use crate::neighbours::NeighbourList;

    /// A square lattice patch with a prescribed velocity field.
    fn patch(n: usize, dx: f64, v: impl Fn([f64; 2]) -> [f64; 2]) -> State {
        let mut st = State::default();
        for k in 0..n * n {
            let x = [(k % n) as f64 * dx, (k / n) as f64 * dx];
            st.push_partial(k as u64, x, v(x), 1000.0 * dx * dx, 1000.0, 1.3 * dx);
        }
        st.owned = n * n;
        st
    }

    fn params(correction: bool) -> PairParams {
        PairParams {
            kernel: KernelKind::CubicSpline,
            h_over_dx: 1.3,
            av_alpha: 1.0,
            av_beta: 2.0,
            artificial_stress: 0.3,
            xsph: 0.0,
            kernel_correction: correction,
            isa: Isa::best(),
        }
    }

    #[test]
    fn pair_kernel_matches_the_kernel() {
        for kind in [KernelKind::CubicSpline, KernelKind::WendlandC2] {
            let (h, k) = (1.3e-3, PairKernel::new(kind, 1.3e-3));
            let reference = Kernel::new(kind, h);
            for n in 1..200 {
                let r = n as f64 * 0.0101 * h;
                let g = reference.gradient([r, 0.0], r)[0] / r;
                assert!((k.grad_over_r(r) - g).abs() <= 1e-12 * g.abs().max(1.0 / h.powi(4)));
                assert!((k.w(r) - reference.w(r)).abs() <= 1e-12 * reference.w(0.0));
            }
        }
    }

    #[test]
    fn linear_velocity_gradient_is_recovered_inside() {
        let (n, dx) = (15, 1e-3);
        let st = patch(n, dx, |x| [2.0 * x[0] + 3.0 * x[1], -x[0] + 0.5 * x[1]]);
        let nl = NeighbourList::build(&st.x, &st.id, st.owned, 2.0 * 1.3 * dx);
        let centre = 7 * n + 7;
        let edge = 7 * n;
        let want = [2.0, 3.0, -1.0, 0.5];
        let plain = kinematics(&st, &nl, &params(false));
        // The uncorrected sum carries the lattice's normalisation error (about 1 % here).
        for (a, b) in plain[centre].grad_v.iter().zip(want) {
            assert!(
                (a - b).abs() < 0.02 * b.abs(),
                "interior {:?}",
                plain[centre].grad_v
            );
        }
        // At a free edge only the corrected gradient stays exact.
        let corr = kinematics(&st, &nl, &params(true));
        for (a, b) in corr[edge].rate_grad_v.iter().zip(want) {
            assert!(
                (a - b).abs() < 1e-9,
                "corrected edge {:?}",
                corr[edge].rate_grad_v
            );
        }
        assert!((plain[edge].grad_v[0] - 2.0).abs() > 0.1);
    }

    #[test]
    fn every_instruction_set_gives_the_same_bits() {
        // Across materials, in tension (artificial stress on) and with correction and XSPH,
        // so every branch of the pair terms runs.
        let mut st = two_material_patch(1.2, 340.0);
        for p in st.p.iter_mut() {
            *p = -*p;
        }
        let nl = NeighbourList::build(&st.x, &st.id, st.owned, 2.0 * 1.3 * 1e-3);
        let bits = |isa: Isa| {
            let prm = PairParams {
                isa,
                xsph: 0.5,
                ..params(true)
            };
            let (f, k) = (forces(&st, &nl, &prm), kinematics(&st, &nl, &prm));
            let mut out = Vec::new();
            for (f, k) in f.iter().zip(&k) {
                out.extend([f.acc[0], f.acc[1], f.de_visc, f.xsph_dv[0], f.xsph_dv[1]]);
                out.extend(k.grad_v.iter().chain(&k.rate_grad_v));
            }
            out.into_iter().map(f64::to_bits).collect::<Vec<_>>()
        };
        let reference = bits(Isa::Baseline);
        assert!(reference.iter().any(|&b| f64::from_bits(b).abs() > 0.0));
        for isa in Isa::available() {
            assert!(bits(isa) == reference, "{isa:?} differs from the baseline");
        }
    }

    #[test]
    fn uniform_pressure_gives_no_interior_force_and_momentum_is_conserved() {
        let (n, dx) = (12, 1e-3);
        let mut st = patch(n, dx, |x| [0.3 * x[1], -0.2 * x[0]]);
        for i in 0..st.len() {
            st.p[i] = 1e6 + 1e5 * st.x[i][0] / dx;
            st.s[i] = [1e4, -2e4, 5e3 * st.x[i][1] / dx, 1e4];
            st.c[i] = 3000.0;
        }
        let nl = NeighbourList::build(&st.x, &st.id, st.owned, 2.0 * 1.3 * dx);
        let f = forces(&st, &nl, &params(false));
        // Pairwise antisymmetry: total force vanishes to round-off.
        let total: [f64; 2] = f.iter().enumerate().fold([0.0; 2], |t, (i, o)| {
            [t[0] + st.mass[i] * o.acc[0], t[1] + st.mass[i] * o.acc[1]]
        });
        let scale: f64 = f
            .iter()
            .enumerate()
            .map(|(i, o)| st.mass[i] * o.acc[0].abs())
            .sum();
        assert!(total[0].abs() < 1e-12 * scale && total[1].abs() < 1e-12 * scale);
        // Interior: dv/dt = ∇·σ/ρ = ((−1e5 + 5e3)/dx, 0)/ρ, within the lattice error.
        let c = 6 * n + 6;
        let want = [(-1e5 + 5e3) / dx / 1000.0, 0.0];
        assert!(
            (f[c].acc[0] - want[0]).abs() < 0.02 * want[0].abs(),
            "{:?}",
            f[c].acc
        );
        assert!(
            (f[c].acc[1] - want[1]).abs() < 1e-6 * want[0].abs(),
            "{:?}",
            f[c].acc
        );
    }

    /// Σ m_i v_i·a_i + Σ V_i σ_i : L_i over a patch, relative to the size of its terms: the
    /// discrete energy identity of the pair forms (no viscosity, artificial stress or XSPH).
    fn energy_identity_residual(st: &State) -> f64 {
        let prm = PairParams {
            av_alpha: 0.0,
            av_beta: 0.0,
            artificial_stress: 0.0,
            ..params(false)
        };
        let nl = NeighbourList::build(&st.x, &st.id, st.owned, 2.0 * 1.3 * 1e-3);
        let (f, k) = (forces(st, &nl, &prm), kinematics(st, &nl, &prm));
        let (mut sum, mut scale) = (0.0, 0.0);
        for i in 0..st.owned {
            let work = st.mass[i] * (st.v[i][0] * f[i].acc[0] + st.v[i][1] * f[i].acc[1]);
            let (s, p, l) = (st.s[i], st.p[i], k[i].grad_v);
            let power = st.mass[i] / st.rho[i]
                * ((s[0] - p) * l[0] + (s[1] - p) * l[3] + s[2] * (l[1] + l[2]));
            sum += work + power;
            scale += work.abs() + power.abs();
        }
        (sum / scale).abs()
    }

    #[test]
    fn viscosity_and_artificial_stress_heat_what_they_take() {
        // With both on, in tension (so the artificial stress acts) and across materials: the
        // kinetic energy they remove is the heat they add (Σ m v·a + Σ V σ:L + Σ m ė = 0).
        for (rho, c) in [(1000.0, 3000.0), (1.2, 340.0)] {
            let mut st = two_material_patch(rho, c);
            for p in st.p.iter_mut() {
                *p = -*p;
            }
            let nl = NeighbourList::build(&st.x, &st.id, st.owned, 2.0 * 1.3 * 1e-3);
            let prm = params(false);
            let (f, k) = (forces(&st, &nl, &prm), kinematics(&st, &nl, &prm));
            let (mut sum, mut scale, mut heat) = (0.0, 0.0, 0.0);
            for i in 0..st.owned {
                let m = st.mass[i];
                let work = m * (st.v[i][0] * f[i].acc[0] + st.v[i][1] * f[i].acc[1]);
                let (s, p, l) = (st.s[i], st.p[i], k[i].grad_v);
                let power =
                    m / st.rho[i] * ((s[0] - p) * l[0] + (s[1] - p) * l[3] + s[2] * (l[1] + l[2]));
                sum += work + power + m * f[i].de_visc;
                scale += work.abs() + power.abs();
                heat += (m * f[i].de_visc).abs();
            }
            assert!(
                heat > 1e-3 * scale,
                "the dissipative terms act: {heat} vs {scale}"
            );
            assert!(
                (sum / scale).abs() < 1e-12,
                "ρ {rho}: residual {}",
                sum / scale
            );
        }
    }

    /// A patch whose right half is another material of density `rho` and sound speed `c`,
    /// with uneven velocities and stresses.
    fn two_material_patch(rho: f64, c: f64) -> State {
        let (n, dx) = (10, 1e-3);
        let mut st = patch(n, dx, |x| {
            [
                (x[0] * 700.0).sin() + 0.2,
                (x[1] * 900.0 + x[0] * 300.0).cos(),
            ]
        });
        for i in 0..st.len() {
            let x = [st.x[i][0] / dx, st.x[i][1] / dx];
            st.p[i] = 1e6 * (1.0 + 0.3 * (x[0] * 0.7).sin());
            st.s[i] = [
                2e5 * (x[1] * 0.5).cos(),
                -1e5,
                3e5 * (x[0] * 0.9).sin(),
                1e5,
            ];
            st.c[i] = 3000.0;
            if x[0] >= n as f64 / 2.0 {
                st.material[i] = 1;
                st.rho[i] = rho;
                st.mass[i] = rho * dx * dx;
                st.c[i] = c;
            }
        }
        st
    }

    #[test]
    fn pair_work_is_the_stress_power_across_materials() {
        // Within one material and across impedance ratios of 1, ~3 and ~10⁵ (rock beside
        // air) the momentum and kinematics sums are exact partners: no energy is made.
        for (rho, c) in [(1000.0, 3000.0), (2700.0, 5000.0), (1.2, 340.0)] {
            let r = energy_identity_residual(&two_material_patch(rho, c));
            assert!(r < 1e-12, "ρ {rho}, c {c}: residual {r}");
        }
    }

    #[test]
    fn interface_weights_follow_the_stiffer_side_for_velocity() {
        // Equal impedances: an ordinary pair; rock (Z ≈ 1.35e7) beside air (Z ≈ 408).
        assert_eq!(interface_share(5.0, 5.0), 0.5);
        let air_seen_by_rock = interface_share(2700.0 * 5000.0, 1.2 * 340.0);
        assert!(air_seen_by_rock < 4e-5 && air_seen_by_rock > 0.0);
        assert!(
            (interface_share(1.2 * 340.0, 2700.0 * 5000.0) - (1.0 - air_seen_by_rock)).abs()
                < 1e-15
        );
        assert_eq!(interface_share(0.0, 0.0), 0.5);
    }
}
