//! Adaptive layout by bar-spring relaxation (the seed paper's §2, after DistMesh), one strip
//! per rank.
//!
//! Each region is relaxed on its own (bars only join points of the same region) inside its
//! shape offset inward by dx/2, so that every region's outermost particles sit dx/2 inside its
//! surface and two materials face each other across an interface at about dx.
//!
//! * Bars: the edges of the Delaunay triangles (owned + halo points of the region) whose
//!   centroid lies inside the offset region by more than `KEEP_DEPTH`·dx (this drops the
//!   triangles spanning holes, slits and the slivers along the surface).
//! * Force (eq. 5): f(l, l0) = k (l0 − l) for l < l0, else 0, with k = 1 and
//!   l0 = `FSCALE` × rms bar length (DistMesh's choice: every bar is slightly compressed, so
//!   the points press outward onto the offset surface). The rms is an exact global sum over all
//!   bars, recomputed at each triangulation.
//! * Euler step (eq. 4): P ← P + Δt F(P) with Δt = `DT` (the stiffest mode of a hex bar
//!   network has eigenvalue 6k, so it damps by |1 − 6kΔt| = 0.8 per step). A point on the offset surface keeps only the tangential part of an
//!   outward force (it slides); one that leaves the offset region is projected back onto its
//!   surface along the distance gradient.
//! * Regions are triangulated in columns (`TILE`); a (region, column) is retriangulated when
//!   one of its points has moved more than `RETRIANGULATE`·dx since its last triangulation
//!   (global max). After `REBUILD`·dx of movement, points that crossed a strip edge migrate,
//!   the halo is rebuilt and everything is triangulated anew.
//! * Points whose neighbourhood did not move sleep (`SLEEP`); a point whose move reverses
//!   halves its own step (corner points).
//! * Convergence: the largest move in one iteration below `tolerance`·dx (global max); then
//!   crowded points are removed (`CROWDED`), or else (at most `INSERT_ROUNDS` times) points
//!   are added where a triangle is poorer than `POOR_QUALITY`; if either changed anything,
//!   the relaxation goes on.
//! * Smoothing: one pass moves the vertices of triangles poorer than `SMOOTH_BELOW` (off the
//!   surface, no two neighbours at once) to the mean of their neighbours where that helps.
//! * Cells: each final point's area (a third of its kept triangles plus its share of the
//!   dx/2 band along the surface) for the per-particle volumes.
//!
//! * Graded scenes: the points start on the nested hex levels (`GradedLattice`) and keep
//!   their level's spacing s; a bar's rest length is l0 times the mean of its ends' s / dx
//!   (DistMesh's L0 = Fscale h(x) rms(L/h)), and every per-point length above follows the
//!   point's own s (halo and columns the base dx). See `JITTER` and `step::transition_cap`
//!   for what only a graded start needs; with one spacing every rule is the uniform one.
//!
//! Every per-point sum runs over the point's bars sorted by neighbour id, and the global
//! decisions (l0, maxima) are exact reductions, so the result is the same on any number of
//! ranks as long as the Delaunay triangulation around each owned point is (it is for
//! non-degenerate input and a halo wider than the triangles).

mod distribution;
mod step;
mod topology;
mod triangulation;

use super::graded::GradedLattice;
use super::lattice::{mix, Lattice, Placement};
use crate::config::{LatticeKind, Region, Scene};
use crate::geometry::Point;
use crate::parallel::{Comm, ExactSum, HaloPlan, Strips};

