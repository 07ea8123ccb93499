//! Adaptive layout by bar-spring relaxation (the seed paper's §2, after DistMesh), one strip
//! per rank.
//!
//! Each region is relaxed on its own (bars only join points of the same region) inside its
//! shape offset inward by dx/2, so that every region's outermost particles sit dx/2 inside its
//! surface and two materials face each other across an interface at about dx.
//!
//! * Bars: the edges of the Delaunay triangles (owned + halo points of the region) whose
//!   centroid lies inside the offset region by more than `KEEP_DEPTH`·dx (this drops the
//!   triangles spanning holes, slits and the slivers along the surface).
//! * Force (eq. 5): f(l, l0) = k (l0 − l) for l < l0, else 0, with k = 1 and
//!   l0 = `FSCALE` × rms bar length (DistMesh's choice: every bar is slightly compressed, so
//!   the points press outward onto the offset surface). The rms is an exact global sum over all
//!   bars, recomputed at each triangulation.
//! * Euler step (eq. 4): P ← P + Δt F(P) with Δt = `DT` (stable for k Δt below ~0.25 on a
//!   6-neighbour lattice). A point that leaves the offset region is projected back onto its
//!   surface along the distance gradient; it keeps its tangential motion, so it slides.
//! * The triangulation is rebuilt only when some point has moved more than
//!   `RETRIANGULATE`·dx since the last one (global max), which is also when points that
//!   crossed a strip edge migrate and the halo is rebuilt.
//! * Convergence: the largest move in one iteration below `tolerance`·dx (global max).
//!
//! Every per-point sum runs over the point's bars sorted by neighbour id, and the global
//! decisions (l0, maxima) are exact reductions, so the result is the same on any number of
//! ranks as long as the Delaunay triangulation around each owned point is (it is for
//! non-degenerate input and a halo wider than the triangles).

use super::lattice::Lattice;
use crate::config::{LatticeKind, Region, Scene};
use crate::geometry::Point;
use crate::parallel::{migrate, Comm, ExactSum, HaloPlan, Strips};
use rayon::prelude::*;

/// Bar rest length over the rms bar length.
pub const FSCALE: f64 = 1.2;
/// Euler step (force constant k = 1, so forces are lengths).
pub const DT: f64 = 0.2;
/// Largest move since the last triangulation, over dx, that triggers a new one.
pub const RETRIANGULATE: f64 = 0.1;
/// Triangles are bars only if their centroid lies this deep (× dx) inside the offset region.
pub const KEEP_DEPTH: f64 = 0.1;
/// Halo width over dx: covers bars (≈ 1.2 dx), their Delaunay circles and the drift allowed
/// between triangulations.
const HALO: f64 = 4.0;
/// Points farther than this (× dx, beyond the offset surface) at a triangulation cannot reach
/// the surface before the next one, so their distance is not evaluated every step.
const SURFACE_WATCH: f64 = 1.0;

/// Lattice points are taken into a region down to this depth (× dx) below its surface;
/// those between it and the offset surface (depth dx/2) start projected onto the offset
/// surface. Going √3/4 dx beyond the offset surface (half a hex row) gives the outer layer
/// its share of points, so that the count matches a hex packing of nearest-neighbour
/// distance dx whose outer row lies on the offset surface, and the relaxation stays local.
pub fn intake_depth() -> f64 {
    0.5 - 0.25 * 3f64.sqrt()
}

/// Shape offset and projection tolerance for dx.
fn offset(dx: f64) -> f64 {
    -0.5 * dx
}
fn gradient_step(dx: f64) -> f64 {
    1e-4 * dx
}

/// The initial points of every region: (lattice id, position, region index), in id order.
pub fn initial_points(scene: &Scene, dx: f64) -> Vec<(u64, Point, u16)> {
    let (lo, hi) = scene.domain;
    let lattice = Lattice::new(LatticeKind::Hex, dx, lo, hi);
    let depth = intake_depth() * dx;
    lattice
        .select(|p| {
            scene.regions.iter().enumerate().find_map(|(k, r)| {
                let d = r.shape.distance(p);
                (d < -depth).then(|| {
                    let q = if d > offset(dx) {
                        r.shape.project(p, offset(dx), gradient_step(dx))
                    } else {
                        p
                    };
                    (q, k as u16)
                })
            })
        })
        .into_iter()
        .map(|(id, _, (q, k))| (id, q, k))
        .collect()
}

/// Result of the relaxation on this rank: its owned points sorted by id.
pub struct Relaxed {
    pub id: Vec<u64>,
    pub pos: Vec<Point>,
    pub region: Vec<u16>,
    pub iterations: usize,
    pub converged: bool,
    pub last_move_over_dx: f64,
}

