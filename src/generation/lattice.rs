//! The regular lattice every layout starts from: square or hexagonal, spacing dx, anchored on
//! the domain's lower-left corner so that each point's index (and so its global particle id)
//! is fixed by the scene alone, whatever the number of ranks.

use crate::config::LatticeKind;
use crate::geometry::Point;
use rayon::prelude::*;

#[derive(Clone, Debug)]
pub struct Lattice {
    pub kind: LatticeKind,
    pub dx: f64,
    lo: Point,
    row_step: f64,
    pub columns: usize,
    pub rows: usize,
}

impl Lattice {
    /// Lattice covering the box `lo..hi`; the first row and column sit dx/2 inside `lo`.
    pub fn new(kind: LatticeKind, dx: f64, lo: Point, hi: Point) -> Lattice {
        let row_step = match kind {
            LatticeKind::Square => dx,
            LatticeKind::Hex => 0.5 * 3f64.sqrt() * dx,
        };
        let columns = ((hi[0] - lo[0]) / dx).ceil() as usize + 1;
        let rows = ((hi[1] - lo[1]) / row_step).ceil() as usize + 1;
        Lattice {
            kind,
            dx,
            lo,
            row_step,
            columns,
            rows,
        }
    }

    /// Area each lattice point stands for.
    pub fn cell_area(&self) -> f64 {
        self.dx * self.row_step
    }

    pub fn point(&self, column: usize, row: usize) -> Point {
        let shift = match self.kind {
            LatticeKind::Hex if row % 2 == 1 => 0.5 * self.dx,
            _ => 0.0,
        };
        [
            self.lo[0] + (column as f64 + 0.5) * self.dx + shift,
            self.lo[1] + 0.5 * self.dx + row as f64 * self.row_step,
        ]
    }

    /// Global id of a lattice point.
    pub fn id(&self, column: usize, row: usize) -> u64 {
        (row * self.columns + column) as u64
    }

    /// Every lattice point for which `select` returns a label, as (id, point, label), in id
    /// order. Rows are scanned in parallel.
    pub fn select<L: Send>(
        &self,
        select: impl Fn(Point) -> Option<L> + Sync,
    ) -> Vec<(u64, Point, L)> {
        (0..self.rows)
            .into_par_iter()
            .flat_map_iter(|row| {
                let select = &select;
                (0..self.columns).filter_map(move |column| {
                    let p = self.point(column, row);
                    select(p).map(|label| (self.id(column, row), p, label))
                })
            })
            .collect()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn hex_neighbours_are_dx_apart_and_ids_are_unique() {
        let l = Lattice::new(LatticeKind::Hex, 0.1, [0.0, 0.0], [1.0, 1.0]);
        let a = l.point(3, 4);
        for (c, r) in [(2, 4), (4, 4), (3, 5), (2, 5), (3, 3), (2, 3)] {
            let b = l.point(c, r);
            let d = (a[0] - b[0]).hypot(a[1] - b[1]);
            assert!((d - 0.1).abs() < 1e-12, "({c},{r}): {d}");
        }
        let all = l.select(|_| Some(()));
        assert_eq!(all.len(), l.rows * l.columns);
        assert!(all.windows(2).all(|w| w[0].0 < w[1].0));
        assert!((l.cell_area() - 0.1 * 0.1 * 3f64.sqrt() / 2.0).abs() < 1e-15);
    }
}
