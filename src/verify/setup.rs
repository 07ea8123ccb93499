//! Building blocks shared by the problems: lattice layouts, run tables, materials from the
//! default material file, a timed run that also watches the time step.

use super::{Cost, Options};
use crate::config::{
    Boundary, BoundaryKind, ChargeKind, Config, Hole, MaterialTable, RunConfig, Side, SphParams,
    DEFAULT_FLUID_H_MAX_RATIO,
};
use crate::generation::transition::{self, TransitionReport};
use crate::geometry::Point;
use crate::layout::Layout;
use crate::materials::{from_table, History, Material};
use crate::parallel::Comm;
use crate::solver::{Simulation, Totals};
use crate::Result;
use std::path::Path;

use std::time::Instant;

/// The project's default material tables (configs/materials.toml), compiled in.
pub const MATERIALS: &str = include_str!("../../configs/materials.toml");

pub fn material_table(name: &str) -> MaterialTable {
    let all: toml::Table = toml::from_str(MATERIALS).expect("configs/materials.toml parses");
    all[name]
        .as_table()
        .unwrap_or_else(|| panic!("configs/materials.toml has no [{name}]"))
        .clone()
}

pub fn material(name: &str) -> Box<dyn Material> {
    from_table(name, &material_table(name)).expect("default material builds")
}

/// A linear-elastic material from E, ν, ρ.
pub fn elastic(name: &str, youngs: f64, poisson: f64, rho: f64) -> Box<dyn Material> {
    let text = format!(
        "model = \"elastic\"\ndensity = \"{rho} kg/m^3\"\nyoungs_modulus = \"{youngs} Pa\"\npoisson_ratio = {poisson}\n"
    );
    let table: MaterialTable = toml::from_str(&text).expect("elastic table");
    from_table(name, &table).expect("elastic material builds")
}

/// Particles of a layout being built: one per call, spacing dx, density rho.
pub struct LayoutBuilder {
    pub layout: Layout,
    dx: f64,
}

impl LayoutBuilder {
    pub fn new(materials: &[&str], dx: f64) -> LayoutBuilder {
        LayoutBuilder {
            layout: Layout {
                materials: materials.iter().map(|s| s.to_string()).collect(),
                ..Default::default()
            },
            dx,
        }
    }

    pub fn push(&mut self, x: Point, material: u16, region: u16, rho: f64) {
        let l = &mut self.layout;
        let v = self.dx * self.dx;
        l.id.push(l.id.len() as u64);
        l.x.push(x);
        l.region.push(region);
        l.material.push(material);
        l.volume.push(v);
        l.mass.push(rho * v);
        l.spacing.push(self.dx);
    }

    /// This rank's share of the layout: every `size`-th particle by id (the solver balances
    /// them into strips), all of them on one rank.
    pub fn share(self, comm: &dyn Comm) -> Layout {
        let (rank, size) = (comm.rank(), comm.size() as u64);
        if size == 1 {
            return self.layout;
        }
        let l = self.layout;
        let mine: Vec<usize> = (0..l.len())
            .filter(|&i| (l.id[i] % size) as usize == rank)
            .collect();
        Layout {
            id: mine.iter().map(|&i| l.id[i]).collect(),
            x: mine.iter().map(|&i| l.x[i]).collect(),
            region: mine.iter().map(|&i| l.region[i]).collect(),
            material: mine.iter().map(|&i| l.material[i]).collect(),
            volume: mine.iter().map(|&i| l.volume[i]).collect(),
            mass: mine.iter().map(|&i| l.mass[i]).collect(),
            spacing: mine.iter().map(|&i| l.spacing[i]).collect(),
            materials: l.materials,
        }
    }

    /// A square lattice over [lo, hi] (cell centres) where `keep` holds.
    pub fn fill(
        &mut self,
        lo: Point,
        hi: Point,
        material: u16,
        region: u16,
        rho: f64,
        keep: impl Fn(Point) -> bool,
    ) {
        let nx = ((hi[0] - lo[0]) / self.dx).round() as usize;
        let ny = ((hi[1] - lo[1]) / self.dx).round() as usize;
        for j in 0..ny {
            for i in 0..nx {
                let p = [
                    lo[0] + (i as f64 + 0.5) * self.dx,
                    lo[1] + (j as f64 + 0.5) * self.dx,
                ];
                if keep(p) {
                    self.push(p, material, region, rho);
                }
            }
        }
    }
}

