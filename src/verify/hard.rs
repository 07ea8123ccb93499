//! Hard cases: scenes that stress the scheme where SPH is known to be fragile. Each returns
//! what its pass criteria need (tests/hard_cases.rs asserts them): the run's error if it broke
//! down (NaN/Inf or a collapsing dt stop the solver, naming the particle), the smallest
//! dt / first dt, an energy error, interpenetrated particles, the closest pair.

use super::setup::{
    self, boundary, elastic, enclosing_materials, enclosing_materials_among, interpenetrated,
    interpenetrated_by_material, lateral_symmetry, material, material_table, plane_charge,
    run_config, scene_variant, set, timed_run, void_gap_no_gauges, LayoutBuilder, Watch,
};
use super::Options;
use crate::config::Hole;
use crate::config::{BoundaryKind, LayoutMethod, Side, DEFAULT_ARTIFICIAL_STRESS};
use crate::generation::generate;
use crate::layout::Layout;
use crate::materials::Material;
use crate::neighbours::NeighbourList;
use crate::parallel::Comm;
use crate::solver::state::State;
use crate::solver::Simulation;
use crate::Result;

/// What a hard case ended with.
#[derive(Debug, Default)]
pub struct Outcome {
    pub particles: u64,
    pub steps: u64,
    pub dt_ratio: f64,
    /// Largest |E − E0| over the scale the case states.
    pub energy_error: f64,
    pub interpenetrated: usize,
    /// Of those, broken fragments (failed, below ρ0: no tension, no shear at p ≤ 0): a granular
    /// cloud that mixes with its neighbours, not two continua passing through each other (the
    /// rule tests/blast_air_gap.rs applies to the enclosing side).
    pub enclosed_fragments: usize,
    /// The same per material: (name, count).
    pub inside_by_material: Vec<(String, usize)>,
    /// Intact particles that intact particles of another material enclose (fragments neither
    /// counted nor enclosing: the rule of tests/blast_air_gap.rs): two continua passing
    /// through each other.
    pub intact_inside_intact: usize,
    /// Closest pair distance over dx at the end.
    pub closest_over_dx: f64,
    /// Closest pair of different materials over dx at the end.
    pub closest_across_over_dx: f64,
}

fn finish(sim: &Simulation, watch: &Watch, scale: f64, dx: f64) -> Outcome {
    let st = sim.gather_sorted();
    let n = st.owned;
    let list = NeighbourList::build(&st.x, &st.id, n, dx);
    let (mut closest, mut across) = (f64::INFINITY, f64::INFINITY);
    for i in 0..n {
        for &j in list.of(i) {
            let j = j as usize;
            let d = (st.x[i][0] - st.x[j][0]).hypot(st.x[i][1] - st.x[j][1]) / dx;
            closest = closest.min(d);
            if st.material[i] != st.material[j] {
                across = across.min(d);
            }
        }
    }
    Outcome {
        particles: watch.cost.particles,
        steps: watch.cost.steps,
        dt_ratio: watch.dt_ratio,
        energy_error: watch.energy_error(scale),
        interpenetrated: interpenetrated(sim, dx),
        enclosed_fragments: enclosed_fragments(sim, &st, dx),
        inside_by_material: interpenetrated_by_material(sim, dx),
        intact_inside_intact: intact_inside_intact(sim, &st, dx),
        closest_over_dx: closest.min(1.0),
        closest_across_over_dx: across.min(1.0),
    }
}

fn is_fragment(sim: &Simulation, st: &State, i: usize) -> bool {
    setup::is_fragment(
        &*sim.materials[st.material[i] as usize],
        &st.history[i],
        st.rho[i],
    )
}

fn intact_inside_intact(sim: &Simulation, st: &State, dx: f64) -> usize {
    let n = st.owned;
    let intact: Vec<bool> = (0..n).map(|i| !is_fragment(sim, st, i)).collect();
    let enclosing =
        enclosing_materials_among(&st.x[..n], &st.id[..n], &st.material[..n], &intact, dx);
    (0..n).filter(|&i| intact[i] && enclosing[i] != 0).count()
}

/// Enclosed particles that are broken, dilated fragments.
fn enclosed_fragments(sim: &Simulation, st: &State, dx: f64) -> usize {
    let n = st.owned;
    let enclosing = enclosing_materials(&st.x[..n], &st.id[..n], &st.material[..n], dx);
    (0..n)
        .filter(|&i| enclosing[i] != 0 && is_fragment(sim, st, i))
        .count()
}

