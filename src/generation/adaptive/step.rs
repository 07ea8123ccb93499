//! The relaxation step: one Euler step of the awake points, the halo positions and the global
//! maxima in one exchange, and the result of the relaxation.

use super::{gradient_step, offset, PointState, Relaxed, Relaxer, DT, ON_SURFACE};
use crate::geometry::Point;
use rayon::prelude::*;

impl Relaxer<'_> {
    /// One Euler step of the owned points that are awake; returns the global largest move
    /// and updates the global largest drift of each region since its last triangulation.
    pub(super) fn step(&mut self) -> f64 {
        let dx = self.dx;
        let l0 = self.rest_length;
        let n_keys = self.region_bars.len();
        let (pos, bars, start, state) = (&self.pos, &self.bars, &self.bar_start, &self.state);
        let (regions, region, watch, scale) =
            (self.regions, &self.region, &self.watch, &self.scale);
        self.awake
            .par_iter()
            .with_min_len(1024)
            .map(|&i| {
                let i = i as usize;
                let mut st = state[i];
                let q = move_point(
                    pos[i],
                    &bars[start[i]..start[i + 1]],
                    pos,
                    (scale, scale[i]),
                    l0,
                    &mut st,
                    watch[i],
                    &regions[region[i] as usize].shape,
                    dx * scale[i],
                );
                (q, st)
            })
            .collect_into_vec(&mut self.moves);
        // apply the moves; the movers and their neighbours are awake in the next step
        let mut step_max = 0.0f64;
        let mut next_awake = std::mem::take(&mut self.spare);
        next_awake.clear();
        let wake = |i: u32, marked: &mut Vec<bool>, list: &mut Vec<u32>| {
            if !marked[i as usize] {
                marked[i as usize] = true;
                list.push(i);
            }
        };
        for (&i, &(q, st)) in self.awake.iter().zip(&self.moves) {
            let i = i as usize;
            let p = self.pos[i];
            // moves and drifts relative to the point's own spacing (× dx)
            let scale = self.scale[i];
            let m = ((q[0] - p[0]).powi(2) + (q[1] - p[1]).powi(2)).sqrt() / scale;
            step_max = step_max.max(m);
            self.pos[i] = q;
            self.state[i] = st;
            let k = self.key_of[i] as usize;
            let d = ((q[0] - st.at_triangulation[0]).powi(2)
                + (q[1] - st.at_triangulation[1]).powi(2))
            .sqrt()
                / scale;
            self.drift_max[k] = self.drift_max[k].max(d);
            let r = ((q[0] - st.at_rebuild[0]).powi(2) + (q[1] - st.at_rebuild[1]).powi(2)).sqrt();
            self.drift_max[n_keys] = self.drift_max[n_keys].max(r);
            if m >= self.sleep {
                wake(i as u32, &mut self.marked, &mut next_awake);
                for &j in &self.bars[self.bar_start[i]..self.bar_start[i + 1]] {
                    if (j as usize) < self.owned {
                        wake(j, &mut self.marked, &mut next_awake);
                    }
                }
            }
        }
        // The halo positions from the partner strips, and every rank's local maxima (drifts
        // per key, drift since the rebuild, this step's largest move).
        let owned = self.owned;
        let pos = &self.pos;
        let halo = self
            .plan
            .exchange(self.comm, 2, |i, b| b.extend_from_slice(&pos[i]));
        let mut local = self.drift_max.clone();
        local.push(step_max);
        let mut global = self.comm.max_f64s(&local);
        for (k, rec) in halo.chunks_exact(2).enumerate() {
            let p = self.pos[owned + k];
            let m =
                ((rec[0] - p[0]).powi(2) + (rec[1] - p[1]).powi(2)).sqrt() / self.scale[owned + k];
            self.pos[owned + k] = [rec[0], rec[1]];
            if m >= self.sleep {
                for &u in &self.halo_users[self.halo_start[k]..self.halo_start[k + 1]] {
                    wake(u, &mut self.marked, &mut next_awake);
                }
            }
        }
        for &i in &next_awake {
            self.marked[i as usize] = false;
        }
        self.spare = std::mem::replace(&mut self.awake, next_awake);
        let step_max = global.pop().unwrap_or(0.0);
        self.rebuild_drift = global.pop().unwrap_or(0.0);
        self.region_drift = global;
        step_max
    }

    pub(super) fn finish(mut self, iterations: usize, converged: bool, last_move: f64) -> Relaxed {
        self.refresh_halo();
        let cell = self.cell_areas();
        let mut order: Vec<usize> = (0..self.owned).collect();
        order.sort_unstable_by_key(|&i| self.id[i]);
        Relaxed {
            id: order.iter().map(|&i| self.id[i]).collect(),
            pos: order.iter().map(|&i| self.pos[i]).collect(),
            region: order.iter().map(|&i| self.region[i]).collect(),
            spacing: order.iter().map(|&i| self.dx * self.scale[i]).collect(),
            cell: order.iter().map(|&i| cell[i]).collect(),
            iterations,
            converged,
            last_move_over_dx: last_move,
        }
    }
}

