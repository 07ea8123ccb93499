//! The SPH pair sums, written once: kinematics (velocity gradient → continuity, strain rate,
//! spin, stress power, in `kinematics`) and forces (momentum with the full Cauchy stress,
//! artificial viscosity, artificial stress, XSPH, viscous heating, in `forces`), both run by the
//! one pair pass of `pair_pass`. They read owned + halo slices and know nothing of ranks; every
//! particle sums over its neighbours in the list's (global id) order.

mod forces;
mod kinematics;
mod pair_pass;
#[cfg(test)]
mod tests;

pub use forces::{forces, forces_of, ForcesOut};
pub use kinematics::{
    kinematics, kinematics_at_level, kinematics_shifted, Gradient, KinematicsOut,
};

use crate::config::{RunConfig, SphParams};
use crate::isa::Isa;

/// Coefficients of the pair terms and the instruction set their loops run with.
#[derive(Clone, Copy, Debug)]
pub struct PairParams {
    pub sph: SphParams,
    /// Bit m set: material m is a fluid. Its particles keep the plain SPH velocity gradient
    /// when their partners have other smoothing lengths (their h follows the density, so
    /// nearly every fluid pair is mixed, and the renormalisation matrix of a spread-out gas
    /// particle is near singular).
    pub fluid_materials: u64,
    /// Instruction set of the pair loops (the results do not depend on it).
    pub isa: Isa,
}

impl PairParams {
    /// The same with the fluid bits of `materials` (by index) set when the fluids' h follows
    /// their density (`follow_density`); with fixed h every material keeps the mixed-h rule.
    pub fn with_fluids(
        mut self,
        materials: &[Box<dyn crate::materials::Material>],
        follow_density: bool,
    ) -> Self {
        if !follow_density {
            return self;
        }
        self.fluid_materials = materials
            .iter()
            .enumerate()
            .filter(|(m, mat)| *m < 64 && mat.is_fluid())
            .fold(0, |bits, (m, _)| bits | 1 << m);
        self
    }

    /// Whether material `m` is a fluid (see `fluid_materials`).
    #[inline]
    pub fn is_fluid(&self, m: u16) -> bool {
        m < 64 && self.fluid_materials >> m & 1 == 1
    }

    pub fn from_run(run: &RunConfig) -> PairParams {
        PairParams {
            sph: run.sph,
            fluid_materials: 0,
            isa: Isa::best(),
        }
    }
}

/// The weight w_j = Z_j / (Z_i + Z_j) of particle j at the interface between two materials,
/// with Z = ρ c the acoustic impedance. The pair's interface velocity is the acoustic
/// (Riemann) one, v* = w_i v_i + w_j v_j, and its interface stress σ* = w_j σ_i + w_i σ_j:
/// both follow the stiffer side for velocity and the softer side for stress, as across a
/// real interface. Between equal impedances w = ½ and the pair is an ordinary SPH pair.
#[inline]
fn interface_share(zi: f64, zj: f64) -> f64 {
    if zi + zj > 0.0 {
        zj / (zi + zj)
    } else {
        0.5
    }
}
