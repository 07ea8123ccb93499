//! The regular lattice every layout starts from: square or hexagonal, spacing dx, anchored on
//! the domain's lower-left corner so that each point's index (and so its global particle id)
//! is fixed by the scene alone, whatever the number of ranks.
//!
//! A layout *realisation* n > 0 (`particles.realisation`) places the lattice with a
//! sub-spacing offset and a rotation drawn from n (splitmix64), for ensembles of layouts that
//! differ only by where the lattice sits: the conventional layout's rows then run at another
//! angle to the charge, and the adaptive relaxation starts from other points.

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
    /// Rotation about a centre for a placed lattice: (centre, cos, sin).
    frame: Option<(Point, f64, f64)>,
}

/// Where a realisation puts the lattice: offset along its own axes (fractions of the spacing
/// and of the row step) and rotation (radians, within the lattice's symmetry angle).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Placement {
    pub offset: [f64; 2],
    pub rotation: f64,
}

/// splitmix64 (Steele, Lea & Flood 2014): the realisation's draws, the same on every rank.
pub(crate) fn mix(mut z: u64) -> u64 {
    z = z.wrapping_add(0x9e37_79b9_7f4a_7c15);
    z = (z ^ (z >> 30)).wrapping_mul(0xbf58_476d_1ce4_e5b9);
    z = (z ^ (z >> 27)).wrapping_mul(0x94d0_49bb_1331_11eb);
    z ^ (z >> 31)
}

