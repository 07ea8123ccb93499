//! Neighbour lists against all pairs, and the pair order.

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

/// The lists of the first `owned` particles by testing every pair: j is a neighbour of i
/// when |x_i − x_j| < h_i + h_j + skin; each list in (id, index) order.
fn all_pairs_variable(
    x: &[Point],
    id: &[u64],
    h: &[f64],
    owned: usize,
    skin: f64,
) -> (Vec<usize>, Vec<u32>) {
    let mut offsets = vec![0];
    let mut list = Vec::new();
    for i in 0..owned {
        let mut mine: Vec<(u64, u32)> = (0..x.len())
            .filter(|&j| {
                let d = (x[i][0] - x[j][0]).hypot(x[i][1] - x[j][1]);
                j != i && d < h[i] + h[j] + skin
            })
            .map(|j| (id[j], j as u32))
            .collect();
        mine.sort_unstable();
        list.extend(mine.iter().map(|&(_, j)| j));
        offsets.push(list.len());
    }
    (offsets, list)
}

/// Variable-h lists hold exactly the pairs within h_i + h_j + skin, on a layout whose
/// spacing jumps 4:1 across x = 0 (brute force as the reference).
#[test]
fn variable_h_lists_equal_all_pairs_within_the_pair_support() {
    let mut x = Vec::new();
    let mut h = Vec::new();
    for k in 0..1600 {
        let (i, j) = ((k % 40) as f64, (k / 40) as f64);
        x.push([-i * 0.25e-3 - 0.1e-3, j * 0.25e-3]);
        h.push(0.3e-3);
    }
    for k in 0..100 {
        let (i, j) = ((k % 10) as f64, (k / 10) as f64);
        x.push([i * 1e-3 + 0.4e-3, j * 1e-3]);
        h.push(1.2e-3);
    }
    let n = x.len();
    let id: Vec<u64> = (0..n as u64).map(|k| (k * 337) % 1709).collect();
    let owned = 1500;
    let skin = 0.06e-3;
    let fast = NeighbourList::build_variable(&x, &id, &h, owned, skin);
    let (offsets, list) = all_pairs_variable(&x, &id, &h, owned, skin);
    assert_eq!(fast.offsets, offsets);
    assert_eq!(fast.list, list);
    // Some fine particles reach coarse ones beyond their own 2 h + skin.
    let reach_far = (0..owned).any(|i| {
        fast.of(i).iter().any(|&j| {
            let d = (x[i][0] - x[j as usize][0]).hypot(x[i][1] - x[j as usize][1]);
            d > 2.0 * h[i] + skin
        })
    });
    assert!(reach_far);
}

/// A 30:1 range of h in one cloud (fine rock, a few coarse products inside it, a level of
/// every factor of two between, h jittered within each): the lists still hold exactly the
/// pairs within the pair support.
#[test]
fn variable_h_lists_over_many_levels_equal_all_pairs() {
    let mut x = Vec::new();
    let mut h = Vec::new();
    for k in 0..2500_usize {
        let (i, j) = ((k % 50) as f64, (k / 50) as f64);
        x.push([i * 0.3e-3, j * 0.3e-3]);
        // Five levels across the cloud, each h jittered by a fixed pattern.
        let level = ((k % 50) / 10) as i32;
        h.push(0.35e-3 * f64::powi(2.0, level) * (1.0 + 0.1 * ((k * 7919) % 13) as f64 / 13.0));
    }
    for k in 0..9 {
        x.push([3e-3 + 4e-3 * (k % 3) as f64, 3e-3 + 4e-3 * (k / 3) as f64]);
        h.push(10e-3);
    }
    let n = x.len();
    let id: Vec<u64> = (0..n as u64).map(|k| (k * 7877) % 2521).collect();
    let owned = 2000;
    let skin = 0.05e-3;
    let fast = NeighbourList::build_variable(&x, &id, &h, owned, skin);
    let (offsets, list) = all_pairs_variable(&x, &id, &h, owned, skin);
    assert_eq!(fast.offsets, offsets);
    assert_eq!(fast.list, list);
}

#[test]
fn the_pair_order_names_each_pair_with_an_owned_particle_once() {
    let n = 400;
    let x: Vec<Point> = (0..n)
        .map(|k| [(k % 20) as f64 * 1e-3, (k / 20) as f64 * 1e-3])
        .collect();
    let id: Vec<u64> = (0..n as u64).map(|k| (k * 211) % 401).collect();
    let owned = 300;
    let nl = NeighbourList::build(&x, &id, owned, 2.5e-3);
    let mut seen = std::collections::BTreeSet::new();
    let local = |p: u32| nl.sequence[p as usize];
    for p in 0..nl.ordered {
        let (a, partners) = (local(p as u32), nl.upper_of(p));
        assert_eq!(nl.position[a as usize] as usize, p);
        assert!(partners
            .windows(2)
            .all(|w| id[local(w[0]) as usize] < id[local(w[1]) as usize]));
        for &pb in partners {
            let b = local(pb);
            assert!(id[b as usize] > id[a as usize] && pb as usize > p);
            assert!(seen.insert((a.min(b), a.max(b))), "pair ({a}, {b}) twice");
        }
    }
    let mut want = std::collections::BTreeSet::new();
    for i in 0..owned {
        for &j in nl.of(i) {
            want.insert((i.min(j as usize) as u32, i.max(j as usize) as u32));
            // Earlier partners have earlier positions.
            let (pi, pj) = (nl.position[i], nl.position[j as usize]);
            assert_eq!(id[j as usize] < id[i], pj < pi);
        }
    }
    assert_eq!(seen, want);
    assert!(nl.sequence[..nl.ordered]
        .iter()
        .any(|&a| a as usize >= owned));
}