/// A bar of square-lattice segments `(start, end, spacing)` of cell-centred particles of
/// material `name`, all `height` high, density `rho`.
pub fn segmented_bar(name: &str, segments: &[(f64, f64, f64)], height: f64, rho: f64) -> Layout {
    let mut l = Layout {
        materials: vec![name.into()],
        ..Default::default()
    };
    for &(start, end, s) in segments {
        let nx = ((end - start) / s).round() as usize;
        let ny = (height / s).round() as usize;
        for j in 0..ny {
            for i in 0..nx {
                l.id.push(l.id.len() as u64);
                l.x.push([start + (i as f64 + 0.5) * s, (j as f64 + 0.5) * s]);
                l.region.push(0);
                l.material.push(0);
                l.volume.push(s * s);
                l.mass.push(rho * s * s);
                l.spacing.push(s);
            }
        }
    }
    l
}

/// The generator's relaxation of the points beside each change of spacing
/// (`generation::transition`) on a one-body layout of density `rho`, masses following the
/// volumes.
pub fn relax_transitions(
    layout: &mut Layout,
    boundaries: &[Boundary],
    rho: f64,
    opts: &Options,
) -> TransitionReport {
    let group = vec![0; layout.len()];
    let setting = transition::Setting {
        kernel: opts.kernel,
        h_over_dx: opts.h_over_dx,
        boundaries,
        freedom: transition::Freedom::PositionsAndVolumes,
    };
    let (x, v, s) = (&mut layout.x, &mut layout.volume, &layout.spacing);
    let report = transition::relax(x, v, s, &group, &setting);
    for (m, v) in layout.mass.iter_mut().zip(&layout.volume) {
        *m = rho * v;
    }
    report
}

/// A run table with the given options: the `[run]` defaults, but output at the end only and no
/// artificial stress (the problems that need it set it).
pub fn run_config(end_time: f64, boundaries: Vec<Boundary>, opts: &Options) -> RunConfig {
    RunConfig {
        end_time,
        output_interval: end_time,
        sph: SphParams {
            kernel: opts.kernel,
            h_over_dx: opts.h_over_dx,
            artificial_stress: 0.0,
            kernel_correction: opts.kernel_correction,
            ..SphParams::default()
        },
        boundaries,
        ..RunConfig::default()
    }
}

/// `run` with the fluids' h rule of `opts.fluid_h` (the default cap of
/// `run.fluid_h_max_ratio` over the base h of spacing `dx`).
pub fn fluid_h(mut run: RunConfig, dx: f64, opts: &Options) -> RunConfig {
    run.fluid_h = opts
        .fluid_h
        .with_cap(DEFAULT_FLUID_H_MAX_RATIO * opts.h_over_dx * dx);
    run
}

/// Symmetry planes at y = 0 and y = width: a strip becomes a uniaxial-strain bar.
pub fn lateral_symmetry(width: f64) -> Vec<Boundary> {
    vec![
        boundary(Side::Bottom, BoundaryKind::Symmetry, 0.0),
        boundary(Side::Top, BoundaryKind::Symmetry, width),
    ]
}

pub fn boundary(side: Side, kind: BoundaryKind, position: f64) -> Boundary {
    Boundary {
        side,
        kind,
        position,
    }
}

/// A plain charge lit along the left edge (x = 0) of a strip `rows` particles of `dx` high:
/// one detonation point per row, so the front is planar.
pub fn plane_charge(dx: f64, rows: usize) -> Hole {
    let width = rows as f64 * dx;
    Hole {
        centre: [0.0, 0.5 * width],
        radius: width,
        charge: ChargeKind::Plain,
        direction: 0.0,
        delay: 0.0,
        detonation_points: (0..rows).map(|j| [0.0, (j as f64 + 0.5) * dx]).collect(),
        notch: None,
    }
}

/// What a timed run observed besides its cost.
#[derive(Clone, Debug, Default)]
pub struct Watch {
    pub cost: Cost,
    /// Totals of every step.
    pub totals: Vec<Totals>,
    /// Smallest dt over the first dt (the last step, cut to the end time, excluded).
    pub dt_ratio: f64,
}

impl Watch {
    /// Largest |E − E0| / scale over the run, E = kinetic + internal.
    pub fn energy_error(&self, scale: f64) -> f64 {
        let Some(first) = self.totals.first() else {
            return f64::NAN;
        };
        let e0 = first.kinetic + first.internal;
        self.totals
            .iter()
            .map(|t| (t.kinetic + t.internal - e0).abs() / scale)
            .fold(0.0, f64::max)
    }
}

