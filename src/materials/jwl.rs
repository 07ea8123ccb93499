//! JWL detonation products with programmed burn (seed paper eq. 18; LS-DYNA
//! HIGH_EXPLOSIVE_BURN + EOS_JWL).
//!
//! P_JWL = A (1 − ω/(R1 V)) e^(−R1 V) + B (1 − ω/(R2 V)) e^(−R2 V) + ω E / V with V = ρ0/ρ and
//! E = ρ0 e the energy per unit initial volume. The pressure is F · P_JWL, clamped at ≥ 0
//! (products carry no tension), and the deviatoric stress is zero. The burn fraction F is
//! monotone: F = max(F_old, F1, F2) with the programmed term
//! F1 = clamp((t − t_l) D / (ramp · h), 0, 1), t_l = delay + min_k |x − x_k| / D, and the
//! volumetric term F2 = clamp((1 − V) / (1 − V_CJ), 0, 1) (LS-DYNA's default, BETA = 0; turn it off
//! with `volumetric_burn = false`). F2 lights explosive that the products compress ahead of the
//! programmed front, which otherwise (at p = 0) is squeezed and then lit above P_CJ.

use super::cj::{cj_state, CjState};
use super::{
    check_keys, optional_bool, param, required_positive, History, InitContext, Material,
    PointState, StrainRate,
};
use crate::config::MaterialTable;
use crate::units::Dim;
use crate::Error;

/// Relative difference between D_CJ and the configured D beyond which we warn.
pub const CJ_WARN: f64 = 0.05;

/// The JWL products' equation of state in relative volume V and energy per initial volume E.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct JwlEos {
    pub a: f64,
    pub b: f64,
    pub r1: f64,
    pub r2: f64,
    pub omega: f64,
}

impl JwlEos {
    /// The cold (energy-independent) part f(V).
    pub fn cold(&self, v: f64) -> f64 {
        let w = self.omega;
        self.a * (1.0 - w / (self.r1 * v)) * (-self.r1 * v).exp()
            + self.b * (1.0 - w / (self.r2 * v)) * (-self.r2 * v).exp()
    }
    /// df/dV.
    pub fn cold_slope(&self, v: f64) -> f64 {
        let w = self.omega;
        let term =
            |amp: f64, r: f64| amp * (-r * v).exp() * (w / (r * v * v) - r * (1.0 - w / (r * v)));
        term(self.a, self.r1) + term(self.b, self.r2)
    }
    pub fn pressure(&self, v: f64, e_vol: f64) -> f64 {
        self.cold(v) + self.omega * e_vol / v
    }
    /// Isentrope slope (∂P/∂V)_s = ∂P/∂V|_E − P ∂P/∂E|_V, using dE = −P dV.
    pub fn isentrope_slope(&self, v: f64, e_vol: f64) -> f64 {
        let p = self.pressure(v, e_vol);
        self.cold_slope(v) - self.omega * e_vol / (v * v) - self.omega * p / v
    }
}

/// The history slots of an explosive particle.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct BurnState {
    pub lighting_time: f64,
    pub burn_fraction: f64,
    /// Length of travel over which F1 ramps from 0 to 1.
    pub burn_width: f64,
}

impl BurnState {
    pub fn from_history(h: &History) -> BurnState {
        BurnState {
            lighting_time: h[0],
            burn_fraction: h[1],
            burn_width: h[2],
        }
    }
    pub fn write(&self, h: &mut History) {
        h[0] = self.lighting_time;
        h[1] = self.burn_fraction;
        h[2] = self.burn_width;
    }
}

const NAMES: [&str; 3] = ["lighting_time", "burn_fraction", "burn_width"];

const KEYS: &[&str] = &[
    "density",
    "detonation_velocity",
    "a",
    "b",
    "r1",
    "r2",
    "omega",
    "e0",
    "cj_pressure",
    "burn_ramp",
    "volumetric_burn",
];

#[derive(Clone, Debug)]
pub struct Jwl {
    pub name: String,
    pub rho0: f64,
    /// Configured detonation velocity (drives the programmed burn).
    pub detonation_velocity: f64,
    pub eos: JwlEos,
    /// Detonation energy per unit initial volume.
    pub e0: f64,
    /// Burn ramp length in smoothing lengths.
    pub burn_ramp: f64,
    pub volumetric_burn: bool,
    /// CJ state implied by the JWL, ρ0 and E0.
    pub cj: CjState,
    warnings: Vec<String>,
}

