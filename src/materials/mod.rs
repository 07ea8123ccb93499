//! Material models. Each model owns the meaning of its per-particle history slots and is
//! reached through one [`Material`] trait object per material id, so the physics loop never
//! switches on material kinds.
//!
//! Contract with the solver, per particle and step:
//! 1. the solver advances density (continuity) and specific internal energy (work of the old
//!    stress plus viscous heating), and rotates the deviatoric stress by the Jaumann spin term;
//! 2. [`Material::update`] then adds the constitutive increment for the strain rate over `dt`,
//!    applies plasticity/damage/burn, and sets pressure and sound speed.
//!
//! Energy: the specific internal energy `e` includes the explosive's detonation energy from
//! the start ([`Material::initial_energy`]), so there is no separate chemical-energy account:
//! total energy = kinetic + internal (Σ m e) is what the solver conserves. The programmed burn
//! only releases that energy as pressure (p = F · P_JWL); it never adds energy.
//!
//! Material order: [`material_names`] is the canonical order of material ids (the distinct
//! materials of the scene's regions, in region order); `Layout::materials` and [`build_all`]
//! follow it.

mod cj;
mod elastic;
mod elastic_constants;
mod fracture;
mod gas;
mod jh2;
mod jwl;
mod plastic_kinematic;
mod tensor;

#[cfg(test)]
mod gas_tests;
#[cfg(test)]
mod jh2_tests;
#[cfg(test)]
mod jwl_tests;
#[cfg(test)]
mod plastic_kinematic_tests;
#[cfg(test)]
mod point_driver;
#[cfg(test)]
mod registry_tests;

pub use cj::{cj_state, hugoniot_min_volume, hugoniot_pressure, CjState};
pub use elastic::Elastic;
pub use elastic_constants::ElasticConstants;
pub use fracture::{
    max_principal, rayleigh_speed, with_tensile_failure, FlawModel, FlawState, TensileFailure,
    FLAW_KEYS,
};
pub use gas::{IdealGas, LinearPolynomial};
pub use jh2::{solve_mu_hel, BreakCause, HelState, Jh2, Jh2State};
pub use jwl::{BurnState, Jwl, JwlEos};
pub use plastic_kinematic::{KinematicState, PlasticKinematic};
pub use tensor::{deviatoric_rate, equivalent_rate, von_mises};

use crate::config::{Config, Hole, MaterialTable, Scene};
use crate::geometry::Point;
use crate::units::{Dim, Quantity};
use crate::Error;

/// Number of history slots per particle (damage, plastic strain, burn fraction, back stress …).
pub const HISTORY: usize = 10;
pub type History = [f64; HISTORY];

/// Plane-strain kinematics over one step: strain rate D (xx, yy, xy; D_zz = 0) and spin W_xy.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct StrainRate {
    pub d: [f64; 3],
    pub w: f64,
    pub dt: f64,
}

/// The mechanical state a material reads and writes.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct PointState {
    /// Current density (already advanced by the solver).
    pub rho: f64,
    /// Current specific internal energy (J/kg, already advanced by the solver).
    pub e: f64,
    /// Deviatoric stress (xx, yy, xy, zz); in: rotated old stress, out: new stress.
    pub s: [f64; 4],
    /// Pressure (out; positive in compression).
    pub p: f64,
    /// Sound speed (out), used for the time step and artificial viscosity.
    pub c: f64,
    /// Simulated time at the end of the step.
    pub time: f64,
}

/// What a material may need to initialise a particle's history.
#[derive(Clone, Copy, Debug)]
pub struct InitContext<'a> {
    /// The particle's global id (keys per-particle random properties such as rock flaws).
    pub id: u64,
    /// The particle's volume per unit thickness (m²).
    pub volume: f64,
    pub position: Point,
    /// The hole the particle's region belongs to (charge regions).
    pub hole: Option<&'a Hole>,
    pub smoothing_length: f64,
}

pub trait Material: Send + Sync {
    fn name(&self) -> &str;
    /// Reference density.
    fn rho0(&self) -> f64;
    /// Specific internal energy at the start (e.g. detonation energy of an explosive).
    fn initial_energy(&self) -> f64 {
        0.0
    }
    /// History at the start of the run.
    fn init_history(&self, _ctx: &InitContext) -> History {
        [0.0; HISTORY]
    }
    /// Constitutive update over one step (see the module contract).
    fn update(&self, rate: &StrainRate, state: &mut PointState, history: &mut History);
    /// Names of the history slots written to snapshots, in slot order.
    fn history_names(&self) -> &'static [&'static str] {
        &[]
    }
    /// Sound speed for a state (also used before the first update).
    fn sound_speed(&self, rho: f64, e: f64) -> f64;
    /// Shear wave speed (for absorbing boundaries; zero for fluids).
    fn shear_wave_speed(&self, _rho: f64, _e: f64) -> f64 {
        0.0
    }
    /// Whether the material is a fluid (explosive and its products, air): its particles spread
    /// out as it expands, and their smoothing length may follow the density
    /// (`run.fluid_h = "density"`).
    fn is_fluid(&self) -> bool {
        false
    }
    /// Whether a particle is broken or gaseous: it then bears no tension in the artificial
    /// stress and damage maps (cracks, detonation products).
    fn is_failed(&self, _history: &History) -> bool {
        false
    }
    /// Notes found while building the model (parameter sets that are legal but questionable,
    /// e.g. a JWL whose CJ velocity is far from the configured D). The caller prints them.
    fn warnings(&self) -> Vec<String> {
        Vec::new()
    }
}

