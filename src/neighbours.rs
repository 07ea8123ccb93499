//! Neighbour lists from a cell grid over owned + halo particles.
//!
//! Each owned particle gets the particles within `radius`, sorted by global id: every sum over
//! neighbours then runs in an order that depends on the particles alone, not on how they are
//! split between ranks or threads.

use crate::geometry::Point;
use rayon::prelude::*;

/// Compressed neighbour lists of the owned particles: the neighbours of `i` are
/// `list[offsets[i]..offsets[i + 1]]` (local indices into owned + halo, self excluded).
///
/// Beside them the half lists, which name every pair once so that a pair loop can evaluate
/// it for both particles: the pairs of `i` are its neighbours of higher local index (every
/// halo particle among them), `half[half_offsets[i]..half_offsets[i + 1]]` in list order, and
/// a pair's index is its position in `half`. `code[e]` of list entry `e` is
/// 2 · pair + side, side 0 when the entry's particle is the pair's first (lower index), 1
/// when it is the second: a per-particle sum in list order reads each pair's record for its
/// own side.
#[derive(Clone, Debug, Default)]
pub struct NeighbourList {
    pub offsets: Vec<usize>,
    pub list: Vec<u32>,
    pub half_offsets: Vec<usize>,
    pub half: Vec<u32>,
    pub code: Vec<u32>,
    /// Lowest and highest owned local index among each owned particle and its neighbours:
    /// how far back and ahead a pair loop over index order reaches.
    pub low: Vec<u32>,
    pub reach: Vec<u32>,
}

/// Owned particles per task when building lists.
const CHUNK: usize = 512;

impl NeighbourList {
    pub fn of(&self, i: usize) -> &[u32] {
        &self.list[self.offsets[i]..self.offsets[i + 1]]
    }

    /// Pair codes of the entries of `i` (see [`NeighbourList`]).
    pub fn codes_of(&self, i: usize) -> &[u32] {
        &self.code[self.offsets[i]..self.offsets[i + 1]]
    }

    /// Partners of the pairs of `i` (its neighbours of higher local index).
    pub fn half_of(&self, i: usize) -> &[u32] {
        &self.half[self.half_offsets[i]..self.half_offsets[i + 1]]
    }

    /// Number of pairs.
    pub fn pairs(&self) -> usize {
        self.half.len()
    }

    pub fn owned(&self) -> usize {
        self.offsets.len().saturating_sub(1)
    }

    /// Build the lists of the first `owned` particles among all of `x`.
    pub fn build(x: &[Point], id: &[u64], owned: usize, radius: f64) -> NeighbourList {
        if owned == 0 {
            return NeighbourList::from_lists(vec![0], Vec::new(), id);
        }
        let grid = CellGrid::new(x, radius);
        let r2 = radius * radius;
        // Chunks keep the allocation count low; each chunk's lists are contiguous.
        let parts: Vec<(Vec<usize>, Vec<u32>)> = (0..owned)
            .into_par_iter()
            .step_by(CHUNK)
            .map(|start| {
                let end = (start + CHUNK).min(owned);
                let mut counts = Vec::with_capacity(end - start);
                let mut list = Vec::new();
                let mut mine: Vec<(u64, u32)> = Vec::new();
                for i in start..end {
                    mine.clear();
                    grid.visit_near(x[i], |j| {
                        let d0 = x[i][0] - x[j][0];
                        let d1 = x[i][1] - x[j][1];
                        if j != i && d0 * d0 + d1 * d1 < r2 {
                            mine.push((id[j], j as u32));
                        }
                    });
                    mine.sort_unstable();
                    counts.push(mine.len());
                    list.extend(mine.iter().map(|&(_, j)| j));
                }
                (counts, list)
            })
            .collect();
        let mut offsets = Vec::with_capacity(owned + 1);
        offsets.push(0);
        let mut list = Vec::with_capacity(parts.iter().map(|p| p.1.len()).sum());
        for (counts, l) in parts {
            for c in counts {
                offsets.push(offsets.last().unwrap() + c);
            }
            list.extend(l);
        }
        NeighbourList::from_lists(offsets, list, id)
    }

