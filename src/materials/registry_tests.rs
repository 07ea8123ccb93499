//! The model registry, the canonical material order and the default materials file.

use super::*;
use crate::config::Config;
use std::path::Path;

pub const MATERIALS_TOML: &str = include_str!("../../configs/materials.toml");

/// A table of the default materials file with some keys replaced (`key = value` TOML lines).
pub fn default_table(name: &str, overrides: &str) -> MaterialTable {
    let all: toml::Table = toml::from_str(MATERIALS_TOML).unwrap();
    let mut t = all[name].as_table().unwrap().clone();
    let extra: toml::Table = toml::from_str(overrides).unwrap();
    for (k, v) in extra {
        t.insert(k, v);
    }
    t
}

#[test]
fn every_default_material_builds() {
    let all: toml::Table = toml::from_str(MATERIALS_TOML).unwrap();
    for (name, t) in &all {
        let m = from_table(name, t.as_table().unwrap()).unwrap_or_else(|e| panic!("{name}: {e}"));
        assert_eq!(m.name(), name);
        assert!(m.rho0() > 0.0);
        let c = m.sound_speed(m.rho0(), m.initial_energy());
        assert!(c.is_finite() && c > 0.0, "{name}: c = {c}");
    }
}

#[test]
fn unknown_keys_and_models_are_rejected_by_name() {
    let t = default_table("granite", "k4 = \"1 GPa\"");
    let msg = from_table("granite", &t).err().unwrap().to_string();
    assert!(msg.contains("materials.granite.k4"), "{msg}");
    let t = default_table("pvc", "model = \"johnson_cook\"");
    let msg = from_table("pvc", &t).err().unwrap().to_string();
    assert!(
        msg.contains("johnson_cook") && msg.contains("plastic_kinematic"),
        "{msg}"
    );
}

#[test]
fn wrong_units_are_rejected() {
    let t = default_table("emulsion", "detonation_velocity = \"4900 GPa\"");
    let msg = from_table("emulsion", &t).err().unwrap().to_string();
    assert!(msg.contains("detonation_velocity"), "{msg}");
}

#[test]
fn material_order_follows_the_regions() {
    // tiny.toml fills every region kind, the air gap included.
    let path = Path::new(env!("CARGO_MANIFEST_DIR")).join("configs/tiny.toml");
    let config = Config::load(&path).unwrap();
    let names = material_names(&config.scene);
    assert_eq!(names, ["granite", "emulsion", "pvc", "air"]);
    let built = build_all(&config).unwrap();
    let built_names: Vec<&str> = built.iter().map(|m| m.name()).collect();
    assert_eq!(built_names, names);
}

/// The absorbing boundary's shear impedance: √(G/ρ) from each solid's configured shear
/// modulus and density (PVC 1496 m/s, docs/materials.md), 0 for the explosive and the air.
#[test]
fn shear_wave_speeds_of_the_default_materials() {
    let all: toml::Table = toml::from_str(MATERIALS_TOML).unwrap();
    for (name, t) in &all {
        let t = t.as_table().unwrap();
        let m = from_table(name, t).unwrap();
        let rho = m.rho0();
        let want = match param(t, name, "shear_modulus", Dim::PRESSURE).unwrap() {
            Some(g) => (g / rho).sqrt(),
            None => 0.0,
        };
        let got = m.shear_wave_speed(rho, m.initial_energy());
        assert!(
            (got - want).abs() <= 1e-12 * want.max(1.0),
            "{name}: {got} vs {want}"
        );
    }
    let pvc = from_table("pvc", all["pvc"].as_table().unwrap()).unwrap();
    assert!((pvc.shear_wave_speed(1430.0, 0.0) - 1496.0).abs() < 1.0);
}