/// Colliding rings with artificial stress at `dx` (energy over the initial kinetic energy).
pub fn rings(comm: &dyn Comm, dx: f64) -> Result<Outcome> {
    let o = super::rings::collide(comm, dx, 0.3)?;
    Ok(Outcome {
        particles: o.cost.particles,
        steps: o.cost.steps,
        dt_ratio: o.dt_ratio,
        energy_error: o.energy_error,
        interpenetrated: o.interpenetrated,
        enclosed_fragments: 0,
        inside_by_material: Vec::new(),
        intact_inside_intact: o.interpenetrated,
        closest_over_dx: f64::NAN,
        closest_across_over_dx: f64::NAN,
    })
}

/// The tiny shaped-charge scene (configs/tiny.toml, void gap) at the coarsest spacing the
/// config accepts: 2 particles across the thinnest region (the tube wall beside the slits),
/// to `end_time`. Energy over the detonation energy.
pub fn thin_tube(comm: &dyn Comm, end_time: f64) -> Result<Outcome> {
    let edits = |spacing: String| {
        move |doc: &mut toml::Table| {
            void_gap_no_gauges(doc);
            set(doc, "particles", "method", "lattice");
            set(doc, "particles", "spacing", spacing);
        }
    };
    let fine = scene_variant("tiny", edits("0.5 mm".into()))?;
    let thinnest = fine
        .scene
        .regions
        .iter()
        .map(|r| r.thinnest)
        .fold(f64::INFINITY, f64::min);
    let dx = 0.5 * thinnest * (1.0 - 1e-6);
    let mut config = scene_variant("tiny", edits(format!("{dx} m")))?;
    config.run.end_time = end_time;
    let (layout, _) = generate(comm, &config, LayoutMethod::Lattice)?;
    let mut sim = Simulation::new(comm, &config, layout)?;
    let watch = timed_run(&mut sim, |_, _| {})?;
    let e0 = watch.totals.first().map_or(1.0, |t| t.internal);
    Ok(finish(&sim, &watch, e0, dx))
}

/// A 40 mm emulsion strip lit at its left end, free at both ends: the products expand into
/// the void behind and ahead of the burnt charge until 2 L / D. Energy over E0.
pub fn products_into_void(comm: &dyn Comm, dx: f64) -> Result<Outcome> {
    let (length, rows) = (0.04, 4);
    let jwl = super::detonation::table_emulsion();
    let mut b = LayoutBuilder::new(&["emulsion"], dx);
    b.fill(
        [0.0, 0.0],
        [length, rows as f64 * dx],
        0,
        0,
        jwl.rho0,
        |_| true,
    );
    let run = run_config(
        2.0 * length / jwl.detonation_velocity,
        lateral_symmetry(rows as f64 * dx),
        &Options::default(),
    );
    let mut sim = Simulation::from_parts(
        comm,
        run,
        vec![material("emulsion")],
        &b.layout,
        &[Some(plane_charge(dx, rows))],
    )?;
    let watch = timed_run(&mut sim, |_, _| {})?;
    let e0 = watch.totals[0].kinetic + watch.totals[0].internal;
    Ok(finish(&sim, &watch, e0, dx))
}

/// The layout of [`jwl_against_air`]: emulsion at `compression` × ρ0 beside air, the charge
/// lit everywhere, and the strip width (for the lateral symmetry planes).
pub fn jwl_against_air_scene(dx: f64, compression: f64) -> Result<(Layout, Hole, f64)> {
    let (length, rows) = (0.02, 4);
    let jwl = super::detonation::table_emulsion();
    let air = material_table("air");
    let rho_air = crate::materials::from_table("air", &air)?.rho0();
    let mut b = LayoutBuilder::new(&["emulsion", "air"], dx);
    let width = rows as f64 * dx;
    b.fill(
        [0.0, 0.0],
        [length, width],
        0,
        0,
        compression * jwl.rho0,
        |_| true,
    );
    b.fill([length, 0.0], [2.0 * length, width], 1, 1, rho_air, |_| {
        true
    });
    // Lit everywhere at t = 0: a detonation point at every explosive particle.
    let mut hole = plane_charge(dx, rows);
    hole.detonation_points = b
        .layout
        .x
        .iter()
        .zip(&b.layout.material)
        .filter(|(_, &m)| m == 0)
        .map(|(&x, _)| x)
        .collect();
    Ok((b.layout, hole, width))
}

