//! The kinematics pair sums: the velocity gradient (and its renormalised form) of every owned
//! particle.

use super::pair_pass::masked_pass;
use super::{interface_share, PairParams};
use crate::geometry::Point;
use crate::kernel::Kernel;
use crate::neighbours::NeighbourList;
use crate::solver::state::State;
use rayon::prelude::*;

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
    let pts = kinematic_points(st, nl, |i| {
        (
            [
                st.x[i][0] - back * st.v[i][0],
                st.x[i][1] - back * st.v[i][1],
            ],
            st.v[i],
        )
    });
    gradients(pts, nl, st.owned, prm, None)
}

/// Multi-rate stepping (`solver::multirate`): the velocity gradients over the step of
/// length `dt` of level `level` that ends now, for the owned particles `readers` marks (by
/// local index; the others get zeros). An entry of that level or a coarser one moved with
/// its velocity over the whole step, and enters as in [`kinematics_shifted`] (x − ½ dt v, v);
/// a finer one was kicked within it, and enters with its mean velocity over the step, its
/// displacement d since the step's start over dt, at x − ½ d.
pub fn kinematics_at_level(
    st: &State,
    nl: &NeighbourList,
    prm: &PairParams,
    level: u8,
    dt: f64,
    readers: &[bool],
) -> Vec<KinematicsOut> {
    let back = 0.5 * dt;
    let pts = kinematic_points(st, nl, |i| {
        if st.level[i] >= level {
            return (
                [
                    st.x[i][0] - back * st.v[i][0],
                    st.x[i][1] - back * st.v[i][1],
                ],
                st.v[i],
            );
        }
        let start = st.x_start[i][level as usize - 1];
        let d = [st.x[i][0] - start[0], st.x[i][1] - start[1]];
        (
            [st.x[i][0] - 0.5 * d[0], st.x[i][1] - 0.5 * d[1]],
            [d[0] / dt, d[1] / dt],
        )
    });
    gradients(pts, nl, st.owned, prm, Some(readers))
}

/// The pair pass of the kinematics over the points `pts` (by position in `nl`), summed for
/// the owned particles `readers` marks (all with `None`).
fn gradients(
    mut pts: Vec<KinematicPoint>,
    nl: &NeighbourList,
    owned: usize,
    prm: &PairParams,
    readers: Option<&[bool]>,
) -> Vec<KinematicsOut> {
    mark_mixed(&mut pts, nl, owned, prm, readers);
    let correct = prm.sph.kernel_correction;
    let first = |a: usize| Kernel::new(prm.sph.kernel, pts[a].h);
    let sums: Vec<[[f64; 4]; 2]> = masked_pass(
        prm.isa,
        nl,
        owned,
        readers,
        first,
        #[inline(always)]
        |own, a, b, acc_a, acc_b| kinematic_pair(&pts, prm, own, a, b, acc_a, acc_b),
    );
    sums.into_iter()
        .enumerate()
        .map(|(i, [grad_v, m])| KinematicsOut {
            grad_v,
            rate_grad_v: if correct || pts[nl.position[i] as usize].mixed {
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
    own: &Kernel,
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
        Kernel::pair(prm.sph.kernel, pi.h, pj.h)
    };
    if r2 >= k.support2() {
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
    let correct = prm.sph.kernel_correction;
    if let Some([l, m]) = acc_a {
        add_gradient_term(l, pj.volume, dv_a, g);
        if correct || pi.mixed {
            subtract_gradient_term(m, pj.volume, d, g);
        }
    }
    if let Some([l, m]) = acc_b {
        add_gradient_term(l, pi.volume, dv_b, g);
        if correct || pj.mixed {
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
    /// An owned particle with a partner of another smoothing length within the pair support:
    /// its strain rate and spin are renormalised whatever `kernel_correction` says (a change
    /// of spacing breaks the first-order consistency of the plain sum).
    mixed: bool,
}

/// Mark the owned entries that have a partner of another h within the pair's support (at
/// the entries' positions, so the marks do not depend on when the lists were built).
fn mark_mixed(
    pts: &mut [KinematicPoint],
    nl: &NeighbourList,
    owned: usize,
    prm: &PairParams,
    readers: Option<&[bool]>,
) {
    // One smoothing length everywhere (every uniform layout): no marks, and no pass over the
    // lists on the hot path.
    if pts.windows(2).all(|w| w[0].h == w[1].h) {
        return;
    }
    let marks: Vec<bool> = (0..owned)
        .into_par_iter()
        .map(|i| {
            let a = &pts[nl.position[i] as usize];
            // Only the particles summed need the mark.
            if prm.is_fluid(a.material) || readers.is_some_and(|r| !r[i]) {
                return false;
            }
            nl.of(i).iter().any(|&j| {
                let b = &pts[nl.position[j as usize] as usize];
                if b.h == a.h {
                    return false;
                }
                let d = [a.x[0] - b.x[0], a.x[1] - b.x[1]];
                d[0] * d[0] + d[1] * d[1] < Kernel::pair(prm.sph.kernel, a.h, b.h).support2()
            })
        })
        .collect();
    for (i, m) in marks.into_iter().enumerate() {
        pts[nl.position[i] as usize].mixed = m;
    }
}

/// The points of every local entry, by position in `nl`, at the position and velocity
/// `at(i)` gives for entry i.
fn kinematic_points(
    st: &State,
    nl: &NeighbourList,
    at: impl Fn(usize) -> (Point, Point) + Sync,
) -> Vec<KinematicPoint> {
    nl.sequence
        .par_iter()
        .map(|&i| i as usize)
        .map(|i| {
            let (x, v) = at(i);
            KinematicPoint {
                x,
                v,
                volume: st.mass[i] / st.rho[i],
                h: st.h[i],
                z: st.rho[i] * st.c[i],
                material: st.material[i],
                mixed: false,
            }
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
