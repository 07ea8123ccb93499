//! Gases without shear: the ideal γ-law gas and LS-DYNA's linear polynomial EOS.
//!
//! Ideal gas: p = (γ − 1) ρ e, initial e0 = p0 / ((γ − 1) ρ0), c² = γ p / ρ. By default
//! (`gauge = true`) the stress it reports is the gauge pressure p − p0: the solids around a
//! gap are stress-free, so a gap at rest at atmospheric pressure is then in equilibrium
//! (absolute pressure against 0 Pa solids pushed the light air particles at ~10⁷ m/s²). The
//! solver's energy equation then does the work of the gauge pressure only; the EOS adds the
//! work of the ambient back exactly, e_abs = e − p0 (1/ρ − 1/ρ0) (de = −p dv, p0 constant),
//! so the gas stays on its adiabat and e is its energy relative to the ambient atmosphere.
//! Linear polynomial: P = C0 + C1 μ + C2 μ² + C3 μ³ + (C4 + C5 μ + C6 μ²) E with μ = ρ/ρ0 − 1 and
//! E = ρ0 e per unit initial volume; C2 μ² and C6 μ² are dropped in expansion (LS-DYNA); the
//! pressure is cut off at `min_pressure` (default 0: no tension).

use super::{
    check_keys, optional_bool, param, required, required_positive, History, Material, PointState,
    StrainRate,
};
use crate::config::MaterialTable;
use crate::units::Dim;
use crate::Error;

#[derive(Clone, Debug)]
pub struct IdealGas {
    pub name: String,
    pub rho0: f64,
    pub gamma: f64,
    /// Initial specific internal energy, from the initial pressure.
    pub e0: f64,
    /// Ambient pressure subtracted from the reported stress (p0 with `gauge`, else 0).
    pub ambient: f64,
}

impl IdealGas {
    pub fn from_table(name: &str, t: &MaterialTable) -> Result<IdealGas, Error> {
        check_keys(t, name, &["density", "gamma", "pressure", "gauge"])?;
        let rho0 = required_positive(t, name, "density", Dim::DENSITY)?;
        let gamma = required(t, name, "gamma", Dim::NONE)?;
        if gamma <= 1.0 {
            return Err(Error::field(
                &format!("materials.{name}.gamma"),
                gamma,
                "must exceed 1",
            ));
        }
        let p0 = param(t, name, "pressure", Dim::PRESSURE)?.unwrap_or(0.0);
        if p0 < 0.0 {
            return Err(Error::field(
                &format!("materials.{name}.pressure"),
                p0,
                "must not be negative",
            ));
        }
        let gauge = optional_bool(t, name, "gauge", true)?;
        Ok(IdealGas {
            name: name.to_string(),
            rho0,
            gamma,
            e0: p0 / ((gamma - 1.0) * rho0),
            ambient: if gauge { p0 } else { 0.0 },
        })
    }
    /// Absolute pressure (≥ 0) from the solver's energy e (which excludes the ambient's work).
    pub fn absolute_pressure(&self, rho: f64, e: f64) -> f64 {
        let e_abs = e - self.ambient * (1.0 / rho - 1.0 / self.rho0);
        ((self.gamma - 1.0) * rho * e_abs).max(0.0)
    }
    /// The pressure in the stress: absolute minus ambient (≥ −p0).
    pub fn pressure(&self, rho: f64, e: f64) -> f64 {
        self.absolute_pressure(rho, e) - self.ambient
    }
}

impl Material for IdealGas {
    fn is_fluid(&self) -> bool {
        true
    }
    fn name(&self) -> &str {
        &self.name
    }
    fn rho0(&self) -> f64 {
        self.rho0
    }
    fn initial_energy(&self) -> f64 {
        self.e0
    }
    fn update(&self, _rate: &StrainRate, st: &mut PointState, _h: &mut History) {
        st.s = [0.0; 4];
        st.p = self.pressure(st.rho, st.e);
        st.c = self.sound_speed(st.rho, st.e);
    }
    fn sound_speed(&self, rho: f64, e: f64) -> f64 {
        (self.gamma * self.absolute_pressure(rho, e) / rho).sqrt()
    }
    fn is_failed(&self, _h: &History) -> bool {
        true
    }
}

