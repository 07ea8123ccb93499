//! Unit tests of the material options' cards: each option of configs/materials.toml's models
//! that changes a card (tensile erosion, efmin, programmed burn only, burn ramp, Cowper–Symonds,
//! failure strain, the linear polynomial EOS, absolute gas pressure, linear elasticity).

use super::deck_reader::*;
use super::*;
use crate::parallel::Serial;

/// The tiny scene filled with variants of the default materials, defined in the config.
const VARIANTS: &str = r#"
[fill]
rock = "rock_pf"
tube = "pvc_cs"
explosive = "emulsion_pb"
gap = "gas_poly"

[materials.rock_pf]
model = "jh2"
density = "2773 kg/m^3"
shear_modulus = "24.9 GPa"
k1 = "47.2 GPa"
hel = "4.5 GPa"
a = 1.44
n = 0.78
c = 0.005
b = 0.48
m = 0.78
sfmax = 0.20
t = "48 MPa"
d1 = 0.005
d2 = 0.70
beta = 1.0
eps0 = "1 1/s"
fs = -1.0
efmin = 0.01
tensile_failure = "pressure_floor"

[materials.pvc_cs]
model = "plastic_kinematic"
density = "1430 kg/m^3"
shear_modulus = "3.2 GPa"
poisson_ratio = 0.32
yield_stress = "61.7 MPa"
cs_c = "1e4 1/s"
cs_p = 4.0
failure_strain = 0.5

[materials.emulsion_pb]
model = "jwl"
density = "1200 kg/m^3"
detonation_velocity = "4900 m/s"
a = "326 GPa"
b = "5.81 GPa"
r1 = 5.81
r2 = 1.56
omega = 0.57
e0 = "2.67 GPa"
volumetric_burn = false
burn_ramp = 2.0

[materials.gas_poly]
model = "linear_polynomial"
density = "1.225 kg/m^3"
c0 = "0.01 MPa"
c1 = "0.2 MPa"
c4 = 0.4
c5 = 0.4
e0 = "0.25 MPa"
"#;

/// The deck of `config`'s materials on one particle each (no layout needed for the cards).
fn material_deck(cfg: &Config) -> (String, Vec<String>) {
    let layout = one_per_material(cfg, 2e-3, 0.05);
    let materials = layout.materials.clone();
    let all = gather(&Serial, &layout);
    (keyword_text(&all, &materials, cfg).unwrap(), materials)
}

/// The tiny config with its `[fill]` table replaced by `fill` (and materials added).
fn tiny_with(fill: &str) -> Config {
    let text = tiny_text();
    let start = text.find("[fill]").unwrap();
    let end = start + text[start..].find("\n\n").unwrap();
    config_from(&format!("{}{}{}", &text[..start], fill, &text[end..]))
}

#[test]
fn material_options_map_to_their_fields() {
    let cfg = tiny_with(VARIANTS);
    let (text, materials) = material_deck(&cfg);
    let deck = read_deck(&text);
    let mid = |name: &str| materials.iter().position(|m| m == name).unwrap() as i64 + 1;
    let mat = |keyword: &str, name: &str| -> &Keyword {
        deck.iter()
            .find(|k| k.name == keyword && k.int(0, "mid") == mid(name))
            .unwrap()
    };
    // JH-2: tensile erosion is FS < 0; the HEL pressure is eq. 16's without p_hel.
    let rock = mat("MAT_JOHNSON_HOLMQUIST_CERAMICS", "rock_pf");
    assert_eq!(rock.real(2, "fs"), -1.0);
    let jh2 = crate::materials::Jh2::from_table("rock_pf", &cfg.materials["rock_pf"]).unwrap();
    assert!(close(rock.real(1, "phel"), jh2.derived_hel.pressure, 1e-5));
    assert!(text.contains("not mapped: efmin = 0.01"));
    assert!(!text.contains("tensile_failure = \"flaws\""));
    // JWL: programmed burn only is BETA = 2; the ramp is named as not mapped.
    assert_eq!(
        mat("MAT_HIGH_EXPLOSIVE_BURN", "emulsion_pb").real(0, "beta"),
        2.0
    );
    assert!(text.contains("not mapped: burn_ramp = 2 h"));
    // PVC: Cowper–Symonds C, P and the failure strain.
    let pvc = mat("MAT_PLASTIC_KINEMATIC", "pvc_cs");
    assert_eq!((pvc.real(1, "src"), pvc.real(1, "srp")), (1e4, 4.0));
    assert_eq!((pvc.real(1, "fs"), pvc.real(1, "vp")), (0.5, 0.0));
    // Linear polynomial: C0..C6 and E0 as given, PC the default cut-off 0.
    let gas = mat("MAT_NULL", "gas_poly");
    assert_eq!(gas.real(0, "pc"), 0.0);
    let poly = deck
        .iter()
        .find(|k| k.name == "EOS_LINEAR_POLYNOMIAL" && k.int(0, "eosid") == mid("gas_poly"))
        .unwrap();
    let c: Vec<f64> = (0..7).map(|i| poly.real(0, &format!("c{i}"))).collect();
    assert_eq!(c, vec![1e4, 2e5, 0.0, 0.0, 0.4, 0.4, 0.0]);
    assert_eq!((poly.real(1, "e0"), poly.real(1, "v0")), (2.5e5, 1.0));

    // Linear elastic rock (E, PR from K, G) and an ideal gas in absolute pressure.
    let cfg = tiny_with(
        "[fill]\nrock = \"elastic_granite\"\ntube = \"pvc\"\nexplosive = \"emulsion\"\n\
         gap = \"air_abs\"\n\n[materials.air_abs]\nmodel = \"ideal_gas\"\n\
         density = \"1.225 kg/m^3\"\ngamma = 1.4\npressure = \"0.1 MPa\"\ngauge = false\n",
    );
    let (text, materials) = material_deck(&cfg);
    let deck = read_deck(&text);
    let mid = |name: &str| materials.iter().position(|m| m == name).unwrap() as i64 + 1;
    let elastic = one(&deck, "MAT_ELASTIC");
    assert_eq!(elastic.int(0, "mid"), mid("elastic_granite"));
    let (k, g) = (47.2e9, 24.9e9);
    assert!(close(
        elastic.real(0, "e"),
        9.0 * k * g / (3.0 * k + g),
        1e-6
    ));
    assert!(close(
        elastic.real(0, "pr"),
        (3.0 * k - 2.0 * g) / (6.0 * k + 2.0 * g),
        1e-6
    ));
    let gas = deck
        .iter()
        .find(|k| k.name == "MAT_NULL" && k.int(0, "mid") == mid("air_abs"))
        .unwrap();
    assert_eq!(gas.real(0, "pc"), 0.0);
    let poly = one(&deck, "EOS_LINEAR_POLYNOMIAL");
    assert_eq!(poly.real(0, "c0"), 0.0);
    assert!(close(poly.real(1, "e0"), 1e5 / 0.4, 1e-6));
    // Every material's part still has a section and its material.
    let parts = all(&deck, "PART");
    assert_eq!(parts.len(), materials.len());
    assert_eq!(all(&deck, "SECTION_SPH").len(), materials.len());
}
