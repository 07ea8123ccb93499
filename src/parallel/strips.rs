//! Domain decomposition into strips along x with balanced particle counts.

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

    /// Balanced cuts from the particles each rank holds, via a global histogram (exact integer
    /// counts, so every rank gets the same edges).
    pub fn rebalance(comm: &dyn Comm, local_x: &[f64], lo: f64, hi: f64) -> Strips {
        let size = comm.size();
        if size == 1 {
            return Strips::single();
        }
        let bins = 1024 * size;
        let width = (hi - lo) / bins as f64;
        let mut hist = vec![0u64; bins];
        for &x in local_x {
            let b = (((x - lo) / width).floor().max(0.0) as usize).min(bins - 1);
            hist[b] += 1;
        }
        let hist = comm.sum_u64(&hist);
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

    /// Largest strip population over the mean, minus one (0 = perfectly balanced).
    pub fn imbalance(comm: &dyn Comm, local: usize) -> f64 {
        // Two reductions (log P rounds), not a gather of every rank's count.
        let max = comm.max_f64(local as f64);
        let mean = comm.sum_u64(&[local as u64])[0] as f64 / comm.size() as f64;
        if mean > 0.0 {
            max / mean - 1.0
        } else {
            0.0
        }
    }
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
}
