//! Particle layouts: the conventional lattice cut by the geometry, and the adaptive
//! relaxation of the seed paper's §2. Each rank produces the particles of its own strip.
//!
//! Volumes are renormalised per region: V_i = A_region c_i / Σ_region c_j with the exact
//! region area (`Shape::area`) and a cell area c_i per point (dx² on the lattice, so every
//! lattice particle gets A/N; the point's share of its kept Delaunay triangles plus the dx/2
//! band to the surface for the adaptive layout), so each region's volumes add up to its
//! area; the adaptive layout's volumes are then fitted to the kernel sums within 0.4 % of
//! each region's area (`kernel_volumes`); mass = rho0 V.

pub mod adaptive;
pub mod graded;
pub mod kernel_volumes;
pub mod lattice;
mod least_squares;
pub mod metrics;
mod neighbours;
pub mod transition;
pub mod triangulate;

pub use metrics::{metrics, BandMetrics, Metrics, RegionMetrics};

use crate::config::{Config, LayoutMethod};
use crate::geometry::Point;
use crate::layout::Layout;
use crate::parallel::{Comm, ExactSum, Strips};
use crate::Error;
use lattice::{Lattice, Placement};

/// How a layout was made.
#[derive(Clone, Debug)]
pub struct GenerationReport {
    pub method: LayoutMethod,
    /// Relaxation iterations (0 for the lattice).
    pub iterations: usize,
    /// Whether the relaxation met its tolerance (always true for the lattice).
    pub converged: bool,
    /// Largest move in the last iteration, over dx.
    pub max_move_over_dx: f64,
    /// Wall time of the generation (rank 0's clock after a barrier).
    pub seconds: f64,
    /// The strips the particles were distributed by.
    pub strips: Strips,
    /// Global particle count.
    pub particles: usize,
    /// The relaxation beside the changes of spacing of a graded lattice.
    pub transition: Option<transition::TransitionReport>,
}

/// Lay out the particles of `config`'s scene with `method`; each rank returns its strip.
pub fn generate(
    comm: &dyn Comm,
    config: &Config,
    method: LayoutMethod,
) -> Result<(Layout, GenerationReport), Error> {
    comm.barrier();
    let start = std::time::Instant::now();
    let scene = &config.scene;
    let dx = scene.particles.spacing;
    // The adaptive relaxation starts from hex lattices whatever the lattice kind.
    let kind = match method {
        LayoutMethod::Lattice => scene.particles.lattice,
        LayoutMethod::Adaptive => crate::config::LatticeKind::Hex,
    };
    let graded = scene
        .particles
        .grading
        .as_ref()
        .map(|_| graded::GradedLattice::of_kind(scene, kind));
    let points = match method {
        LayoutMethod::Lattice if graded.is_some() => graded
            .as_ref()
            .unwrap()
            .select(|p| scene.region_at(p).map(|k| k as u16)),
        LayoutMethod::Lattice => {
            let (lo, hi) = scene.domain;
            let kind = scene.particles.lattice;
            let placement = Placement::realisation(scene.particles.realisation, kind);
            let lattice = Lattice::placed(kind, dx, lo, hi, placement);
            lattice
                .select(|p| scene.region_at(p).map(|k| k as u16))
                .into_iter()
                .collect()
        }
        LayoutMethod::Adaptive => adaptive::initial_points(scene, dx),
    };
    // Beside each change of spacing the points move and their volumes change until a
    // uniform stress exerts no force there (`transition`); the same serial computation on
    // every rank. The changed volumes replace the lattice cells.
    let mut points = points;
    let mut relaxed_cells = std::collections::BTreeMap::new();
    let relax = method == LayoutMethod::Lattice
        && scene
            .particles
            .grading
            .as_ref()
            .is_some_and(|g| g.relax_transitions);
    let transition = graded.as_ref().filter(|_| relax).map(|g| {
        let spacing: Vec<f64> = points.iter().map(|p| g.spacing_of(p.0)).collect();
        let group: Vec<u16> = points.iter().map(|p| p.2).collect();
        let mut x: Vec<Point> = points.iter().map(|p| p.1).collect();
        let mut volume: Vec<f64> = spacing.iter().map(|s| s * s).collect();
        let setting = transition::Setting {
            kernel: config.run.sph.kernel,
            h_over_dx: config.run.sph.h_over_dx,
            boundaries: &config.run.boundaries,
            freedom: transition::Freedom::PositionsAndVolumes,
        };
        let report = transition::relax(&mut x, &mut volume, &spacing, &group, &setting);
        for (k, (p, x)) in points.iter_mut().zip(x).enumerate() {
            if volume[k] != spacing[k] * spacing[k] {
                relaxed_cells.insert(p.0, volume[k]);
            }
            p.1 = x;
        }
        report
    });
    let strips = balanced_strips(comm, &points);
    let me = comm.rank();
    let mine: Vec<(u64, Point, u16)> = points
        .into_iter()
        .filter(|p| strips.owner(p.1[0]) == me)
        .collect();
    let spacing_of = |id: u64| graded.as_ref().map_or(dx, |g| g.spacing_of(id));
    let (id, x, region, cell, spacing, iterations, converged, last_move) = match method {
        LayoutMethod::Lattice => {
            let id: Vec<u64> = mine.iter().map(|m| m.0).collect();
            let x = mine.iter().map(|m| m.1).collect();
            let region = mine.iter().map(|m| m.2).collect();
            // A lattice point stands for its level's cell, s² up to the lattice's shape factor.
            let cell = match &graded {
                Some(g) => id
                    .iter()
                    .map(|&i| {
                        relaxed_cells
                            .get(&i)
                            .copied()
                            .unwrap_or_else(|| g.spacing_of(i).powi(2))
                    })
                    .collect(),
                None => vec![dx * dx; mine.len()],
            };
            let spacing = id.iter().map(|&i| spacing_of(i)).collect();
            (id, x, region, cell, spacing, 0, true, 0.0)
        }
        LayoutMethod::Adaptive => {
            let opts = adaptive::Options {
                dx,
                tolerance: scene.particles.tolerance,
                max_iterations: scene.particles.max_iterations,
            };
            let spacing: Vec<f64> = mine.iter().map(|m| spacing_of(m.0)).collect();
            let r = adaptive::relax(comm, scene, &strips, mine, &spacing, &opts);
            (
                r.id,
                r.pos,
                r.region,
                r.cell,
                r.spacing,
                r.iterations,
                r.converged,
                r.last_move_over_dx,
            )
        }
    };
    let fit = (method == LayoutMethod::Adaptive).then_some(&strips);
    let layout = assemble(comm, config, fit, id, x, region, cell, spacing)?;
    let particles = comm.sum_u64(&[layout.len() as u64])[0] as usize;
    comm.barrier();
    let seconds = comm.max_f64(start.elapsed().as_secs_f64());
    Ok((
        layout,
        GenerationReport {
            method,
            iterations,
            converged,
            max_move_over_dx: last_move,
            seconds,
            strips,
            particles,
            transition,
        },
    ))
}

