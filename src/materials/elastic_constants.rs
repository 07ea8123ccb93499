//! Isotropic elastic constants from any two of Young's modulus E, shear modulus G and
//! Poisson's ratio ν. Three given values must agree within 2 %: an over-determined set that
//! contradicts itself is an error naming what each pair implies (the seed paper's PVC table).

use super::param;
use crate::config::MaterialTable;
use crate::units::Dim;
use crate::Error;

/// Relative tolerance for an over-determined (E, G, ν) set.
pub const CONSISTENCY_TOLERANCE: f64 = 0.02;

#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ElasticConstants {
    pub youngs: f64,
    pub shear: f64,
    pub poisson: f64,
    pub bulk: f64,
}

fn gpa(x: f64) -> String {
    format!("{:.4} GPa", x * 1e-9)
}

impl ElasticConstants {
    fn from_e_nu(e: f64, nu: f64) -> ElasticConstants {
        ElasticConstants {
            youngs: e,
            shear: e / (2.0 * (1.0 + nu)),
            poisson: nu,
            bulk: e / (3.0 * (1.0 - 2.0 * nu)),
        }
    }

    /// Read `youngs_modulus`, `shear_modulus`, `poisson_ratio` (any two, or all three if
    /// consistent) from a material table.
    pub fn from_table(t: &MaterialTable, material: &str) -> Result<ElasticConstants, Error> {
        let e = param(t, material, "youngs_modulus", Dim::PRESSURE)?;
        let g = param(t, material, "shear_modulus", Dim::PRESSURE)?;
        let nu = param(t, material, "poisson_ratio", Dim::NONE)?;
        let field = format!("materials.{material}");
        let c = match (e, g, nu) {
            (Some(e), Some(g), Some(nu)) => {
                let e_from_g_nu = 2.0 * g * (1.0 + nu);
                let g_from_e_nu = e / (2.0 * (1.0 + nu));
                let nu_from_e_g = e / (2.0 * g) - 1.0;
                if ((e - e_from_g_nu) / e).abs() > CONSISTENCY_TOLERANCE {
                    return Err(Error::field(
                        &field,
                        format!(
                            "youngs_modulus = {}, shear_modulus = {}, poisson_ratio = {nu}",
                            gpa(e),
                            gpa(g)
                        ),
                        &format!(
                            "the three elastic constants disagree by more than {} %: (G, ν) imply E = {}, \
                             (E, ν) imply G = {}, (E, G) imply ν = {nu_from_e_g:.4}; give only the two you trust",
                            CONSISTENCY_TOLERANCE * 100.0,
                            gpa(e_from_g_nu),
                            gpa(g_from_e_nu)
                        ),
                    ));
                }
                Self::from_e_nu(e, nu)
            }
            (Some(e), None, Some(nu)) => Self::from_e_nu(e, nu),
            (None, Some(g), Some(nu)) => Self::from_e_nu(2.0 * g * (1.0 + nu), nu),
            (Some(e), Some(g), None) => Self::from_e_nu(e, e / (2.0 * g) - 1.0),
            _ => {
                return Err(Error::field(
                    &field,
                    "elastic constants",
                    "give two of youngs_modulus, shear_modulus, poisson_ratio",
                ))
            }
        };
        if !(c.youngs > 0.0 && c.shear > 0.0 && c.poisson > -1.0 && c.poisson < 0.5) {
            return Err(Error::field(
                &field,
                format!(
                    "E = {}, G = {}, ν = {}",
                    gpa(c.youngs),
                    gpa(c.shear),
                    c.poisson
                ),
                "needs E > 0, G > 0 and -1 < ν < 0.5",
            ));
        }
        Ok(c)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn table(text: &str) -> MaterialTable {
        toml::from_str(text).unwrap()
    }

    #[test]
    fn pairs_imply_the_same_constants() {
        // E = 2G(1+ν), K = E/(3(1-2ν)): G = 3.2 GPa, ν = 0.32 → E = 8.448 GPa, K = 7.8222 GPa.
        let from_g_nu = ElasticConstants::from_table(
            &table("shear_modulus = \"3.2 GPa\"\npoisson_ratio = 0.32"),
            "pvc",
        )
        .unwrap();
        assert!((from_g_nu.youngs - 8.448e9).abs() < 1.0);
        assert!((from_g_nu.bulk - 8.448e9 / 1.08).abs() < 1.0);
        let from_e_g = ElasticConstants::from_table(
            &table("youngs_modulus = \"8.448 GPa\"\nshear_modulus = \"3.2 GPa\""),
            "pvc",
        )
        .unwrap();
        assert!((from_e_g.poisson - 0.32).abs() < 1e-12);
        assert!((from_e_g.bulk - from_g_nu.bulk).abs() < 1e-3 * from_g_nu.bulk);
    }

    #[test]
    fn paper_table_3_is_rejected_naming_the_implied_values() {
        let t =
            table("youngs_modulus = \"43 GPa\"\nshear_modulus = \"3.2 GPa\"\npoisson_ratio = 0.32");
        let msg = ElasticConstants::from_table(&t, "pvc")
            .unwrap_err()
            .to_string();
        for part in [
            "43.0000 GPa",
            "3.2000 GPa",
            "0.32",
            "E = 8.4480 GPa",
            "G = 16.2879 GPa",
        ] {
            assert!(msg.contains(part), "{msg} lacks {part}");
        }
    }

    #[test]
    fn consistent_triple_within_two_percent_is_accepted() {
        let t = table(
            "youngs_modulus = \"8.5 GPa\"\nshear_modulus = \"3.2 GPa\"\npoisson_ratio = 0.32",
        );
        assert!(ElasticConstants::from_table(&t, "pvc").is_ok());
    }
}