pub struct Options {
    pub dx: f64,
    pub tolerance: f64,
    pub max_iterations: usize,
}

/// Points of one rank: `owned` first, then halo copies.
struct Relaxer<'a> {
    comm: &'a dyn Comm,
    strips: &'a Strips,
    regions: &'a [Region],
    dx: f64,
    id: Vec<u64>,
    region: Vec<u16>,
    pos: Vec<Point>,
    owned: usize,
    plan: HaloPlan,
    /// Bars of owned point i: `bars[bar_start[i]..bar_start[i+1]]`, sorted by neighbour id.
    bar_start: Vec<usize>,
    bars: Vec<u32>,
    /// Owned positions at the last triangulation.
    reference: Vec<Point>,
    /// Owned points close enough to their offset surface to be checked every step.
    watch: Vec<bool>,
    rest_length: f64,
    next: Vec<Point>,
}

pub fn relax(
    comm: &dyn Comm,
    scene: &Scene,
    strips: &Strips,
    mine: Vec<(u64, Point, u16)>,
    opts: &Options,
) -> Relaxed {
    let owned = mine.len();
    let mut r = Relaxer {
        comm,
        strips,
        regions: &scene.regions,
        dx: opts.dx,
        id: mine.iter().map(|m| m.0).collect(),
        pos: mine.iter().map(|m| m.1).collect(),
        region: mine.iter().map(|m| m.2).collect(),
        owned,
        plan: HaloPlan::default(),
        bar_start: Vec::new(),
        bars: Vec::new(),
        reference: Vec::new(),
        watch: Vec::new(),
        rest_length: 0.0,
        next: Vec::new(),
    };
    r.retriangulate();
    let mut iterations = 0;
    let mut converged = false;
    let mut last_move = f64::INFINITY;
    while iterations < opts.max_iterations {
        let (moved, drift) = r.step();
        iterations += 1;
        last_move = moved / opts.dx;
        if last_move < opts.tolerance {
            converged = true;
            break;
        }
        if drift > RETRIANGULATE * opts.dx {
            r.retriangulate();
        }
    }
    r.finish(iterations, converged, last_move)
}

