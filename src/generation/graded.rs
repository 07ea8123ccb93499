//! The graded lattice: nested lattices of spacing base / 2^k (each holds every point of the
//! coarser ones, `Lattice::refined`), a point of level k kept where the scene's size field
//! puts level k (`SizeField::level_at`). Between two levels the fine lattice stops and the
//! coarse one goes on: a transition row of the coarse spacing faces the fine rows, and no two
//! points are closer than the fine spacing (the coarse points are points of the fine lattice).
//!
//! Ids: level k's point (column, row) has id `id_start[k]` + row × columns + column, fixed by
//! the scene alone, whatever the number of ranks.

use super::lattice::{Lattice, Placement};
use crate::config::{LatticeKind, Scene, SizeField};
use crate::geometry::Point;

pub struct GradedLattice {
    levels: Vec<Lattice>,
    id_start: Vec<u64>,
    field: SizeField,
}

impl GradedLattice {
    /// The levels of `scene`'s size field on its lattice kind and realisation.
    pub fn new(scene: &Scene) -> GradedLattice {
        GradedLattice::of_kind(scene, scene.particles.lattice)
    }

    /// The levels of `scene`'s size field on lattices of `kind` (the adaptive relaxation
    /// starts from hex lattices whatever `particles.lattice` says).
    pub fn of_kind(scene: &Scene, kind: LatticeKind) -> GradedLattice {
        let field = scene.size_field();
        let (lo, hi) = scene.domain;
        let placement = Placement::realisation(scene.particles.realisation, kind);
        let base = Lattice::placed(kind, field.base, lo, hi, placement);
        let mut levels = vec![base.clone()];
        for k in 1..field.levels() {
            levels.push(base.refined(1 << k));
        }
        let mut id_start = vec![0u64];
        for l in &levels[..levels.len() - 1] {
            id_start.push(id_start.last().unwrap() + l.id_count());
        }
        GradedLattice {
            levels,
            id_start,
            field,
        }
    }

    /// The points of every level where that level is wanted and `label` gives a label, as
    /// (id, point, label) in id order.
    pub fn select<L: Send>(
        &self,
        label: impl Fn(Point) -> Option<L> + Sync,
    ) -> Vec<(u64, Point, L)> {
        let field = &self.field;
        let mut out = Vec::new();
        for (k, l) in self.levels.iter().enumerate() {
            let keep = |p: Point| {
                if field.level_at(p) == k {
                    label(p)
                } else {
                    None
                }
            };
            let mut pts = if k == 0 {
                l.select(keep)
            } else {
                match field.level_box(k) {
                    Some((lo, hi)) => l.select_in(lo, hi, keep),
                    None => Vec::new(),
                }
            };
            pts.iter_mut().for_each(|p| p.0 += self.id_start[k]);
            out.extend(pts);
        }
        out
    }

