//! Neighbour lists from a cell grid over owned + halo particles.
//!
//! Each owned particle gets the particles within `radius`, sorted by global id: every sum over
//! neighbours then runs in an order that depends on the particles alone, not on how they are
//! split between ranks or threads.

mod cell_grid;
mod h_levels;
#[cfg(test)]
mod tests;

pub(crate) use cell_grid::CellGrid;
use h_levels::HLevels;

use crate::geometry::Point;
use crate::isa::Isa;
use rayon::prelude::*;

/// Compressed neighbour lists of the owned particles: the neighbours of `i` are
/// `list[offsets[i]..offsets[i + 1]]` (local indices into owned + halo, self excluded).
///
/// Beside them every pair with an owned particle once, for pair loops that evaluate a pair
/// for both of its particles, on positions: `sequence[pos]` is the local index at each
/// position. The first `ordered` positions hold the owned particles and the halo particles
/// that come first in such a pair, sorted by (global id, index); the other local entries
/// follow. The partners of position p that follow it in that order are the positions
/// `upper[upper_offsets[p]..upper_offsets[p + 1]]` (in id order). A loop over the order that
/// adds each pair's terms to both particles as it goes gives each particle its terms in the
/// id order of its partners: the partners before it arrive at their turns, those after it
/// at its own.
#[derive(Clone, Debug, Default)]
pub struct NeighbourList {
    pub offsets: Vec<usize>,
    pub list: Vec<u32>,
    pub sequence: Vec<u32>,
    pub ordered: usize,
    pub upper_offsets: Vec<usize>,
    pub upper: Vec<u32>,
    /// Position of each local entry (inverse of `sequence`).
    pub position: Vec<u32>,
}

/// Owned particles per task when building lists.
const CHUNK: usize = 512;

impl NeighbourList {
    pub fn of(&self, i: usize) -> &[u32] {
        &self.list[self.offsets[i]..self.offsets[i + 1]]
    }

    /// Positions of the partners of position `p` later in the order (see [`NeighbourList`]).
    pub fn upper_of(&self, p: usize) -> &[u32] {
        &self.upper[self.upper_offsets[p]..self.upper_offsets[p + 1]]
    }

    pub fn owned(&self) -> usize {
        self.offsets.len().saturating_sub(1)
    }