/// Run to the end time; `observe` sees the simulation after every step.
pub fn timed_run(
    sim: &mut Simulation,
    mut observe: impl FnMut(&Simulation, &Totals),
) -> Result<Watch> {
    let particles = sim.particles();
    let start = Instant::now();
    let mut watch = Watch {
        dt_ratio: 1.0,
        ..Default::default()
    };
    let mut last = sim.time;
    let mut min_dt = f64::INFINITY;
    let first_step = sim.step;
    let first_base = sim.levels.base_steps;
    let end = sim.run.end_time;
    sim.run_to_end(|s, t| {
        if s.time < end {
            min_dt = min_dt.min(s.time - last);
        }
        last = s.time;
        watch.totals.push(*t);
        observe(s, t);
    })?;
    let wall = sim.comm.max_f64(start.elapsed().as_secs_f64());
    if min_dt.is_finite() && sim.dt_first > 0.0 {
        watch.dt_ratio = min_dt / sim.dt_first;
    }
    watch.cost = Cost {
        particles,
        // Multi-rate: the base steps (the rate is then the single-rate equivalent's).
        steps: if sim.run.time_levels > 0 {
            sim.levels.base_steps - first_base
        } else {
            sim.step - first_step
        },
        wall_s: wall,
        ranks: sim.comm.size(),
    };
    Ok(watch)
}

/// Particles that ended up inside another material: inside the convex hull of that
/// material's particles within 1.5 dx (no half-plane around the particle is free of them).
/// At a contact surface the other material covers less than a half-plane, and a wall two
/// particles thick between two materials has neither all around it (a majority-of-neighbours
/// count flagged such walls). A count over the gathered state, so identical on every rank.
pub fn interpenetrated(sim: &Simulation, dx: f64) -> usize {
    interpenetrated_by_material(sim, dx)
        .iter()
        .map(|(_, n)| n)
        .sum()
}

/// The same count per material (name, particles inside other materials).
pub fn interpenetrated_by_material(sim: &Simulation, dx: f64) -> Vec<(String, usize)> {
    let st = sim.gather_sorted();
    let n = st.owned;
    let inside = enclosing_materials(&st.x[..n], &st.id[..n], &st.material[..n], dx);
    let mut counts = vec![0usize; sim.materials.len()];
    for (i, mask) in inside.iter().enumerate() {
        if *mask != 0 {
            counts[st.material[i] as usize] += 1;
        }
    }
    sim.materials
        .iter()
        .zip(counts)
        .map(|(m, c)| (m.name().to_string(), c))
        .collect()
}

/// A failed particle below its reference density: a fragment among opened cracks, which
/// carries neither tension nor (with p = 0 and the fractured strength at p = 0) shear. Failed
/// rock at ρ ≥ ρ0 (crushed, still compacted) and intact solid still enclose.
pub fn is_fragment(material: &dyn Material, history: &History, rho: f64) -> bool {
    material.is_failed(history) && rho < material.rho0()
}

/// For every particle, the set (bit m for material m < 64) of other materials whose
/// particles within 1.5 dx enclose it: no half-plane around it is free of them.
pub fn enclosing_materials(x: &[[f64; 2]], id: &[u64], material: &[u16], dx: f64) -> Vec<u64> {
    enclosing_materials_among(x, id, material, &vec![true; x.len()], dx)
}

/// [`enclosing_materials`] with only the particles where `encloses` holds counted as
/// enclosing; the others are ignored (e.g. fragments of failed, dilated rock: a granular
/// cloud that another material's particles may mix with).
pub fn enclosing_materials_among(
    x: &[[f64; 2]],
    id: &[u64],
    material: &[u16],
    encloses: &[bool],
    dx: f64,
) -> Vec<u64> {
    let list = crate::neighbours::NeighbourList::build(x, id, x.len(), 1.5 * dx);
    (0..x.len())
        .map(|i| {
            let mut angles: Vec<(u16, f64)> = list
                .of(i)
                .iter()
                .map(|&j| j as usize)
                .filter(|&j| material[j] != material[i] && encloses[j])
                .map(|j| {
                    let d = [x[j][0] - x[i][0], x[j][1] - x[i][1]];
                    (material[j], d[1].atan2(d[0]))
                })
                .collect();
            angles.sort_by(|a, b| a.0.cmp(&b.0).then(a.1.total_cmp(&b.1)));
            angles
                .chunk_by(|a, b| a.0 == b.0)
                .filter(|group| largest_gap(group.iter().map(|a| a.1)) < std::f64::consts::PI)
                .fold(0u64, |mask, group| mask | 1u64 << group[0].0.min(63))
        })
        .collect()
}

