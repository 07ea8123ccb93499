//! Layout quality metrics, computed distributed (owned particles, halo copies from the
//! neighbouring strips), with the solver's kernel and each particle's h = h_over_dx × its
//! spacing (a pair's kernel of the mean h, `Kernel::pair`, as in the solver). Lengths are
//! reported over the particle's own spacing ("dx" below).
//!
//! Bands (support radius 2h):
//! * `free_surface`: within 2h of the domain edge or of a void (an empty hole, or a void gap):
//!   no layout fills the kernel there, so these are reported apart from the others;
//! * `boundary`: otherwise within 2h of the surface of its own region (a material interface);
//! * `interior`: the rest;
//! * `seam` (more than one rank): interior particles within 2h of a strip edge, to compare
//!   with `interior`.
//!
//! Per band: nearest-neighbour distance (any material) mean and coefficient of variation, and
//! how well each material's own particles reproduce the kernel moments of its region. With
//! j over the particles of i's region (self included in the sum of W):
//! * `kernel_sum_err`: |Σ_j V_j W_ij − ∫_Ω W| (the integral over the part of the support
//!   inside the region: 1 in the interior, so there this is |Σ V W − 1|);
//! * `grad_consistency`: h |Σ_j V_j ∇W_ij − ∫_Ω ∇W| (h |Σ V ∇W| in the interior);
//! * `linear_grad_err`: the relative error of the SPH gradient Σ_j V_j (f_j − f_i) ∇W_ij of a
//!   linear field against its continuous counterpart over Ω, for the worst field direction
//!   (spectral norm of M − M_Ω, M_Ω = I in the interior);
//! * `mixed_kernel_sum_err`: |Σ_j V_j W_ij − 1| with j over every material.
//!
//! The region integrals come from a fine quadrature (cells of h/16, see `Moments`). Measured
//! against them, the error is what the layout adds at a surface, whatever lies beyond it; the
//! mixed sum instead rewards a layout that ignores interfaces (one lattice through all
//! materials scores as in the interior at every filled interface).
//!
//! Per region: particle count, Σ V against the area, and the outermost layer's distance from
//! the region's surface (a particle is outermost when no particle of its region lies within
//! 1.5 dx in front of it, i.e. more than 0.4 dx along the outward normal; dx the larger
//! spacing of the two).
//!
//! Triangulation: per region, the Delaunay triangles kept as in the relaxation (centroid
//! deeper than s/2 + `KEEP_DEPTH`·s, s the finest spacing of its vertices); edge-length CV and
//! quality 2 r_in / r_out.
//!
//! Graded layouts (more than one spacing) are also reported per spacing level: the bands'
//! figures over the level's particles outside the free-surface band, the quality and the
//! edge-length CV of the triangles whose vertices all have that spacing, and apart from them
//! the triangles that join two spacings.

mod moments;
mod report;
mod triangles;

pub(super) use moments::region_kernel_integral;
pub use report::{BandMetrics, LevelMetrics, Metrics, RegionMetrics};

use super::neighbours::Grid;
use crate::config::{ChargeKind, Config, RegionKind, Scene};
use crate::geometry::{Point, Shape};
use crate::kernel::Kernel;
use crate::layout::Layout;
use crate::parallel::{Comm, ExactSum, HaloPlan, Strips};
use moments::{spectral_norm, Moments};
use rayon::prelude::*;
use triangles::triangle_metrics;

/// Whether any point of `void` lies within `radius` of `p`. The hole-minus-charge shapes'
/// distance is only a bound where two charge regions touch (inside the union of the
/// explosive and the tube, min() of their distances sees their interface as a surface), so
/// when the bound says "near", the disc is sampled (24 rings of 32 points) for
/// a point of the hole that no region holds.
fn void_within(void: &Shape, scene: &Scene, p: Point, radius: f64) -> bool {
    if void.distance(p) >= radius {
        return false;
    }
    const RAYS: usize = 32;
    const RINGS: usize = 24;
    (0..=RINGS).any(|k| {
        let r = radius * k as f64 / RINGS as f64;
        (0..RAYS).any(|a| {
            let t = std::f64::consts::TAU * a as f64 / RAYS as f64;
            let q = [p[0] + r * t.cos(), p[1] + r * t.sin()];
            void.distance(q) < 0.0 && scene.region_at(q).is_none()
        })
    })
}