    /// Build the lists of the first `owned` particles among all of `x`.
    pub fn build(x: &[Point], id: &[u64], owned: usize, radius: f64) -> NeighbourList {
        let rank = IdRank::new(id);
        if owned == 0 {
            return NeighbourList::from_lists(vec![0], Vec::new(), &rank);
        }
        let grid = CellGrid::new(x, radius);
        let r2 = radius * radius;
        // Chunks keep the allocation count low; each chunk's lists are contiguous. A list is
        // sorted as ranks (one u32 each) and mapped back to indices.
        let parts: Vec<(Vec<usize>, Vec<u32>)> = (0..owned)
            .into_par_iter()
            .step_by(CHUNK)
            .map(|start| {
                let range = start..(start + CHUNK).min(owned);
                // The candidate loop compiled for the CPU's instruction set (see `isa`).
                Isa::best().run(
                    #[inline(always)]
                    || chunk_lists(&grid, x, &rank, range, r2),
                )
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
        NeighbourList::from_lists(offsets, list, &rank)
    }

    /// Lists for particles of different smoothing lengths `h`: `j` is a neighbour of `i` when
    /// |x_i − x_j| < h_i + h_j + `skin` (twice the mean smoothing length, the support of the
    /// pair kernel, plus the skin). With one h this is [`NeighbourList::build`] with radius
    /// 2h + skin.
    pub fn build_variable(
        x: &[Point],
        id: &[u64],
        h: &[f64],
        owned: usize,
        skin: f64,
    ) -> NeighbourList {
        let (h_min, h_max) = h
            .iter()
            .fold((f64::INFINITY, 0.0f64), |(a, b), &v| (a.min(v), b.max(v)));
        if owned == 0 || h_min == h_max {
            let radius = if owned == 0 { 0.0 } else { 2.0 * h_max + skin };
            return NeighbourList::build(x, id, owned, radius);
        }
        let rank = IdRank::new(id);
        let levels = HLevels::new(x, h, h_min, skin);
        let parts: Vec<(Vec<usize>, Vec<u32>)> = (0..owned)
            .into_par_iter()
            .step_by(CHUNK)
            .map(|start| {
                let mut counts = Vec::new();
                let mut list = Vec::new();
                let mut mine: Vec<u32> = Vec::new();
                for i in start..(start + CHUNK).min(owned) {
                    mine.clear();
                    let (p, hi) = (x[i], h[i]);
                    levels.visit(p, hi, skin, |j| {
                        let d0 = p[0] - x[j][0];
                        let d1 = p[1] - x[j][1];
                        let r = hi + h[j] + skin;
                        if j != i && d0 * d0 + d1 * d1 < r * r {
                            mine.push(rank.of[j]);
                        }
                    });
                    mine.sort_unstable();
                    counts.push(mine.len());
                    list.extend(mine.iter().map(|&k| rank.order[k as usize]));
                }
                (counts, list)
            })
            .collect();
        let mut offsets = Vec::with_capacity(owned + 1);
        offsets.push(0);
        let mut list = Vec::new();
        for (counts, l) in parts {
            for c in counts {
                offsets.push(offsets.last().unwrap() + c);
            }
            list.extend(l);
        }
        NeighbourList::from_lists(offsets, list, &rank)
    }

    /// The full lists with the pair order.
    fn from_lists(offsets: Vec<usize>, list: Vec<u32>, rank: &IdRank) -> NeighbourList {
        let owned = offsets.len() - 1;
        let entries = rank.of.len();
        let mut nl = NeighbourList {
            offsets,
            list,
            ..Default::default()
        };
        let key = |j: usize| rank.of[j];
        // Lists are sorted by rank: the partners before a particle are a prefix.
        let split: Vec<usize> = (0..owned)
            .into_par_iter()
            .map(|i| nl.of(i).partition_point(|&j| key(j as usize) < key(i)))
            .collect();
        // Halo particles before an owned partner: (halo rank, owned rank).
        let mut halo_first: Vec<(u32, u32)> = (0..owned)
            .flat_map(|i| {
                nl.of(i)[..split[i]]
                    .iter()
                    .filter(|&&h| h as usize >= owned)
                    .map(move |&h| (key(h as usize), key(i)))
            })
            .collect();
        halo_first.sort_unstable();
        let mut keys: Vec<u32> = (0..owned).map(key).collect();
        keys.extend(halo_first.iter().map(|&(h, _)| h));
        keys.sort_unstable();
        keys.dedup();
        nl.ordered = keys.len();
        nl.sequence = keys.iter().map(|&k| rank.order[k as usize]).collect();
        let mut in_order = vec![false; entries];
        for &a in &nl.sequence {
            in_order[a as usize] = true;
        }
        nl.sequence
            .extend((0..entries as u32).filter(|&j| !in_order[j as usize]));
        nl.position = vec![0; entries];
        for (p, &a) in nl.sequence.iter().enumerate() {
            nl.position[a as usize] = p as u32;
        }
        let parts: Vec<(Vec<usize>, Vec<u32>)> = (0..nl.ordered)
            .into_par_iter()
            .step_by(CHUNK)
            .map(|start| {
                let end = (start + CHUNK).min(nl.ordered);
                let mut counts = Vec::with_capacity(end - start);
                let mut upper = Vec::new();
                for (&a, &k) in nl.sequence[start..end].iter().zip(&keys[start..end]) {
                    let a = a as usize;
                    let before = upper.len();
                    if a < owned {
                        let later = &nl.list[nl.offsets[a] + split[a]..nl.offsets[a + 1]];
                        upper.extend(later.iter().map(|&j| nl.position[j as usize]));
                    } else {
                        let lo = halo_first.partition_point(|e| e.0 < k);
                        let hi = halo_first.partition_point(|e| e.0 <= k);
                        upper.extend(
                            halo_first[lo..hi]
                                .iter()
                                .map(|e| nl.position[rank.order[e.1 as usize] as usize]),
                        );
                    }
                    counts.push(upper.len() - before);
                }
                (counts, upper)
            })
            .collect();
        nl.upper_offsets = Vec::with_capacity(nl.ordered + 1);
        nl.upper_offsets.push(0);
        nl.upper = Vec::with_capacity(parts.iter().map(|p| p.1.len()).sum());
        for (counts, upper) in parts {
            for c in counts {
                nl.upper_offsets.push(nl.upper_offsets.last().unwrap() + c);
            }
            nl.upper.extend(upper);
        }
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
        NeighbourList::from_lists(offsets, list, &IdRank::new(id))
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

/// The lists of the owned particles `range` as (list lengths, concatenated lists).
#[inline(always)]
fn chunk_lists(
    grid: &CellGrid,
    x: &[Point],
    rank: &IdRank,
    range: std::ops::Range<usize>,
    r2: f64,
) -> (Vec<usize>, Vec<u32>) {
    let mut counts = Vec::with_capacity(range.len());
    let mut list = Vec::new();
    let mut mine: Vec<u32> = Vec::new();
    for i in range {
        mine.clear();
        grid.visit_near(x[i], |j| {
            let d0 = x[i][0] - x[j][0];
            let d1 = x[i][1] - x[j][1];
            if j != i && d0 * d0 + d1 * d1 < r2 {
                mine.push(rank.of[j]);
            }
        });
        mine.sort_unstable();
        counts.push(mine.len());
        list.extend(mine.iter().map(|&k| rank.order[k as usize]));
    }
    (counts, list)
}

/// The local entries in (global id, index) order: `order[k]` is the entry of rank k and
/// `of[j]` the rank of entry j. Lists sort as ranks, one u32 each, instead of (id, index).
struct IdRank {
    order: Vec<u32>,
    of: Vec<u32>,
}

impl IdRank {
    fn new(id: &[u64]) -> IdRank {
        let mut order: Vec<u32> = (0..id.len() as u32).collect();
        // Stored entries are mostly in id order already (the sort then checks one run).
        order.sort_unstable_by_key(|&j| (id[j as usize], j));
        let mut of = vec![0; id.len()];
        for (k, &j) in order.iter().enumerate() {
            of[j as usize] = k as u32;
        }
        IdRank { order, of }
    }
}
