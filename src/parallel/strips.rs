//! Domain decomposition into strips along x with balanced cost (particle updates).

use super::Comm;

#[derive(Clone, Debug, PartialEq)]
pub struct Strips {
    /// `size + 1` edges; rank r owns x in [edges[r], edges[r+1]). The outer edges are ±∞.
    pub edges: Vec<f64>,
}

impl Strips {
    pub fn single() -> Strips {
        Strips {
            edges: vec![f64::NEG_INFINITY, f64::INFINITY],
        }
    }

    pub fn size(&self) -> usize {
        self.edges.len() - 1
    }

    /// Owner rank of a point at `x`.
    pub fn owner(&self, x: f64) -> usize {
        // first interior edge greater than x
        self.edges[1..self.edges.len() - 1].partition_point(|&e| e <= x)
    }

    /// Whether `p` lies in `rank`'s strip of `size` equal strips over the domain [lo, hi] in x
    /// (the first and last strip reaching out to ±∞): how ranks share a file's particles
    /// before the solver balances the strips.
    pub fn in_uniform_strip(
        p: [f64; 2],
        (lo, hi): ([f64; 2], [f64; 2]),
        rank: usize,
        size: usize,
    ) -> bool {
        let width = (hi[0] - lo[0]) / size as f64;
        let k = ((p[0] - lo[0]) / width).floor();
        (k.max(0.0) as usize).min(size - 1) == rank
    }

    /// Cuts between quantiles of the (global, sorted) x coordinates, moved to the nearest gap
    /// between distinct values so that columns of a lattice are not split.
    pub fn balanced(sorted_x: &[f64], size: usize) -> Strips {
        let n = sorted_x.len();
        let mut edges = vec![f64::NEG_INFINITY];
        for k in 1..size {
            let mut i = (k * n / size).clamp(1, n.max(1));
            if n < 2 {
                edges.push(f64::INFINITY);
                continue;
            }
            while i < n && sorted_x[i] == sorted_x[i - 1] {
                i += 1;
            }
            let cut = if i >= n {
                f64::INFINITY
            } else {
                0.5 * (sorted_x[i - 1] + sorted_x[i])
            };
            let prev = *edges.last().unwrap();
            edges.push(cut.max(prev));
        }
        edges.push(f64::INFINITY);
        Strips { edges }
    }

    /// Balanced cuts from the particles each rank holds, each weighing its `cost` (updates per
    /// coarse step; all 1 balances counts), via a global histogram (exact integer sums, so
    /// every rank gets the same edges).
    pub fn rebalance(comm: &dyn Comm, local_x: &[f64], cost: &[u64], lo: f64, hi: f64) -> Strips {
        debug_assert_eq!(local_x.len(), cost.len());
        let size = comm.size();
        if size == 1 {
            return Strips::single();
        }
        let bins = 1024 * size;
        let hist = comm.sum_u64(&histogram(local_x, cost, lo, hi, bins));
        Strips::cuts(&hist, lo, hi, size)
    }

    /// `size` strips over [lo, hi] of equal sums of the histogram `hist` (bins of equal
    /// width), each cut at a bin edge.
    fn cuts(hist: &[u64], lo: f64, hi: f64, size: usize) -> Strips {
        let width = (hi - lo) / hist.len() as f64;
        let total: u64 = hist.iter().sum();
        let mut edges = vec![f64::NEG_INFINITY];
        let mut cum = 0u64;
        let mut k = 1;
        for (b, &c) in hist.iter().enumerate() {
            cum += c;
            while k < size && cum * size as u64 >= k as u64 * total {
                edges.push(lo + (b + 1) as f64 * width);
                k += 1;
            }
        }
        while edges.len() < size {
            edges.push(hi);
        }
        edges.push(f64::INFINITY);
        Strips { edges }
    }

    /// Ranks other than `me` whose strip comes within `w` of `x`.
    pub fn ranks_near(&self, x: f64, w: f64, me: usize) -> impl Iterator<Item = usize> + '_ {
        let first = self.owner(x - w);
        let last = self.owner(x + w);
        (first..=last).filter(move |&r| r != me)
    }

    /// Largest strip cost over the mean, minus one (0 = perfectly balanced).
    pub fn imbalance(comm: &dyn Comm, local: u64) -> f64 {
        // Two reductions (log P rounds), not a gather of every rank's count.
        let max = comm.max_f64(local as f64);
        let mean = comm.sum_u64(&[local])[0] as f64 / comm.size() as f64;
        if mean > 0.0 {
            max / mean - 1.0
        } else {
            0.0
        }
    }
}

/// The sums of `cost` over `bins` bins of equal width over [lo, hi] in x (outliers in the end
/// bins).
fn histogram(x: &[f64], cost: &[u64], lo: f64, hi: f64, bins: usize) -> Vec<u64> {
    let width = (hi - lo) / bins as f64;
    let mut hist = vec![0u64; bins];
    for (&x, &w) in x.iter().zip(cost) {
        let b = (((x - lo) / width).floor().max(0.0) as usize).min(bins - 1);
        hist[b] += w;
    }
    hist
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn owner_and_balance() {
        let xs: Vec<f64> = (0..100).map(|i| (i / 10) as f64).collect();
        let s = Strips::balanced(&xs, 3);
        assert_eq!(s.size(), 3);
        let counts: Vec<usize> = (0..3)
            .map(|r| xs.iter().filter(|&&x| s.owner(x) == r).count())
            .collect();
        assert_eq!(counts.iter().sum::<usize>(), 100);
        assert!(counts.iter().all(|&c| (30..=40).contains(&c)), "{counts:?}");
        // columns are never split
        for c in 0..10 {
            let owners: std::collections::BTreeSet<usize> = xs
                .iter()
                .filter(|&&x| x == c as f64)
                .map(|&x| s.owner(x))
                .collect();
            assert_eq!(owners.len(), 1);
        }
        assert_eq!(Strips::single().owner(1e300), 0);
        let near: Vec<usize> = s.ranks_near(s.edges[1] - 0.1, 0.5, 0).collect();
        assert_eq!(near, vec![1]);
    }

    /// Particles that step 8 times per coarse step weigh 8: two strips split the cost, not
    /// the count. On x = 0.5, 1.5, …, 99.5 with cost 8 below x = 20 (160 of 240) the halves
    /// meet between the particles at 14.5 and 15.5 (the count cuts between 49.5 and 50.5).
    #[test]
    fn strips_balance_the_cost_of_their_particles() {
        let x: Vec<f64> = (0..100).map(|i| i as f64 + 0.5).collect();
        let cost: Vec<u64> = x.iter().map(|&x| if x < 20.0 { 8 } else { 1 }).collect();
        let hist = histogram(&x, &cost, 0.0, 100.0, 2048);
        let by_cost = Strips::cuts(&hist, 0.0, 100.0, 2);
        assert!(
            (14.5..15.5).contains(&by_cost.edges[1]),
            "{:?}",
            by_cost.edges
        );
        let ones = vec![1; x.len()];
        let by_count = Strips::cuts(&histogram(&x, &ones, 0.0, 100.0, 2048), 0.0, 100.0, 2);
        assert!(
            (49.5..50.5).contains(&by_count.edges[1]),
            "{:?}",
            by_count.edges
        );
        let halves: Vec<u64> = (0..2)
            .map(|r| {
                x.iter()
                    .zip(&cost)
                    .filter(|(&x, _)| by_cost.owner(x) == r)
                    .map(|(_, &w)| w)
                    .sum()
            })
            .collect();
        assert_eq!(halves, vec![120, 120]);
    }
}
