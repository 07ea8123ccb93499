//! Elastic–plastic solid with mixed hardening and Cowper–Symonds rate scaling (seed paper
//! eq. 19; LS-DYNA MAT_PLASTIC_KINEMATIC).
//!
//! Von Mises yield on ξ = s − α: √(3/2 ξ:ξ) ≤ σ_Y = CS (σ0 + β Ep εp), CS = 1 + (ε̇/C)^(1/P)
//! (1 when C, P are not given), Ep = E Etan / (E − Etan); the back stress α moves by
//! (1 − β) Ep Δεp along the flow direction. Pressure K μ. Beyond the failure strain (if given)
//! the particle carries no shear and no tension.

use super::elastic_constants::ElasticConstants;
use super::tensor::{add, deviatoric_rate, elastic_trial, equivalent_rate, scale, sub, von_mises};
use super::{check_keys, param, required, History, Material, PointState, StrainRate};
use crate::config::MaterialTable;
use crate::units::Dim;
use crate::Error;

/// The history slots of a plastic-kinematic particle.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct KinematicState {
    pub plastic_strain: f64,
    /// Back stress (xx, yy, xy); zz = −xx − yy (deviatoric).
    pub back: [f64; 3],
    /// 1 once the failure strain is reached.
    pub failed: f64,
}

impl KinematicState {
    pub fn from_history(h: &History) -> KinematicState {
        KinematicState {
            plastic_strain: h[0],
            back: [h[1], h[2], h[3]],
            failed: h[4],
        }
    }
    pub fn write(&self, h: &mut History) {
        h[0] = self.plastic_strain;
        h[1..4].copy_from_slice(&self.back);
        h[4] = self.failed;
    }
    fn back_deviator(&self) -> [f64; 4] {
        let [xx, yy, xy] = self.back;
        [xx, yy, xy, -xx - yy]
    }
}

const NAMES: [&str; 5] = ["plastic_strain", "back_xx", "back_yy", "back_xy", "failed"];

const KEYS: &[&str] = &[
    "density",
    "youngs_modulus",
    "shear_modulus",
    "poisson_ratio",
    "yield_stress",
    "tangent_modulus",
    "beta",
    "cs_c",
    "cs_p",
    "failure_strain",
];

#[derive(Clone, Debug)]
pub struct PlasticKinematic {
    pub name: String,
    pub rho0: f64,
    pub elastic: ElasticConstants,
    pub yield_stress: f64,
    pub tangent_modulus: f64,
    /// Plastic hardening modulus Ep = E Etan / (E − Etan).
    pub hardening: f64,
    /// 1 = isotropic, 0 = kinematic.
    pub beta: f64,
    /// Cowper–Symonds (C, P), if rate effects are on.
    pub cowper_symonds: Option<(f64, f64)>,
    pub failure_strain: Option<f64>,
}

