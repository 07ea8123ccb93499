//! Topology edits after convergence: removing crowded points, adding points at poor
//! triangles, and one smoothing pass over poor vertices.

use super::SMOOTH_BELOW;
use super::{gradient_step, offset, PointState, Relaxer, CROWDED, ON_SURFACE, POOR_QUALITY};
use crate::geometry::Point;

impl Relaxer<'_> {
    /// Remove the points crowded onto a lower-id neighbour (global count) and retriangulate.
    pub(super) fn remove_crowded(&mut self) -> u64 {
        self.rebuild();
        let crowded: Vec<bool> = (0..self.owned)
            .map(|i| {
                let p = self.pos[i];
                self.bars[self.bar_start[i]..self.bar_start[i + 1]]
                    .iter()
                    .any(|&j| {
                        let q = self.pos[j as usize];
                        let s = self.scale[i].min(self.scale[j as usize]);
                        let limit = CROWDED * (self.dx * s);
                        self.id[j as usize] < self.id[i] && (p[0] - q[0]).hypot(p[1] - q[1]) < limit
                    })
            })
            .collect();
        let mut crowded = crowded;
        // Coincident points (two pushed onto the same corner) share no bar: spade merges them.
        let mut by_position: Vec<(u16, u64, u64, u64, usize)> = (0..self.pos.len())
            .map(|i| {
                let p = self.pos[i];
                (
                    self.region[i],
                    p[0].to_bits(),
                    p[1].to_bits(),
                    self.id[i],
                    i,
                )
            })
            .collect();
        by_position.sort_unstable();
        for w in by_position.windows(2) {
            if w[0].0 == w[1].0 && w[0].1 == w[1].1 && w[0].2 == w[1].2 && w[1].4 < self.owned {
                crowded[w[1].4] = true;
            }
        }
        let removed = crowded.iter().filter(|&&c| c).count() as u64;
        let removed = self.comm.sum_u64(&[removed])[0];
        if removed > 0 {
            let keep: Vec<bool> = crowded.iter().map(|c| !c).collect();
            self.keep_owned(&keep);
            self.rebuild();
        }
        removed
    }

    /// Add a point at the centroid of each kept triangle poorer than `POOR_QUALITY` whose
    /// vertices share one spacing (the worst per lowest-id vertex, on the rank owning that
    /// vertex), with id above every current id and that spacing, and rebuild; returns the
    /// global count. Called right after a rebuild. A triangle joining two spacings is poor
    /// by its sides' ratio, not by a missing point, so it is left to the bars.
    pub(super) fn insert_at_poor_triangles(&mut self) -> u64 {
        let (pos, id, region, owned) = (&self.pos, &self.id, &self.region, self.owned);
        let scale = &self.scale;
        let mut poor: Vec<(u64, f64, Point, u16, f64)> = self
            .region_triangles()
            .into_iter()
            .filter_map(|mut t| {
                // vertices in id order: the quality's and the new point's rounding must not
                // depend on the order a strip's triangulation lists them in
                t.sort_unstable_by_key(|&v| id[v as usize]);
                let low = t[0];
                let [a, b, c] = t.map(|v| pos[v as usize]);
                let q = crate::generation::triangulate::quality(a, b, c);
                let [sa, sb, sc] = t.map(|v| scale[v as usize]);
                let one_spacing = sa == sb && sb == sc;
                ((low as usize) < owned && q < POOR_QUALITY && one_spacing).then(|| {
                    (
                        id[low as usize],
                        q,
                        gap_point([a, b, c]),
                        region[t[0] as usize],
                        sa,
                    )
                })
            })
            .collect();
        poor.sort_unstable_by(|a, b| a.0.cmp(&b.0).then(a.1.total_cmp(&b.1)));
        poor.dedup_by_key(|p| p.0);
        let added = self.comm.sum_u64(&[poor.len() as u64])[0];
        if added == 0 {
            return 0;
        }
        let local_top = self.id[..owned].iter().copied().max().unwrap_or(0);
        let first = self.comm.max_f64(local_top as f64) as u64 + 1;
        self.drop_halo();
        for (low, _, p, k, s) in poor {
            self.id.push(first + low);
            self.region.push(k);
            self.pos.push(p);
            self.scale.push(s);
            self.state.push(PointState::at(p));
        }
        self.owned = self.id.len();
        self.rebuild();
        added
    }

    /// One pass: every vertex off its offset surface with a kept triangle poorer than
    /// `SMOOTH_BELOW` is a candidate; a candidate with no lower-id candidate among its
    /// triangle neighbours (so no two neighbours move at once) moves to the mean of those
    /// neighbours (summed in id order) if that raises the worst quality of its triangles.
    pub(super) fn smooth_poor_vertices(&mut self) {
        let dx = self.dx;
        self.refresh_halo();
        let tris = self.region_triangles();
        let n = self.pos.len();
        let mut start = vec![0usize; n + 1];
        for t in &tris {
            t.iter().for_each(|&v| start[v as usize + 1] += 1);
        }
        for i in 0..n {
            start[i + 1] += start[i];
        }
        let mut incident = vec![0u32; start[n]];
        let mut fill = start.clone();
        for (k, t) in tris.iter().enumerate() {
            for &v in t {
                incident[fill[v as usize]] = k as u32;
                fill[v as usize] += 1;
            }
        }
        let (pos, id, region, regions) = (&self.pos, &self.id, &self.region, self.regions);
        let spacing = |i: usize| dx * self.scale[i];
        let worst = |i: usize, p: Point| {
            incident[start[i]..start[i + 1]]
                .iter()
                .map(|&k| {
                    let [a, b, c] =
                        tris[k as usize].map(|v| if v as usize == i { p } else { pos[v as usize] });
                    crate::generation::triangulate::quality(a, b, c)
                })
                .fold(f64::INFINITY, f64::min)
        };
        let off_surface = |i: usize| {
            let s = spacing(i);
            regions[region[i] as usize].shape.distance(pos[i]) < offset(s) - ON_SURFACE * s
        };
        let candidate: Vec<bool> = (0..n)
            .map(|i| start[i + 1] > start[i] && off_surface(i) && worst(i, pos[i]) < SMOOTH_BELOW)
            .collect();
        let neighbours = |i: usize| {
            let mut near: Vec<(u64, u32)> = incident[start[i]..start[i + 1]]
                .iter()
                .flat_map(|&k| tris[k as usize])
                .filter(|&v| v as usize != i)
                .map(|v| (id[v as usize], v))
                .collect();
            near.sort_unstable();
            near.dedup();
            near
        };
        let moves: Vec<(usize, Point)> = (0..self.owned)
            .filter(|&i| candidate[i])
            .filter_map(|i| {
                let near = neighbours(i);
                if near
                    .iter()
                    .any(|&(nid, v)| candidate[v as usize] && nid < id[i])
                {
                    return None;
                }
                let mut mean = [0.0, 0.0];
                for &(_, v) in &near {
                    mean[0] += pos[v as usize][0];
                    mean[1] += pos[v as usize][1];
                }
                let m = near.len() as f64;
                let shape = &regions[region[i] as usize].shape;
                let mut q = [mean[0] / m, mean[1] / m];
                let s = spacing(i);
                if shape.distance(q) > offset(s) {
                    q = shape.project(q, offset(s), gradient_step(s));
                }
                (worst(i, q) > worst(i, pos[i])).then_some((i, q))
            })
            .collect();
        for (i, q) in moves {
            self.pos[i] = q;
        }
    }
}

