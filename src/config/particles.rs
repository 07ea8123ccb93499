//! The particle layout options of a scene: spacing, method, lattice, relaxation limits,
//! realisation and graded resolution (`[particles]`, `[particles.grading]`).

use super::grading::{Grading, GradingFile};
use crate::geometry::Point;
use crate::units::{Dim, Quantity};
use crate::Error;
use serde::Deserialize;

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ParticlesFile {
    pub spacing: Quantity,
    #[serde(default)]
    pub method: Option<String>,
    #[serde(default)]
    pub lattice: Option<String>,
    /// Relaxation stops when the largest move is below `tolerance` × spacing.
    #[serde(default)]
    pub tolerance: Option<f64>,
    #[serde(default)]
    pub max_iterations: Option<usize>,
    /// Layout realisation: 0 (default) anchors the lattice on the domain corner; n > 0 places
    /// it with a sub-spacing offset and a rotation drawn from n (generation/lattice.rs).
    #[serde(default)]
    pub realisation: Option<u32>,
    /// Graded resolution: finer spacing at the hole walls and along bands.
    #[serde(default)]
    pub grading: Option<GradingFile>,
}

#[derive(Clone, Copy, Debug, PartialEq, Eq, serde::Serialize)]
#[serde(rename_all = "lowercase")]
pub enum LayoutMethod {
    Lattice,
    Adaptive,
}

impl LayoutMethod {
    pub fn parse(s: &str, field: &str) -> Result<Self, Error> {
        match s {
            "lattice" | "conventional" => Ok(LayoutMethod::Lattice),
            "adaptive" => Ok(LayoutMethod::Adaptive),
            _ => Err(Error::field(
                field,
                s,
                "must be \"lattice\" or \"adaptive\"",
            )),
        }
    }
    pub fn name(self) -> &'static str {
        match self {
            LayoutMethod::Lattice => "lattice",
            LayoutMethod::Adaptive => "adaptive",
        }
    }
}

#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum LatticeKind {
    Square,
    Hex,
}

impl LatticeKind {
    pub fn parse(s: &str, field: &str) -> Result<Self, Error> {
        match s {
            "square" => Ok(LatticeKind::Square),
            "hex" | "hexagonal" => Ok(LatticeKind::Hex),
            _ => Err(Error::field(field, s, "must be \"square\" or \"hex\"")),
        }
    }
    pub fn name(self) -> &'static str {
        match self {
            LatticeKind::Square => "square",
            LatticeKind::Hex => "hex",
        }
    }
}

#[derive(Clone, Debug)]
pub struct ParticleOptions {
    pub spacing: f64,
    pub method: LayoutMethod,
    pub lattice: LatticeKind,
    pub tolerance: f64,
    pub max_iterations: usize,
    pub realisation: u32,
    /// Refinement zones (None: one spacing everywhere).
    pub grading: Option<Grading>,
}

impl ParticleOptions {
    /// Resolve and check `[particles]` for the domain `domain`.
    pub fn from_file(p: &ParticlesFile, domain: (Point, Point)) -> Result<ParticleOptions, Error> {
        let spacing = p.spacing.positive("particles.spacing", Dim::LENGTH)?;
        let method = LayoutMethod::parse(
            p.method.as_deref().unwrap_or("adaptive"),
            "particles.method",
        )?;
        let lattice =
            LatticeKind::parse(p.lattice.as_deref().unwrap_or("hex"), "particles.lattice")?;
        let tolerance = p.tolerance.unwrap_or(1e-3);
        if !(tolerance.is_finite() && tolerance > 0.0) {
            return Err(Error::field(
                "particles.tolerance",
                tolerance,
                "must be a positive number",
            ));
        }
        let max_iterations = p.max_iterations.unwrap_or(1000);
        if max_iterations == 0 {
            return Err(Error::field(
                "particles.max_iterations",
                0,
                "must be at least 1",
            ));
        }
        let particles = ParticleOptions {
            spacing,
            method,
            lattice,
            tolerance,
            max_iterations,
            realisation: p.realisation.unwrap_or(0),
            grading: p
                .grading
                .as_ref()
                .map(|g| Grading::from_file(g, spacing, domain))
                .transpose()?,
        };
        Ok(particles)
    }
}
