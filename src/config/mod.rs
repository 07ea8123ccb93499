//! Scene and run configuration, read from TOML.
//!
//! The raw file structs (`*File`) mirror the TOML with units as strings and reject unknown
//! keys; [`Config::load`] resolves them into SI values and validates them, naming the field and
//! the value in every error.

mod describe;
mod digest;
mod grading;
mod holes;
mod output;
mod particles;
mod regions;
mod run;
mod scene;

pub use digest::{check_scene, digest, scene_record};
pub use grading::{Band, Grading, SizeField};
pub use output::{OutputConfig, OutputFile};

pub use run::{
    time_levels, Boundary, BoundaryKind, FluidH, FluidHMode, GaugeSpec, RunConfig, RunFile, Side,
    SphParams, DEFAULT_ARTIFICIAL_STRESS, DEFAULT_FLUID_H_MAX_RATIO, MAX_TIME_LEVEL,
};
pub use scene::{
    ChargeKind, Hole, LatticeKind, LayoutMethod, ParticleOptions, Region, RegionKind, Scene,
};

use crate::Error;
use serde::Deserialize;
use std::collections::BTreeMap;
use std::path::{Path, PathBuf};

/// A material's parameters as written: a TOML table the material models parse themselves.
pub type MaterialTable = toml::Table;

/// The whole config file as written.
#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ConfigFile {
    pub scene: scene::SceneMeta,
    pub domain: scene::DomainFile,
    pub particles: scene::ParticlesFile,
    #[serde(default)]
    pub charge: Option<scene::ChargeFile>,
    pub fill: scene::FillFile,
    #[serde(default)]
    pub holes: Vec<scene::HoleFile>,
    /// Material tables defined inline (override those of the materials file by name).
    #[serde(default)]
    pub materials: BTreeMap<String, MaterialTable>,
    #[serde(default)]
    pub run: Option<RunFile>,
    #[serde(default)]
    pub output: Option<OutputFile>,
}

/// A resolved, validated configuration.
#[derive(Clone, Debug)]
pub struct Config {
    /// The config file's text, stored with every output.
    pub text: String,
    pub path: PathBuf,
    pub scene: Scene,
    /// Material tables by name: those the scene uses, from the materials file and inline.
    pub materials: BTreeMap<String, MaterialTable>,
    pub run: RunConfig,
    pub output: OutputConfig,
}

impl Config {
    pub fn load(path: &Path) -> Result<Config, Error> {
        let text = std::fs::read_to_string(path).map_err(|source| Error::ConfigRead {
            path: path.to_path_buf(),
            source,
        })?;
        Config::from_text(&text, path)
    }

    /// Parse config text; `path` locates the materials file and names the config in errors.
    pub fn from_text(text: &str, path: &Path) -> Result<Config, Error> {
        let file: ConfigFile = toml::from_str(text).map_err(|source| Error::ConfigSyntax {
            path: path.to_path_buf(),
            source,
        })?;
        let scene = Scene::from_file(&file)?;
        let materials = load_materials(&file, path, &scene)?;
        // Each material's parameters are checked now, before any work is done with them.
        for (name, table) in &materials {
            crate::materials::from_table(name, table)?;
        }
        let run = RunConfig::from_file(file.run.as_ref(), &scene)?;
        let output = OutputConfig::from_file(file.output.as_ref())?;
        Ok(Config {
            text: text.to_string(),
            path: path.to_path_buf(),
            scene,
            materials,
            run,
            output,
        })
    }

    /// Reference density of a material the scene uses.
    pub fn density(&self, material: &str) -> Result<f64, Error> {
        let table = self
            .materials
            .get(material)
            .ok_or_else(|| Error::UnknownMaterial(material.to_string()))?;
        let field = format!("materials.{material}.density");
        let q: crate::units::Quantity = table
            .get("density")
            .ok_or_else(|| Error::field(&field, "(missing)", "is required"))?
            .clone()
            .try_into()
            .map_err(|e| Error::field(&field, "", &format!("{e}")))?;
        q.positive(&field, crate::units::Dim::DENSITY)
    }
}

/// The materials file (path from `scene.materials`, relative to the config), merged with inline
/// tables; only the materials the scene fills its regions with are kept, and each must exist.
fn load_materials(
    file: &ConfigFile,
    path: &Path,
    scene: &Scene,
) -> Result<BTreeMap<String, MaterialTable>, Error> {
    let mut all: BTreeMap<String, MaterialTable> = BTreeMap::new();
    if let Some(rel) = &file.scene.materials {
        let base = path.parent().unwrap_or(Path::new("."));
        let mpath = base.join(rel);
        let text = std::fs::read_to_string(&mpath).map_err(|e| {
            Error::field(
                "scene.materials",
                rel,
                &format!("cannot read {}: {e}", mpath.display()),
            )
        })?;
        let table: toml::Table = toml::from_str(&text).map_err(|source| Error::ConfigSyntax {
            path: mpath.clone(),
            source,
        })?;
        for (name, v) in table {
            match v {
                toml::Value::Table(t) => {
                    all.insert(name, t);
                }
                other => {
                    return Err(Error::NotAMaterial {
                        path: mpath.clone(),
                        name,
                        value: other.to_string(),
                    })
                }
            }
        }
    }
    for (name, t) in &file.materials {
        all.insert(name.clone(), t.clone());
    }
    let mut used = BTreeMap::new();
    for region in &scene.regions {
        let name = &region.material;
        let table = all.get(name).ok_or_else(|| {
            let known: Vec<&str> = all.keys().map(String::as_str).collect();
            Error::field(
                &format!("fill.{}", region.kind.key()),
                name,
                &format!("is not a defined material (defined: {})", known.join(", ")),
            )
        })?;
        used.insert(name.clone(), table.clone());
    }
    Ok(used)
}

#[cfg(test)]
mod tests;