/// Where a point is missing next to a poor triangle: on the bisector of its widest angle, at
/// the mean length of the two sides that enclose it (so that angle is split in two).
fn gap_point(t: [Point; 3]) -> Point {
    let side = |u: Point, v: Point| (v[0] - u[0]).hypot(v[1] - u[1]);
    let widest = (0..3)
        .max_by(|&i, &j| {
            let opposite = |k: usize| side(t[(k + 1) % 3], t[(k + 2) % 3]);
            opposite(i).total_cmp(&opposite(j))
        })
        .unwrap();
    let (a, b, c) = (t[widest], t[(widest + 1) % 3], t[(widest + 2) % 3]);
    let (lb, lc) = (side(a, b), side(a, c));
    let u = [
        (b[0] - a[0]) / lb + (c[0] - a[0]) / lc,
        (b[1] - a[1]) / lb + (c[1] - a[1]) / lc,
    ];
    let n = u[0].hypot(u[1]);
    let l = 0.5 * (lb + lc);
    [a[0] + l * u[0] / n, a[1] + l * u[1] / n]
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn gap_point_splits_the_widest_angle_at_the_mean_side() {
        // A 100° corner (the tube's slit corner) with sides 1 and 0.8: the new point lies
        // on the bisector (50° from each side) at 0.9 from the corner.
        let t = 100f64.to_radians();
        let corner = [2.0, 1.0];
        let b = [3.0, 1.0];
        let c = [2.0 + 0.8 * t.cos(), 1.0 + 0.8 * t.sin()];
        for tri in [[corner, b, c], [b, c, corner], [c, corner, b]] {
            let p = gap_point(tri);
            let (dx, dy) = (p[0] - corner[0], p[1] - corner[1]);
            assert!((dx.hypot(dy) - 0.9).abs() < 1e-12);
            assert!((dy.atan2(dx) - 0.5 * t).abs() < 1e-12);
        }
    }
}