/// Strips with balanced counts of the (globally known) initial points.
fn balanced_strips(comm: &dyn Comm, points: &[(u64, Point, u16)]) -> Strips {
    if comm.size() == 1 {
        return Strips::single();
    }
    let mut xs: Vec<f64> = points.iter().map(|p| p.1[0]).collect();
    xs.sort_unstable_by(f64::total_cmp);
    Strips::balanced(&xs, comm.size())
}

/// Region areas with the quadrature resolution used for volumes and for area errors.
pub fn region_areas(config: &Config) -> Vec<f64> {
    let res = config.scene.size_field().finest() / 16.0;
    config
        .scene
        .regions
        .iter()
        .map(|r| r.shape.area(res))
        .collect()
}

/// Distinct material names of the regions (the canonical order of
/// [`crate::materials::material_names`]) and each region's index into them.
pub fn material_table(config: &Config) -> (Vec<String>, Vec<u16>) {
    let names = crate::materials::material_names(&config.scene);
    let index = config
        .scene
        .regions
        .iter()
        .map(|r| {
            names
                .iter()
                .position(|m| *m == r.material)
                .expect("region material listed") as u16
        })
        .collect();
    (names, index)
}

/// Labels, volumes (each point's `cell` renormalised so its region's volumes add up to the
/// region's area, with exact global sums; then, with `fit`, fitted to the kernel sums, see
/// `kernel_volumes`) and masses.
#[allow(clippy::too_many_arguments)]
fn assemble(
    comm: &dyn Comm,
    config: &Config,
    fit: Option<&Strips>,
    id: Vec<u64>,
    x: Vec<Point>,
    region: Vec<u16>,
    cell: Vec<f64>,
    spacing: Vec<f64>,
) -> Result<Layout, Error> {
    let regions = &config.scene.regions;
    let mut local = vec![ExactSum::new(); regions.len()];
    region
        .iter()
        .zip(&cell)
        .for_each(|(&k, &c)| local[k as usize].add(c));
    let cell_sums = comm.sum_exact(&local);
    let areas = region_areas(config);
    let (materials, region_material) = material_table(config);
    let density = regions
        .iter()
        .map(|r| config.density(&r.material))
        .collect::<Result<Vec<_>, _>>()?;
    let scale: Vec<f64> = areas
        .iter()
        .zip(&cell_sums)
        .map(|(a, &s)| if s > 0.0 { a / s } else { 0.0 })
        .collect();
    let mut volume: Vec<f64> = region
        .iter()
        .zip(&cell)
        .map(|(&k, &c)| scale[k as usize] * c)
        .collect();
    if let Some(strips) = fit {
        let smoothing = kernel_volumes::Smoothing {
            kind: config.run.sph.kernel,
            h_over_dx: config.run.sph.h_over_dx,
            spacing: &spacing,
        };
        kernel_volumes::fit(
            comm,
            &config.scene,
            &smoothing,
            strips,
            &areas,
            &id,
            &x,
            &region,
            &mut volume,
        );
    }
    Ok(Layout {
        mass: region
            .iter()
            .zip(&volume)
            .map(|(&k, v)| density[k as usize] * v)
            .collect(),
        material: region
            .iter()
            .map(|&k| region_material[k as usize])
            .collect(),
        spacing,
        volume,
        id,
        x,
        region,
        materials,
    })
}