/// Void surfaces: empty holes, and charged holes whose gap is void (the hole minus the
/// charge's regions).
fn void_shapes(scene: &Scene) -> Vec<Shape> {
    scene
        .holes
        .iter()
        .enumerate()
        .filter_map(|(i, h)| {
            let circle = Shape::Circle {
                centre: h.centre,
                radius: h.radius,
            };
            let charge: Vec<Shape> = scene
                .regions
                .iter()
                .filter(|r| r.hole == Some(i))
                .map(|r| r.shape.clone())
                .collect();
            let has_gap = scene
                .regions
                .iter()
                .any(|r| r.hole == Some(i) && r.kind == RegionKind::Gap);
            match (h.charge, has_gap) {
                (ChargeKind::Empty, _) => Some(circle),
                (_, false) => Some(Shape::difference(circle, Shape::Union(charge))),
                _ => None,
            }
        })
        .collect()
}

#[derive(Clone, Copy, PartialEq)]
enum Band {
    Interior,
    Boundary,
    Free,
}

/// Per-particle results of the neighbour sums.
#[derive(Clone, Copy)]
struct Sample {
    band: Band,
    /// Index of the particle's spacing in the layout's levels (coarsest first).
    level: usize,
    seam: bool,
    nn: f64,
    kernel_sum_err: f64,
    mixed_kernel_sum_err: f64,
    grad_consistency: f64,
    linear_grad_err: f64,
    outer: bool,
    surface_distance: f64,
}

#[derive(Default)]
struct BandSums {
    count: u64,
    nn: ExactSum,
    nn2: ExactSum,
    ks2: ExactSum,
    ks_max: f64,
    mixed2: ExactSum,
    mixed_max: f64,
    grad_max: f64,
    lin_max: f64,
}

impl BandSums {
    fn add(&mut self, s: &Sample) {
        self.count += 1;
        if s.nn.is_finite() {
            self.nn.add(s.nn);
            self.nn2.add(s.nn * s.nn);
        }
        self.ks2.add(s.kernel_sum_err * s.kernel_sum_err);
        self.ks_max = self.ks_max.max(s.kernel_sum_err);
        self.mixed2
            .add(s.mixed_kernel_sum_err * s.mixed_kernel_sum_err);
        self.mixed_max = self.mixed_max.max(s.mixed_kernel_sum_err);
        self.grad_max = self.grad_max.max(s.grad_consistency);
        self.lin_max = self.lin_max.max(s.linear_grad_err);
    }

    /// The band's figures (nn already over each particle's spacing).
    fn finish(&self, comm: &dyn Comm) -> BandMetrics {
        let n = comm.sum_u64(&[self.count])[0];
        let sums = comm.sum_exact(&[
            self.nn.clone(),
            self.nn2.clone(),
            self.ks2.clone(),
            self.mixed2.clone(),
        ]);
        let nf = n.max(1) as f64;
        let mean = sums[0] / nf;
        let var = (sums[1] / nf - mean * mean).max(0.0);
        BandMetrics {
            particles: n,
            nn_mean_over_dx: mean,
            nn_cv: if mean > 0.0 { var.sqrt() / mean } else { 0.0 },
            kernel_sum_err_max: comm.max_f64(self.ks_max),
            kernel_sum_err_rms: (sums[2] / nf).sqrt(),
            mixed_kernel_sum_err_max: comm.max_f64(self.mixed_max),
            mixed_kernel_sum_err_rms: (sums[3] / nf).sqrt(),
            grad_consistency_max: comm.max_f64(self.grad_max),
            linear_grad_err_max: comm.max_f64(self.lin_max),
        }
    }
}

/// The distinct spacings of a layout, coarsest first (global).
fn spacing_levels(comm: &dyn Comm, layout: &Layout) -> Vec<f64> {
    let mut mine: Vec<f64> = layout.spacing.clone();
    mine.sort_unstable_by(|a, b| b.total_cmp(a));
    mine.dedup();
    let mut all: Vec<f64> = comm.all_gather_f64(&mine).into_iter().flatten().collect();
    all.sort_unstable_by(|a, b| b.total_cmp(a));
    all.dedup();
    all
}