/// Emulsion compressed to `compression` × ρ0 (tens of GPa once burnt, lit at once) beside a
/// block of air of the same size, to 10 µs. Energy over the initial total.
pub fn jwl_against_air(comm: &dyn Comm, dx: f64, compression: f64) -> Result<Outcome> {
    let (layout, hole, width) = jwl_against_air_scene(dx, compression)?;
    let run = run_config(1e-5, lateral_symmetry(width), &Options::default());
    let mut sim = Simulation::from_parts(
        comm,
        run,
        vec![material("emulsion"), material("air")],
        &layout,
        &[Some(hole), None],
    )?;
    let watch = timed_run(&mut sim, |_, _| {})?;
    let e0 = watch.totals[0].kinetic + watch.totals[0].internal;
    Ok(finish(&sim, &watch, e0, dx))
}

/// The scene of [`blocks_driven_together`]: two elastic granite blocks of 20 × 10 dx, 2 dx
/// apart, their materials, and the end time (the meeting plus three transit times of a block).
pub fn blocks_scene(dx: f64, speed: f64) -> (Layout, Vec<Box<dyn Material>>, f64) {
    let (w, hgt) = (20.0 * dx, 10.0 * dx);
    let rho = 2773.0;
    let mut b = LayoutBuilder::new(&["left", "right"], dx);
    b.fill([-w - dx, 0.0], [-dx, hgt], 0, 0, rho, |_| true);
    b.fill([dx, 0.0], [w + dx, hgt], 1, 1, rho, |_| true);
    let c_p = ((47.2e9 + 4.0 / 3.0 * 24.9e9) / rho).sqrt();
    let (e, nu) = (9.0 * 47.2e9 * 24.9e9 / (3.0 * 47.2e9 + 24.9e9), 0.2753);
    let mats = vec![elastic("left", e, nu, rho), elastic("right", e, nu, rho)];
    (b.layout, mats, dx / speed + 3.0 * w / c_p)
}

/// Two granite blocks thrown at each other at ±`speed` (pairing and interpenetration at the
/// impact), for three transit times of a block. Energy over the initial kinetic energy.
pub fn blocks_driven_together(comm: &dyn Comm, dx: f64, speed: f64) -> Result<Outcome> {
    let (layout, mats, end_time) = blocks_scene(dx, speed);
    // With the scenes' artificial stress: the rebound leaves the blocks in tension of
    // several GPa, where particles pair by the tensile instability (closest 0.011 dx without).
    let mut run = run_config(end_time, Vec::new(), &Options::default());
    run.sph.artificial_stress = DEFAULT_ARTIFICIAL_STRESS;
    let mut sim = Simulation::from_parts(comm, run, mats, &layout, &[None, None])?;
    sim.set_velocity(|_, x| [if x[0] < 0.0 { speed } else { -speed }, 0.0]);
    let watch = timed_run(&mut sim, |_, _| {})?;
    let kinetic = 0.5 * layout.mass.iter().sum::<f64>() * speed * speed;
    Ok(finish(&sim, &watch, kinetic, dx))
}

/// A single row of granite particles (2 neighbours each, no symmetry planes) stretched and
/// squeezed by v = v0 sin(π x / L), with kernel-gradient correction on (its matrix is then
/// singular and must fall back), for one transit time. Energy over the initial kinetic.
pub fn few_neighbours(comm: &dyn Comm, dx: f64) -> Result<Outcome> {
    let n = 60;
    let rho = 2773.0;
    let mut b = LayoutBuilder::new(&["elastic_granite"], dx);
    b.fill([0.0, 0.0], [n as f64 * dx, dx], 0, 0, rho, |_| true);
    let length = n as f64 * dx;
    let c_p = ((47.2e9 + 4.0 / 3.0 * 24.9e9) / rho).sqrt();
    let opts = Options {
        kernel_correction: true,
        ..Options::default()
    };
    let run = run_config(
        length / c_p,
        vec![boundary(Side::Left, BoundaryKind::Free, 0.0)],
        &opts,
    );
    let layout = b.layout;
    let mut sim = Simulation::from_parts(
        comm,
        run,
        vec![material("elastic_granite")],
        &layout,
        &[None],
    )?;
    let v0 = 1.0;
    sim.set_velocity(|_, x| [v0 * (std::f64::consts::PI * x[0] / length).sin(), 0.0]);
    let watch = timed_run(&mut sim, |_, _| {})?;
    let kinetic = 0.25 * layout.mass.iter().sum::<f64>() * v0 * v0;
    Ok(finish(&sim, &watch, kinetic, dx))
}
