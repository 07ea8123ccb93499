//! The particles one rank owns before a run: what the generator makes, the layout file
//! holds (`io::layout`) and the solver starts from.

use crate::geometry::Point;

/// The particles one rank owns (global ids are rank-count independent).
#[derive(Clone, Debug, Default)]
pub struct Layout {
    pub id: Vec<u64>,
    pub x: Vec<Point>,
    /// Region index into `Scene::regions`.
    pub region: Vec<u16>,
    /// Material index into `Layout::materials`.
    pub material: Vec<u16>,
    pub volume: Vec<f64>,
    pub mass: Vec<f64>,
    /// Local particle spacing.
    pub spacing: Vec<f64>,
    /// Material names by material index (the same on every rank).
    pub materials: Vec<String>,
}

impl Layout {
    pub fn len(&self) -> usize {
        self.id.len()
    }
    pub fn is_empty(&self) -> bool {
        self.id.is_empty()
    }
}
