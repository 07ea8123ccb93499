//! Delaunay triangulation (spade, robust predicates) of one region's points, keeping the
//! triangles whose centroid lies inside the region's offset shape: the others span holes or
//! concave stretches of the surface and are not part of the material.

use crate::geometry::Point;
use spade::{DelaunayTriangulation, HasPosition, Point2, Triangulation};

struct Vertex {
    p: Point2<f64>,
    index: u32,
}

impl HasPosition for Vertex {
    type Scalar = f64;
    fn position(&self) -> Point2<f64> {
        self.p
    }
}

/// Triangles (as indices into `points`) of the Delaunay triangulation of `points[members]`
/// whose centroid satisfies `keep`.
pub fn kept_triangles(
    points: &[Point],
    members: &[u32],
    keep: impl Fn(Point) -> bool,
) -> Vec<[u32; 3]> {
    kept_triangles_by(points, members, |c, _| keep(c))
}

/// As [`kept_triangles`], with `keep` given the centroid and the triangle's vertices.
pub fn kept_triangles_by(
    points: &[Point],
    members: &[u32],
    keep: impl Fn(Point, [u32; 3]) -> bool,
) -> Vec<[u32; 3]> {
    if members.len() < 3 {
        return Vec::new();
    }
    let vertices: Vec<Vertex> = members
        .iter()
        .map(|&k| {
            let p = points[k as usize];
            Vertex {
                p: Point2::new(p[0], p[1]),
                index: k,
            }
        })
        .collect();
    // Coincident points are merged by spade; the dropped copy simply gets no triangles.
    let Ok(tri) = DelaunayTriangulation::<Vertex>::bulk_load(vertices) else {
        return Vec::new();
    };
    tri.inner_faces()
        .filter_map(|f| {
            let [a, b, c] = f.vertices().map(|v| v.data().index);
            let (pa, pb, pc) = (points[a as usize], points[b as usize], points[c as usize]);
            let centroid = [(pa[0] + pb[0] + pc[0]) / 3.0, (pa[1] + pb[1] + pc[1]) / 3.0];
            keep(centroid, [a, b, c]).then_some([a, b, c])
        })
        .collect()
}

/// Triangle quality 2 r_in / r_out (1 for equilateral, 0 for degenerate).
pub fn quality(a: Point, b: Point, c: Point) -> f64 {
    let la = (b[0] - c[0]).hypot(b[1] - c[1]);
    let lb = (a[0] - c[0]).hypot(a[1] - c[1]);
    let lc = (a[0] - b[0]).hypot(a[1] - b[1]);
    let denom = la * lb * lc;
    if denom <= 0.0 {
        return 0.0;
    }
    ((lb + lc - la) * (lc + la - lb) * (la + lb - lc) / denom).max(0.0)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn quality_of_known_triangles() {
        let s3 = 3f64.sqrt();
        assert!((quality([0.0, 0.0], [1.0, 0.0], [0.5, 0.5 * s3]) - 1.0).abs() < 1e-12);
        // right isosceles: 2 r_in / r_out = 2 (sqrt 2 - 1)
        let q = quality([0.0, 0.0], [1.0, 0.0], [0.0, 1.0]);
        assert!((q - 2.0 * (2f64.sqrt() - 1.0)).abs() < 1e-12);
        assert_eq!(quality([0.0, 0.0], [1.0, 0.0], [2.0, 0.0]), 0.0);
    }

    #[test]
    fn square_minus_hole_drops_triangles_over_the_hole() {
        let mut pts = Vec::new();
        for i in 0..11 {
            for j in 0..11 {
                let p = [i as f64 * 0.1 + 1e-4 * j as f64, j as f64 * 0.1];
                if (p[0] - 0.5).hypot(p[1] - 0.5) > 0.25 {
                    pts.push(p);
                }
            }
        }
        let members: Vec<u32> = (0..pts.len() as u32).collect();
        let all = kept_triangles(&pts, &members, |_| true);
        let kept = kept_triangles(&pts, &members, |c| (c[0] - 0.5).hypot(c[1] - 0.5) > 0.25);
        assert!(kept.len() < all.len());
        for t in &kept {
            let c = t.iter().fold([0.0, 0.0], |s, &k| {
                [
                    s[0] + pts[k as usize][0] / 3.0,
                    s[1] + pts[k as usize][1] / 3.0,
                ]
            });
            assert!((c[0] - 0.5).hypot(c[1] - 0.5) > 0.25);
        }
    }
}
