//! Kernel moments of a layout and of the region it fills: the SPH sums at a particle and
//! their continuous counterparts from a fine quadrature of the support.

use crate::geometry::{Point, Shape};
use crate::kernel::Kernel;

/// Kernel moments at a point: Σ V W, Σ V ∇W and the linear-gradient matrix
/// M = −Σ V (x_i − x_j) ⊗ ∇W (the identity for a complete support).
#[derive(Clone, Copy, Default)]
pub(super) struct Moments {
    pub(super) w: f64,
    pub(super) g: [f64; 2],
    pub(super) m: [[f64; 2]; 2],
}

/// Quadrature cells per h for the exact moments of a region.
const CELLS_PER_H: f64 = 16.0;

impl Moments {
    /// Add a neighbour of volume `v` at offset `d` = x_i − x_j, with `w` = v W and gradient.
    pub(super) fn add(&mut self, v: f64, w: f64, d: [f64; 2], grad: [f64; 2]) {
        self.w += w;
        self.g[0] += v * grad[0];
        self.g[1] += v * grad[1];
        for (a, row) in self.m.iter_mut().enumerate() {
            for (b, cell) in row.iter_mut().enumerate() {
                *cell -= v * d[a] * grad[b];
            }
        }
    }

    /// The continuous moments of a support lying wholly inside the material.
    pub(super) fn full() -> Moments {
        Moments {
            w: 1.0,
            g: [0.0, 0.0],
            m: [[1.0, 0.0], [0.0, 1.0]],
        }
    }

    /// The continuous moments over the part of the support inside `shape`: midpoint
    /// quadrature on cells of h/16, each weighted by its inside fraction from the centre
    /// distance (exact for a straight surface parallel to a cell side); about 1e-3 accurate.
    pub(super) fn of_region(kernel: &Kernel, shape: &Shape, p: Point) -> Moments {
        let mut out = Moments::default();
        support_quadrature(kernel, shape, p, |v, d, r| {
            out.add(v, v * kernel.w(r), d, kernel.gradient(d, r))
        });
        out
    }
}

/// The cells of the quadrature of `Moments::of_region` at `p`: calls `f(v, d, r)` with each
/// cell's area inside `shape`, its offset d = p − c and distance r, in a fixed order (block
/// by block). The distance is evaluated once per block of `BLOCK`² cells, and per cell only
/// in the blocks it cannot place wholly on one side (|d| never overestimates the distance).
fn support_quadrature(
    kernel: &Kernel,
    shape: &Shape,
    p: Point,
    mut f: impl FnMut(f64, [f64; 2], f64),
) {
    const BLOCK: usize = 4;
    let s = kernel.h / CELLS_PER_H;
    let reach = kernel.support();
    let n = (2.0 * reach / s).ceil() as usize;
    let blocks = n.div_ceil(BLOCK);
    let half_diagonal = 0.5 * std::f64::consts::SQRT_2 * BLOCK as f64 * s;
    for block in 0..blocks * blocks {
        let (a0, b0) = (block / blocks * BLOCK, block % blocks * BLOCK);
        let centre = [
            p[0] - reach + (a0 as f64 + 0.5 * BLOCK as f64) * s,
            p[1] - reach + (b0 as f64 + 0.5 * BLOCK as f64) * s,
        ];
        let to_centre = (centre[0] - p[0]).hypot(centre[1] - p[1]);
        if to_centre - half_diagonal >= reach {
            continue;
        }
        // the block's inside fraction if it lies wholly inside or outside, None if mixed
        let d = shape.distance(centre);
        let side = if d < -(half_diagonal + 0.5 * s) {
            Some(1.0)
        } else if d > half_diagonal + 0.5 * s {
            continue;
        } else {
            None
        };
        for a in a0..(a0 + BLOCK).min(n) {
            for b in b0..(b0 + BLOCK).min(n) {
                let c = [
                    p[0] - reach + (a as f64 + 0.5) * s,
                    p[1] - reach + (b as f64 + 0.5) * s,
                ];
                let d = [p[0] - c[0], p[1] - c[1]];
                let r = (d[0] * d[0] + d[1] * d[1]).sqrt();
                if r >= reach {
                    continue;
                }
                let inside = side.unwrap_or_else(|| (0.5 - shape.distance(c) / s).clamp(0.0, 1.0));
                if inside > 0.0 {
                    f(inside * s * s, d, r);
                }
            }
        }
    }
}

/// ∫ W over the part of the support at `p` inside `shape` (the quadrature of the metrics).
pub(in crate::generation) fn region_kernel_integral(
    kernel: &Kernel,
    shape: &Shape,
    p: Point,
) -> f64 {
    let mut w = 0.0;
    support_quadrature(kernel, shape, p, |v, _, r| w += v * kernel.w(r));
    w
}

/// Spectral norm of a 2×2 matrix.
pub(super) fn spectral_norm(a: [[f64; 2]; 2]) -> f64 {
    let p = a[0][0] * a[0][0] + a[1][0] * a[1][0];
    let r = a[0][1] * a[0][1] + a[1][1] * a[1][1];
    let q = a[0][0] * a[0][1] + a[1][0] * a[1][1];
    (0.5 * (p + r) + (0.25 * (p - r) * (p - r) + q * q).sqrt()).sqrt()
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::kernel::KernelKind;

    #[test]
    fn region_moments_match_half_plane_and_full_support() {
        let kernel = Kernel::new(KernelKind::CubicSpline, 1.2e-3);
        let half = Shape::Rect {
            lo: [-1.0, -1.0],
            hi: [0.0, 1.0],
        };
        // on the edge: half the kernel, the gradient of the missing half, M = I/2
        let m = Moments::of_region(&kernel, &half, [0.0, 0.0]);
        assert!((m.w - 0.5).abs() < 1e-3, "{}", m.w);
        assert!(m.g[1].abs() < 1e-9);
        assert!((m.m[0][0] - 0.5).abs() < 2e-3 && (m.m[1][1] - 0.5).abs() < 2e-3);
        // g_x = ∫_{x<0} W'(r) cos θ dA = −2 ∫_0^{2h} W(r) dr (by parts), here by Simpson
        let n = 2000;
        let step = kernel.support() / n as f64;
        let line: f64 = (0..=n)
            .map(|k| {
                let c = if k == 0 || k == n {
                    1.0
                } else {
                    (2 + 2 * (k % 2)) as f64
                };
                c * kernel.w(k as f64 * step)
            })
            .sum::<f64>()
            * step
            / 3.0;
        assert!(
            (m.g[0] + 2.0 * line).abs() * kernel.h < 2e-3,
            "{} vs {}",
            m.g[0],
            -2.0 * line
        );
        let m = Moments::of_region(&kernel, &half, [-0.01, 0.0]);
        assert!((m.w - 1.0).abs() < 1e-3 && m.g[0].abs() * kernel.h < 1e-3);
        assert!((m.m[0][0] - 1.0).abs() < 2e-3 && m.m[0][1].abs() < 1e-3);
    }

    #[test]
    fn spectral_norm_of_known_matrices() {
        assert!((spectral_norm([[3.0, 0.0], [0.0, -4.0]]) - 4.0).abs() < 1e-12);
        assert!((spectral_norm([[1.0, 1.0], [0.0, 0.0]]) - 2f64.sqrt()).abs() < 1e-12);
    }
}
