//! Particles binned into square cells, and the cell visits of the neighbour search.

use crate::geometry::Point;

/// Particles binned into square cells (counting sort; each cell's members in index order).
/// The neighbour lists use cells of side ≥ half the search radius: the 5 × 5 cells around a
/// particle cover 6.25 r² against 9 r² for cells of side r, so fewer candidates are tested.
/// The generator's queries (generation/neighbours.rs) use cells of side r.
pub(crate) struct CellGrid {
    pub(crate) lo: Point,
    pub(crate) cell: f64,
    pub(crate) nx: usize,
    pub(crate) ny: usize,
    /// Members of cell c: `members[start[c]..start[c + 1]]`.
    pub(crate) start: Vec<u32>,
    pub(crate) members: Vec<u32>,
}

impl CellGrid {
    pub(super) fn new(x: &[Point], radius: f64) -> CellGrid {
        CellGrid::with_cell(x, (0.5 * radius).max(f64::MIN_POSITIVE))
    }

    /// `x` binned into cells of side `cell`, from the lowest coordinates on.
    pub(crate) fn with_cell(x: &[Point], cell: f64) -> CellGrid {
        let mut lo = [f64::INFINITY; 2];
        let mut hi = [f64::NEG_INFINITY; 2];
        for p in x {
            for k in 0..2 {
                lo[k] = lo[k].min(p[k]);
                hi[k] = hi[k].max(p[k]);
            }
        }
        if x.is_empty() {
            (lo, hi) = ([0.0; 2], [0.0; 2]);
        }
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

    pub(super) fn cell_of(&self, p: Point) -> usize {
        let (cx, cy) = self.cell_xy(p);
        cy * self.nx + cx
    }

    /// Call `f` for every particle of the cells within `reach` of `p` whose largest member
    /// h (`cell_h`) plus `extra` reaches `p`.
    #[inline(always)]
    pub(super) fn visit_reach(
        &self,
        p: Point,
        reach: f64,
        cell_h: &[f64],
        extra: f64,
        mut f: impl FnMut(usize),
    ) {
        // Only the cells the square of half-side `reach` around p overlaps: a query far from
        // a level's particles visits none (in a graded layout most particles lie far from
        // the fine levels' grids).
        let span = |k: usize, n: usize| {
            let a = ((p[k] - reach - self.lo[k]) / self.cell).floor();
            let b = ((p[k] + reach - self.lo[k]) / self.cell).floor();
            let a = a.max(0.0) as usize;
            let b = b.min(n as f64 - 1.0);
            (a, if b < 0.0 { None } else { Some(b as usize) })
        };
        let ((x_lo, x_hi), (y_lo, y_hi)) = (span(0, self.nx), span(1, self.ny));
        let (Some(x_hi), Some(y_hi)) = (x_hi, y_hi) else {
            return;
        };
        for y in y_lo..=y_hi {
            let row = y * self.nx;
            let y0 = self.lo[1] + y as f64 * self.cell;
            let dy = (y0 - p[1]).max(p[1] - y0 - self.cell).max(0.0);
            for xc in x_lo..=x_hi {
                let c = row + xc;
                let (a, b) = (self.start[c] as usize, self.start[c + 1] as usize);
                if a == b {
                    continue;
                }
                let x0 = self.lo[0] + xc as f64 * self.cell;
                let dx = (x0 - p[0]).max(p[0] - x0 - self.cell).max(0.0);
                let r = cell_h[c] + extra;
                if dx * dx + dy * dy >= r * r {
                    continue;
                }
                for &j in &self.members[a..b] {
                    f(j as usize);
                }
            }
        }
    }

    /// Call `f` for every particle in the 5 × 5 cells around `p` (all within the radius).
    #[inline(always)]
    pub(super) fn visit_near(&self, p: Point, mut f: impl FnMut(usize)) {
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
