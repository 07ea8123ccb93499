//! SPH smoothing kernels with 2-D normalisation; both have compact support 2h.
//!
//! One piecewise implementation, [`Kernel::w_and_grad_over_r`], serves every use: the pair
//! loops take ∇W = d · (dW/dr)/r from it with no division in the common branches, and
//! [`Kernel::w`], [`Kernel::grad_over_r`], [`Kernel::dw`] and [`Kernel::gradient`] are its
//! parts (the unused half is compiled away where they are inlined).

/// The kernel a run uses (`run.kernel`).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum KernelKind {
    CubicSpline,
    WendlandC2,
}

#[derive(Clone, Copy, Debug)]
pub struct Kernel {
    pub kind: KernelKind,
    pub h: f64,
    inv_h: f64,
    /// W(0), the normalisation constant.
    norm: f64,
    /// Normalisation over h² (gradient factor).
    grad_norm: f64,
    /// (2h)².
    support2: f64,
}

impl Kernel {
    #[inline]
    pub fn new(kind: KernelKind, h: f64) -> Kernel {
        let norm = match kind {
            KernelKind::CubicSpline => 10.0 / (7.0 * std::f64::consts::PI * h * h),
            KernelKind::WendlandC2 => 7.0 / (4.0 * std::f64::consts::PI * h * h),
        };
        Kernel {
            kind,
            h,
            inv_h: 1.0 / h,
            norm,
            grad_norm: norm / (h * h),
            support2: 4.0 * h * h,
        }
    }

    /// The kernel of the mean smoothing length of two particles.
    #[inline]
    pub fn pair(kind: KernelKind, hi: f64, hj: f64) -> Kernel {
        Kernel::new(kind, 0.5 * (hi + hj))
    }

    /// Support radius (W = 0 beyond).
    pub fn support(&self) -> f64 {
        2.0 * self.h
    }

    /// The square of the support radius.
    #[inline]
    pub fn support2(&self) -> f64 {
        self.support2
    }

    /// (W(r), (dW/dr) / r).
    #[inline]
    pub fn w_and_grad_over_r(&self, r: f64) -> (f64, f64) {
        let q = r * self.inv_h;
        match self.kind {
            KernelKind::CubicSpline => {
                if q < 1.0 {
                    (
                        self.norm * (1.0 - 1.5 * q * q + 0.75 * q * q * q),
                        self.grad_norm * (-3.0 + 2.25 * q),
                    )
                } else if q < 2.0 {
                    let t = 2.0 - q;
                    (
                        0.25 * self.norm * t * t * t,
                        -0.75 * self.grad_norm * t * t / q,
                    )
                } else {
                    (0.0, 0.0)
                }
            }
            KernelKind::WendlandC2 => {
                if q < 2.0 {
                    let t = 1.0 - 0.5 * q;
                    (
                        self.norm * t * t * t * t * (2.0 * q + 1.0),
                        -5.0 * self.grad_norm * t * t * t,
                    )
                } else {
                    (0.0, 0.0)
                }
            }
        }
    }

    /// W(r).
    #[inline]
    pub fn w(&self, r: f64) -> f64 {
        self.w_and_grad_over_r(r).0
    }

    /// (dW/dr) / r.
    #[inline]
    pub fn grad_over_r(&self, r: f64) -> f64 {
        self.w_and_grad_over_r(r).1
    }

    /// d/dr of (dW/dr) / r: the Hessian of W(x) is (W'/r) I + (d/dr (W'/r)) x xᵀ / r.
    pub fn grad_over_r_slope(&self, r: f64) -> f64 {
        let q = r * self.inv_h;
        let scale = self.grad_norm * self.inv_h;
        match self.kind {
            KernelKind::CubicSpline => {
                if q < 1.0 {
                    2.25 * scale
                } else if q < 2.0 {
                    let t = 2.0 - q;
                    0.75 * scale * t * (2.0 / q + t / (q * q))
                } else {
                    0.0
                }
            }
            KernelKind::WendlandC2 => {
                if q < 2.0 {
                    let t = 1.0 - 0.5 * q;
                    7.5 * scale * t * t
                } else {
                    0.0
                }
            }
        }
    }

    /// The Hessian (xx, xy, yy) of W(x) at the offset `d`, |d| = `r` > 0.
    pub fn hessian(&self, d: [f64; 2], r: f64) -> [f64; 3] {
        let (g, slope) = (self.grad_over_r(r), self.grad_over_r_slope(r) / r);
        [
            g + slope * d[0] * d[0],
            slope * d[0] * d[1],
            g + slope * d[1] * d[1],
        ]
    }

    /// dW/dr.
    #[inline]
    pub fn dw(&self, r: f64) -> f64 {
        self.grad_over_r(r) * r
    }

