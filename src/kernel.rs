//! SPH smoothing kernels with 2-D normalisation; both have compact support 2h.

use crate::config::KernelKind;

#[derive(Clone, Copy, Debug)]
pub struct Kernel {
    pub kind: KernelKind,
    pub h: f64,
    norm: f64,
}

impl Kernel {
    pub fn new(kind: KernelKind, h: f64) -> Kernel {
        let norm = match kind {
            KernelKind::CubicSpline => 10.0 / (7.0 * std::f64::consts::PI * h * h),
            KernelKind::WendlandC2 => 7.0 / (4.0 * std::f64::consts::PI * h * h),
        };
        Kernel { kind, h, norm }
    }

    /// Support radius (W = 0 beyond).
    pub fn support(&self) -> f64 {
        2.0 * self.h
    }

    /// W(r).
    pub fn w(&self, r: f64) -> f64 {
        let q = r / self.h;
        self.norm
            * match self.kind {
                KernelKind::CubicSpline => {
                    if q < 1.0 {
                        1.0 - 1.5 * q * q + 0.75 * q * q * q
                    } else if q < 2.0 {
                        0.25 * (2.0 - q).powi(3)
                    } else {
                        0.0
                    }
                }
                KernelKind::WendlandC2 => {
                    if q < 2.0 {
                        let t = 1.0 - 0.5 * q;
                        t.powi(4) * (2.0 * q + 1.0)
                    } else {
                        0.0
                    }
                }
            }
    }

    /// dW/dr.
    pub fn dw(&self, r: f64) -> f64 {
        let q = r / self.h;
        self.norm / self.h
            * match self.kind {
                KernelKind::CubicSpline => {
                    if q < 1.0 {
                        -3.0 * q + 2.25 * q * q
                    } else if q < 2.0 {
                        -0.75 * (2.0 - q).powi(2)
                    } else {
                        0.0
                    }
                }
                KernelKind::WendlandC2 => {
                    if q < 2.0 {
                        -5.0 * q * (1.0 - 0.5 * q).powi(3)
                    } else {
                        0.0
                    }
                }
            }
    }

    /// ∇_i W(x_i − x_j) for the offset `d = x_i − x_j` at distance `r = |d|`.
    pub fn gradient(&self, d: [f64; 2], r: f64) -> [f64; 2] {
        if r <= 0.0 {
            return [0.0, 0.0];
        }
        let s = self.dw(r) / r;
        [s * d[0], s * d[1]]
    }
}

#[cfg(test)]
mod tests {
    use super::*;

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
}
