//! Relaxation of the points beside a change of spacing, so that a uniform stress exerts no
//! force there.
//!
//! The solver's momentum equation (the sum form, conservative pair by pair) gives a particle
//! under a uniform stress σ the acceleration 2 σ/ρ_i · s_i, with s_i = Σ_j V_j ∇_i W_ij the
//! gradient sum over its neighbours (the pair kernel of the mean h). On a uniform lattice s_i
//! vanishes by symmetry; where the spacing changes it does not, and a wave that crosses
//! leaves a standing stress noise of ±26 % (docs/solver.md, "Graded resolution"). Here the
//! points within a few supports of a change move (by a fraction of their spacing) until
//! s_i = 0 on every moved point, so the solver stays conservative and the change exerts no
//! force. s_i is V_i⁻¹ ∂E/∂x_i with E = ½ Σ_ij V_i V_j W_ij, but the lattice is a saddle of E
//! for the cubic spline (a descent on E first converges, then pairs the rows), so the roots
//! are found by Newton steps on s = 0 with the analytic kernel Hessian, each solved in the
//! least-squares sense (CGLS) and halved until the largest residual falls.
//!
//! Points whose support meets a free surface (or another group, e.g. another material) stay
//! where they are: there s_i ≠ 0 is the surface's traction-free condition. Mirror images
//! across the symmetry planes of the run take part as neighbours. The computation is serial
//! over all points and deterministic, so every rank gets the same positions.

use super::least_squares::Jacobian;
use crate::config::{Boundary, BoundaryKind};
use crate::geometry::Point;
use crate::kernel::Kernel;
use crate::kernel::KernelKind;
use rayon::prelude::*;

/// What the relaxation did.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct TransitionReport {
    /// Points allowed to move (beside a change of spacing, supports inside one group).
    pub mobile: usize,
    pub iterations: usize,
    /// Largest h_i |s_i| over the points whose support lies inside one group, before and
    /// after (dimensionless; 0 on a uniform lattice).
    pub residual_before: f64,
    pub residual_after: f64,
    /// Largest displacement over the point's spacing.
    pub max_move: f64,
    /// Largest relative change of a volume.
    pub max_volume_change: f64,
}

/// What the relaxation may change.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Freedom {
    /// The positions only: the points beside the change reach s = 0, but the interior points
    /// just beyond them keep h |s| ≈ 2·10⁻³ (the least-squares floor; 2:1 noise ≈ 1 %).
    Positions,
    /// Positions and volumes (masses follow at the reference density): s = 0 to round-off on
    /// every interior point (the generator's choice).
    PositionsAndVolumes,
}

/// Points beside a change within this many pair supports move.
const REACH: f64 = 2.0;
/// Stop once the largest h |s| of the moving points is below this, or after MAX_ITERATIONS
/// Newton steps.
const TOLERANCE: f64 = 1e-10;
const MAX_ITERATIONS: usize = 60;
/// No point moves more than this fraction of its spacing.
const MAX_MOVE: f64 = 0.3;
/// Stop once a Newton step lowers the sum of squared residuals by less than this fraction.
const STALL: f64 = 1e-3;
/// Iterations of CGLS per Newton step (an inexact Newton step; the damping and the step
/// test keep it safe).
const CGLS_ITERATIONS: usize = 200;

/// How to relax: the solver's kernel and h/dx, the run's boundaries (their `Symmetry` planes
/// mirror the points) and what may change.
#[derive(Clone, Copy, Debug)]
pub struct Setting<'a> {
    pub kernel: KernelKind,
    pub h_over_dx: f64,
    pub boundaries: &'a [Boundary],
    pub freedom: Freedom,
}

