//! Particle volumes fitted to the kernel sums of the adaptive layout.
//!
//! With volumes equal to the cells (an exact partition of each region), the kernel sum
//! Σ_j V_j W_ij of a particle near a surface overshoots the part of its support inside the
//! region, ∫_Ω W, by about 2 % in the two outer layers: it is a midpoint rule whose node sits
//! at the particle itself, with error (dx²/24) ∂_n(∫W) at the surface (about 4 % on the 2 mm
//! explosive disc, where the surface curves too). No cell construction removes it, the cells
//! being exact already; the volumes have to depart from the cells.
//!
//! So the volumes are corrected by a multiplicative (Shepard) iteration over every particle,
//! j running over the particles of i's region:
//!   V_i ← V_i · b_i / Σ_j V_j W_ij,   b_i = ∫_Ω W (1 where the support lies inside Ω),
//! and after each sweep each region's volumes are rescaled so that their sum stays within
//! `AREA_BUDGET` of the region's area (inside the required 0.5 %). Removing the bias takes
//! 1.5 % of the tube's area at 1 mm and 2.7 % at 2 mm; what the budget does not cover is
//! spread over the region by the rescaling. The smooth part of the error goes in a few
//! sweeps (a sweep multiplies an error mode by 1 − Â(k), Â the kernel's discrete transform,
//! which is close to 1 for smooth modes).
//!
//! Every sum runs over neighbours sorted by id and the region sums are exact, so the
//! volumes are the same on any number of ranks.

use super::metrics::region_kernel_integral;
use super::neighbours::Grid;
use crate::config::Scene;
use crate::geometry::Point;
use crate::kernel::{Kernel, KernelKind};
use crate::parallel::{Comm, ExactSum, HaloPlan, Strips};
use rayon::prelude::*;

/// Relative departure of a region's volume sum from its area that the fit may use.
pub const AREA_BUDGET: f64 = 0.004;
/// Shepard sweeps.
pub const SWEEPS: usize = 10;
/// Largest change of a volume in one sweep (a factor), against a stray particle with
/// almost no neighbours.
const STEP_LIMIT: f64 = 1.5;

/// The kernels of the fit: each particle's h = `h_over_dx` × its spacing, a pair's the
/// kernel of the mean h (`Kernel::pair`, as in the solver).
pub struct Smoothing<'a> {
    pub kind: KernelKind,
    pub h_over_dx: f64,
    /// This rank's particles' spacings.
    pub spacing: &'a [f64],
}