/// Bar rest length over the rms bar length.
pub const FSCALE: f64 = 1.2;
/// Euler step (force constant k = 1, so forces are lengths). Explicit Euler on a hex bar
/// network is stable for Δt < 2/6 (stiffest mode 6k, plus a few % from the compressed bars'
/// tangential stiffness); a point whose move reverses halves its own step, which catches
/// any residual oscillation. 0.3 settles in about 2/3 of the steps 0.2 needs.
pub const DT: f64 = 0.3;
/// Largest move since the last triangulation, over dx, that triggers a new one.
pub const RETRIANGULATE: f64 = 0.2;
/// Triangles are bars only if their centroid lies this deep (× dx) inside the offset region.
pub const KEEP_DEPTH: f64 = 0.1;
/// After convergence, a point closer than this (× dx) to a lower-id point of its region is
/// removed and the relaxation resumes: where a feature is too thin for the lattice's count
/// to be right (a slit a few dx wide), the surplus points would otherwise stay crowded.
pub const CROWDED: f64 = 0.75;
/// After convergence with nothing crowded, a point is added at the centroid of every kept
/// triangle poorer than this (2 r_in / r_out; one per lowest-id vertex) and the relaxation
/// resumes, at most `INSERT_ROUNDS` times: where an outer layer and the next one hold
/// point counts that do not match (a corner wider than 90°, a curved layer), a triangle
/// spans a gap that the repulsive bars cannot close.
pub const POOR_QUALITY: f64 = 0.8;
const INSERT_ROUNDS: usize = 2;
/// Insertion rounds on a graded scene: where a fine level faces a coarser one, the row next
/// to it opens gaps that each round's relaxation partly reopens. Measured on
/// configs/single_hole_graded.toml (worst same-spacing triangle per level, coarse → fine):
/// 2 rounds 0.82 / 0.50 / 0.78 / 0.55, 3 rounds 0.82 / 0.89 / 0.60 / 0.78, 4 rounds 0.82 /
/// 0.89 / 0.86 / 0.81 (6,260 iterations against 5,718).
const INSERT_ROUNDS_GRADED: usize = 4;
/// After the relaxation, vertices (off the surface) of kept triangles poorer than this move
/// to the mean of their neighbours where that helps (`smooth_poor_vertices`): what is left
/// then are dislocation cores where a curved layer gains a point (quality 0.80 ± 0.005),
/// which a point inserted there makes worse (a third round at 0.5 mm: 0.78).
const SMOOTH_BELOW: f64 = 0.82;
/// Points within this (× dx) of their offset surface count as lying on it.
const ON_SURFACE: f64 = 1e-6;
/// A point is left asleep (not moved) while neither it nor any bar neighbour moved more
/// than this fraction of the tolerance in the last step: its forces have not changed, so
/// its move would stay below that; this keeps the settled bulk of the lattice out of the
/// work of each step.
const SLEEP: f64 = 0.1;
/// Largest move since the last full rebuild (migration, halo, every region triangulated),
/// over dx, that triggers the next one; the halo is wide enough for that slack.
const REBUILD: f64 = 1.0;
/// Regions are triangulated in columns of this width (× dx) along x, each with the points
/// within `TILE_MARGIN`·dx of it, so that a retriangulation redoes only the columns where
/// something moved. A point's column is fixed by its position at the last full rebuild.
const TILE: f64 = 48.0;
const TILE_MARGIN: f64 = 4.0;
/// Halo width over dx: covers bars (≈ 1.2 dx), their Delaunay circles and the drift allowed
/// between triangulations.
const HALO: f64 = 4.0;
/// Points farther than this (× dx, beyond the offset surface) at a triangulation cannot reach
/// the surface before the next one, so their distance is not evaluated every step.
const SURFACE_WATCH: f64 = 1.0;

/// Lattice points are taken into a region down to this depth (× dx) below its surface;
/// those between it and the offset surface (depth dx/2) start projected onto the offset
/// surface. Going √3/4 dx beyond the offset surface (half a hex row) gives the outer layer
/// its share of points, so that the count matches a hex packing of nearest-neighbour
/// distance dx whose outer row lies on the offset surface, and the relaxation stays local.
pub fn intake_depth() -> f64 {
    0.5 - 0.25 * 3f64.sqrt()
}

/// Shape offset and projection tolerance for dx.
fn offset(dx: f64) -> f64 {
    -0.5 * dx
}
fn gradient_step(dx: f64) -> f64 {
    1e-4 * dx
}

/// The initial points of every region: (lattice id, position, region index), in id order.
/// On a graded scene they come from the nested hex lattices (`GradedLattice`), each point
/// taken in, and projected, at its own level's spacing.
pub fn initial_points(scene: &Scene, dx: f64) -> Vec<(u64, Point, u16)> {
    let intake = |p: Point, s: f64| {
        scene.regions.iter().enumerate().find_map(|(k, r)| {
            let d = r.shape.distance(p);
            (d < -intake_depth() * s).then(|| {
                let q = if d > offset(s) {
                    r.shape.project(p, offset(s), gradient_step(s))
                } else {
                    p
                };
                (q, k as u16)
            })
        })
    };
    let picked = if scene.particles.grading.is_some() {
        let graded = GradedLattice::of_kind(scene, LatticeKind::Hex);
        let field = scene.size_field();
        let mut picked = graded.select(|p| intake(p, field.level_spacing(field.level_at(p))));
        for (id, p, (q, k)) in picked.iter_mut() {
            let s = graded.spacing_of(*id);
            let r = &scene.regions[*k as usize].shape;
            if r.distance(*p) < offset(s) - s {
                *q = jittered(*q, *id, s);
            }
        }
        picked
    } else {
        let (lo, hi) = scene.domain;
        let placement = Placement::realisation(scene.particles.realisation, LatticeKind::Hex);
        let lattice = Lattice::placed(LatticeKind::Hex, dx, lo, hi, placement);
        lattice.select(|p| intake(p, dx))
    };
    picked
        .into_iter()
        .map(|(id, _, (q, k))| (id, q, k))
        .collect()
}