    /// The spacing of the point with id `id`.
    pub fn spacing_of(&self, id: u64) -> f64 {
        let k = self.id_start.partition_point(|&s| s <= id) - 1;
        self.levels[k].dx
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::config::Config;

    /// configs/tiny.toml (shaped charge, 2 mm) as a lattice graded to 0.5 mm at the wall.
    fn graded_scene(extra: &str) -> Scene {
        let dir = std::path::Path::new(concat!(env!("CARGO_MANIFEST_DIR"), "/configs"));
        let text = std::fs::read_to_string(dir.join("tiny.toml")).unwrap();
        let text = text
            .replace("method = \"adaptive\"", "method = \"lattice\"")
            .replace(
                "lattice = \"hex\"",
                &format!(
                    "lattice = \"hex\"\n{extra}\n[particles.grading]\nwall_spacing = \"0.5 mm\""
                ),
            );
        Config::from_text(&text, &dir.join("graded.toml"))
            .expect("config")
            .scene
    }

    /// Through `generate`: each particle carries its level's spacing, and each region's
    /// volumes add up to its area.
    #[test]
    fn generated_layouts_carry_the_level_spacings_and_fill_each_region() {
        let dir = std::path::Path::new(concat!(env!("CARGO_MANIFEST_DIR"), "/configs"));
        let text = std::fs::read_to_string(dir.join("tiny.toml"))
            .unwrap()
            .replace("method = \"adaptive\"", "method = \"lattice\"")
            .replace(
                "lattice = \"hex\"",
                "lattice = \"hex\"\n[particles.grading]\nwall_spacing = \"0.5 mm\"",
            );
        let config = Config::from_text(&text, &dir.join("graded.toml")).unwrap();
        let comm = crate::parallel::Serial;
        let (layout, _) =
            crate::generation::generate(&comm, &config, crate::config::LayoutMethod::Lattice)
                .unwrap();
        let g = GradedLattice::new(&config.scene);
        let mut seen: Vec<f64> = Vec::new();
        for i in 0..layout.len() {
            assert_eq!(layout.spacing[i], g.spacing_of(layout.id[i]));
            if !seen.contains(&layout.spacing[i]) {
                seen.push(layout.spacing[i]);
            }
        }
        assert_eq!(seen.len(), 3, "{seen:?}");
        let areas = crate::generation::region_areas(&config);
        for (k, a) in areas.iter().enumerate() {
            let v: f64 = (0..layout.len())
                .filter(|&i| layout.region[i] as usize == k)
                .map(|i| layout.volume[i])
                .sum();
            assert!((v / a - 1.0).abs() < 1e-9, "region {k}: {v} vs {a}");
        }
    }

    /// The adaptive relaxation of a graded scene (tests/data/solver_small_graded.toml, 0.5 mm
    /// at the wall to 2 mm) converges, keeps each region's area within 0.5 %, its particles
    /// carry the levels' spacings, and it does what it is for: at every level the triangles
    /// and edges are more regular than on the nested lattices of the same scene, and so are
    /// the triangles where two levels meet. (Measured 2026-12-21: q_min per level 0.81 / 0.87
    /// / 0.81 against 0.46 / 0.49 / 0 on the lattices, 0.68 against 0.44 where levels meet;
    /// edge CV 0.061–0.063 against 0.110–0.121.)
    #[test]
    fn adaptive_relaxation_of_a_graded_scene_improves_on_the_nested_lattices() {
        let path = std::path::Path::new(concat!(
            env!("CARGO_MANIFEST_DIR"),
            "/tests/data/solver_small_graded.toml"
        ));
        let config = Config::load(path).unwrap();
        let comm = crate::parallel::Serial;
        let metrics_of = |method| {
            let (layout, report) = crate::generation::generate(&comm, &config, method).unwrap();
            let m = crate::generation::metrics(&comm, &config, &layout, &report.strips);
            (layout, report, m)
        };
        let (layout, report, adaptive) = metrics_of(crate::config::LayoutMethod::Adaptive);
        let (_, _, lattice) = metrics_of(crate::config::LayoutMethod::Lattice);
        assert!(report.converged);
        let levels: Vec<f64> = adaptive.levels.iter().map(|l| l.spacing).collect();
        assert_eq!(levels, [2e-3, 1e-3, 0.5e-3]);
        assert!(layout.spacing.iter().all(|s| levels.contains(s)));
        for r in &adaptive.regions {
            assert!(r.area_error.abs() < 5e-3, "{}: {}", r.name, r.area_error);
        }
        for (a, l) in adaptive.levels.iter().zip(&lattice.levels) {
            let (qa, ql) = (
                a.triangle_quality_min.unwrap(),
                l.triangle_quality_min.unwrap(),
            );
            assert!(
                qa > ql,
                "{} mm: q_min {qa} vs lattice {ql}",
                a.spacing * 1e3
            );
            assert!(a.edge_cv < l.edge_cv, "{} mm: edge CV", a.spacing * 1e3);
        }
        let (qa, ql) = (
            adaptive.transition_quality_min.unwrap(),
            lattice.transition_quality_min.unwrap(),
        );
        assert!(qa > ql, "where levels meet: {qa} vs {ql}");
    }

    /// Points lie at their level's spacing from their neighbours, no two closer than the
    /// finest spacing, ids unique, and each point's spacing is within 2× of h(x).
    #[test]
    fn levels_meet_without_overlap_and_follow_the_size_field() {
        for extra in ["", "realisation = 2"] {
            let scene = graded_scene(extra);
            let g = GradedLattice::new(&scene);
            let pts = g.select(|p| scene.region_at(p));
            let mut ids: Vec<u64> = pts.iter().map(|p| p.0).collect();
            ids.dedup();
            assert_eq!(ids.len(), pts.len(), "ids unique and sorted");
            let field = scene.size_field();
            let mut per_level = [0usize; 3];
            for &(id, p, _) in &pts {
                let s = g.spacing_of(id);
                let h = field.spacing_at(p);
                assert!(
                    s <= h * (1.0 + 1e-9) && s > 0.5 * h * (1.0 - 1e-9),
                    "{s} at h {h}"
                );
                per_level[(2e-3 / s).log2().round() as usize] += 1;
            }
            assert!(per_level.iter().all(|&n| n > 100), "{per_level:?}");
            let x: Vec<Point> = pts.iter().map(|p| p.1).collect();
            let ids: Vec<u64> = pts.iter().map(|p| p.0).collect();
            let nl = crate::neighbours::NeighbourList::build(&x, &ids, x.len(), 0.5e-3 * 0.999);
            assert_eq!(nl.list.len(), 0, "points closer than the finest spacing");
        }
    }
}
