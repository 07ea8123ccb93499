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

pub use forces::{forces, ForcesOut};
pub use kinematics::{kinematics, kinematics_shifted, Gradient, KinematicsOut};

use crate::config::{RunConfig, SphParams};
use crate::isa::Isa;

/// Coefficients of the pair terms and the instruction set their loops run with.
#[derive(Clone, Copy, Debug)]
pub struct PairParams {
    pub sph: SphParams,
    /// Instruction set of the pair loops (the results do not depend on it).
    pub isa: Isa,
}

impl PairParams {
    pub fn from_run(run: &RunConfig) -> PairParams {
        PairParams {
            sph: run.sph,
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