/// A graded start's interior points are moved by up to `JITTER` × their spacing, a fixed
/// draw per id: where two levels meet, fine and coarse rows form isosceles trapezoids, whose
/// four corners lie on one circle, and the Delaunay triangulation of such a set depends on
/// which other points it is given (so on the strips). The move only breaks those ties: it
/// lies far above rounding and far below the relaxation's tolerance (1e-3 × spacing). Points
/// within a spacing of their offset surface keep their place: the outer rows are straight,
/// and jittered they would make sliver triangles along the hull.
const JITTER: f64 = 1e-4;

fn jittered(p: Point, id: u64, s: f64) -> Point {
    let unit = |j: u64| (mix(mix(id) ^ j) >> 11) as f64 / (1u64 << 53) as f64 - 0.5;
    [p[0] + JITTER * s * unit(1), p[1] + JITTER * s * unit(2)]
}

/// Result of the relaxation on this rank: its owned points sorted by id.
pub struct Relaxed {
    pub id: Vec<u64>,
    pub pos: Vec<Point>,
    pub region: Vec<u16>,
    /// Each point's spacing (its level's on a graded scene; a point added at a poor
    /// triangle takes its triangle's).
    pub spacing: Vec<f64>,
    /// Area of each point's cell (see `Relaxer::cell_areas`), before renormalisation.
    pub cell: Vec<f64>,
    pub iterations: usize,
    pub converged: bool,
    pub last_move_over_dx: f64,
}

pub struct Options {
    /// The base (coarsest) spacing: halo and column widths follow it, every per-point length
    /// follows the point's own spacing.
    pub dx: f64,
    pub tolerance: f64,
    pub max_iterations: usize,
}

/// One region's bars on this rank: (owned index, neighbour id, neighbour index), sorted, and
/// the exact sum of their squared lengths.
type RegionBars = (Vec<(u32, u64, u32)>, ExactSum);

/// What the relaxation keeps of one owned point besides its id, region and position (it
/// travels with the point when it migrates).
#[derive(Clone, Copy, Debug, PartialEq)]
struct PointState {
    /// The point's last move.
    last_move: Point,
    /// Its step scale (× `DT`): halved when a move reverses, recovering gradually.
    step_scale: f64,
    /// Its position at its region's last triangulation.
    at_triangulation: Point,
    /// Its position at the last full rebuild.
    at_rebuild: Point,
}

impl PointState {
    /// Values per point in a migration record.
    const LEN: usize = 7;

    /// A point that has not moved yet, at `p`.
    fn at(p: Point) -> PointState {
        PointState {
            last_move: [0.0, 0.0],
            step_scale: 1.0,
            at_triangulation: p,
            at_rebuild: p,
        }
    }

    /// Append the record of [`PointState::unpack`].
    fn pack(&self, b: &mut Vec<f64>) {
        b.extend_from_slice(&[
            self.last_move[0],
            self.last_move[1],
            self.step_scale,
            self.at_triangulation[0],
            self.at_triangulation[1],
            self.at_rebuild[0],
            self.at_rebuild[1],
        ]);
    }

    fn unpack(r: &[f64]) -> PointState {
        PointState {
            last_move: [r[0], r[1]],
            step_scale: r[2],
            at_triangulation: [r[3], r[4]],
            at_rebuild: [r[5], r[6]],
        }
    }
}