impl Placement {
    /// Realisation `n`: none for 0; otherwise offsets uniform in [0, 1) and a rotation uniform
    /// over the lattice's symmetry angle (60° hex, 90° square).
    pub fn realisation(n: u32, kind: LatticeKind) -> Option<Placement> {
        if n == 0 {
            return None;
        }
        let unit = |j: u64| (mix(mix(u64::from(n)) ^ j) >> 11) as f64 / (1u64 << 53) as f64;
        let symmetry = match kind {
            LatticeKind::Square => 0.5 * std::f64::consts::PI,
            LatticeKind::Hex => std::f64::consts::PI / 3.0,
        };
        Some(Placement {
            offset: [unit(1), unit(2)],
            rotation: symmetry * unit(3),
        })
    }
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
            frame: None,
        }
    }

    /// The lattice of realisation `placement` (None: `new`). A placed lattice covers the
    /// box's circumscribed circle in its own rotated frame about the box centre, so every
    /// point of the box is within reach whatever the rotation.
    pub fn placed(
        kind: LatticeKind,
        dx: f64,
        lo: Point,
        hi: Point,
        placement: Option<Placement>,
    ) -> Lattice {
        let Some(pl) = placement else {
            return Lattice::new(kind, dx, lo, hi);
        };
        let centre = [0.5 * (lo[0] + hi[0]), 0.5 * (lo[1] + hi[1])];
        let reach = 0.5 * (hi[0] - lo[0]).hypot(hi[1] - lo[1]) + 2.0 * dx;
        let mut l = Lattice::new(kind, dx, [-reach, -reach], [reach, reach]);
        l.lo = [
            -reach + pl.offset[0] * dx,
            -reach + pl.offset[1] * l.row_step,
        ];
        l.frame = Some((centre, pl.rotation.cos(), pl.rotation.sin()));
        l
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
        let p = [
            self.lo[0] + (column as f64 + 0.5) * self.dx + shift,
            self.lo[1] + 0.5 * self.dx + row as f64 * self.row_step,
        ];
        match self.frame {
            None => p,
            Some((c, cos, sin)) => [
                c[0] + cos * p[0] - sin * p[1],
                c[1] + sin * p[0] + cos * p[1],
            ],
        }
    }

    /// Global id of a lattice point.
    pub fn id(&self, column: usize, row: usize) -> u64 {
        (row * self.columns + column) as u64
    }

    /// The lattice of spacing dx / `factor` (even) that holds every point of this one: the
    /// same frame and first point, `factor` times the rows and columns. Graded layouts nest
    /// such lattices.
    pub fn refined(&self, factor: usize) -> Lattice {
        assert!(
            factor >= 2 && factor.is_multiple_of(2),
            "refinement factor {factor}"
        );
        let dx = self.dx / factor as f64;
        let shift = 0.5 * (self.dx - dx);
        Lattice {
            kind: self.kind,
            dx,
            lo: [self.lo[0] + shift, self.lo[1] + shift],
            row_step: self.row_step / factor as f64,
            columns: self.columns * factor,
            rows: self.rows * factor,
            frame: self.frame,
        }
    }

    /// Column and row ranges whose points can lie in the box `lo..hi`.
    fn index_box(&self, lo: Point, hi: Point) -> (std::ops::Range<usize>, std::ops::Range<usize>) {
        let corners = [lo, [hi[0], lo[1]], [lo[0], hi[1]], hi];
        let mut a = [f64::INFINITY; 2];
        let mut b = [f64::NEG_INFINITY; 2];
        for p in corners {
            // Into the lattice's own frame (the inverse of `point`'s rotation).
            let q = match self.frame {
                None => p,
                Some((c, cos, sin)) => {
                    let d = [p[0] - c[0], p[1] - c[1]];
                    [cos * d[0] + sin * d[1], -sin * d[0] + cos * d[1]]
                }
            };
            for k in 0..2 {
                a[k] = a[k].min(q[k]);
                b[k] = b[k].max(q[k]);
            }
        }
        let span = |from: f64, to: f64, origin: f64, step: f64, n: usize| {
            let first = ((from - origin) / step - 1.0).floor().max(0.0) as usize;
            let last = (((to - origin) / step + 1.0).ceil().max(0.0) as usize).min(n);
            first.min(last)..last
        };
        (
            span(a[0], b[0], self.lo[0], self.dx, self.columns),
            span(a[1], b[1], self.lo[1], self.row_step, self.rows),
        )
    }

    /// As [`Lattice::select`] for the points in the box `lo..hi` only (points outside it are
    /// not offered to `select`).
    pub fn select_in<L: Send>(
        &self,
        lo: Point,
        hi: Point,
        select: impl Fn(Point) -> Option<L> + Sync,
    ) -> Vec<(u64, Point, L)> {
        let (columns, rows) = self.index_box(lo, hi);
        rows.into_par_iter()
            .flat_map_iter(|row| {
                let select = &select;
                columns.clone().filter_map(move |column| {
                    let p = self.point(column, row);
                    let inside = p[0] >= lo[0] && p[0] <= hi[0] && p[1] >= lo[1] && p[1] <= hi[1];
                    inside
                        .then(|| select(p))
                        .flatten()
                        .map(|label| (self.id(column, row), p, label))
                })
            })
            .collect()
    }

    /// Number of ids of this lattice (rows × columns).
    pub fn id_count(&self) -> u64 {
        (self.rows * self.columns) as u64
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

    /// A refined lattice holds every point of the coarse one (with or without placement), and
    /// a box selection is the full selection cut to the box.
    #[test]
    fn refined_lattices_nest_and_box_selection_cuts() {
        for placement in [None, Placement::realisation(3, LatticeKind::Hex)] {
            let coarse = Lattice::placed(LatticeKind::Hex, 0.1, [0.0, 0.0], [1.0, 1.0], placement);
            let fine = coarse.refined(4);
            assert!((fine.dx - 0.025).abs() < 1e-15);
            for (c, r) in [(0, 0), (3, 4), (5, 7)] {
                let p = coarse.point(c, r);
                let shift = if r % 2 == 1 { 2 } else { 0 };
                let q = fine.point(4 * c + shift, 4 * r);
                assert!((p[0] - q[0]).hypot(p[1] - q[1]) < 1e-12, "{p:?} vs {q:?}");
            }
            let (lo, hi) = ([0.3, 0.2], [0.45, 0.5]);
            let inside =
                |p: Point| p[0] >= lo[0] && p[0] <= hi[0] && p[1] >= lo[1] && p[1] <= hi[1];
            let all: Vec<_> = fine
                .select(|p| inside(p).then_some(()))
                .iter()
                .map(|x| x.0)
                .collect();
            let mut cut: Vec<_> = fine
                .select_in(lo, hi, |_| Some(()))
                .iter()
                .map(|x| x.0)
                .collect();
            cut.sort_unstable();
            assert!(all.len() > 50);
            assert_eq!(all, cut);
        }
    }

    /// A placed lattice keeps its spacing, is rotated by the realisation's angle, fills the
    /// box at the lattice's density, and differs from realisation to realisation.
    #[test]
    fn placed_lattices_are_rotated_lattices_that_fill_the_box() {
        assert_eq!(Placement::realisation(0, LatticeKind::Hex), None);
        let (lo, hi, dx) = ([0.0, 0.0], [1.0, 0.5], 0.01);
        let mut angles = Vec::new();
        for n in 1..=4 {
            let pl = Placement::realisation(n, LatticeKind::Hex).unwrap();
            assert!(pl.offset.iter().all(|&u| (0.0..1.0).contains(&u)));
            assert!((0.0..std::f64::consts::PI / 3.0).contains(&pl.rotation));
            angles.push(pl.rotation);
            let l = Lattice::placed(LatticeKind::Hex, dx, lo, hi, Some(pl));
            let (a, b) = (l.point(10, 7), l.point(11, 7));
            let along = (b[1] - a[1]).atan2(b[0] - a[0]);
            assert!((along - pl.rotation).abs() < 1e-12, "row angle {along}");
            assert!(((b[0] - a[0]).hypot(b[1] - a[1]) - dx).abs() < 1e-12);
            let inside = l
                .select(|p| {
                    (p[0] >= lo[0] && p[0] < hi[0] && p[1] >= lo[1] && p[1] < hi[1]).then_some(())
                })
                .len() as f64;
            // Points per area: 1 / cell area; the edge effect is below one row of the box's
            // perimeter (3 m / dx = 300 points of 57,735).
            let expected = 0.5 / l.cell_area();
            assert!((inside - expected).abs() < 300.0, "{inside} vs {expected}");
        }
        angles.dedup();
        assert_eq!(angles.len(), 4);
        // postprocess/fracture_study.py draws the same rotations (its test holds these too).
        let deg = |n| {
            Placement::realisation(n, LatticeKind::Hex)
                .unwrap()
                .rotation
                .to_degrees()
        };
        assert!((deg(1) - 31.603_079_734_309_67).abs() < 1e-9, "{}", deg(1));
        assert!((deg(2) - 42.499_563_702_582_2).abs() < 1e-9, "{}", deg(2));
    }
}