/// Read a parameter as an SI quantity from a material table.
pub fn param(
    table: &MaterialTable,
    material: &str,
    key: &str,
    dim: Dim,
) -> Result<Option<f64>, Error> {
    let field = format!("materials.{material}.{key}");
    match table.get(key) {
        None => Ok(None),
        Some(v) => {
            let q: Quantity = v
                .clone()
                .try_into()
                .map_err(|e| Error::field(&field, v, &format!("is not a quantity: {e}")))?;
            q.si(&field, dim).map(Some)
        }
    }
}

/// A required parameter.
pub fn required(table: &MaterialTable, material: &str, key: &str, dim: Dim) -> Result<f64, Error> {
    param(table, material, key, dim)?.ok_or_else(|| {
        Error::field(
            &format!("materials.{material}.{key}"),
            "(missing)",
            "is required",
        )
    })
}

/// A required, strictly positive parameter.
pub fn required_positive(
    table: &MaterialTable,
    material: &str,
    key: &str,
    dim: Dim,
) -> Result<f64, Error> {
    let v = required(table, material, key, dim)?;
    if v > 0.0 {
        Ok(v)
    } else {
        Err(Error::field(
            &format!("materials.{material}.{key}"),
            v,
            "must be positive",
        ))
    }
}

/// An optional true/false switch.
pub fn optional_bool(
    table: &MaterialTable,
    material: &str,
    key: &str,
    default: bool,
) -> Result<bool, Error> {
    match table.get(key) {
        None => Ok(default),
        Some(v) => v.as_bool().ok_or_else(|| {
            Error::field(
                &format!("materials.{material}.{key}"),
                v,
                "must be true or false",
            )
        }),
    }
}

/// Reject keys a model does not know.
pub fn check_keys(table: &MaterialTable, material: &str, known: &[&str]) -> Result<(), Error> {
    for k in table.keys() {
        if k != "model" && !known.contains(&k.as_str()) {
            return Err(Error::field(
                &format!("materials.{material}.{k}"),
                &table[k],
                &format!(
                    "is not a parameter of this model (known: model, {})",
                    known.join(", ")
                ),
            ));
        }
    }
    Ok(())
}

/// Build the model a material table names with its `model` key.
pub fn from_table(name: &str, table: &MaterialTable) -> Result<Box<dyn Material>, Error> {
    let model = table.get("model").and_then(|v| v.as_str()).ok_or_else(|| {
        Error::field(
            &format!("materials.{name}.model"),
            "(missing)",
            "is required",
        )
    })?;
    Ok(match model {
        "elastic" => Box::new(Elastic::from_table(name, table)?),
        "jh2" => Box::new(Jh2::from_table(name, table)?),
        "jwl" => Box::new(Jwl::from_table(name, table)?),
        "plastic_kinematic" => Box::new(PlasticKinematic::from_table(name, table)?),
        "ideal_gas" => Box::new(IdealGas::from_table(name, table)?),
        "linear_polynomial" => Box::new(LinearPolynomial::from_table(name, table)?),
        other => {
            return Err(Error::field(
                &format!("materials.{name}.model"),
                other,
                &format!("is not a known model ({})", MODELS.join(", ")),
            ))
        }
    })
}

/// The model names `from_table` knows.
pub const MODELS: &[&str] = &[
    "elastic",
    "jh2",
    "jwl",
    "plastic_kinematic",
    "ideal_gas",
    "linear_polynomial",
];

/// The canonical material order: the distinct materials of the scene's regions, in region
/// order. Material ids (`Layout::material`) index this list.
pub fn material_names(scene: &Scene) -> Vec<String> {
    let mut names: Vec<String> = Vec::new();
    for r in &scene.regions {
        if !names.contains(&r.material) {
            names.push(r.material.clone());
        }
    }
    names
}

/// Build every material the scene uses, indexed by material id (see [`material_names`]).
pub fn build_all(config: &Config) -> Result<Vec<Box<dyn Material>>, Error> {
    material_names(&config.scene)
        .iter()
        .map(|name| {
            let table = config
                .materials
                .get(name)
                .ok_or_else(|| Error::UnknownMaterial(name.to_string()))?;
            from_table(name, table)
        })
        .collect()
}
