//! Signed distance functions (negative inside) built from primitives and set operations.
//!
//! Primitives return exact Euclidean distances. Set operations use min/max, which keeps the
//! zero level set exact and never overestimates the distance (|d| ≤ true distance), so a
//! cell whose centre has |d| larger than its half-diagonal lies wholly on one side: the area
//! quadrature below relies on that.

use serde::{Deserialize, Serialize};

pub type Point = [f64; 2];

#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub enum Shape {
    /// Axis-aligned rectangle.
    Rect {
        lo: Point,
        hi: Point,
    },
    Circle {
        centre: Point,
        radius: f64,
    },
    /// Ring between `inner` and `outer` radius.
    Annulus {
        centre: Point,
        inner: f64,
        outer: f64,
    },
    /// Rectangle of half sizes `half` rotated by `angle` (radians) about `centre`.
    Box {
        centre: Point,
        half: Point,
        angle: f64,
    },
    Union(Vec<Shape>),
    Intersection(Vec<Shape>),
    /// `0` minus `1`.
    Difference(Box<Shape>, Box<Shape>),
}

fn rect_sdf(p: Point, c: Point, half: Point) -> f64 {
    let qx = (p[0] - c[0]).abs() - half[0];
    let qy = (p[1] - c[1]).abs() - half[1];
    let outside = (qx.max(0.0).powi(2) + qy.max(0.0).powi(2)).sqrt();
    outside + qx.max(qy).min(0.0)
}

impl Shape {
    pub fn difference(a: Shape, b: Shape) -> Shape {
        Shape::Difference(Box::new(a), Box::new(b))
    }

    /// Signed distance: negative inside, zero on the surface.
    pub fn distance(&self, p: Point) -> f64 {
        match self {
            Shape::Rect { lo, hi } => {
                let c = [0.5 * (lo[0] + hi[0]), 0.5 * (lo[1] + hi[1])];
                let half = [0.5 * (hi[0] - lo[0]), 0.5 * (hi[1] - lo[1])];
                rect_sdf(p, c, half)
            }
            Shape::Circle { centre, radius } => (p[0] - centre[0]).hypot(p[1] - centre[1]) - radius,
            Shape::Annulus {
                centre,
                inner,
                outer,
            } => {
                let r = (p[0] - centre[0]).hypot(p[1] - centre[1]);
                (r - 0.5 * (inner + outer)).abs() - 0.5 * (outer - inner)
            }
            Shape::Box {
                centre,
                half,
                angle,
            } => {
                let (s, c) = angle.sin_cos();
                let dx = p[0] - centre[0];
                let dy = p[1] - centre[1];
                let local = [c * dx + s * dy, -s * dx + c * dy];
                rect_sdf(local, [0.0, 0.0], *half)
            }
            Shape::Union(parts) => parts
                .iter()
                .map(|s| s.distance(p))
                .fold(f64::INFINITY, f64::min),
            Shape::Intersection(parts) => parts
                .iter()
                .map(|s| s.distance(p))
                .fold(f64::NEG_INFINITY, f64::max),
            Shape::Difference(a, b) => a.distance(p).max(-b.distance(p)),
        }
    }

    pub fn contains(&self, p: Point) -> bool {
        self.distance(p) < 0.0
    }

    /// Unit gradient of the distance by central differences with step `eps`.
    pub fn gradient(&self, p: Point, eps: f64) -> Point {
        let gx = self.distance([p[0] + eps, p[1]]) - self.distance([p[0] - eps, p[1]]);
        let gy = self.distance([p[0], p[1] + eps]) - self.distance([p[0], p[1] - eps]);
        let n = gx.hypot(gy);
        if n > 0.0 {
            [gx / n, gy / n]
        } else {
            [0.0, 0.0]
        }
    }

    /// Move `p` onto the level set `distance = level` along the gradient (a few Newton steps,
    /// since set operations make the distance only piecewise exact).
    pub fn project(&self, p: Point, level: f64, eps: f64) -> Point {
        let mut q = p;
        for _ in 0..4 {
            let d = self.distance(q) - level;
            if d.abs() <= 1e-3 * eps {
                break;
            }
            let g = self.gradient(q, eps);
            q = [q[0] - d * g[0], q[1] - d * g[1]];
        }
        q
    }

    /// Bounding box (lo, hi) that contains the shape.
    pub fn bounds(&self) -> (Point, Point) {
        match self {
            Shape::Rect { lo, hi } => (*lo, *hi),
            Shape::Circle { centre, radius }
            | Shape::Annulus {
                centre,
                outer: radius,
                ..
            } => (
                [centre[0] - radius, centre[1] - radius],
                [centre[0] + radius, centre[1] + radius],
            ),
            Shape::Box {
                centre,
                half,
                angle,
            } => {
                let (s, c) = angle.sin_cos();
                let ex = (c * half[0]).abs() + (s * half[1]).abs();
                let ey = (s * half[0]).abs() + (c * half[1]).abs();
                (
                    [centre[0] - ex, centre[1] - ey],
                    [centre[0] + ex, centre[1] + ey],
                )
            }
            Shape::Union(parts) => combined_bounds(parts, f64::INFINITY, f64::min, f64::max),
            Shape::Intersection(parts) => {
                combined_bounds(parts, f64::NEG_INFINITY, f64::max, f64::min)
            }
            Shape::Difference(a, _) => a.bounds(),
        }
    }

