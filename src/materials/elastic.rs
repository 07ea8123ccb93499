//! Linear elasticity (Hooke, with pressure K μ in compression and tension).

use super::{check_keys, required, History, Material, PointState, StrainRate};
use crate::config::MaterialTable;
use crate::units::Dim;
use crate::Error;

#[derive(Clone, Debug)]
pub struct Elastic {
    pub name: String,
    pub rho0: f64,
    pub bulk: f64,
    pub shear: f64,
}

impl Elastic {
    /// From `density` and two of `youngs_modulus`, `poisson_ratio`, `bulk_modulus`, `shear_modulus`.
    pub fn from_table(name: &str, t: &MaterialTable) -> Result<Elastic, Error> {
        check_keys(
            t,
            name,
            &[
                "density",
                "youngs_modulus",
                "poisson_ratio",
                "bulk_modulus",
                "shear_modulus",
            ],
        )?;
        let rho0 = required(t, name, "density", Dim::DENSITY)?;
        let e = super::param(t, name, "youngs_modulus", Dim::PRESSURE)?;
        let nu = super::param(t, name, "poisson_ratio", Dim::NONE)?;
        let k = super::param(t, name, "bulk_modulus", Dim::PRESSURE)?;
        let g = super::param(t, name, "shear_modulus", Dim::PRESSURE)?;
        let (bulk, shear) =
            match (e, nu, k, g) {
                (Some(e), Some(nu), None, None) => {
                    (e / (3.0 * (1.0 - 2.0 * nu)), e / (2.0 * (1.0 + nu)))
                }
                (None, None, Some(k), Some(g)) => (k, g),
                _ => return Err(Error::field(
                    &format!("materials.{name}"),
                    "elastic constants",
                    "give either youngs_modulus + poisson_ratio or bulk_modulus + shear_modulus",
                )),
            };
        if !(bulk > 0.0 && shear > 0.0) {
            return Err(Error::field(
                &format!("materials.{name}"),
                format!("K={bulk}, G={shear}"),
                "moduli must be positive",
            ));
        }
        Ok(Elastic {
            name: name.to_string(),
            rho0,
            bulk,
            shear,
        })
    }
}

impl Material for Elastic {
    fn name(&self) -> &str {
        &self.name
    }
    fn rho0(&self) -> f64 {
        self.rho0
    }
    fn update(&self, rate: &StrainRate, st: &mut PointState, _h: &mut History) {
        let [dxx, dyy, dxy] = rate.d;
        let tr = (dxx + dyy) / 3.0;
        let g2 = 2.0 * self.shear * rate.dt;
        st.s[0] += g2 * (dxx - tr);
        st.s[1] += g2 * (dyy - tr);
        st.s[2] += g2 * dxy;
        st.s[3] += g2 * (-tr);
        st.p = self.bulk * (st.rho / self.rho0 - 1.0);
        st.c = self.sound_speed(st.rho, st.e);
    }
    fn sound_speed(&self, _rho: f64, _e: f64) -> f64 {
        ((self.bulk + 4.0 / 3.0 * self.shear) / self.rho0).sqrt()
    }
    fn shear_wave_speed(&self, _rho: f64, _e: f64) -> f64 {
        (self.shear / self.rho0).sqrt()
    }
}
