//! The distributed SPH solid-dynamics core.
//!
//! A run reads like a recipe: bodies (a [`Layout`] and its materials) → relations (strips,
//! halos, neighbour lists, boundaries) → dynamics (the pair sums of [`physics`]) → the time
//! loop of [`integrate`]. Physics sees owned + halo slices only; every exchange and reduction
//! goes through [`Comm`], and every sum runs in an order fixed by global ids, so a run gives
//! the same bits on any number of ranks and threads.
//!
//! State at the top of a step (and in a snapshot): x^n, v^(n−1/2), ρ^n, e^n, s^n, p^n, c^n,
//! history^n, the previous dt, with halo and neighbour lists built at x^n.

pub mod boundaries;
pub mod decomposition;
pub mod integrate;
pub mod multirate;
pub mod output;
pub mod physics;
pub mod run;
pub mod state;
pub mod stops;

mod breakdown;
mod diagnostics;
mod gauges;

pub use breakdown::Breakdown;
pub use diagnostics::Totals;
pub use gauges::{Gauge, GaugeReading};

use crate::config::{Config, FluidH, Hole, RunConfig};
use crate::geometry::Point;
use crate::layout::Layout;
use crate::materials::{self, InitContext, Material, PointState, StrainRate};
use crate::neighbours::NeighbourList;
use crate::parallel::Comm;
use crate::{Error, Result};
use boundaries::{Boundaries, Ghost};
use decomposition::Decomposition;
use physics::{ForcesOut, PairParams};
use state::State;

pub struct Simulation<'c> {
    pub comm: &'c dyn Comm,
    pub run: RunConfig,
    params: PairParams,
    pub materials: Vec<Box<dyn Material>>,
    state: State,
    boundaries: Boundaries,
    decomposition: Decomposition,
    ghosts: Vec<Ghost>,
    neighbours: NeighbourList,
    /// Largest smoothing length (fixes the search radius and the halo width).
    h_max: f64,
    /// Smallest smoothing length (fixes the skin).
    h_min: f64,
    /// Smallest smoothing length of the layout (h/dx × its finest spacing): a density-h fluid
    /// below it has shrunk its h with its compression (the breakdown report says so).
    h_layout_min: f64,
    pub time: f64,
    pub step: u64,
    /// dt of the previous step (0 before the first).
    pub dt_prev: f64,
    pub dt_first: f64,
    /// Whether halo, ghosts and neighbour lists are valid for the current positions.
    ready: bool,
    /// Owned positions when the lists were built; lists hold pairs within radius + skin, so
    /// they stay complete until two particles have closed the skin between them.
    built_at: Vec<Point>,
    /// Owned smoothing lengths when the lists were built (fluid h may grow since).
    built_h: Vec<f64>,
    pub gauges: Vec<Gauge>,
    /// Wall seconds this rank has spent in halo exchanges and migration (waiting for the
    /// other ranks included).
    pub exchange_seconds: f64,
    /// How many times this run (since its start or restart) has built the neighbour lists.
    pub list_builds: u64,
    /// Multi-rate stepping: this rank's particle updates per level and the base steps.
    pub levels: multirate::LevelCounts,
}

/// The fluid h cap a run uses: none when no material is a fluid (a rock-only scene then skips
/// the h exchange and the h reductions of every step).
fn fluid_h_in_use(fluid_h: Option<FluidH>, materials: &[Box<dyn Material>]) -> Option<FluidH> {
    fluid_h.filter(|_| materials.iter().any(|m| m.is_fluid()))
}

