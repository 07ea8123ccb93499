//! The pair pass: every pair with an owned particle evaluated once, for both of its
//! particles, with per-pair hooks (see [`pair_pass`]).

use crate::isa::Isa;
use crate::neighbours::NeighbourList;
use rayon::prelude::*;

/// Evaluate every pair with an owned particle once, for both of its particles, and return
/// each owned particle's sum (indexed by local index). Particles are named by their
/// positions in `nl` (see [`NeighbourList`]); `first(a)` prepares what the pairs of `a`
/// share; `pair(f, a, b, acc_a, acc_b)` adds the pair's terms to the sums it is given (`None`
/// for a particle that is not this task's). Pairs run in the order of the positions, so every
/// particle gets its terms in the id order of its partners, as a loop over its own list
/// would. A side's terms must be computed with exactly the arithmetic the particle's own loop
/// would use (a − b = −(b − a) and (−a)(−b) = ab are exact): then every particle gets the same
/// bits whichever rank evaluates its pairs. Threads take contiguous ranges of positions; a
/// range's particles first take their terms from the pairs with earlier ranges' particles
/// (those pairs are evaluated again there, a thin layer).
pub(super) fn pair_pass<T, C>(
    isa: Isa,
    nl: &NeighbourList,
    owned: usize,
    first: impl Fn(usize) -> C + Sync,
    pair: impl Fn(&C, usize, usize, Option<&mut T>, Option<&mut T>) + Sync,
) -> Vec<T>
where
    T: Copy + Default + Send,
{
    let n = nl.ordered;
    let threads = rayon::current_num_threads();
    let chunk = if threads == 1 {
        n.max(1)
    } else {
        n.div_ceil(8 * threads).max(256)
    };
    let parts: Vec<(usize, Vec<T>)> = (0..n)
        .into_par_iter()
        .step_by(chunk)
        .map(|start| {
            let end = (start + chunk).min(n);
            // The range's loop compiled for the CPU's instruction set (see `isa`).
            let acc = isa.run(
                #[inline(always)]
                || range_sums(nl, owned, start..end, &first, &pair),
            );
            (start, acc)
        })
        .collect();
    let mut out = vec![T::default(); owned];
    for (start, acc) in parts {
        for (k, t) in acc.into_iter().enumerate() {
            let a = nl.sequence[start + k] as usize;
            if a < owned {
                out[a] = t;
            }
        }
    }
    out
}

/// The sums of the positions `range` of [`pair_pass`] (one task's share).
#[inline(always)]
fn range_sums<T, C>(
    nl: &NeighbourList,
    owned: usize,
    range: std::ops::Range<usize>,
    first: &impl Fn(usize) -> C,
    pair: &impl Fn(&C, usize, usize, Option<&mut T>, Option<&mut T>),
) -> Vec<T>
where
    T: Copy + Default,
{
    let (start, end) = (range.start, range.end);
    let n = nl.ordered;
    let mut acc = vec![T::default(); end - start];
    // First the pairs with earlier ranges' particles, for each particle in the
    // order of its partners (ascending positions): they precede its pairs within
    // the range.
    if start > 0 {
        for p in start..end {
            let a = nl.sequence[p] as usize;
            if a >= owned {
                continue;
            }
            for &j in nl.of(a) {
                let q = nl.position[j as usize] as usize;
                if q < start {
                    pair(&first(q), q, p, None, Some(&mut acc[p - start]));
                } else if q < n {
                    // Ordered partners follow in ascending positions: no more.
                    break;
                }
            }
        }
    }
    for p in start..end {
        let f = first(p);
        let (mine, later) = acc[p - start..].split_first_mut().unwrap();
        for &b in nl.upper_of(p) {
            // Partners come later in the order: b > p.
            let other = later.get_mut(b as usize - (p + 1));
            pair(&f, p, b as usize, Some(&mut *mine), other);
        }
    }
    acc
}

/// The sums [`pair_pass`] gives the owned particles `marked` (ascending positions in `nl`),
/// and zero sums to the others, evaluated run by run: each run of consecutive marked
/// positions is a range of the pass of its own (as a thread's range is), so a pair within a
/// run is evaluated once for both particles and a pair leaving it once for each marked
/// particle in it, in the pass's order. The same bits as the pass for the marked particles,
/// at a cost that follows their number: multi-rate stepping calls it for the few particles
/// that step at a base step (in id order the fine region's particles come in runs of tens).
pub(super) fn gather_pass<T, C>(
    isa: Isa,
    nl: &NeighbourList,
    owned: usize,
    marked: &[usize],
    first: impl Fn(usize) -> C + Sync,
    pair: impl Fn(&C, usize, usize, Option<&mut T>, Option<&mut T>) + Sync,
) -> Vec<T>
where
    T: Copy + Default + Send,
{
    let mut runs: Vec<std::ops::Range<usize>> = Vec::new();
    for &p in marked {
        match runs.last_mut() {
            Some(r) if r.end == p => r.end += 1,
            _ => runs.push(p..p + 1),
        }
    }
    let threads = rayon::current_num_threads();
    let chunk = if threads == 1 {
        runs.len().max(1)
    } else {
        runs.len().div_ceil(8 * threads).max(1)
    };
    let sums: Vec<Vec<T>> = runs
        .par_chunks(chunk)
        .map(|rs| {
            isa.run(
                #[inline(always)]
                || {
                    rs.iter()
                        .flat_map(|r| range_sums(nl, owned, r.clone(), &first, &pair))
                        .collect()
                },
            )
        })
        .collect();
    let mut out = vec![T::default(); owned];
    for (&p, t) in marked.iter().zip(sums.into_iter().flatten()) {
        out[nl.sequence[p] as usize] = t;
    }
    out
}

/// [`pair_pass`] for the owned particles `mask` marks (by local index; all with `None`), the
/// others getting zero sums: the same bits for the marked ones either way. Few marked
/// particles are summed one by one ([`gather_pass`]); many by the pass, which skips the pairs
/// of two unmarked particles.
pub(super) fn masked_pass<T, C>(
    isa: Isa,
    nl: &NeighbourList,
    owned: usize,
    mask: Option<&[bool]>,
    first: impl Fn(usize) -> C + Sync,
    pair: impl Fn(&C, usize, usize, Option<&mut T>, Option<&mut T>) + Sync,
) -> Vec<T>
where
    T: Copy + Default + Send,
{
    let Some(mask) = mask else {
        return pair_pass(isa, nl, owned, first, pair);
    };
    let by_position: Vec<bool> = nl
        .sequence
        .iter()
        .map(|&i| (i as usize) < owned && mask[i as usize])
        .collect();
    let marked: Vec<usize> = (0..nl.ordered).filter(|&p| by_position[p]).collect();
    // A pair costs the pass one evaluation for both particles, the gather one per marked
    // particle: the gather wins below half of the particles marked.
    if 2 * marked.len() < owned {
        return gather_pass(isa, nl, owned, &marked, first, pair);
    }
    pair_pass(
        isa,
        nl,
        owned,
        first,
        #[inline(always)]
        |c, a, b, acc_a, acc_b| {
            let acc_a = acc_a.filter(|_| by_position[a]);
            let acc_b = acc_b.filter(|_| by_position[b]);
            if acc_a.is_some() || acc_b.is_some() {
                pair(c, a, b, acc_a, acc_b);
            }
        },
    )
}