    /// The full lists with their half lists and pair codes.
    fn from_lists(offsets: Vec<usize>, list: Vec<u32>, id: &[u64]) -> NeighbourList {
        let owned = offsets.len() - 1;
        let mut nl = NeighbourList {
            offsets,
            list,
            ..Default::default()
        };
        let halves: Vec<(Vec<usize>, Vec<u32>)> = (0..owned)
            .into_par_iter()
            .step_by(CHUNK)
            .map(|start| {
                let end = (start + CHUNK).min(owned);
                let mut counts = Vec::with_capacity(end - start);
                let mut half = Vec::new();
                for i in start..end {
                    let before = half.len();
                    half.extend(nl.of(i).iter().filter(|&&j| j as usize > i));
                    counts.push(half.len() - before);
                }
                (counts, half)
            })
            .collect();
        nl.half_offsets = Vec::with_capacity(owned + 1);
        nl.half_offsets.push(0);
        for (counts, h) in halves {
            for c in counts {
                nl.half_offsets.push(nl.half_offsets.last().unwrap() + c);
            }
            nl.half.extend(h);
        }
        let codes: Vec<Vec<u32>> = (0..owned)
            .into_par_iter()
            .step_by(CHUNK)
            .map(|start| {
                let end = (start + CHUNK).min(owned);
                let mut code = Vec::with_capacity(nl.offsets[end] - nl.offsets[start]);
                for i in start..end {
                    let mut next_pair = nl.half_offsets[i];
                    for &j in nl.of(i) {
                        let j = j as usize;
                        if j > i {
                            code.push(2 * next_pair as u32);
                            next_pair += 1;
                        } else {
                            // i is among the pairs of j, whose half list is in list order
                            // ((id, index) ascending) like every list.
                            let key = (id[i], i as u32);
                            let pos = nl
                                .half_of(j)
                                .binary_search_by_key(&key, |&k| (id[k as usize], k))
                                .expect("neighbour lists are symmetric between owned particles");
                            code.push(2 * (nl.half_offsets[j] + pos) as u32 + 1);
                        }
                    }
                }
                code
            })
            .collect();
        nl.code = codes.concat();
        (nl.low, nl.reach) = (0..owned)
            .into_par_iter()
            .map(|i| {
                let owned_neighbours = nl.of(i).iter().map(|&j| j as usize).filter(|&j| j < owned);
                let (lo, hi) = owned_neighbours.fold((i, i), |(lo, hi), j| (lo.min(j), hi.max(j)));
                (lo as u32, hi as u32)
            })
            .unzip();
        nl
    }

    /// The same lists by testing every pair (for tests; O(N²)).
    pub fn brute_force(x: &[Point], id: &[u64], owned: usize, radius: f64) -> NeighbourList {
        let mut offsets = vec![0];
        let mut list = Vec::new();
        for i in 0..owned {
            let mut mine: Vec<(u64, u32)> = (0..x.len())
                .filter(|&j| {
                    let d0 = x[i][0] - x[j][0];
                    let d1 = x[i][1] - x[j][1];
                    j != i && d0 * d0 + d1 * d1 < radius * radius
                })
                .map(|j| (id[j], j as u32))
                .collect();
            mine.sort_unstable();
            list.extend(mine.iter().map(|&(_, j)| j));
            offsets.push(list.len());
        }
        NeighbourList::from_lists(offsets, list, id)
    }

    /// Largest list length (for statistics).
    pub fn max_len(&self) -> usize {
        self.offsets
            .windows(2)
            .map(|w| w[1] - w[0])
            .max()
            .unwrap_or(0)
    }
}

/// Particles binned into square cells of side ≥ half the search radius (counting sort): the
/// 5 × 5 cells around a particle cover 6.25 r² against 9 r² for cells of side r, so fewer
/// candidates are tested.
struct CellGrid {
    lo: Point,
    cell: f64,
    nx: usize,
    ny: usize,
    start: Vec<u32>,
    members: Vec<u32>,
}