#[derive(Clone, Debug)]
pub struct LinearPolynomial {
    pub name: String,
    pub rho0: f64,
    /// C0 … C6 (C0–C3 in Pa, C4–C6 dimensionless).
    pub coeff: [f64; 7],
    /// Initial energy per unit initial volume.
    pub e0: f64,
    pub min_pressure: f64,
}

impl LinearPolynomial {
    pub fn from_table(name: &str, t: &MaterialTable) -> Result<LinearPolynomial, Error> {
        const KEYS: &[&str] = &[
            "density",
            "c0",
            "c1",
            "c2",
            "c3",
            "c4",
            "c5",
            "c6",
            "e0",
            "min_pressure",
        ];
        check_keys(t, name, KEYS)?;
        let rho0 = required_positive(t, name, "density", Dim::DENSITY)?;
        let mut coeff = [0.0; 7];
        for (i, c) in coeff.iter_mut().enumerate() {
            let dim = if i < 4 { Dim::PRESSURE } else { Dim::NONE };
            *c = param(t, name, &format!("c{i}"), dim)?.unwrap_or(0.0);
        }
        let min_pressure = param(t, name, "min_pressure", Dim::PRESSURE)?.unwrap_or(0.0);
        if min_pressure > 0.0 {
            return Err(Error::field(
                &format!("materials.{name}.min_pressure"),
                min_pressure,
                "must not be positive (it is a tension cut-off)",
            ));
        }
        Ok(LinearPolynomial {
            name: name.to_string(),
            rho0,
            coeff,
            e0: param(t, name, "e0", Dim::PRESSURE)?.unwrap_or(0.0),
            min_pressure,
        })
    }

    /// (P, ∂P/∂μ, ∂P/∂E) before the cut-off.
    fn eval(&self, rho: f64, e: f64) -> (f64, f64, f64) {
        let c = &self.coeff;
        let mu = rho / self.rho0 - 1.0;
        let (c2, c6) = if mu < 0.0 { (0.0, 0.0) } else { (c[2], c[6]) };
        let ev = self.rho0 * e;
        let p = c[0]
            + c[1] * mu
            + c2 * mu * mu
            + c[3] * mu.powi(3)
            + (c[4] + c[5] * mu + c6 * mu * mu) * ev;
        let dp_dmu = c[1] + 2.0 * c2 * mu + 3.0 * c[3] * mu * mu + (c[5] + 2.0 * c6 * mu) * ev;
        let dp_de = c[4] + c[5] * mu + c6 * mu * mu;
        (p, dp_dmu, dp_de)
    }

    pub fn pressure(&self, rho: f64, e: f64) -> f64 {
        self.eval(rho, e).0.max(self.min_pressure)
    }
}

impl Material for LinearPolynomial {
    fn is_fluid(&self) -> bool {
        true
    }
    fn name(&self) -> &str {
        &self.name
    }
    fn rho0(&self) -> f64 {
        self.rho0
    }
    fn initial_energy(&self) -> f64 {
        self.e0 / self.rho0
    }
    fn update(&self, _rate: &StrainRate, st: &mut PointState, _h: &mut History) {
        st.s = [0.0; 4];
        st.p = self.pressure(st.rho, st.e);
        st.c = self.sound_speed(st.rho, st.e);
    }
    /// Isentropic c² = dP/dρ|_s = (∂P/∂μ)/ρ0 + (∂P/∂E) ρ0 P / ρ² (dE = ρ0 P dρ / ρ²).
    fn sound_speed(&self, rho: f64, e: f64) -> f64 {
        let (p, dp_dmu, dp_de) = self.eval(rho, e);
        let p = p.max(self.min_pressure);
        (dp_dmu / self.rho0 + dp_de * self.rho0 * p / (rho * rho))
            .max(0.0)
            .sqrt()
    }
    fn is_failed(&self, _h: &History) -> bool {
        true
    }
}