/// Quality metrics of `layout` (this rank's particles; collective over `comm`).
pub fn metrics(comm: &dyn Comm, config: &Config, layout: &Layout, strips: &Strips) -> Metrics {
    let scene = &config.scene;
    let dx = scene.particles.spacing;
    let kind = config.run.sph.kernel;
    let h_over_dx = config.run.sph.h_over_dx;
    let levels = spacing_levels(comm, layout);
    let widest = levels.first().copied().unwrap_or(dx);
    let support = Kernel::new(kind, h_over_dx * widest).support();
    let owned = layout.len();

    // owned + halo: id, position, volume, region, spacing
    let mut id = layout.id.clone();
    let mut pos = layout.x.clone();
    let mut vol = layout.volume.clone();
    let mut region = layout.region.clone();
    let mut spacing = layout.spacing.clone();
    let plan = HaloPlan::build(
        strips,
        comm.rank(),
        layout.x.iter().map(|p| p[0]),
        support + 2.0 * widest,
    );
    let halo = plan.exchange(comm, 6, |i, b| {
        b.extend_from_slice(&[
            layout.id[i] as f64,
            layout.x[i][0],
            layout.x[i][1],
            layout.volume[i],
            layout.region[i] as f64,
            layout.spacing[i],
        ])
    });
    for rec in halo.chunks_exact(6) {
        id.push(rec[0] as u64);
        pos.push([rec[1], rec[2]]);
        vol.push(rec[3]);
        region.push(rec[4] as u16);
        spacing.push(rec[5]);
    }

    let (lo, hi) = scene.domain;
    let domain = Shape::Rect { lo, hi };
    let voids = void_shapes(scene);
    let seams: Vec<f64> = strips.edges[1..strips.edges.len() - 1].to_vec();
    let grid = Grid::new(&pos, support);

    let samples: Vec<Sample> = (0..owned)
        .into_par_iter()
        .map(|i| {
            let p = pos[i];
            let s = spacing[i];
            let kernel = Kernel::new(kind, h_over_dx * s);
            let (h, support) = (kernel.h, kernel.support());
            let pair = |j: usize| {
                if spacing[j] == s {
                    kernel
                } else {
                    Kernel::pair(kind, h, h_over_dx * spacing[j])
                }
            };
            let shape = &scene.regions[region[i] as usize].shape;
            let mut near: Vec<(u64, usize, f64)> = Vec::with_capacity(32);
            grid.for_each_within(
                &pos,
                i,
                Kernel::pair(kind, h, h_over_dx * widest).support(),
                |j, r| {
                    if r < pair(j).support() {
                        near.push((id[j], j, r))
                    }
                },
            );
            near.sort_unstable_by_key(|n| n.0);
            let normal = shape.gradient(p, 1e-4 * s);
            let mut nn = f64::INFINITY;
            let mut own = Moments {
                w: vol[i] * kernel.w(0.0),
                ..Moments::default()
            };
            let mut mixed_w = vol[i] * kernel.w(0.0);
            let mut outer = true;
            for &(_, j, r) in &near {
                let q = pos[j];
                let d = [p[0] - q[0], p[1] - q[1]];
                nn = nn.min(r);
                let k = pair(j);
                let w = vol[j] * k.w(r);
                mixed_w += w;
                if region[j] != region[i] {
                    continue;
                }
                own.add(vol[j], w, d, k.gradient(d, r));
                // in front within 1.5 spacings (the larger of the two: a graded layout's
                // coarser neighbour stands in front of a fine particle at up to 1.5 of its own)
                if r < 1.5 * s.max(spacing[j]) && -(d[0] * normal[0] + d[1] * normal[1]) > 0.4 * s {
                    outer = false;
                }
            }
            let free = -domain.distance(p) < support
                || voids.iter().any(|v| void_within(v, scene, p, support));
            let surface_distance = -shape.distance(p);
            let band = if free {
                Band::Free
            } else if surface_distance < support {
                Band::Boundary
            } else {
                Band::Interior
            };
            let seam = band == Band::Interior && seams.iter().any(|&e| (p[0] - e).abs() < support);
            let exact = if surface_distance < support {
                Moments::of_region(&kernel, shape, p)
            } else {
                Moments::full()
            };
            let dm = [
                [own.m[0][0] - exact.m[0][0], own.m[0][1] - exact.m[0][1]],
                [own.m[1][0] - exact.m[1][0], own.m[1][1] - exact.m[1][1]],
            ];
            Sample {
                band,
                level: levels.iter().position(|&l| l == s).unwrap_or(0),
                seam,
                nn: nn / s,
                kernel_sum_err: (own.w - exact.w).abs(),
                mixed_kernel_sum_err: (mixed_w - 1.0).abs(),
                grad_consistency: h * (own.g[0] - exact.g[0]).hypot(own.g[1] - exact.g[1]),
                linear_grad_err: spectral_norm(dm),
                outer,
                surface_distance: surface_distance / s,
            }
        })
        .collect();

    let mut bands: [BandSums; 4] = Default::default();
    let mut per_level: Vec<BandSums> = levels.iter().map(|_| BandSums::default()).collect();
    for s in &samples {
        let k = match s.band {
            Band::Interior => 0,
            Band::Boundary => 1,
            Band::Free => 2,
        };
        bands[k].add(s);
        if s.seam {
            bands[3].add(s);
        }
        if s.band != Band::Free {
            per_level[s.level].add(s);
        }
    }
    let interior = bands[0].finish(comm);
    let boundary = bands[1].finish(comm);
    let free_surface = bands[2].finish(comm);
    let seam = bands[3].finish(comm);

    let regions = region_metrics(comm, config, layout, &samples);
    let tri = triangle_metrics(comm, scene, &levels, &id, &pos, &region, &spacing, owned);
    let level_metrics = if levels.len() > 1 {
        levels
            .iter()
            .zip(&per_level)
            .zip(&tri.levels)
            .map(|((&spacing, sums), t)| LevelMetrics {
                spacing,
                band: sums.finish(comm),
                triangles: t.count,
                triangle_quality_min: t.worst(),
                edge_cv: t.edge_cv,
            })
            .collect()
    } else {
        Vec::new()
    };

    Metrics {
        particles: comm.sum_u64(&[owned as u64])[0],
        method: scene.particles.method.name().to_string(),
        iterations: 0,
        converged: true,
        seconds: 0.0,
        ranks: comm.size(),
        spacing: dx,
        kernel: format!("{:?}", config.run.sph.kernel),
        h_over_dx: config.run.sph.h_over_dx,
        regions,
        interior,
        boundary,
        free_surface,
        seam: (strips.size() > 1).then_some(seam),
        triangles: tri.all.count,
        triangle_quality_min: tri.all.quality_min,
        triangle_quality_mean: tri.quality_mean,
        edge_cv: tri.all.edge_cv,
        levels: level_metrics,
        transition_triangles: tri.transition.count,
        transition_quality_min: tri.transition.worst(),
        layout_digest: digest(comm, layout),
    }
}