impl<'c> Simulation<'c> {
    /// Materials from the config, in the layout's material order; holes by region.
    pub fn new(comm: &'c dyn Comm, config: &Config, layout: Layout) -> Result<Simulation<'c>> {
        let materials = layout
            .materials
            .iter()
            .map(|name| {
                let table = config.materials.get(name).ok_or_else(|| {
                    Error::field("layout.materials", name, "is not defined in the config")
                })?;
                materials::from_table(name, table)
            })
            .collect::<Result<Vec<_>>>()?;
        let holes: Vec<Option<Hole>> = config
            .scene
            .regions
            .iter()
            .map(|r| r.hole.map(|k| config.scene.holes[k].clone()))
            .collect();
        Simulation::from_parts(comm, config.run.clone(), materials, &layout, &holes)
    }

    /// A run from its parts: `holes[region]` is the hole of each layout region.
    pub fn from_parts(
        comm: &'c dyn Comm,
        mut run: RunConfig,
        materials: Vec<Box<dyn Material>>,
        layout: &Layout,
        holes: &[Option<Hole>],
    ) -> Result<Simulation<'c>> {
        run.end_time = stops::end_on_grid(run.end_time, run.output_interval);
        run.fluid_h = fluid_h_in_use(run.fluid_h, &materials);
        // A run built in code, not from a config, gets the config's check.
        let levels = i64::from(run.time_levels);
        run.time_levels =
            crate::config::time_levels(Some(levels), run.sph.xsph, "run.time_levels")?;
        // Each rank checks its own rows; all must know before the first collective.
        let unknown = layout
            .material
            .iter()
            .find(|&&m| m as usize >= materials.len())
            .map(|&m| Error::field("layout.material", m, "has no material of that index"));
        crate::parallel::agree(comm, unknown.map_or(Ok(()), Err))?;
        let mut st = State::default();
        for i in 0..layout.len() {
            let m = layout.material[i] as usize;
            let material = &materials[m];
            let h = run.sph.h_over_dx * layout.spacing[i];
            let rho = layout.mass[i] / layout.volume[i];
            st.push_partial(
                layout.id[i],
                layout.x[i],
                [0.0, 0.0],
                layout.mass[i],
                rho,
                h,
            );
            let hole = holes
                .get(layout.region[i] as usize)
                .and_then(|h| h.as_ref());
            st.material[i] = m as u16;
            st.e[i] = material.initial_energy();
            st.history[i] = material.init_history(&InitContext {
                id: layout.id[i],
                volume: layout.volume[i],
                position: layout.x[i],
                hole,
                smoothing_length: h,
            });
            // A zero-strain update sets pressure and sound speed consistently with ρ and e.
            let mut ps = PointState {
                rho,
                e: st.e[i],
                c: material.sound_speed(rho, st.e[i]),
                ..Default::default()
            };
            material.update(&StrainRate::default(), &mut ps, &mut st.history[i]);
            st.p[i] = ps.p;
            st.c[i] = ps.c;
            st.s[i] = ps.s;
            st.failed[i] = material.is_failed(&st.history[i]);
        }
        st.owned = layout.len();
        let boundaries = Boundaries::new(&run.boundaries);
        boundaries.mark(&mut st, run.sph.h_over_dx);
        let h_max = comm.max_f64(st.h.iter().copied().fold(0.0, f64::max));
        let h_min = comm.min_f64(st.h.iter().copied().fold(f64::INFINITY, f64::min));
        if h_max.is_nan() || h_max <= 0.0 {
            return Err(Error::Run("no particles to simulate".into()));
        }
        let params = PairParams::from_run(&run).with_fluids(&materials, run.fluid_h.is_some());
        let mut sim = Simulation {
            comm,
            params,
            run,
            materials,
            state: st,
            boundaries,
            decomposition: Decomposition::new(),
            ghosts: Vec::new(),
            neighbours: NeighbourList::default(),
            h_max,
            h_min,
            h_layout_min: h_min,
            time: 0.0,
            step: 0,
            dt_prev: 0.0,
            dt_first: 0.0,
            ready: false,
            built_at: Vec::new(),
            built_h: Vec::new(),
            gauges: Vec::new(),
            exchange_seconds: 0.0,
            list_builds: 0,
            levels: Default::default(),
        };
        sim.gauges = sim.find_gauges();
        Ok(sim)
    }

