//! Cell grids per smoothing-length level for the variable-h neighbour search.
//!
//! One grid sized for the finest pairs makes a particle next to a coarse one scan a reach of
//! h_i + h_max cells of the finest size: with products at 9.6 mm beside compressed air at
//! 0.5 mm that is ~1000 cells per particle. Particles are instead binned into levels of h
//! within a factor of two, each level with its own grid of cells sized by that level's
//! largest h. A query visits each level with the reach that level can have: a fine particle
//! sees a few coarse cells, a coarse one the fine cells within its support, which hold its
//! partners. The lists hold the same pairs as a single grid would: only the visits change.

use super::CellGrid;
use crate::geometry::Point;

/// Levels beyond this many factors of two above the finest h share the last level.
const MAX_LEVELS: usize = 24;

struct Level {
    grid: CellGrid,
    /// Local index (into the full arrays) of each member of `grid`.
    index: Vec<u32>,
    /// Largest h of each cell's members.
    cell_h: Vec<f64>,
    h_max: f64,
}

/// The particles binned by h, a grid for each non-empty level.
pub(super) struct HLevels {
    levels: Vec<Level>,
}

impl HLevels {
    pub(super) fn new(x: &[Point], h: &[f64], h_min: f64, skin: f64) -> HLevels {
        let mut members: Vec<Vec<u32>> = vec![Vec::new(); MAX_LEVELS];
        for (j, &hj) in h.iter().enumerate() {
            let k = ((hj / h_min).log2().floor().max(0.0) as usize).min(MAX_LEVELS - 1);
            members[k].push(j as u32);
        }
        let levels = members
            .into_iter()
            .filter(|m| !m.is_empty())
            .map(|index| {
                let h_max = index.iter().map(|&j| h[j as usize]).fold(0.0, f64::max);
                let pts: Vec<Point> = index.iter().map(|&j| x[j as usize]).collect();
                // Cells of half the level's own pair support, as in the uniform search.
                let grid = CellGrid::new(&pts, 2.0 * h_max + skin);
                let mut cell_h = vec![0.0f64; grid.nx * grid.ny];
                for (m, &p) in pts.iter().enumerate() {
                    let c = grid.cell_of(p);
                    cell_h[c] = cell_h[c].max(h[index[m] as usize]);
                }
                Level {
                    grid,
                    index,
                    cell_h,
                    h_max,
                }
            })
            .collect();
        HLevels { levels }
    }

    /// Call `f` with every local index j whose cell could hold a partner of a particle at `p`
    /// with smoothing length `hi` (|p − x_j| < hi + h_j + skin); `f` tests the pair itself.
    #[inline(always)]
    pub(super) fn visit(&self, p: Point, hi: f64, skin: f64, mut f: impl FnMut(usize)) {
        for level in &self.levels {
            let reach = hi + level.h_max + skin;
            level
                .grid
                .visit_reach(p, reach, &level.cell_h, hi + skin, |m| {
                    f(level.index[m] as usize)
                });
        }
    }
}