impl PlasticKinematic {
    pub fn from_table(name: &str, t: &MaterialTable) -> Result<PlasticKinematic, Error> {
        check_keys(t, name, KEYS)?;
        let field = |k: &str| format!("materials.{name}.{k}");
        let rho0 = required(t, name, "density", Dim::DENSITY)?;
        let elastic = ElasticConstants::from_table(t, name)?;
        let yield_stress = required(t, name, "yield_stress", Dim::PRESSURE)?;
        if !(rho0 > 0.0 && yield_stress > 0.0) {
            return Err(Error::field(
                &field("yield_stress"),
                yield_stress,
                "density and yield_stress must be positive",
            ));
        }
        let etan = param(t, name, "tangent_modulus", Dim::PRESSURE)?.unwrap_or(0.0);
        if !(0.0..elastic.youngs).contains(&etan) {
            return Err(Error::field(
                &field("tangent_modulus"),
                etan,
                &format!("must lie in [0, E) with E = {:.4e} Pa", elastic.youngs),
            ));
        }
        let beta = param(t, name, "beta", Dim::NONE)?.unwrap_or(0.0);
        if !(0.0..=1.0).contains(&beta) {
            return Err(Error::field(&field("beta"), beta, "must lie in [0, 1]"));
        }
        let cowper_symonds = match (
            param(t, name, "cs_c", Dim::RATE)?,
            param(t, name, "cs_p", Dim::NONE)?,
        ) {
            (None, None) => None,
            (Some(c), Some(p)) if c > 0.0 && p > 0.0 => Some((c, p)),
            (c, p) => {
                return Err(Error::field(
                    &field("cs_c"),
                    format!("cs_c = {c:?}, cs_p = {p:?}"),
                    "give both cs_c and cs_p, positive, or neither (rate effects off)",
                ))
            }
        };
        let failure_strain = match param(t, name, "failure_strain", Dim::NONE)? {
            Some(f) if f > 0.0 => Some(f),
            Some(f) => {
                return Err(Error::field(
                    &field("failure_strain"),
                    f,
                    "must be positive",
                ))
            }
            None => None,
        };
        Ok(PlasticKinematic {
            name: name.to_string(),
            rho0,
            elastic,
            yield_stress,
            tangent_modulus: etan,
            hardening: elastic.youngs * etan / (elastic.youngs - etan),
            beta,
            cowper_symonds,
            failure_strain,
        })
    }

    /// Cowper–Symonds factor 1 + (ε̇/C)^(1/P).
    pub fn rate_factor(&self, eq_rate: f64) -> f64 {
        match self.cowper_symonds {
            None => 1.0,
            Some((c, p)) => 1.0 + (eq_rate / c).powf(1.0 / p),
        }
    }
}

impl Material for PlasticKinematic {
    fn name(&self) -> &str {
        &self.name
    }
    fn rho0(&self) -> f64 {
        self.rho0
    }
    fn update(&self, rate: &StrainRate, st: &mut PointState, history: &mut History) {
        let mut h = KinematicState::from_history(history);
        let p = self.elastic.bulk * (st.rho / self.rho0 - 1.0);
        if h.failed > 0.0 {
            st.s = [0.0; 4];
            st.p = p.max(0.0);
            st.c = self.sound_speed(st.rho, st.e);
            return;
        }
        let g = self.elastic.shear;
        let e = deviatoric_rate(rate.d);
        let cs = self.rate_factor(equivalent_rate(&e));
        let trial = elastic_trial(&st.s, &e, g, rate.dt);
        let alpha = h.back_deviator();
        let xi = sub(&trial, &alpha);
        let q = von_mises(&xi);
        let y = cs * (self.yield_stress + self.beta * self.hardening * h.plastic_strain);
        st.s = trial;
        if q > y {
            let h_iso = cs * self.beta * self.hardening;
            let h_kin = (1.0 - self.beta) * self.hardening;
            let dep = (q - y) / (3.0 * g + h_iso + h_kin);
            let n = scale(&xi, 1.0 / q);
            st.s = sub(&trial, &scale(&n, 3.0 * g * dep));
            let a = add(&alpha, &scale(&n, h_kin * dep));
            h.back = [a[0], a[1], a[2]];
            h.plastic_strain += dep;
            if self.failure_strain.is_some_and(|f| h.plastic_strain >= f) {
                h.failed = 1.0;
                st.s = [0.0; 4];
            }
        }
        st.p = if h.failed > 0.0 { p.max(0.0) } else { p };
        st.c = self.sound_speed(st.rho, st.e);
        h.write(history);
    }
    fn history_names(&self) -> &'static [&'static str] {
        &NAMES
    }
    fn sound_speed(&self, rho: f64, _e: f64) -> f64 {
        ((self.elastic.bulk + 4.0 / 3.0 * self.elastic.shear) / rho).sqrt()
    }
    fn shear_wave_speed(&self, rho: f64, _e: f64) -> f64 {
        (self.elastic.shear / rho).sqrt()
    }
    fn is_failed(&self, history: &History) -> bool {
        KinematicState::from_history(history).failed > 0.0
    }
}
