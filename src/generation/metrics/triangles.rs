//! Triangle figures of a layout: quality and edge-length CV over all regions, per spacing
//! level, and of the triangles joining two spacings.

use super::super::adaptive::KEEP_DEPTH;
use super::super::triangulate::{kept_triangles_by, quality};
use crate::config::Scene;
use crate::geometry::Point;
use crate::parallel::{Comm, ExactSum};
use rayon::prelude::*;

/// Triangle figures of one set of triangles.
#[derive(Default)]
pub(super) struct TriangleSet {
    pub(super) count: u64,
    pub(super) quality_min: f64,
    pub(super) edge_cv: f64,
}

impl TriangleSet {
    /// The worst quality, if there are triangles.
    pub(super) fn worst(&self) -> Option<f64> {
        (self.count > 0).then_some(self.quality_min)
    }
}

/// Accumulates a set of triangles and their edges (lengths over the edge's mean spacing).
#[derive(Default)]
struct TriangleSums {
    count: u64,
    qmin: f64,
    edges: Vec<(u64, u64, f64)>,
}

impl TriangleSums {
    fn new() -> TriangleSums {
        TriangleSums {
            qmin: f64::INFINITY,
            ..TriangleSums::default()
        }
    }

    /// Global figures (collective).
    fn finish(mut self, comm: &dyn Comm) -> TriangleSet {
        self.edges.sort_unstable_by_key(|e| (e.0, e.1));
        self.edges.dedup_by(|a, b| a.0 == b.0 && a.1 == b.1);
        let mut l1 = ExactSum::new();
        let mut l2 = ExactSum::new();
        for e in &self.edges {
            l1.add(e.2);
            l2.add(e.2 * e.2);
        }
        let count = comm.sum_u64(&[self.count, self.edges.len() as u64]);
        let sums = comm.sum_exact(&[l1, l2]);
        let ne = count[1].max(1) as f64;
        let mean = sums[0] / ne;
        let cv = if mean > 0.0 {
            ((sums[1] / ne - mean * mean).max(0.0)).sqrt() / mean
        } else {
            0.0
        };
        TriangleSet {
            count: count[0],
            quality_min: comm.min_f64(self.qmin),
            edge_cv: cv,
        }
    }
}

/// The triangle figures: over all regions, per spacing level, and of the triangles that
/// join two spacings.
pub(super) struct Triangles {
    pub(super) all: TriangleSet,
    pub(super) quality_mean: f64,
    pub(super) levels: Vec<TriangleSet>,
    pub(super) transition: TriangleSet,
}

/// Triangle figures over all regions. A triangle or an edge is counted by the rank that owns
/// its lowest-id vertex. Over all triangles the edge lengths are absolute (as on a uniform
/// layout); per level, over the level's spacing.
#[allow(clippy::too_many_arguments)]
pub(super) fn triangle_metrics(
    comm: &dyn Comm,
    scene: &Scene,
    levels: &[f64],
    id: &[u64],
    pos: &[Point],
    region: &[u16],
    spacing: &[f64],
    owned: usize,
) -> Triangles {
    let mut members: Vec<Vec<u32>> = vec![Vec::new(); scene.regions.len()];
    for (i, &k) in region.iter().enumerate() {
        members[k as usize].push(i as u32);
    }
    let triangles: Vec<[u32; 3]> = members
        .par_iter()
        .enumerate()
        .flat_map_iter(|(k, m)| {
            let shape = &scene.regions[k].shape;
            kept_triangles_by(pos, m, |c, t| {
                let s = t
                    .map(|v| spacing[v as usize])
                    .into_iter()
                    .fold(f64::INFINITY, f64::min);
                shape.distance(c) < -0.5 * s - KEEP_DEPTH * s
            })
        })
        .collect();
    let lowest_owned = |vs: &[u32]| {
        let low = vs.iter().min_by_key(|&&v| id[v as usize]).unwrap();
        (*low as usize) < owned
    };
    let mut all = TriangleSums::new();
    let mut per_level: Vec<TriangleSums> = levels.iter().map(|_| TriangleSums::new()).collect();
    let mut transition = TriangleSums::new();
    let mut qsum = ExactSum::new();
    for t in &triangles {
        // vertices in id order, so a triangle's quality has the same rounding whichever
        // strip's triangulation found it
        let mut t = *t;
        t.sort_unstable_by_key(|&v| id[v as usize]);
        let t = &t;
        let [a, b, c] = t.map(|v| pos[v as usize]);
        let [sa, sb, sc] = t.map(|v| spacing[v as usize]);
        let mut set = if sa == sb && sb == sc {
            levels
                .iter()
                .position(|&l| l == sa)
                .map(|k| &mut per_level[k])
        } else {
            Some(&mut transition)
        };
        if lowest_owned(t) {
            let q = quality(a, b, c);
            all.count += 1;
            qsum.add(q);
            all.qmin = all.qmin.min(q);
            if let Some(set) = set.as_deref_mut() {
                set.count += 1;
                set.qmin = set.qmin.min(q);
            }
        }
        for (u, v) in [(t[0], t[1]), (t[1], t[2]), (t[2], t[0])] {
            if lowest_owned(&[u, v]) {
                let (pu, pv) = (pos[u as usize], pos[v as usize]);
                let (iu, iv) = (id[u as usize], id[v as usize]);
                let l = (pu[0] - pv[0]).hypot(pu[1] - pv[1]);
                all.edges.push((iu.min(iv), iu.max(iv), l));
                if let Some(set) = set.as_deref_mut() {
                    let s = 0.5 * (spacing[u as usize] + spacing[v as usize]);
                    set.edges.push((iu.min(iv), iu.max(iv), l / s));
                }
            }
        }
    }
    let count = comm.sum_u64(&[all.count])[0];
    let qsum = comm.sum_exact(&[qsum])[0];
    Triangles {
        all: all.finish(comm),
        quality_mean: qsum / count.max(1) as f64,
        levels: per_level.into_iter().map(|t| t.finish(comm)).collect(),
        transition: transition.finish(comm),
    }
}