/// Correct `volume` (this rank's particles, each region's sum equal to `areas`) in place.
#[allow(clippy::too_many_arguments)]
pub fn fit(
    comm: &dyn Comm,
    scene: &Scene,
    smoothing: &Smoothing,
    strips: &Strips,
    areas: &[f64],
    id: &[u64],
    x: &[Point],
    region: &[u16],
    volume: &mut [f64],
) {
    let owned = id.len();
    let h_of = |s: f64| smoothing.h_over_dx * s;
    let widest = smoothing.spacing.iter().copied().fold(0.0, f64::max);
    let support = Kernel::new(smoothing.kind, h_of(comm.max_f64(widest))).support();
    let plan = HaloPlan::build(strips, comm.rank(), x.iter().map(|p| p[0]), support);
    let spacing = smoothing.spacing;
    let halo = plan.exchange(comm, 5, |i, b| {
        b.extend_from_slice(&[id[i] as f64, x[i][0], x[i][1], region[i] as f64, spacing[i]])
    });
    let mut all_id = id.to_vec();
    let mut pos = x.to_vec();
    let mut all_region = region.to_vec();
    let mut all_h: Vec<f64> = spacing.iter().map(|&s| h_of(s)).collect();
    for rec in halo.chunks_exact(5) {
        all_id.push(rec[0] as u64);
        pos.push([rec[1], rec[2]]);
        all_region.push(rec[3] as u16);
        all_h.push(h_of(rec[4]));
    }
    let kernel_of = |i: usize| Kernel::new(smoothing.kind, all_h[i]);
    let grid = Grid::new(&pos, support);
    // Per owned particle: its neighbours of the same region as (index, W), sorted by id, in
    // one flat list (`start` per particle), and the target b_i.
    let mut start = Vec::with_capacity(owned + 1);
    let mut near: Vec<(u32, f64)> = Vec::with_capacity(24 * owned);
    let mut w0 = Vec::with_capacity(owned);
    start.push(0);
    for i in 0..owned {
        let first = near.len();
        let kernel = kernel_of(i);
        w0.push(kernel.w(0.0));
        grid.for_each_within(&pos, i, support, |j, r| {
            if all_region[j] != all_region[i] {
                return;
            }
            if all_h[j] == all_h[i] {
                if r < kernel.support() {
                    near.push((j as u32, kernel.w(r)));
                }
            } else {
                let pair = Kernel::pair(smoothing.kind, all_h[i], all_h[j]);
                if r < pair.support() {
                    near.push((j as u32, pair.w(r)));
                }
            }
        });
        near[first..].sort_unstable_by_key(|&(j, _)| all_id[j as usize]);
        start.push(near.len());
    }
    let targets: Vec<f64> = (0..owned)
        .into_par_iter()
        .map(|i| {
            let shape = &scene.regions[region[i] as usize].shape;
            let kernel = kernel_of(i);
            if -shape.distance(pos[i]) < kernel.support() {
                region_kernel_integral(&kernel, shape, pos[i])
            } else {
                1.0
            }
        })
        .collect();
    let mut all_volume = volume.to_vec();
    for _ in 0..SWEEPS {
        all_volume.truncate(owned);
        let halo = plan.exchange(comm, 1, |i, b| b.push(all_volume[i]));
        all_volume.extend_from_slice(&halo);
        let factors: Vec<f64> = (0..owned)
            .into_par_iter()
            .map(|i| {
                let sum = near[start[i]..start[i + 1]]
                    .iter()
                    .fold(all_volume[i] * w0[i], |s, &(j, w)| {
                        s + all_volume[j as usize] * w
                    });
                (targets[i] / sum).clamp(1.0 / STEP_LIMIT, STEP_LIMIT)
            })
            .collect();
        for (v, f) in volume.iter_mut().zip(&factors) {
            *v *= f;
        }
        keep_within_budget(comm, areas, region, volume);
        all_volume[..owned].copy_from_slice(volume);
    }
}

/// Rescale each region's volumes so that their sum lies within `AREA_BUDGET` of its area.
fn keep_within_budget(comm: &dyn Comm, areas: &[f64], region: &[u16], volume: &mut [f64]) {
    let mut local = vec![ExactSum::new(); areas.len()];
    for (&k, &v) in region.iter().zip(volume.iter()) {
        local[k as usize].add(v);
    }
    let sums = comm.sum_exact(&local);
    let scale: Vec<f64> = areas
        .iter()
        .zip(&sums)
        .map(|(&a, &s)| {
            if s > 0.0 {
                (s / a).clamp(1.0 - AREA_BUDGET, 1.0 + AREA_BUDGET) * a / s
            } else {
                1.0
            }
        })
        .collect();
    for (&k, v) in region.iter().zip(volume.iter_mut()) {
        *v *= scale[k as usize];
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::parallel::Serial;

    #[test]
    fn region_sums_are_held_within_the_budget_and_left_alone_inside_it() {
        // region 0 sums to 1.01 of its area (rescaled to 1 + budget), region 1 to 0.998
        // (inside the budget: unchanged)
        let areas = [2.0, 1.0];
        let region = [0, 0, 1, 1];
        let mut volume = [1.01, 1.01, 0.5, 0.498];
        keep_within_budget(&Serial, &areas, &region, &mut volume);
        let sum0 = volume[0] + volume[1];
        assert!(
            (sum0 / areas[0] - (1.0 + AREA_BUDGET)).abs() < 1e-12,
            "{sum0}"
        );
        assert!((volume[0] - volume[1]).abs() < 1e-15);
        assert_eq!(volume[2..], [0.5, 0.498]);
    }
}