impl Jwl {
    pub fn from_table(name: &str, t: &MaterialTable) -> Result<Jwl, Error> {
        check_keys(t, name, KEYS)?;
        let pos = |key: &str, dim: Dim| required_positive(t, name, key, dim);
        let rho0 = pos("density", Dim::DENSITY)?;
        let d = pos("detonation_velocity", Dim::VELOCITY)?;
        let eos = JwlEos {
            a: pos("a", Dim::PRESSURE)?,
            b: pos("b", Dim::PRESSURE)?,
            r1: pos("r1", Dim::NONE)?,
            r2: pos("r2", Dim::NONE)?,
            omega: pos("omega", Dim::NONE)?,
        };
        let e0 = pos("e0", Dim::PRESSURE)?;
        let burn_ramp = match param(t, name, "burn_ramp", Dim::NONE)? {
            None => 1.0,
            Some(v) if v > 0.0 => v,
            Some(v) => {
                return Err(Error::field(
                    &format!("materials.{name}.burn_ramp"),
                    v,
                    "must be positive (smoothing lengths)",
                ))
            }
        };
        let volumetric_burn = optional_bool(t, name, "volumetric_burn", true)?;
        let cj = cj_state(&eos, rho0, e0)
            .map_err(|msg| Error::field(&format!("materials.{name}"), "JWL", &msg))?;
        let mut warnings = Vec::new();
        let rel = (cj.d - d) / d;
        if rel.abs() > CJ_WARN {
            warnings.push(format!(
                "materials.{name}: the JWL with density and e0 implies D_CJ = {:.0} m/s ({:+.1} % from detonation_velocity = {d:.0} m/s), \
                 P_CJ = {:.2} GPa, V_CJ = {:.4}; the burn front runs at the configured D",
                cj.d,
                100.0 * rel,
                cj.p * 1e-9,
                cj.v
            ));
        }
        if let Some(pcj) = param(t, name, "cj_pressure", Dim::PRESSURE)? {
            let rel = (pcj - cj.p) / cj.p;
            if rel.abs() > CJ_WARN {
                warnings.push(format!(
                    "materials.{name}.cj_pressure = {:.2} GPa differs by {:+.0} % from the P_CJ = {:.2} GPa the JWL implies; \
                     it is not used (the pressure comes from the JWL)",
                    pcj * 1e-9,
                    100.0 * rel,
                    cj.p * 1e-9
                ));
            }
        }
        Ok(Jwl {
            name: name.to_string(),
            rho0,
            detonation_velocity: d,
            eos,
            e0,
            burn_ramp,
            volumetric_burn,
            cj,
            warnings,
        })
    }

    /// Lighting time at a point: the hole's delay plus the travel time from the nearest
    /// detonation point at the configured D; lit at t = 0 without a hole.
    pub fn lighting_time(&self, ctx: &InitContext) -> f64 {
        match ctx.hole {
            None => 0.0,
            Some(hole) => {
                let r = hole
                    .detonation_points
                    .iter()
                    .map(|k| (ctx.position[0] - k[0]).hypot(ctx.position[1] - k[1]))
                    .fold(f64::INFINITY, f64::min);
                hole.delay + r / self.detonation_velocity
            }
        }
    }

    /// Burn fraction at time t for relative volume v.
    pub fn burn_fraction(&self, burn: &BurnState, time: f64, v: f64) -> f64 {
        // A zero ramp width (no smoothing length) is a step at t_l.
        let width = burn.burn_width.max(f64::MIN_POSITIVE);
        let programmed =
            ((time - burn.lighting_time) * self.detonation_velocity / width).clamp(0.0, 1.0);
        let volumetric = if self.volumetric_burn {
            ((1.0 - v) / (1.0 - self.cj.v)).clamp(0.0, 1.0)
        } else {
            0.0
        };
        burn.burn_fraction.max(programmed).max(volumetric)
    }
}

impl Material for Jwl {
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
    fn init_history(&self, ctx: &InitContext) -> History {
        let mut h = [0.0; super::HISTORY];
        BurnState {
            lighting_time: self.lighting_time(ctx),
            burn_fraction: 0.0,
            burn_width: self.burn_ramp * ctx.smoothing_length,
        }
        .write(&mut h);
        h
    }
    fn update(&self, _rate: &StrainRate, st: &mut PointState, history: &mut History) {
        let mut burn = BurnState::from_history(history);
        let v = self.rho0 / st.rho;
        burn.burn_fraction = self.burn_fraction(&burn, st.time, v);
        let e_vol = self.rho0 * st.e;
        st.p = (burn.burn_fraction * self.eos.pressure(v, e_vol)).max(0.0);
        st.s = [0.0; 4];
        st.c = self.sound_speed(st.rho, st.e);
        burn.write(history);
    }
    fn history_names(&self) -> &'static [&'static str] {
        &NAMES
    }
    /// The fully burnt products' sound speed, c² = −V² (∂P/∂V)_s / ρ0, also before the burn so
    /// that the time step is ready for the detonation.
    fn sound_speed(&self, rho: f64, e: f64) -> f64 {
        let v = self.rho0 / rho;
        let c2 = -v * v * self.eos.isentrope_slope(v, self.rho0 * e) / self.rho0;
        c2.max(0.0).sqrt()
    }
    fn is_failed(&self, history: &History) -> bool {
        BurnState::from_history(history).burn_fraction > 0.0
    }
    fn warnings(&self) -> Vec<String> {
        self.warnings.clone()
    }
}