    /// ∇_i W(x_i − x_j) for the offset `d = x_i − x_j` at distance `r = |d|`.
    #[inline]
    pub fn gradient(&self, d: [f64; 2], r: f64) -> [f64; 2] {
        if r <= 0.0 {
            return [0.0, 0.0];
        }
        let s = self.grad_over_r(r);
        [s * d[0], s * d[1]]
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_hessian_is_the_derivative_of_the_gradient() {
        for kind in [KernelKind::CubicSpline, KernelKind::WendlandC2] {
            let k = Kernel::new(kind, 1.3);
            for d in [[0.3, 0.1], [1.0, -0.7], [-1.9, 1.2], [0.05, 2.2]] {
                let r = f64::hypot(d[0], d[1]);
                let hs = k.hessian(d, r);
                let e = 1e-6;
                let grad = |d: [f64; 2]| k.gradient(d, f64::hypot(d[0], d[1]));
                let (px, mx) = (grad([d[0] + e, d[1]]), grad([d[0] - e, d[1]]));
                let (py, my) = (grad([d[0], d[1] + e]), grad([d[0], d[1] - e]));
                let fd = [
                    (px[0] - mx[0]) / (2.0 * e),
                    (py[0] - my[0]) / (2.0 * e),
                    (py[1] - my[1]) / (2.0 * e),
                ];
                for c in 0..3 {
                    assert!((hs[c] - fd[c]).abs() < 1e-6, "{kind:?} {d:?} {hs:?} {fd:?}");
                }
                assert!(((px[1] - mx[1]) / (2.0 * e) - hs[1]).abs() < 1e-6);
            }
        }
    }

    fn integrate(k: &Kernel, f: impl Fn(f64) -> f64) -> f64 {
        // ∫ f(r) 2π r dr by Simpson's rule on [0, 2h]
        let n = 20_000;
        let b = k.support();
        let hstep = b / n as f64;
        let mut s = 0.0;
        for i in 0..=n {
            let r = i as f64 * hstep;
            let w = if i == 0 || i == n {
                1.0
            } else if i % 2 == 1 {
                4.0
            } else {
                2.0
            };
            s += w * f(r) * 2.0 * std::f64::consts::PI * r;
        }
        s * hstep / 3.0
    }

    #[test]
    fn kernels_integrate_to_one() {
        for kind in [KernelKind::CubicSpline, KernelKind::WendlandC2] {
            let k = Kernel::new(kind, 0.013);
            let total = integrate(&k, |r| k.w(r));
            assert!((total - 1.0).abs() < 1e-9, "{kind:?}: {total}");
        }
    }

    #[test]
    fn derivative_matches_finite_difference() {
        for kind in [KernelKind::CubicSpline, KernelKind::WendlandC2] {
            let k = Kernel::new(kind, 0.5);
            for i in 1..40 {
                let r = i as f64 * 0.025;
                let e = 1e-6;
                let fd = (k.w(r + e) - k.w(r - e)) / (2.0 * e);
                assert!(
                    (fd - k.dw(r)).abs() < 1e-6 * k.w(0.0) / k.h,
                    "{kind:?} r={r}"
                );
            }
            assert_eq!(k.w(1.0), 0.0);
            assert_eq!(k.dw(1.0), 0.0);
        }
    }

    /// The textbook forms W = σ/h² f(r/h), dW/dr = σ/h³ f'(r/h).
    fn textbook(kind: KernelKind, h: f64, r: f64) -> (f64, f64) {
        let q = r / h;
        let (sigma, f, df) = match kind {
            KernelKind::CubicSpline => (
                10.0 / (7.0 * std::f64::consts::PI),
                if q < 1.0 {
                    1.0 - 1.5 * q * q + 0.75 * q * q * q
                } else {
                    0.25 * (2.0 - q).powi(3)
                },
                if q < 1.0 {
                    -3.0 * q + 2.25 * q * q
                } else {
                    -0.75 * (2.0 - q).powi(2)
                },
            ),
            KernelKind::WendlandC2 => (
                7.0 / (4.0 * std::f64::consts::PI),
                (1.0 - 0.5 * q).powi(4) * (2.0 * q + 1.0),
                -5.0 * q * (1.0 - 0.5 * q).powi(3),
            ),
        };
        if q >= 2.0 {
            return (0.0, 0.0);
        }
        (sigma / (h * h) * f, sigma / (h * h * h) * df)
    }

    #[test]
    fn kernel_matches_the_textbook_forms() {
        for kind in [KernelKind::CubicSpline, KernelKind::WendlandC2] {
            let h = 1.3e-3;
            let k = Kernel::new(kind, h);
            for n in 1..200 {
                let r = n as f64 * 0.0101 * h;
                let (w, dw) = textbook(kind, h, r);
                let g = dw / r;
                assert!((k.grad_over_r(r) - g).abs() <= 1e-12 * g.abs().max(1.0 / h.powi(4)));
                assert!((k.w(r) - w).abs() <= 1e-12 * k.w(0.0));
                let (w2, g2) = k.w_and_grad_over_r(r);
                assert_eq!((w2, g2), (k.w(r), k.grad_over_r(r)));
            }
        }
    }
}
