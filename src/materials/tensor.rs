//! Plane-strain deviatoric tensor helpers. A deviator is stored as (xx, yy, xy, zz) with
//! tensor (not engineering) shear components; a strain rate as (xx, yy, xy) with D_zz = 0.

/// Deviatoric part of a plane-strain rate (xx, yy, xy, zz).
pub fn deviatoric_rate(d: [f64; 3]) -> [f64; 4] {
    let mean = (d[0] + d[1]) / 3.0;
    [d[0] - mean, d[1] - mean, d[2], -mean]
}

/// Double contraction a : b of two deviators (the shear term counts twice).
pub fn contract(a: &[f64; 4], b: &[f64; 4]) -> f64 {
    a[0] * b[0] + a[1] * b[1] + a[3] * b[3] + 2.0 * a[2] * b[2]
}

/// Von Mises equivalent stress sqrt(3/2 s:s).
pub fn von_mises(s: &[f64; 4]) -> f64 {
    (1.5 * contract(s, s)).sqrt()
}

/// Equivalent strain rate sqrt(2/3 e:e) of a deviatoric rate.
pub fn equivalent_rate(e: &[f64; 4]) -> f64 {
    (2.0 / 3.0 * contract(e, e)).sqrt()
}

/// Trial deviator: the rotated old stress plus the elastic increment 2 G e dt.
pub fn elastic_trial(s: &[f64; 4], e: &[f64; 4], shear: f64, dt: f64) -> [f64; 4] {
    let g2 = 2.0 * shear * dt;
    [
        s[0] + g2 * e[0],
        s[1] + g2 * e[1],
        s[2] + g2 * e[2],
        s[3] + g2 * e[3],
    ]
}

pub fn scale(s: &[f64; 4], f: f64) -> [f64; 4] {
    [s[0] * f, s[1] * f, s[2] * f, s[3] * f]
}

pub fn sub(a: &[f64; 4], b: &[f64; 4]) -> [f64; 4] {
    [a[0] - b[0], a[1] - b[1], a[2] - b[2], a[3] - b[3]]
}

pub fn add(a: &[f64; 4], b: &[f64; 4]) -> [f64; 4] {
    [a[0] + b[0], a[1] + b[1], a[2] + b[2], a[3] + b[3]]
}