/// Sum over particles of a 64-bit mix of their bits, split in 32-bit halves so that the
/// integer sums cannot overflow.
fn digest(comm: &dyn Comm, layout: &Layout) -> String {
    let mix = |mut h: u64, v: u64| {
        h ^= v.wrapping_mul(0x9e37_79b9_7f4a_7c15);
        h = h.rotate_left(29).wrapping_mul(0xbf58_476d_1ce4_e5b9);
        h ^ (h >> 31)
    };
    let mut sums = [0u64; 2];
    for i in 0..layout.len() {
        let mut h = mix(0, layout.id[i]);
        h = mix(h, layout.x[i][0].to_bits());
        h = mix(h, layout.x[i][1].to_bits());
        h = mix(h, layout.region[i] as u64);
        h = mix(h, layout.volume[i].to_bits());
        sums[0] += h >> 32;
        sums[1] += h & 0xffff_ffff;
    }
    let s = comm.sum_u64(&sums);
    format!("{:016x}{:016x}", s[0], s[1])
}

fn region_metrics(
    comm: &dyn Comm,
    config: &Config,
    layout: &Layout,
    samples: &[Sample],
) -> Vec<RegionMetrics> {
    let scene = &config.scene;
    let finest = scene.size_field().finest();
    let n = scene.regions.len();
    let mut count = vec![0u64; n];
    let mut outer_count = vec![0u64; n];
    let mut volume: Vec<ExactSum> = vec![ExactSum::new(); n];
    let mut outer_sum: Vec<ExactSum> = vec![ExactSum::new(); n];
    let mut outer_min = vec![f64::INFINITY; n];
    let mut outer_max = vec![0.0f64; n];
    for (i, s) in samples.iter().enumerate() {
        let k = layout.region[i] as usize;
        count[k] += 1;
        volume[k].add(layout.volume[i]);
        if s.outer {
            outer_count[k] += 1;
            outer_sum[k].add(s.surface_distance);
            outer_min[k] = outer_min[k].min(s.surface_distance);
            outer_max[k] = outer_max[k].max(s.surface_distance);
        }
    }
    let count = comm.sum_u64(&count);
    let outer_count = comm.sum_u64(&outer_count);
    let volume = comm.sum_exact(&volume);
    let outer_sum = comm.sum_exact(&outer_sum);
    scene
        .regions
        .iter()
        .enumerate()
        .map(|(k, r)| {
            // a finer quadrature than the one volumes are normalised by
            let area = r.shape.area(finest / 64.0);
            RegionMetrics {
                name: r.name.clone(),
                material: r.material.clone(),
                particles: count[k],
                area,
                volume_sum: volume[k],
                area_error: (volume[k] - area) / area,
                outer_layer_particles: outer_count[k],
                outer_distance_mean_over_dx: outer_sum[k] / outer_count[k].max(1) as f64,
                outer_distance_min_over_dx: comm.min_f64(outer_min[k]),
                outer_distance_max_over_dx: comm.max_f64(outer_max[k]),
            }
        })
        .collect()
}
