//! A uniform cell grid for fixed-radius neighbour queries over owned + halo points.

use crate::geometry::Point;

pub struct Grid {
    lo: Point,
    cell: f64,
    nx: usize,
    ny: usize,
    start: Vec<u32>,
    items: Vec<u32>,
}

impl Grid {
    /// Bins `points` into square cells of side `cell` (the largest query radius).
    pub fn new(points: &[Point], cell: f64) -> Grid {
        let mut lo = [f64::INFINITY; 2];
        let mut hi = [f64::NEG_INFINITY; 2];
        for p in points {
            for k in 0..2 {
                lo[k] = lo[k].min(p[k]);
                hi[k] = hi[k].max(p[k]);
            }
        }
        if points.is_empty() {
            lo = [0.0; 2];
            hi = [0.0; 2];
        }
        let nx = ((hi[0] - lo[0]) / cell) as usize + 1;
        let ny = ((hi[1] - lo[1]) / cell) as usize + 1;
        let mut grid = Grid {
            lo,
            cell,
            nx,
            ny,
            start: vec![0; nx * ny + 1],
            items: vec![0; points.len()],
        };
        let cells: Vec<usize> = points.iter().map(|&p| grid.cell_of(p)).collect();
        for &c in &cells {
            grid.start[c + 1] += 1;
        }
        for c in 0..nx * ny {
            grid.start[c + 1] += grid.start[c];
        }
        let mut fill = grid.start.clone();
        for (i, &c) in cells.iter().enumerate() {
            grid.items[fill[c] as usize] = i as u32;
            fill[c] += 1;
        }
        grid
    }

    fn cell_of(&self, p: Point) -> usize {
        let cx = (((p[0] - self.lo[0]) / self.cell) as usize).min(self.nx - 1);
        let cy = (((p[1] - self.lo[1]) / self.cell) as usize).min(self.ny - 1);
        cy * self.nx + cx
    }

    /// Calls `f(j, distance)` for every point j ≠ `i` within `radius` (≤ cell) of point `i`.
    pub fn for_each_within(
        &self,
        points: &[Point],
        i: usize,
        radius: f64,
        mut f: impl FnMut(usize, f64),
    ) {
        let p = points[i];
        let cx = ((p[0] - self.lo[0]) / self.cell).floor() as i64;
        let cy = ((p[1] - self.lo[1]) / self.cell).floor() as i64;
        for y in (cy - 1).max(0)..=(cy + 1).min(self.ny as i64 - 1) {
            for x in (cx - 1).max(0)..=(cx + 1).min(self.nx as i64 - 1) {
                let c = y as usize * self.nx + x as usize;
                for &j in &self.items[self.start[c] as usize..self.start[c + 1] as usize] {
                    let j = j as usize;
                    if j == i {
                        continue;
                    }
                    let q = points[j];
                    let r = (p[0] - q[0]).hypot(p[1] - q[1]);
                    if r < radius {
                        f(j, r);
                    }
                }
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn finds_the_same_neighbours_as_brute_force() {
        let pts: Vec<Point> = (0..400)
            .map(|k| {
                let t = k as f64;
                [(t * 0.618).fract(), (t * 0.377).fract() * 0.5]
            })
            .collect();
        let grid = Grid::new(&pts, 0.1);
        for i in (0..400).step_by(37) {
            let mut found = Vec::new();
            grid.for_each_within(&pts, i, 0.1, |j, _| found.push(j));
            found.sort();
            let brute: Vec<usize> = (0..400)
                .filter(|&j| j != i && (pts[i][0] - pts[j][0]).hypot(pts[i][1] - pts[j][1]) < 0.1)
                .collect();
            assert_eq!(found, brute);
        }
    }
}