/// Largest angle between consecutive directions (sorted, in (−π, π]), around the circle;
/// 2π for fewer than two directions.
fn largest_gap(sorted: impl Iterator<Item = f64>) -> f64 {
    let a: Vec<f64> = sorted.collect();
    if a.len() < 2 {
        return std::f64::consts::TAU;
    }
    let wrap = a[0] + std::f64::consts::TAU - a[a.len() - 1];
    a.windows(2).map(|w| w[1] - w[0]).fold(wrap, f64::max)
}

/// A scene from configs/`name`.toml with `edit` applied to its TOML before validation (so the
/// usual checks, e.g. the resolution check, apply to the edited scene).
pub fn scene_variant(name: &str, edit: impl FnOnce(&mut toml::Table)) -> Result<Config> {
    let path = Path::new(env!("CARGO_MANIFEST_DIR")).join(format!("configs/{name}.toml"));
    let text = std::fs::read_to_string(&path)?;
    let mut doc: toml::Table =
        toml::from_str(&text).map_err(|source| crate::Error::ConfigSyntax {
            path: path.clone(),
            source,
        })?;
    edit(&mut doc);
    let text = toml::to_string(&doc)?;
    Config::from_text(&text, &path)
}

/// Set `table.key = value` in a scene's TOML (the table created if missing).
pub fn set(doc: &mut toml::Table, table: &str, key: &str, value: impl Into<toml::Value>) {
    let t = doc
        .entry(table)
        .or_insert_with(|| toml::Value::Table(toml::Table::new()));
    if let toml::Value::Table(t) = t {
        t.insert(key.into(), value.into());
    }
}

/// The edits every quick blasting scene shares: the gap as void (an air gap breaks down at
/// the first contact with the products, see tests/hard_cases.rs) and no gauges.
pub fn void_gap_no_gauges(doc: &mut toml::Table) {
    set(doc, "fill", "gap", "void");
    set(doc, "run", "gauges", toml::Value::Array(Vec::new()));
}

/// The single-hole shaped charge cut to a 120 mm block at 2 mm with a void gap: runs to
/// 0.7 ms in seconds (tests/blast_stability.rs).
pub fn coarse_single_hole() -> Result<Config> {
    scene_variant("single_hole", |doc| {
        set(
            doc,
            "domain",
            "lo",
            toml::Value::try_from(["-60 mm", "-60 mm"]).expect("lo"),
        );
        set(
            doc,
            "domain",
            "hi",
            toml::Value::try_from(["60 mm", "60 mm"]).expect("hi"),
        );
        set(doc, "particles", "spacing", "2 mm");
        void_gap_no_gauges(doc);
    })
}

#[cfg(test)]
mod tests {
    use super::{enclosing_materials, enclosing_materials_among, largest_gap};
    use std::f64::consts::PI;

    /// One particle of material 1 ringed by six of material 0 at 1 dx.
    fn ring(dx: f64) -> (Vec<[f64; 2]>, Vec<u64>, Vec<u16>) {
        let mut x = vec![[0.0, 0.0]];
        x.extend((0..6).map(|k| {
            let a = k as f64 * PI / 3.0;
            [dx * a.cos(), dx * a.sin()]
        }));
        let material = [1].into_iter().chain([0; 6]).collect();
        (x, (0..7).collect(), material)
    }

    #[test]
    fn only_the_counted_particles_enclose() {
        let dx = 2e-3;
        let (x, id, material) = ring(dx);
        assert_eq!(enclosing_materials(&x, &id, &material, dx)[0], 1);
        // All six counted: enclosed, as without the flags.
        let all = [true; 7];
        assert_eq!(
            enclosing_materials_among(&x, &id, &material, &all, dx)[0],
            1
        );
        // One of the six ignored: a 120° gap, still enclosed.
        let one_off = [true, false, true, true, true, true, true];
        assert_eq!(
            enclosing_materials_among(&x, &id, &material, &one_off, dx)[0],
            1
        );
        // Three in a row ignored: a 240° gap, a half-plane free of them.
        let half_off = [true, false, false, false, true, true, true];
        assert_eq!(
            enclosing_materials_among(&x, &id, &material, &half_off, dx)[0],
            0
        );
    }

    #[test]
    fn largest_gap_tells_a_surrounded_point_from_a_surface_point() {
        // Six neighbours all around: gaps of 60°.
        let around = (0..6).map(|k| -PI + (k as f64 + 0.5) * PI / 3.0);
        assert!((largest_gap(around) - PI / 3.0).abs() < 1e-12);
        // Neighbours across a flat contact only (−48°..48°): the free side is the gap.
        let surface = [-0.84, 0.0, 0.84].into_iter();
        assert!((largest_gap(surface) - (2.0 * PI - 1.68)).abs() < 1e-12);
        assert_eq!(largest_gap([1.0].into_iter()), 2.0 * PI);
    }
}