/// Relax the points `x` (volumes `volume`, spacings `spacing`, groups `group`: points of
/// different groups do not see each other as neighbours of the same body) beside changes
/// of spacing. Points with one spacing everywhere are not touched.
pub fn relax(
    x: &mut [Point],
    volume: &mut [f64],
    spacing: &[f64],
    group: &[u16],
    setting: &Setting,
) -> TransitionReport {
    let Setting {
        kernel,
        h_over_dx,
        boundaries,
        freedom,
    } = *setting;
    let n = x.len();
    let s_max = spacing.iter().copied().fold(0.0, f64::max);
    let s_min = spacing.iter().copied().fold(f64::INFINITY, f64::min);
    if n == 0 || s_max == s_min {
        return TransitionReport::default();
    }
    let h: Vec<f64> = spacing.iter().map(|s| h_over_dx * s).collect();
    // Reach of the mirror images: REACH of the largest pair supports plus the room the
    // points may move.
    let radius = (REACH * 2.0 * h_over_dx * s_max + 2.0 * MAX_MOVE * s_max).max(2.6 * s_max);
    let mirrors: Vec<(usize, f64)> = boundaries
        .iter()
        .filter(|b| b.kind == BoundaryKind::Symmetry)
        .map(|b| (b.side.axis().0, b.position))
        .collect();
    // Sources of the mirror images (index into x) and the planes they are mirrored in.
    let mut images: Vec<(usize, usize)> = Vec::new();
    for (m, &(axis, at)) in mirrors.iter().enumerate() {
        images.extend(
            (0..n)
                .filter(|&i| (x[i][axis] - at).abs() < radius)
                .map(|i| (i, m)),
        );
    }
    let all_points = |x: &[Point]| -> Vec<Point> {
        let mut p = x.to_vec();
        for &(i, m) in &images {
            let (axis, at) = mirrors[m];
            let mut q = x[i];
            q[axis] = 2.0 * at - q[axis];
            p.push(q);
        }
        p
    };
    let source = |j: usize| if j < n { j } else { images[j - n].0 };
    let pts = all_points(x);
    // Bins of the coarsest spacing: a point's query reaches only as far as its
    // own partners can be (fine points do not scan the coarse reach).
    let cell = s_max;
    let key = |p: Point| ((p[0] / cell).floor() as i64, (p[1] / cell).floor() as i64);
    let mut bins: std::collections::HashMap<(i64, i64), Vec<usize>> = Default::default();
    for (j, &p) in pts.iter().enumerate() {
        bins.entry(key(p)).or_default().push(j);
    }
    let h_max = h_over_dx * s_max;
    // Neighbours within the reach of a change (REACH pair supports) plus the room both may
    // move, or within the surface test's reach; fixed for the whole relaxation.
    let nbrs: Vec<Vec<usize>> = (0..n)
        .into_par_iter()
        .map(|i| {
            let reach = |k: usize| {
                let room = 2.0 * MAX_MOVE * spacing[i].max(spacing[k]);
                (REACH * (h[i] + h[k]) + room).max(2.6 * spacing[i].max(spacing[k]))
            };
            let far = (REACH * (h[i] + h_max) + 2.0 * MAX_MOVE * s_max).max(2.6 * s_max);
            let (cx, cy) = key(pts[i]);
            let m = (far / cell).ceil() as i64;
            let mut v = Vec::new();
            for bx in cx - m..=cx + m {
                for by in cy - m..=cy + m {
                    let Some(members) = bins.get(&(bx, by)) else {
                        continue;
                    };
                    for &j in members {
                        let k = if j < n { j } else { images[j - n].0 };
                        let r = (pts[i][0] - pts[j][0]).hypot(pts[i][1] - pts[j][1]);
                        if j != i && r < reach(k) {
                            v.push(j);
                        }
                    }
                }
            }
            v.sort_unstable();
            v
        })
        .collect();
    let support = |i: usize, j: usize| h[i] + h[source(j)];
    // A surface point lacks a neighbour within 2.6 spacings in one of 8 sectors (a square or
    // hex lattice has one in every sector there).
    let surface: Vec<bool> = (0..n)
        .map(|i| {
            let mut sectors = 0u8;
            for &j in &nbrs[i] {
                let d = [pts[j][0] - pts[i][0], pts[j][1] - pts[i][1]];
                let reach = 2.6 * spacing[i].max(spacing[source(j)]);
                if d[0].hypot(d[1]) < reach && group[source(j)] == group[i] {
                    let a = d[1].atan2(d[0]) + std::f64::consts::PI;
                    let k = ((a / (std::f64::consts::PI / 4.0)) as usize).min(7);
                    sectors |= 1 << k;
                }
            }
            sectors != u8::MAX
        })
        .collect();
    // Interior: no surface point and no other group within the support.
    let interior: Vec<bool> = (0..n)
        .map(|i| {
            !surface[i]
                && nbrs[i].iter().all(|&j| {
                    let r = (pts[j][0] - pts[i][0]).hypot(pts[j][1] - pts[i][1]);
                    let k = source(j);
                    r >= support(i, j) || (!surface[k] && group[k] == group[i])
                })
        })
        .collect();
    let beside_change: Vec<bool> = (0..n)
        .map(|i| {
            nbrs[i].iter().any(|&j| {
                let r = (pts[j][0] - pts[i][0]).hypot(pts[j][1] - pts[i][1]);
                let k = source(j);
                spacing[k] != spacing[i] && group[k] == group[i] && r < REACH * support(i, j)
            })
        })
        .collect();
    let mobile: Vec<usize> = (0..n)
        .filter(|&i| interior[i] && beside_change[i])
        .collect();
    let is_mobile: Vec<bool> = {
        let mut m = vec![false; n];
        mobile.iter().for_each(|&i| m[i] = true);
        m
    };
    // Residual rows: the moving points and the interior points whose support they reach (the
    // moves must not push the error out to them), solved in the least-squares sense.
    let rowset: Vec<usize> = (0..n)
        .filter(|&i| {
            interior[i]
                && (is_mobile[i]
                    || nbrs[i].iter().any(|&j| {
                        let r = (pts[j][0] - pts[i][0]).hypot(pts[j][1] - pts[i][1]);
                        is_mobile[source(j)] && r < support(i, j) + MAX_MOVE * spacing[i]
                    }))
        })
        .collect();
    let vol: Vec<f64> = volume.to_vec();
    let gradient_sum = |pts: &[Point], vol: &[f64], i: usize| -> [f64; 2] {
        let mut s = [0.0; 2];
        for &j in &nbrs[i] {
            let k = source(j);
            let kern = Kernel::pair(kernel, h[i], h[k]);
            let d = [pts[i][0] - pts[j][0], pts[i][1] - pts[j][1]];
            let r = d[0].hypot(d[1]);
            if r < kern.support() {
                let g = kern.grad_over_r(r) * vol[k];
                s[0] += g * d[0];
                s[1] += g * d[1];
            }
        }
        s
    };
    let residual = |pts: &[Point], vol: &[f64]| -> f64 {
        (0..n)
            .filter(|&i| interior[i])
            .map(|i| {
                let s = gradient_sum(pts, vol, i);
                h[i] * s[0].hypot(s[1])
            })
            .fold(0.0, f64::max)
    };
    let residual_before = residual(&pts, &vol);
    let start: Vec<Point> = mobile.iter().map(|&i| x[i]).collect();
    let mut slot = vec![usize::MAX; n];
    for (k, &i) in mobile.iter().enumerate() {
        slot[i] = k;
    }
    // Unknowns per moving point: its move over its spacing (2), and with `volumes` its
    // relative change of volume.
    let volumes = freedom == Freedom::PositionsAndVolumes;
    let per = if volumes { 3 } else { 2 };
    // Reflection of each image (diagonal): −1 on its plane's axis.
    let reflection = |j: usize| -> [f64; 2] {
        if j < n {
            [1.0, 1.0]
        } else {
            let mut r = [1.0, 1.0];
            r[mirrors[images[j - n].1].0] = -1.0;
            r
        }
    };
    // Residual rows h_i s_i (two per row point).
    let rows = |pts: &[Point], vol: &[f64]| -> Vec<f64> {
        rowset
            .iter()
            .flat_map(|&i| {
                let s = gradient_sum(pts, vol, i);
                [h[i] * s[0], h[i] * s[1]]
            })
            .collect()
    };
    let largest = |r: &[f64]| {
        r.chunks_exact(2)
            .map(|v| v[0].hypot(v[1]))
            .fold(0.0, f64::max)
    };
    let squares = |r: &[f64]| r.iter().map(|v| v * v).sum::<f64>();
    let jacobian = |pts: &[Point], vol: &[f64]| -> Jacobian {
        let mut rows_out: Vec<Vec<(usize, f64)>> = Vec::with_capacity(2 * rowset.len());
        for &i in &rowset {
            // The row's two components, as (column, value) pairs.
            let mut rx: Vec<(usize, f64)> = Vec::new();
            let mut ry: Vec<(usize, f64)> = Vec::new();
            let mut diag = [0.0; 4];
            for &j in &nbrs[i] {
                let k = source(j);
                let kern = Kernel::pair(kernel, h[i], h[k]);
                let d = [pts[i][0] - pts[j][0], pts[i][1] - pts[j][1]];
                let r = d[0].hypot(d[1]);
                if r >= kern.support() || r == 0.0 {
                    continue;
                }
                let hs = kern.hessian(d, r);
                let w = vol[k] * h[i];
                let m = [hs[0] * w, hs[1] * w, hs[1] * w, hs[2] * w];
                for c in 0..4 {
                    diag[c] += m[c] * spacing[i];
                }
                if slot[k] != usize::MAX {
                    let (rf, col) = (reflection(j), per * slot[k]);
                    let sk = spacing[k];
                    rx.push((col, -m[0] * rf[0] * sk));
                    rx.push((col + 1, -m[1] * rf[1] * sk));
                    ry.push((col, -m[2] * rf[0] * sk));
                    ry.push((col + 1, -m[3] * rf[1] * sk));
                    if volumes {
                        // ∂(h_i s_i)/∂(δV_k / V_k) = h_i V_k ∇W.
                        let g = kern.grad_over_r(r) * w;
                        rx.push((col + 2, g * d[0]));
                        ry.push((col + 2, g * d[1]));
                    }
                }
            }
            if slot[i] != usize::MAX {
                let col = per * slot[i];
                rx.extend([(col, diag[0]), (col + 1, diag[1])]);
                ry.extend([(col, diag[2]), (col + 1, diag[3])]);
            }
            rows_out.push(rx);
            rows_out.push(ry);
        }
        Jacobian {
            rows: rows_out,
            columns: per * mobile.len(),
        }
    };
    let mut pts = pts;
    let mut vol = vol;
    let mut res = rows(&pts, &vol);
    let mut iterations = 0;
    // Levenberg–Marquardt damping of the Newton steps (the Jacobian has near-null modes),
    // relative to the squared scale of its entries (O(1) in these units).
    let mut damping = 1e-2;
    while iterations < MAX_ITERATIONS && largest(&res) >= TOLERANCE {
        iterations += 1;
        let minus: Vec<f64> = res.iter().map(|v| -v).collect();
        let jac = jacobian(&pts, &vol);
        let (before, saved, saved_vol) = (squares(&res), x.to_vec(), vol.clone());
        let mut improved = false;
        while damping < 1e6 {
            let u = jac.least_squares(&minus, damping, CGLS_ITERATIONS);
            for (k, &i) in mobile.iter().enumerate() {
                let s = spacing[i];
                let mut p = [
                    saved[i][0] + u[per * k] * s,
                    saved[i][1] + u[per * k + 1] * s,
                ];
                let d = [p[0] - start[k][0], p[1] - start[k][1]];
                let (len, cap) = (d[0].hypot(d[1]), MAX_MOVE * s);
                if len > cap {
                    p = [
                        start[k][0] + d[0] * cap / len,
                        start[k][1] + d[1] * cap / len,
                    ];
                }
                x[i] = p;
                if volumes {
                    vol[i] = saved_vol[i] * (1.0 + u[per * k + 2]);
                }
            }
            pts = all_points(x);
            let trial = rows(&pts, &vol);
            if squares(&trial) < before {
                res = trial;
                improved = true;
                damping = (damping / 3.0).max(1e-12);
                break;
            }
            damping *= 4.0;
        }
        if !improved {
            x.copy_from_slice(&saved);
            vol = saved_vol;
            pts = all_points(x);
            break;
        }
        // Stalled (the moves are at their cap, or the least-squares floor is reached).
        if squares(&res) > (1.0 - STALL) * before {
            break;
        }
    }
    let max_volume_change = mobile
        .iter()
        .map(|&i| (vol[i] / volume[i] - 1.0).abs())
        .fold(0.0, f64::max);
    volume.copy_from_slice(&vol);
    let residual_after = residual(&pts, &vol);
    let max_move = mobile
        .iter()
        .zip(&start)
        .map(|(&i, a)| (x[i][0] - a[0]).hypot(x[i][1] - a[1]) / spacing[i])
        .fold(0.0, f64::max);
    TransitionReport {
        mobile: mobile.len(),
        iterations,
        residual_before,
        residual_after,
        max_move,
        max_volume_change,
    }
}

#[cfg(test)]
#[path = "transition_tests.rs"]
mod tests;
