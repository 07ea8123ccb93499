//! Triangulation: the Delaunay triangles of each (region, column), the bars built from them
//! with the rest length, and the cell areas of the final points.

use super::step::bar_scale;
use super::{offset, RegionBars, Relaxer, FSCALE, KEEP_DEPTH, SURFACE_WATCH};
use crate::generation::triangulate::kept_triangles_by;
use crate::geometry::{Point, Shape};
use crate::parallel::ExactSum;
use rayon::prelude::*;

impl Relaxer<'_> {
    /// Triangulate the `stale` (region, column) keys anew (same points and halo) and
    /// rebuild the bars.
    pub(super) fn retriangulate(&mut self, stale: &[bool]) {
        self.triangulate(stale);
        self.assemble_bars();
        self.watch.resize(self.owned, false);
        for key in (0..stale.len()).filter(|&k| stale[k]) {
            for &i in &self.key_owned[key] {
                let i = i as usize;
                let s = self.dx * self.scale[i];
                self.state[i].at_triangulation = self.pos[i];
                self.watch[i] = self.regions[self.region[i] as usize]
                    .shape
                    .distance(self.pos[i])
                    > offset(s) - SURFACE_WATCH * s;
                // wake every point of the stale keys (on top of those already awake)
                if !self.marked[i] {
                    self.marked[i] = true;
                    self.awake.push(i as u32);
                }
            }
        }
        for &i in &self.awake {
            self.marked[i as usize] = false;
        }
        for (k, d) in self.drift_max.iter_mut().enumerate() {
            if k < stale.len() && stale[k] {
                *d = 0.0;
            }
        }
    }

    /// Delaunay-triangulate the owned + halo points of each stale (region, column) with its
    /// margin, keep the triangles whose centroid lies deep enough inside the offset region,
    /// and store the bars of the owned points of that key.
    pub(super) fn triangulate(&mut self, stale: &[bool]) {
        let owned = self.owned as u32;
        let keep = keep_test(self.dx, &self.scale);
        let scale = &self.scale;
        let (keys, members) = (&self.key_of, &self.key_members);
        let (pos, id, regions, tiles) = (&self.pos, &self.id, self.regions, self.tiles);
        let fresh: Vec<Option<RegionBars>> = members
            .par_iter()
            .enumerate()
            .map(|(key, m)| {
                stale[key].then(|| {
                    let shape = &regions[key / tiles].shape;
                    let tris = kept_triangles_by(pos, m, |c, t| keep(shape, c, t));
                    let mut pairs = Vec::with_capacity(4 * tris.len());
                    for t in &tris {
                        for (u, v) in [(t[0], t[1]), (t[1], t[2]), (t[2], t[0])] {
                            if u < owned && keys[u as usize] as usize == key {
                                pairs.push((u, id[v as usize], v));
                            }
                            if v < owned && keys[v as usize] as usize == key {
                                pairs.push((v, id[u as usize], u));
                            }
                        }
                    }
                    pairs.sort_unstable();
                    pairs.dedup();
                    let mut sum = ExactSum::new();
                    for &(u, _, v) in &pairs {
                        let (a, b) = (pos[u as usize], pos[v as usize]);
                        let s = bar_scale(scale[u as usize], scale[v as usize]);
                        sum.add(((a[0] - b[0]).powi(2) + (a[1] - b[1]).powi(2)) / (s * s));
                    }
                    (pairs, sum)
                })
            })
            .collect();
        for (k, f) in fresh.into_iter().enumerate() {
            if let Some(f) = f {
                self.region_bars[k] = f;
            }
        }
    }

    /// The bar lists of all regions in one CSR over the owned points (each owned point's bars
    /// come from its own region, already sorted by neighbour id), and the rest length from
    /// the exact global rms of the bar lengths over their scales (a bar's rest length is this
    /// times its scale, DistMesh's L0 = Fscale h(x) rms(L/h)).
    pub(super) fn assemble_bars(&mut self) {
        self.bar_start = vec![0; self.owned + 1];
        let mut total = ExactSum::new();
        let mut count = 0u64;
        for (pairs, sum) in &self.region_bars {
            for &(u, _, _) in pairs {
                self.bar_start[u as usize + 1] += 1;
            }
            total.merge(sum);
            count += pairs.len() as u64;
        }
        for i in 0..self.owned {
            self.bar_start[i + 1] += self.bar_start[i];
        }
        self.bars.resize(self.bar_start[self.owned], 0);
        let mut fill = self.bar_start.clone();
        for (pairs, _) in &self.region_bars {
            for &(u, _, v) in pairs {
                self.bars[fill[u as usize]] = v;
                fill[u as usize] += 1;
            }
        }
        let halo = self.pos.len() - self.owned;
        self.halo_start = vec![0; halo + 1];
        for &v in &self.bars {
            if v as usize >= self.owned {
                self.halo_start[v as usize - self.owned + 1] += 1;
            }
        }
        for k in 0..halo {
            self.halo_start[k + 1] += self.halo_start[k];
        }
        self.halo_users = vec![0; self.halo_start[halo]];
        let mut fill = self.halo_start.clone();
        for u in 0..self.owned {
            for &v in &self.bars[self.bar_start[u]..self.bar_start[u + 1]] {
                if v as usize >= self.owned {
                    let k = v as usize - self.owned;
                    self.halo_users[fill[k]] = u as u32;
                    fill[k] += 1;
                }
            }
        }
        let total = self.comm.sum_exact(&[total])[0];
        let count = self.comm.sum_u64(&[count])[0];
        self.rest_length = if count > 0 {
            FSCALE * (total / count as f64).sqrt()
        } else {
            self.dx
        };
    }

    /// The kept triangles of every region's owned + halo points (whole regions, not tiles).
    pub(super) fn region_triangles(&self) -> Vec<[u32; 3]> {
        let keep = keep_test(self.dx, &self.scale);
        let mut members: Vec<Vec<u32>> = vec![Vec::new(); self.regions.len()];
        for (i, &k) in self.region.iter().enumerate() {
            members[k as usize].push(i as u32);
        }
        let (pos, regions) = (&self.pos, self.regions);
        members
            .par_iter()
            .enumerate()
            .flat_map_iter(|(k, m)| {
                let shape = &regions[k].shape;
                kept_triangles_by(pos, m, |c, t| keep(shape, c, t))
            })
            .collect()
    }

    /// The area of each owned point's cell: a third of every kept triangle it is a vertex
    /// of, plus, along the surface (an edge of a single kept triangle), the band of depth
    /// dx/2 between the outer layer and the region's surface, half an edge's share to each
    /// end. Every point's parts are summed in the order of the other vertices' ids, so the
    /// areas do not depend on the rank count. A point without triangles gets the hex cell.
    pub(super) fn cell_areas(&self) -> Vec<f64> {
        let (pos, id, owned) = (&self.pos, &self.id, self.owned);
        let mut parts: Vec<(u32, u64, u64, f64)> = Vec::new();
        let mut edges: Vec<(u64, u64, u32, u32)> = Vec::new();
        for t in self.region_triangles() {
            let mut t = t;
            t.sort_unstable_by_key(|&v| id[v as usize]);
            let [a, b, c] = t.map(|v| pos[v as usize]);
            let area = 0.5 * ((b[0] - a[0]) * (c[1] - a[1]) - (b[1] - a[1]) * (c[0] - a[0])).abs();
            for k in 0..3 {
                let v = t[k];
                if (v as usize) < owned {
                    let (u, w) = (t[(k + 1) % 3], t[(k + 2) % 3]);
                    parts.push((v, id[u as usize], id[w as usize], area / 3.0));
                }
            }
            for (u, v) in [(t[0], t[1]), (t[1], t[2]), (t[0], t[2])] {
                if (u as usize) < owned || (v as usize) < owned {
                    edges.push((id[u as usize], id[v as usize], u, v));
                }
            }
        }
        edges.par_sort_unstable();
        let scale = &self.scale;
        let mut k = 0;
        while k < edges.len() {
            let e = edges[k];
            let mut n = 1;
            while k + n < edges.len() && edges[k + n].0 == e.0 && edges[k + n].1 == e.1 {
                n += 1;
            }
            if n == 1 {
                let (p, q) = (pos[e.2 as usize], pos[e.3 as usize]);
                let band = 0.5 * (self.dx * bar_scale(scale[e.2 as usize], scale[e.3 as usize]));
                let share = 0.5 * band * (p[0] - q[0]).hypot(p[1] - q[1]);
                for (v, other) in [(e.2, e.1), (e.3, e.0)] {
                    if (v as usize) < owned {
                        parts.push((v, other, u64::MAX, share));
                    }
                }
            }
            k += n;
        }
        parts.par_sort_unstable_by(|a, b| (a.0, a.1, a.2).cmp(&(b.0, b.1, b.2)));
        let mut cell = vec![0.0; owned];
        for &(v, _, _, x) in &parts {
            cell[v as usize] += x;
        }
        for (i, c) in cell.iter_mut().enumerate().filter(|(_, c)| **c <= 0.0) {
            let s = self.dx * scale[i];
            *c = 0.5 * 3f64.sqrt() * s * s;
        }
        cell
    }
}

/// Whether a triangle is kept: its centroid lies `KEEP_DEPTH` × the spacing deeper than the
/// offset surface, both at the finest spacing among its vertices (`dx` × `scale`).
fn keep_test(dx: f64, scale: &[f64]) -> impl Fn(&Shape, Point, [u32; 3]) -> bool + Sync + '_ {
    move |shape, c, t| {
        let s = dx
            * t.map(|v| scale[v as usize])
                .into_iter()
                .fold(f64::INFINITY, f64::min);
        shape.distance(c) < offset(s) - KEEP_DEPTH * s
    }
}