impl Relaxer<'_> {
    fn drop_halo(&mut self) {
        self.id.truncate(self.owned);
        self.region.truncate(self.owned);
        self.pos.truncate(self.owned);
    }

    /// Send owned points that left this rank's strip to their new owner.
    fn migrate(&mut self) {
        self.drop_halo();
        let xs: Vec<f64> = self.pos.iter().map(|p| p[0]).collect();
        let (id, region, pos) = (&self.id, &self.region, &self.pos);
        let (leaving, arrived) = migrate(self.comm, self.strips, &xs, |i, b| {
            b.extend_from_slice(&[id[i] as f64, region[i] as f64, pos[i][0], pos[i][1]])
        });
        let mut gone = vec![false; self.owned];
        leaving.iter().for_each(|&i| gone[i] = true);
        let mut k = 0;
        self.id.retain(|_| {
            k += 1;
            !gone[k - 1]
        });
        k = 0;
        self.region.retain(|_| {
            k += 1;
            !gone[k - 1]
        });
        k = 0;
        self.pos.retain(|_| {
            k += 1;
            !gone[k - 1]
        });
        for rec in arrived.chunks_exact(4) {
            self.id.push(rec[0] as u64);
            self.region.push(rec[1] as u16);
            self.pos.push([rec[2], rec[3]]);
        }
        self.owned = self.id.len();
    }

    fn retriangulate(&mut self) {
        self.migrate();
        let me = self.comm.rank();
        self.plan = HaloPlan::build(
            self.strips,
            me,
            self.pos.iter().map(|p| p[0]),
            HALO * self.dx,
        );
        let (id, region, pos) = (&self.id, &self.region, &self.pos);
        let halo = self.plan.exchange(self.comm, 4, |i, b| {
            b.extend_from_slice(&[id[i] as f64, region[i] as f64, pos[i][0], pos[i][1]])
        });
        for rec in halo.chunks_exact(4) {
            self.id.push(rec[0] as u64);
            self.region.push(rec[1] as u16);
            self.pos.push([rec[2], rec[3]]);
        }
        self.build_bars();
        let dx = self.dx;
        let level = offset(dx) - SURFACE_WATCH * dx;
        self.reference = self.pos[..self.owned].to_vec();
        self.watch = (0..self.owned)
            .into_par_iter()
            .map(|i| {
                self.regions[self.region[i] as usize]
                    .shape
                    .distance(self.pos[i])
                    > level
            })
            .collect();
        self.next = vec![[0.0; 2]; self.owned];
    }

    /// Bars from each region's kept Delaunay triangles, and the rest length from the exact
    /// global rms of their lengths.
    fn build_bars(&mut self) {
        let n = self.pos.len();
        let keep_level = offset(self.dx) - KEEP_DEPTH * self.dx;
        let mut members: Vec<Vec<u32>> = vec![Vec::new(); self.regions.len()];
        for i in 0..n {
            members[self.region[i] as usize].push(i as u32);
        }
        let triangles: Vec<Vec<[u32; 3]>> = members
            .par_iter()
            .enumerate()
            .map(|(k, m)| {
                let shape = &self.regions[k].shape;
                super::triangulate::kept_triangles(&self.pos, m, |c| shape.distance(c) < keep_level)
            })
            .collect();
        let owned = self.owned as u32;
        let mut pairs: Vec<(u32, u64, u32)> = Vec::new();
        for t in triangles.iter().flatten() {
            for (u, v) in [(t[0], t[1]), (t[1], t[2]), (t[2], t[0])] {
                if u < owned {
                    pairs.push((u, self.id[v as usize], v));
                }
                if v < owned {
                    pairs.push((v, self.id[u as usize], u));
                }
            }
        }
        pairs.par_sort_unstable();
        pairs.dedup();
        self.bar_start = vec![0; self.owned + 1];
        for &(u, _, _) in &pairs {
            self.bar_start[u as usize + 1] += 1;
        }
        for i in 0..self.owned {
            self.bar_start[i + 1] += self.bar_start[i];
        }
        self.bars = pairs.iter().map(|p| p.2).collect();
        let mut sum = ExactSum::new();
        for &(u, _, v) in &pairs {
            let (a, b) = (self.pos[u as usize], self.pos[v as usize]);
            let d = [a[0] - b[0], a[1] - b[1]];
            sum.add(d[0] * d[0] + d[1] * d[1]);
        }
        let total = self.comm.sum_exact(&[sum])[0];
        let count = self.comm.sum_u64(&[pairs.len() as u64])[0];
        self.rest_length = if count > 0 {
            FSCALE * (total / count as f64).sqrt()
        } else {
            self.dx
        };
    }

    /// One Euler step of the owned points; returns the global largest move of this step and
    /// since the last triangulation.
    fn step(&mut self) -> (f64, f64) {
        let dx = self.dx;
        let l0 = self.rest_length;
        let (pos, bars, start) = (&self.pos, &self.bars, &self.bar_start);
        let (regions, region, watch, reference) =
            (self.regions, &self.region, &self.watch, &self.reference);
        let (moved, drift) = self
            .next
            .par_iter_mut()
            .enumerate()
            .with_min_len(4096)
            .map(|(i, out)| {
                let p = pos[i];
                let mut f = [0.0, 0.0];
                for &j in &bars[start[i]..start[i + 1]] {
                    let q = pos[j as usize];
                    let d = [p[0] - q[0], p[1] - q[1]];
                    let l = d[0].hypot(d[1]);
                    if l < l0 && l > 0.0 {
                        let s = (l0 - l) / l;
                        f[0] += s * d[0];
                        f[1] += s * d[1];
                    }
                }
                let mut q = [p[0] + DT * f[0], p[1] + DT * f[1]];
                if watch[i] {
                    let shape = &regions[region[i] as usize].shape;
                    if shape.distance(q) > offset(dx) {
                        q = shape.project(q, offset(dx), gradient_step(dx));
                    }
                }
                *out = q;
                let r = reference[i];
                (
                    (q[0] - p[0]).hypot(q[1] - p[1]),
                    (q[0] - r[0]).hypot(q[1] - r[1]),
                )
            })
            .reduce(|| (0.0, 0.0), |a, b| (a.0.max(b.0), a.1.max(b.1)));
        self.pos[..self.owned].copy_from_slice(&self.next);
        let pos = &self.pos;
        let halo = self
            .plan
            .exchange(self.comm, 2, |i, b| b.extend_from_slice(&pos[i]));
        for (k, rec) in halo.chunks_exact(2).enumerate() {
            self.pos[self.owned + k] = [rec[0], rec[1]];
        }
        let all = self.comm.all_gather_f64(&[moved, drift]);
        all.iter()
            .fold((0.0f64, 0.0f64), |a, r| (a.0.max(r[0]), a.1.max(r[1])))
    }

    fn finish(mut self, iterations: usize, converged: bool, last_move: f64) -> Relaxed {
        self.migrate();
        let mut order: Vec<usize> = (0..self.owned).collect();
        order.sort_unstable_by_key(|&i| self.id[i]);
        Relaxed {
            id: order.iter().map(|&i| self.id[i]).collect(),
            pos: order.iter().map(|&i| self.pos[i]).collect(),
            region: order.iter().map(|&i| self.region[i]).collect(),
            iterations,
            converged,
            last_move_over_dx: last_move,
        }
    }
}