    /// Area by adaptive quadrature: cells wholly inside or outside are taken whole; cells on
    /// the surface are split down to `resolution`, where the inside fraction is estimated from
    /// the centre distance (exact for a straight edge parallel to a cell side).
    pub fn area(&self, resolution: f64) -> f64 {
        let (lo, hi) = self.bounds();
        let size = (hi[0] - lo[0]).max(hi[1] - lo[1]);
        if size.is_nan() || size <= 0.0 {
            return 0.0;
        }
        let mut total = 0.0;
        let mut stack = vec![([lo[0], lo[1]], size)];
        while let Some((corner, s)) = stack.pop() {
            let c = [corner[0] + 0.5 * s, corner[1] + 0.5 * s];
            let d = self.distance(c);
            let half_diag = 0.5 * s * std::f64::consts::SQRT_2;
            if d <= -half_diag {
                total += s * s;
            } else if d >= half_diag {
            } else if s <= resolution {
                total += s * s * (0.5 - d / s).clamp(0.0, 1.0);
            } else {
                let h = 0.5 * s;
                stack.push((corner, h));
                stack.push(([corner[0] + h, corner[1]], h));
                stack.push(([corner[0], corner[1] + h], h));
                stack.push(([corner[0] + h, corner[1] + h], h));
            }
        }
        total
    }
}

/// The bounds of `parts` corner by corner: `lo_of` combines two lower corners' coordinates
/// and `hi_of` two upper ones, from `start` (lower) and −`start` (upper): min/max from ∞
/// for a union, max/min from −∞ for an intersection.
fn combined_bounds(
    parts: &[Shape],
    start: f64,
    lo_of: fn(f64, f64) -> f64,
    hi_of: fn(f64, f64) -> f64,
) -> (Point, Point) {
    parts
        .iter()
        .map(Shape::bounds)
        .fold(([start; 2], [-start; 2]), |(lo, hi), (l, h)| {
            (
                [lo_of(lo[0], l[0]), lo_of(lo[1], l[1])],
                [hi_of(hi[0], h[0]), hi_of(hi[1], h[1])],
            )
        })
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::f64::consts::PI;

    /// A rectangle of half-sides `half` about the origin less a centred hole of `radius`.
    fn holed_rect(half: [f64; 2], radius: f64) -> Shape {
        Shape::difference(
            Shape::Rect {
                lo: [-half[0], -half[1]],
                hi: half,
            },
            Shape::Circle {
                centre: [0.0, 0.0],
                radius,
            },
        )
    }

    #[test]
    fn primitive_distances_are_exact() {
        let c = Shape::Circle {
            centre: [1.0, 2.0],
            radius: 0.5,
        };
        let r = Shape::Rect {
            lo: [0.0, 0.0],
            hi: [2.0, 1.0],
        };
        let a = Shape::Annulus {
            centre: [0.0, 0.0],
            inner: 1.0,
            outer: 2.0,
        };
        let b = Shape::Box {
            centre: [0.0, 0.0],
            half: [1.0, 0.1],
            angle: PI / 2.0,
        };
        // (shape, point, signed distance, tolerance)
        let cases = [
            (&c, [1.0, 2.0], -0.5, 1e-15),
            (&c, [4.0, 6.0], 4.5, 1e-12),
            (&r, [1.0, 0.5], -0.5, 1e-15),
            (&r, [3.0, 2.0], 2f64.sqrt(), 1e-12),
            (&r, [1.0, -0.25], 0.25, 1e-15),
            (&a, [1.5, 0.0], -0.5, 1e-15),
            (&a, [0.0, 0.2], 0.8, 1e-15),
            (&b, [0.0, 0.5], -0.1, 1e-12),
            (&b, [0.3, 0.0], 0.2, 1e-12),
        ];
        for (shape, p, d, tol) in cases {
            assert!((shape.distance(p) - d).abs() < tol, "{shape:?} at {p:?}");
        }
    }

    #[test]
    fn projection_lands_on_the_level_set() {
        let rock = holed_rect([1.0, 1.0], 0.3);
        for p in [[0.1, 0.05], [1.3, 0.2], [0.9, -1.2], [-0.2, 0.0]] {
            let q = rock.project(p, -0.01, 1e-6);
            assert!((rock.distance(q) + 0.01).abs() < 1e-8, "{p:?} -> {q:?}");
        }
    }

    #[test]
    fn quadrature_area_matches_analytic() {
        let res = 1e-4;
        let c = Shape::Circle {
            centre: [0.1, -0.2],
            radius: 0.3,
        };
        let exact = PI * 0.09;
        assert!((c.area(res) - exact).abs() / exact < 1e-5);
        let rock = holed_rect([0.5, 0.4], 0.024);
        let exact = 0.8 - PI * 0.024f64.powi(2);
        assert!((rock.area(res) - exact).abs() / exact < 1e-6);
    }
}