/// The new position of a point at `p` with bar neighbours `near`: Euler step of the bar
/// forces (summed in the bars' id order; a bar's rest length is `l0` times the mean of its
/// ends' `scale`), sliding along and projected back onto the offset surface of the point's
/// spacing `dx`; updates the last move and the step scale in `state`.
#[allow(clippy::too_many_arguments)]
fn move_point(
    p: Point,
    near: &[u32],
    pos: &[Point],
    (scale, scale_i): (&[f64], f64),
    l0: f64,
    state: &mut PointState,
    watch: bool,
    shape: &crate::geometry::Shape,
    dx: f64,
) -> Point {
    let mut f = [0.0, 0.0];
    let mut mixed = false;
    for &j in near {
        let q = pos[j as usize];
        let d = [p[0] - q[0], p[1] - q[1]];
        let l = (d[0] * d[0] + d[1] * d[1]).sqrt();
        let scale_j = scale[j as usize];
        mixed |= scale_j != scale_i;
        let rest = l0 * bar_scale(scale_i, scale_j);
        if l < rest && l > 0.0 {
            let s = (rest - l) / l;
            f[0] += s * d[0];
            f[1] += s * d[1];
        }
    }
    let step = DT * state.step_scale * transition_cap(mixed, near.len());
    if watch && shape.distance(p) > offset(dx) - ON_SURFACE * dx {
        // On the surface, the outward part of the force is held by the surface: keep the
        // tangential part only, so the point slides.
        let n = shape.gradient(p, gradient_step(dx));
        let outward = f[0] * n[0] + f[1] * n[1];
        if outward > 0.0 {
            f = [f[0] - outward * n[0], f[1] - outward * n[1]];
        }
    }
    let mut q = [p[0] + step * f[0], p[1] + step * f[1]];
    if watch && shape.distance(q) > offset(dx) {
        q = shape.project(q, offset(dx), gradient_step(dx));
    }
    // A point whose move reverses (a corner point pushed out and projected back to
    // alternate sides) halves its step; the step recovers gradually.
    let m = [q[0] - p[0], q[1] - p[1]];
    let last = state.last_move;
    state.step_scale = if m[0] * last[0] + m[1] * last[1] < 0.0 {
        0.5 * state.step_scale
    } else {
        (1.25 * state.step_scale).min(1.0)
    };
    state.last_move = m;
    q
}

/// A bar's scale: the mean of its ends' spacings over dx (exactly 1 on a uniform scene, so
/// the uniform relaxation's arithmetic is unchanged).
pub(super) fn bar_scale(a: f64, b: f64) -> f64 {
    0.5 * (a + b)
}

/// The step factor of a point with bars to points of another spacing: DT × min(1, 6 / bars).
/// Explicit Euler on the bar network is stable while DT × λ < 2, λ ≤ (bars) k the point's
/// collective stiffness (6k on the hex network, so DT = 0.3 damps its stiffest mode by 0.8);
/// a coarse point facing a fine level has up to twice the bars, and with the full step it
/// keeps oscillating (its halved step recovers into the same instability): on
/// configs/single_hole_graded.toml the largest move stays at 3 % of the spacing after 6000
/// iterations without this factor. A point whose bars all join its own spacing keeps the
/// full step (the uniform relaxation is unchanged). `mixed`: whether any of its `bars` joins
/// another spacing.
fn transition_cap(mixed: bool, bars: usize) -> f64 {
    if mixed {
        (6.0 / bars as f64).min(1.0)
    } else {
        1.0
    }
}
