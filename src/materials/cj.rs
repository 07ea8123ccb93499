//! Chapman–Jouguet state of JWL products: the Rayleigh line P = ρ0 D² (1 − V) from the
//! unreacted state (V = 1, P = 0, E = E0) tangent to the products' Hugoniot
//! E(V) − E0 = ½ P (1 − V) (energies per unit initial volume, V relative).

use super::jwl::JwlEos;

#[derive(Clone, Copy, Debug, PartialEq)]
pub struct CjState {
    /// Detonation velocity.
    pub d: f64,
    pub p: f64,
    /// Relative volume V_CJ = ρ0 / ρ_CJ.
    pub v: f64,
    /// Particle velocity u = D (1 − V).
    pub u: f64,
}

/// The Hugoniot is defined for V > ω / (2 + ω), where its denominator V/ω − (1 − V)/2 > 0.
pub fn hugoniot_min_volume(eos: &JwlEos) -> f64 {
    eos.omega / (2.0 + eos.omega)
}

/// Products' Hugoniot pressure: the JWL solved with E = E0 + ½ P (1 − V).
pub fn hugoniot_pressure(eos: &JwlEos, e0: f64, v: f64) -> f64 {
    let w = eos.omega;
    (e0 + eos.cold(v) * v / w) / (v / w - 0.5 * (1.0 - v))
}

fn hugoniot_slope(eos: &JwlEos, e0: f64, v: f64) -> f64 {
    let w = eos.omega;
    let num = e0 + eos.cold(v) * v / w;
    let num_slope = (eos.cold_slope(v) * v + eos.cold(v)) / w;
    let den = v / w - 0.5 * (1.0 - v);
    let den_slope = 1.0 / w + 0.5;
    (num_slope * den - num * den_slope) / (den * den)
}

/// Tangency: D²(V) = P_H(V) / (ρ0 (1 − V)) is stationary where P_H'(V)(1 − V) + P_H(V) = 0;
/// the CJ point is its minimum. A scan brackets the root nearest the smallest D², bisection
/// refines it.
pub fn cj_state(eos: &JwlEos, rho0: f64, e0: f64) -> Result<CjState, String> {
    let lo = hugoniot_min_volume(eos);
    let g = |v: f64| hugoniot_slope(eos, e0, v) * (1.0 - v) + hugoniot_pressure(eos, e0, v);
    let d2 = |v: f64| hugoniot_pressure(eos, e0, v) / (rho0 * (1.0 - v));
    const SCAN: usize = 4000;
    let at = |i: usize| lo + (1.0 - lo) * (i as f64) / (SCAN as f64);
    let mut best: Option<(f64, f64, f64)> = None;
    for i in 1..SCAN - 1 {
        let (a, b) = (at(i), at(i + 1));
        if g(a) <= 0.0 && g(b) > 0.0 {
            let (mut x, mut y) = (a, b);
            for _ in 0..200 {
                let mid = 0.5 * (x + y);
                if g(mid) <= 0.0 {
                    x = mid;
                } else {
                    y = mid;
                }
            }
            let v = 0.5 * (x + y);
            let dd = d2(v);
            if dd > 0.0 && best.is_none_or(|(_, bd, _)| dd < bd) {
                best = Some((v, dd, hugoniot_pressure(eos, e0, v)));
            }
        }
    }
    let (v, dd, p) =
        best.ok_or("the products' Hugoniot has no Rayleigh-line tangency (no CJ state)")?;
    let d = dd.sqrt();
    Ok(CjState {
        d,
        p,
        v,
        u: d * (1.0 - v),
    })
}