    /// Continue from a snapshot read by [`output::read_restart`].
    pub fn restore(
        comm: &'c dyn Comm,
        config: &Config,
        point: output::RestartPoint,
    ) -> Result<Simulation<'c>> {
        let materials = point
            .materials
            .iter()
            .map(|name| {
                let table = config.materials.get(name).ok_or_else(|| {
                    Error::field("restart.materials", name, "is not defined in the config")
                })?;
                materials::from_table(name, table)
            })
            .collect::<Result<Vec<_>>>()?;
        // Each rank checks its own rows; all must know before the first collective.
        let st = output::state_from_snapshot(&point.snapshot).and_then(|mut st| {
            if point.snapshot.values::<f64>("dt_own").is_err() {
                // A single-rate run's particles all took its last step.
                st.dt_own.fill(point.dt_prev);
            }
            for i in 0..st.owned {
                let m = materials.get(st.material[i] as usize).ok_or_else(|| {
                    Error::field("snapshot.material", st.material[i], "has no material")
                })?;
                st.failed[i] = m.is_failed(&st.history[i]);
            }
            Ok(st)
        });
        let st = crate::parallel::agree(comm, st)?;
        let h_max = comm.max_f64(st.h.iter().copied().fold(0.0, f64::max));
        let h_min = comm.min_f64(st.h.iter().copied().fold(f64::INFINITY, f64::min));
        let h_layout_min = config.run.sph.h_over_dx * config.scene.size_field().finest();
        let mut run = config.run.clone();
        run.end_time = stops::end_on_grid(run.end_time, run.output_interval);
        run.fluid_h = fluid_h_in_use(run.fluid_h, &materials);
        Ok(Simulation {
            comm,
            params: PairParams::from_run(&run).with_fluids(&materials, run.fluid_h.is_some()),
            run,
            materials,
            state: st,
            boundaries: Boundaries::new(&config.run.boundaries),
            decomposition: Decomposition::new(),
            ghosts: Vec::new(),
            neighbours: NeighbourList::default(),
            h_max,
            h_min,
            h_layout_min,
            time: point.snapshot.time,
            step: point.snapshot.step,
            dt_prev: point.dt_prev,
            dt_first: point.dt_first,
            ready: false,
            built_at: Vec::new(),
            built_h: Vec::new(),
            gauges: point
                .gauges
                .into_iter()
                .map(|(name, id)| Gauge { name, id })
                .collect(),
            exchange_seconds: 0.0,
            list_builds: 0,
            levels: Default::default(),
        })
    }

    /// The particles: owned first, then halo copies and ghosts (valid after a step).
    pub fn state(&self) -> &State {
        &self.state
    }

    /// Set the density and stress of the owned particles (before the first step): `f(id, x)`
    /// gives (ρ, p, s) with s the deviator [xx, yy, xy, zz].
    pub fn set_stress(&mut self, f: impl Fn(u64, Point) -> (f64, f64, [f64; 4])) {
        self.state.truncate_to_owned();
        for i in 0..self.state.owned {
            (self.state.rho[i], self.state.p[i], self.state.s[i]) =
                f(self.state.id[i], self.state.x[i]);
        }
        self.ready = false;
    }

    /// Set the specific internal energy of the owned particles of `material` to `e(ρ)`
    /// (between steps: a prescribed pressure through the material's equation of state).
    pub fn set_energy(&mut self, material: u16, e: impl Fn(f64) -> f64) {
        let st = &mut self.state;
        for i in 0..st.owned {
            if st.material[i] == material {
                st.e[i] = e(st.rho[i]);
            }
        }
    }

    /// Set the initial velocity (before the first step).
    pub fn set_velocity(&mut self, v: impl Fn(u64, Point) -> Point) {
        self.state.truncate_to_owned();
        for i in 0..self.state.owned {
            if !Boundaries::is_fixed(&self.state, i) {
                self.state.v[i] = v(self.state.id[i], self.state.x[i]);
            }
        }
        self.ready = false;
    }

    /// Move the fixed layers at a constant velocity (grips): `v(id, x)` for each fixed particle.
    pub fn set_grip_velocity(&mut self, v: impl Fn(u64, Point) -> Point) {
        self.state.truncate_to_owned();
        for i in 0..self.state.owned {
            if Boundaries::is_fixed(&self.state, i) {
                self.state.v[i] = v(self.state.id[i], self.state.x[i]);
            }
        }
        self.ready = false;
    }

    /// Search radius: the largest pair support.
    fn radius(&self) -> f64 {
        2.0 * self.h_max
    }

    /// Extra search distance that lets lists be reused over several steps (a tenth of the
    /// finest pair support).
    fn skin(&self) -> f64 {
        0.1 * (2.0 * self.h_min)
    }

    /// Reuse the lists while every particle has moved less than half the skin since they were
    /// built (a global test, so all ranks agree); otherwise rebuild.
    fn update_relations(&mut self) {
        if !self.ready {
            self.relate();
            return;
        }
        let st = &self.state;
        // Squared distances: no hypot per particle (when the lists are rebuilt does not
        // change the results, only how many pairs outside the support they carry).
        let moved2 = (0..st.owned)
            .map(|i| {
                let a = self.built_at[i];
                let d = [st.x[i][0] - a[0], st.x[i][1] - a[1]];
                d[0] * d[0] + d[1] * d[1]
            })
            .fold(0.0, f64::max);
        // A pair's support h_a + h_b grows by at most twice the largest growth of an h.
        let grown = if self.run.fluid_h.is_some() {
            (0..st.owned)
                .map(|i| st.h[i] - self.built_h[i])
                .fold(0.0, f64::max)
        } else {
            0.0
        };
        if 2.0 * self.comm.max_f64(moved2.sqrt() + grown) >= self.skin() {
            self.relate();
            return;
        }
        let start = std::time::Instant::now();
        self.decomposition
            .refresh_kinematics(self.comm, &mut self.state);
        self.exchange_seconds += start.elapsed().as_secs_f64();
        let first = self.decomposition.halo_end;
        Boundaries::refresh_ghost_kinematics(&self.ghosts, &mut self.state, first);
    }

    /// Migrate, rebuild halo (kinematics fields), ghosts and neighbour lists at the current x.
    fn relate(&mut self) {
        self.state.truncate_to_owned();
        // A relative margin keeps pairs right at the search radius inside the halo despite
        // rounding.
        let width = (self.radius() + self.skin()) * (1.0 + 1e-9);
        let start = std::time::Instant::now();
        self.decomposition.refresh(
            self.comm,
            &mut self.state,
            width,
            self.run.rebalance_threshold,
            self.run.time_levels,
        );
        self.exchange_seconds += start.elapsed().as_secs_f64();
        self.ghosts = self.boundaries.add_ghosts(&mut self.state, width);
        self.neighbours = NeighbourList::build_variable(
            &self.state.x,
            &self.state.id,
            &self.state.h,
            self.state.owned,
            self.skin(),
        );
        self.built_at = self.state.x[..self.state.owned].to_vec();
        self.built_h = self.state.h[..self.state.owned].to_vec();
        self.ready = true;
        self.list_builds += 1;
    }

    /// Halo and ghost stress fields up to date for the forces stage.
    fn refresh_stress(&mut self) {
        let start = std::time::Instant::now();
        self.decomposition
            .refresh_stress(self.comm, &mut self.state, self.run.fluid_h.is_some());
        self.exchange_seconds += start.elapsed().as_secs_f64();
        let first = self.decomposition.halo_end;
        Boundaries::refresh_ghost_stress(&self.ghosts, &mut self.state, first);
    }

    /// One time step (with `run.time_levels` > 0 one block of multi-rate steps, see
    /// [`multirate`]); returns the totals at the step's start time (after the kick, which
    /// gives the half-step velocities they need).
    pub fn step(&mut self) -> Result<Totals> {
        if self.run.time_levels > 0 {
            return self.step_block();
        }
        if !self.ready {
            self.relate();
        }
        self.refresh_stress();
        let f = physics::forces(&self.state, &self.neighbours, &self.params);
        let acc = self.accelerations(&f);
        let (local_dt, limiting) =
            integrate::stable_dt(&self.state, &f, &acc, self.run.cfl, self.run.fluid_h);
        let dt = self.comm.min_f64(local_dt);
        if self.dt_first == 0.0 {
            self.dt_first = dt;
        }
        self.check_dt(dt, local_dt == dt && limiting != usize::MAX, limiting)?;
        let (dt, landing) = stops::step_to_stop(self.time, dt, self.next_stop());
        let dt_kick = if self.dt_prev == 0.0 {
            0.5 * dt
        } else {
            0.5 * (self.dt_prev + dt)
        };
        let v_old: Vec<Point> = self.state.v[..self.state.owned].to_vec();
        let e_old: Vec<f64> = self.state.e[..self.state.owned].to_vec();
        integrate::kick_drift(&mut self.state, &f, &acc, dt_kick, dt, Boundaries::is_fixed);
        let totals = self.totals(&v_old, &e_old);
        self.time = landing.unwrap_or(self.time + dt);
        self.step += 1;
        self.dt_prev = dt;
        self.update_relations();
        let k = self.kinematics_at_mid_step(dt);
        integrate::advance_materials(
            &mut self.state,
            &k,
            &self.materials,
            dt,
            self.time,
            self.run.fluid_h,
            None,
        );
        self.refresh_h_range();
        self.check_finite()?;
        Ok(totals)
    }

    /// The global h range after a material update (fluid h may have changed).
    fn refresh_h_range(&mut self) {
        if self.run.fluid_h.is_some() {
            let h = &self.state.h[..self.state.owned];
            self.h_max = self.comm.max_f64(h.iter().copied().fold(0.0, f64::max));
            self.h_min = self
                .comm
                .min_f64(h.iter().copied().fold(f64::INFINITY, f64::min));
        }
    }

    /// The next time a step must land on exactly: the next output time or the end time.
    pub fn next_stop(&self) -> f64 {
        stops::next_stop(self.time, self.run.end_time, self.run.output_interval)
    }

    /// The velocity gradients of the step at its mid positions x^(n+½) = x^(n+1) − ½ dt
    /// v^(n+½) (owned, halo and ghosts alike): the work of the stress in the two kicks around
    /// the step is the stress power at x^n and at x^(n+1), whose mean the mid positions give
    /// to second order; at x^(n+1) the energy equation would err at first order in dt
    /// (`examples/energy_probe` measures it). With XSPH the mid positions are off by ½ dt
    /// times its correction.
    fn kinematics_at_mid_step(&self, dt: f64) -> Vec<physics::KinematicsOut> {
        physics::kinematics_shifted(&self.state, &self.neighbours, &self.params, 0.5 * dt)
    }

    /// Accelerations with the boundary dashpots.
    fn accelerations(&self, f: &[ForcesOut]) -> Vec<[f64; 2]> {
        // Only the absorbing layer needs the wave speeds (a virtual call per particle).
        let speeds: Vec<(f64, f64)> = (0..self.state.owned)
            .map(|i| {
                if self.state.flags[i] & state::flag::ABSORBING == 0 {
                    return (0.0, 0.0);
                }
                let m = &self.materials[self.state.material[i] as usize];
                let c = self.state.c[i];
                (c, m.shear_wave_speed(self.state.rho[i], self.state.e[i]))
            })
            .collect();
        (0..self.state.owned)
            .map(|i| {
                let mut a = f[i].acc;
                self.boundaries.absorb(&self.state, &speeds, i, &mut a);
                a
            })
            .collect()
    }

    /// Step until the end time; `observe` sees each step's totals.
    pub fn run_to_end(&mut self, mut observe: impl FnMut(&Simulation, &Totals)) -> Result<()> {
        while self.time < self.run.end_time {
            let t = self.step()?;
            observe(self, &t);
        }
        Ok(())
    }

    /// Neighbour lists of the current relations (for tests and statistics).
    pub fn neighbours(&mut self) -> &NeighbourList {
        if !self.ready {
            self.relate();
        }
        &self.neighbours
    }
}