/// Points of one rank: `owned` first, then halo copies.
struct Relaxer<'a> {
    comm: &'a dyn Comm,
    strips: &'a Strips,
    regions: &'a [Region],
    dx: f64,
    sleep: f64,
    id: Vec<u64>,
    region: Vec<u16>,
    pos: Vec<Point>,
    /// Each point's spacing over `dx` (1 on a uniform scene), owned and halo.
    scale: Vec<f64>,
    owned: usize,
    /// Owned: what each point keeps between steps.
    state: Vec<PointState>,
    plan: HaloPlan,
    /// Bars of each region's owned points from its last triangulation, as (owned index,
    /// neighbour id, neighbour index) sorted, with the exact sum of their squared lengths.
    region_bars: Vec<RegionBars>,
    /// Column tiling: left edge, width and count.
    tile_lo: f64,
    tile_width: f64,
    tiles: usize,
    rebuild_drift: f64,
    /// Bars of owned point i: `bars[bar_start[i]..bar_start[i+1]]`, sorted by neighbour id.
    bar_start: Vec<usize>,
    bars: Vec<u32>,
    /// Owned points close enough to their offset surface to be checked every step.
    watch: Vec<bool>,
    /// Owned points to move in the next step: those that moved more than `sleep` in the
    /// last one and their bar neighbours (all points of a freshly triangulated region).
    awake: Vec<u32>,
    /// Owned points with a bar to halo point k: `halo_users[halo_start[k]..halo_start[k+1]]`.
    halo_start: Vec<usize>,
    halo_users: Vec<u32>,
    /// Scratch: the moves of the awake points, and marks for building the next awake list.
    moves: Vec<(Point, PointState)>,
    marked: Vec<bool>,
    /// Running local maxima since the last triangulation of the drift of each region's
    /// points, and (last) since the last full rebuild.
    drift_max: Vec<f64>,
    rest_length: f64,
    spare: Vec<u32>,
    region_drift: Vec<f64>,
    /// Fixed at each full rebuild: every owned point's (region, column) key, the owned
    /// points of each key, and each key's points to triangulate (owned + halo, with the
    /// column margin).
    key_of: Vec<u32>,
    key_owned: Vec<Vec<u32>>,
    key_members: Vec<Vec<u32>>,
}

/// Relax this rank's points `mine` (id, position, region), `spacing` giving each one's.
pub fn relax(
    comm: &dyn Comm,
    scene: &Scene,
    strips: &Strips,
    mine: Vec<(u64, Point, u16)>,
    spacing: &[f64],
    opts: &Options,
) -> Relaxed {
    let tile_width = TILE * opts.dx;
    let (lo, hi) = scene.domain;
    let tiles = ((hi[0] - lo[0]) / tile_width).ceil().max(1.0) as usize;
    let n_keys = scene.regions.len() * tiles;
    let mut r = Relaxer {
        tile_lo: lo[0],
        tile_width,
        tiles,
        comm,
        strips,
        regions: &scene.regions,
        dx: opts.dx,
        sleep: SLEEP * opts.tolerance * opts.dx,
        id: mine.iter().map(|m| m.0).collect(),
        pos: mine.iter().map(|m| m.1).collect(),
        region: mine.iter().map(|m| m.2).collect(),
        scale: spacing.iter().map(|s| s / opts.dx).collect(),
        owned: mine.len(),
        state: mine.iter().map(|m| PointState::at(m.1)).collect(),
        plan: HaloPlan::default(),
        region_bars: vec![(Vec::new(), ExactSum::new()); n_keys],
        rebuild_drift: 0.0,
        bar_start: Vec::new(),
        bars: Vec::new(),
        watch: Vec::new(),
        awake: Vec::new(),
        halo_start: Vec::new(),
        halo_users: Vec::new(),
        moves: Vec::new(),
        marked: Vec::new(),
        drift_max: vec![0.0; n_keys + 1],
        rest_length: 0.0,
        spare: Vec::new(),
        region_drift: vec![0.0; n_keys],
        key_of: Vec::new(),
        key_owned: vec![Vec::new(); n_keys],
        key_members: vec![Vec::new(); n_keys],
    };
    r.rebuild();
    let mut iterations = 0;
    let mut converged = false;
    let mut last_move = f64::INFINITY;
    let limit = RETRIANGULATE * opts.dx;
    let mut insert_rounds = 0;
    let rounds = if scene.particles.grading.is_some() {
        INSERT_ROUNDS_GRADED
    } else {
        INSERT_ROUNDS
    };
    while iterations < opts.max_iterations {
        let moved = r.step();
        iterations += 1;
        last_move = moved / opts.dx;
        if last_move < opts.tolerance {
            let removed = r.remove_crowded();
            let added = if removed == 0 && insert_rounds < rounds {
                insert_rounds += 1;
                r.insert_at_poor_triangles()
            } else {
                0
            };
            if removed == 0 && added == 0 {
                converged = true;
                break;
            }
        } else if r.rebuild_drift > REBUILD * opts.dx {
            r.rebuild();
        } else if r.region_drift.iter().any(|&d| d > limit) {
            let stale: Vec<bool> = r.region_drift.iter().map(|&d| d > limit).collect();
            r.retriangulate(&stale);
        }
    }
    r.smooth_poor_vertices();
    r.finish(iterations, converged, last_move)
}