impl CellGrid {
    fn new(x: &[Point], radius: f64) -> CellGrid {
        let mut lo = [f64::INFINITY; 2];
        let mut hi = [f64::NEG_INFINITY; 2];
        for p in x {
            for k in 0..2 {
                lo[k] = lo[k].min(p[k]);
                hi[k] = hi[k].max(p[k]);
            }
        }
        let cell = (0.5 * radius).max(f64::MIN_POSITIVE);
        let nx = (((hi[0] - lo[0]) / cell).floor() as usize + 1).max(1);
        let ny = (((hi[1] - lo[1]) / cell).floor() as usize + 1).max(1);
        let mut grid = CellGrid {
            lo,
            cell,
            nx,
            ny,
            start: vec![0; nx * ny + 1],
            members: vec![0; x.len()],
        };
        let cells: Vec<usize> = x.iter().map(|&p| grid.cell_of(p)).collect();
        for &c in &cells {
            grid.start[c + 1] += 1;
        }
        for c in 0..nx * ny {
            grid.start[c + 1] += grid.start[c];
        }
        let mut fill = grid.start.clone();
        for (j, &c) in cells.iter().enumerate() {
            grid.members[fill[c] as usize] = j as u32;
            fill[c] += 1;
        }
        grid
    }

    fn cell_xy(&self, p: Point) -> (usize, usize) {
        let cx = (((p[0] - self.lo[0]) / self.cell) as usize).min(self.nx - 1);
        let cy = (((p[1] - self.lo[1]) / self.cell) as usize).min(self.ny - 1);
        (cx, cy)
    }

    fn cell_of(&self, p: Point) -> usize {
        let (cx, cy) = self.cell_xy(p);
        cy * self.nx + cx
    }

    /// Call `f` for every particle in the 5 × 5 cells around `p` (all within the radius).
    fn visit_near(&self, p: Point, mut f: impl FnMut(usize)) {
        let (cx, cy) = self.cell_xy(p);
        for y in cy.saturating_sub(2)..=(cy + 2).min(self.ny - 1) {
            let row = y * self.nx;
            let a = self.start[row + cx.saturating_sub(2)] as usize;
            let b = self.start[row + (cx + 2).min(self.nx - 1) + 1] as usize;
            for &j in &self.members[a..b] {
                f(j as usize);
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn cell_lists_equal_all_pairs() {
        // A jittered lattice with an owned part and a halo part, ids not in index order.
        let n = 900;
        let x: Vec<Point> = (0..n)
            .map(|k| {
                let (i, j) = ((k % 30) as f64, (k / 30) as f64);
                let jit = ((k * 7919) % 101) as f64 / 101.0 - 0.5;
                [i * 1e-3 + 3e-4 * jit, j * 1e-3 - 2e-4 * jit]
            })
            .collect();
        let id: Vec<u64> = (0..n as u64).map(|k| (k * 337) % 1009).collect();
        let owned = 700;
        let r = 2.4e-3;
        let fast = NeighbourList::build(&x, &id, owned, r);
        let slow = NeighbourList::brute_force(&x, &id, owned, r);
        assert_eq!(fast.offsets, slow.offsets);
        assert_eq!(fast.list, slow.list);
        assert!(
            fast.max_len() >= 16,
            "lists too short to test: {}",
            fast.max_len()
        );
    }

    #[test]
    fn pair_codes_name_each_pair_once_per_owned_side() {
        let n = 400;
        let x: Vec<Point> = (0..n)
            .map(|k| [(k % 20) as f64 * 1e-3, (k / 20) as f64 * 1e-3])
            .collect();
        let id: Vec<u64> = (0..n as u64).map(|k| (k * 211) % 401).collect();
        let owned = 300;
        let nl = NeighbourList::build(&x, &id, owned, 2.5e-3);
        let first: Vec<usize> = (0..owned)
            .flat_map(|i| std::iter::repeat_n(i, nl.half_of(i).len()))
            .collect();
        let mut uses = vec![0u8; 2 * nl.pairs()];
        for i in 0..owned {
            for (&j, &c) in nl.of(i).iter().zip(nl.codes_of(i)) {
                let (pair, side) = (c as usize / 2, c % 2);
                let (a, b) = (first[pair], nl.half[pair] as usize);
                assert_eq!(if side == 0 { (a, b) } else { (b, a) }, (i, j as usize));
                uses[c as usize] += 1;
            }
        }
        // Side 1 of a pair with a halo particle is nobody's; every other record has one user.
        for (pair, &b) in nl.half.iter().enumerate() {
            let halo = b as usize >= owned;
            assert_eq!((uses[2 * pair], uses[2 * pair + 1]), (1, u8::from(!halo)));
        }
        assert!(nl.half.iter().any(|&b| b as usize >= owned));
    }
}
