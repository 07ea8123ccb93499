//! Multi-rate (block) time stepping, `run.time_levels` = K > 0: a particle whose stable step
//! is at least 2^k times the smallest steps every 2^k base steps (k ≤ K), so the coarse rock of
//! a graded scene steps 2, 4, 8 … times less often than the charge beside the fine wall.
//!
//! A block starts with every particle synchronised (the run's state at a snapshot is one):
//! all take forces and their stable steps dt_i; the base step Δ is the global minimum and
//! particle i gets level k_i = ⌊log2(min(dt_i, its pairs' step) / Δ)⌋ ≤ K (`pair_dts`). The block spans 2^top Δ, top the
//! largest level present (cut to land on the next output or end time, as a single step is).
//! At base sub-step s of the block the particles with s mod 2^k = 0 start a step of 2^k Δ:
//! forces (the pair pass adds terms only to them; their partners enter as they are, a
//! coarser partner with its stress from the start of its own step), then the leapfrog kick
//! ½ (dt_own + dt) a with their own previous step. Every particle drifts every sub-step with
//! its velocity. A particle whose step ends advances its density, energy and stress over it
//! from the velocity gradient at the step's mid positions: a partner of its level or a
//! coarser one moved with one velocity over the step and enters as in single-rate stepping;
//! a finer one was kicked within it and enters with its mean velocity over the step (its
//! displacement since the step's start, `State::x_start`, over dt). The gradients of every
//! level ending at a sub-step are taken before any of them advances.
//!
//! Momentum is exchanged pairwise only between particles stepping together; at a change of
//! level a pair's two impulses are taken at different times, so momentum and energy are
//! conserved to the order of the scheme rather than to round-off (docs/solver.md,
//! "Multi-rate stepping", measures it). Levels, Δ and every sum depend on the particles
//! alone, not on the ranks: a run is bit-identical on any rank count and across a restart
//! (snapshots fall on block ends, where every particle is synchronised; each particle's own
//! previous step is in the snapshot).

use super::boundaries::Boundaries;
use super::diagnostics::Totals;
use super::state::State;
use super::state::MAX_LEVEL;
use super::{integrate, physics, stops, Simulation};
use crate::geometry::Point;
use crate::kernel::{Kernel, KernelKind};
use crate::neighbours::NeighbourList;
use crate::Result;
use rayon::prelude::*;

/// The level of a particle with stable step `dt` over base step `base`: the largest k ≤ `cap`
/// with 2^k base ≤ dt.
pub fn level_of(dt: f64, base: f64, cap: u8) -> u8 {
    let mut k = 0;
    while k < cap && base * f64::from(2u32 << k) <= dt {
        k += 1;
    }
    k
}

/// The step each owned particle's pairs allow: cfl h_ij / (max(c_i, c_j) + |v_i − v_j|) over
/// its partners within the pair support. A particle's own step sees its own sound speed only;
/// beside a stiffer or faster partner (the tube striking the rock, products against the
/// tube) the pair's signal is faster, and a particle that stepped by its own would take
/// the partner's pulses in steps too long for them. Single-rate stepping never meets this:
/// every particle takes the smallest step.
fn pair_dts(st: &State, nl: &NeighbourList, kernel: KernelKind, cfl: f64) -> Vec<f64> {
    (0..st.owned)
        .into_par_iter()
        .map(|i| {
            nl_partners(st, nl, kernel, i)
                .map(|j| {
                    let h = Kernel::pair(kernel, st.h[i], st.h[j]).h;
                    let dv = [st.v[i][0] - st.v[j][0], st.v[i][1] - st.v[j][1]];
                    let signal = st.c[i].max(st.c[j]) + (dv[0] * dv[0] + dv[1] * dv[1]).sqrt();
                    cfl * h / signal
                })
                .fold(f64::INFINITY, f64::min)
        })
        .collect()
}

/// The partners of owned particle `i` within their pair support.
fn nl_partners<'a>(
    st: &'a State,
    nl: &'a NeighbourList,
    kernel: KernelKind,
    i: usize,
) -> impl Iterator<Item = usize> + 'a {
    nl.of(i).iter().map(|&j| j as usize).filter(move |&j| {
        let k = Kernel::pair(kernel, st.h[i], st.h[j]);
        let d = [st.x[i][0] - st.x[j][0], st.x[i][1] - st.x[j][1]];
        d[0] * d[0] + d[1] * d[1] < k.support2()
    })
}

/// Particle updates per level since the run (or its restart) started on this rank, finest
/// first, and the base steps taken.
#[derive(Clone, Copy, Debug, Default)]
pub struct LevelCounts {
    pub updates: [u64; MAX_LEVEL + 1],
    pub base_steps: u64,
}

impl Simulation<'_> {
    /// One block of multi-rate stepping (see the module); returns the totals at its start.
    pub(super) fn step_block(&mut self) -> Result<Totals> {
        if !self.ready {
            self.relate();
        }
        self.refresh_stress();
        // Sub-step 0: every particle starts a step.
        let f = physics::forces(&self.state, &self.neighbours, &self.params);
        let acc = self.accelerations(&f);
        let dts = integrate::particle_dts(&self.state, &f, &acc, self.run.cfl, self.run.fluid_h);
        let (local, limiting) =
            dts.iter()
                .enumerate()
                .fold((f64::INFINITY, usize::MAX), |best, (i, &dt)| {
                    if dt < best.0 {
                        (dt, i)
                    } else {
                        best
                    }
                });
        let base = self.comm.min_f64(local);
        if self.dt_first == 0.0 {
            self.dt_first = base;
        }
        self.check_dt(base, local == base && limiting != usize::MAX, limiting)?;
        let n = self.state.owned;
        let cap = self.run.time_levels;
        let pair = pair_dts(
            &self.state,
            &self.neighbours,
            self.params.sph.kernel,
            self.run.cfl,
        );
        for i in 0..n {
            self.state.level[i] = level_of(dts[i].min(pair[i]), base, cap);
        }
        self.limit_levels(cap);
        let top_local = self.state.level[..n].iter().copied().max().unwrap_or(0);
        let mut top = self.comm.max_f64(f64::from(top_local)) as u8;
        // A block reaching past the next stop is cut to land on it as a single step is; one
        // that would be cut below half its length takes fewer levels instead.
        let stop = self.next_stop();
        while top > 0 && stop - self.time < base * f64::from(1u32 << (top - 1)) {
            top -= 1;
        }
        for level in &mut self.state.level[..n] {
            *level = (*level).min(top);
        }
        let subs = 1u32 << top;
        let (length, landing) = stops::step_to_stop(self.time, base * f64::from(subs), stop);
        let sub = length / f64::from(subs);
        let t0 = self.time;
        for i in 0..n {
            self.state.x_start[i] = [self.state.x[i]; MAX_LEVEL];
        }
        let v_old: Vec<Point> = self.state.v[..n].to_vec();
        let e_old: Vec<f64> = self.state.e[..n].to_vec();
        self.kick(&f, &acc, sub, None);
        let totals = self.totals(&v_old, &e_old);
        for s in 0..subs {
            if s > 0 {
                self.refresh_stress();
                let n = self.state.owned;
                let active: Vec<bool> = self.state.level[..n]
                    .iter()
                    .map(|&k| s.is_multiple_of(1 << k))
                    .collect();
                let f =
                    physics::forces_of(&self.state, &self.neighbours, &self.params, Some(&active));
                let acc = self.accelerations(&f);
                self.kick(&f, &acc, sub, Some(&active));
            }
            let st = &mut self.state;
            for i in 0..st.owned {
                st.x[i][0] += sub * st.v[i][0];
                st.x[i][1] += sub * st.v[i][1];
            }
            self.time = if s + 1 == subs {
                landing.unwrap_or(t0 + length)
            } else {
                t0 + f64::from(s + 1) * sub
            };
            self.update_relations();
            self.advance_ending(s + 1, top, sub);
            self.refresh_h_range();
            self.check_finite()?;
        }
        self.step += 1;
        self.levels.base_steps += u64::from(subs);
        self.dt_prev = length;
        Ok(totals)
    }

    /// No particle more than one level above a partner within the pair support (Saitoh &
    /// Makino 2009's limiter, with a factor 2 between neighbours): a particle stepping 8 ×
    /// less often than the products beside it took their pressure as samples 8 base steps
    /// apart. Each round lowers a level to one above its lowest partner's; `cap` rounds reach
    /// every particle a level-0 one constrains.
    fn limit_levels(&mut self, cap: u8) {
        for _ in 0..cap {
            self.refresh_levels();
            let st = &self.state;
            let kernel = self.params.sph.kernel;
            let limited: Vec<u8> = (0..st.owned)
                .into_par_iter()
                .map(|i| {
                    nl_partners(st, &self.neighbours, kernel, i)
                        .map(|j| st.level[j] + 1)
                        .fold(st.level[i], u8::min)
                })
                .collect();
            let changed = limited != self.state.level[..self.state.owned];
            self.state.level[..self.state.owned].copy_from_slice(&limited);
            if self.comm.max_f64(f64::from(u8::from(changed))) == 0.0 {
                break;
            }
        }
    }

    /// The halo's and the ghosts' levels and step-start positions.
    fn refresh_levels(&mut self) {
        let start = std::time::Instant::now();
        self.decomposition
            .refresh_levels(self.comm, &mut self.state);
        self.exchange_seconds += start.elapsed().as_secs_f64();
        let first = self.decomposition.halo_end;
        Boundaries::refresh_ghost_levels(&self.ghosts, &mut self.state, first);
    }

    /// The kick of the owned particles `active` marks (all with `None`), each over its own
    /// step `sub` × 2^level: v += ½ (dt_own + dt) a (½ dt at a particle's first step), the
    /// viscous heat over dt into e.
    fn kick(
        &mut self,
        f: &[physics::ForcesOut],
        acc: &[[f64; 2]],
        sub: f64,
        active: Option<&[bool]>,
    ) {
        let st = &mut self.state;
        for i in 0..st.owned {
            if active.is_some_and(|a| !a[i]) {
                continue;
            }
            let level = st.level[i];
            let dt = sub * f64::from(1u32 << level);
            let dt_kick = if st.dt_own[i] == 0.0 {
                0.5 * dt
            } else {
                0.5 * (st.dt_own[i] + dt)
            };
            if !Boundaries::is_fixed(st, i) {
                st.v[i][0] += dt_kick * acc[i][0];
                st.v[i][1] += dt_kick * acc[i][1];
            }
            st.e[i] += dt * f[i].de_visc;
            st.dt_own[i] = dt;
            self.levels.updates[level as usize] += 1;
        }
    }

    /// Advance the materials of the particles whose step ends at sub-step `ended` (every
    /// level k with `ended` mod 2^k = 0), from the gradients of all of them first; then the
    /// step-start positions of the levels starting a step.
    fn advance_ending(&mut self, ended: u32, top: u8, sub: f64) {
        let levels: Vec<u8> = (0..=top)
            .filter(|&k| ended.is_multiple_of(1 << k))
            .collect();
        if levels.iter().any(|&k| k > 0) {
            self.refresh_levels();
        }
        let n = self.state.owned;
        let passes: Vec<(u8, Vec<bool>, Vec<physics::KinematicsOut>)> = levels
            .iter()
            .filter_map(|&k| {
                let readers: Vec<bool> = self.state.level[..n].iter().map(|&l| l == k).collect();
                if !readers.contains(&true) {
                    return None;
                }
                let dt = sub * f64::from(1u32 << k);
                let kin = physics::kinematics_at_level(
                    &self.state,
                    &self.neighbours,
                    &self.params,
                    k,
                    dt,
                    &readers,
                );
                Some((k, readers, kin))
            })
            .collect();
        for (k, readers, kin) in passes {
            integrate::advance_materials(
                &mut self.state,
                &kin,
                &self.materials,
                sub * f64::from(1u32 << k),
                self.time,
                self.run.fluid_h,
                Some(&readers),
            );
        }
        let st = &mut self.state;
        for level in 1..=MAX_LEVEL {
            if ended.is_multiple_of(1 << level) {
                for i in 0..st.owned {
                    st.x_start[i][level - 1] = st.x[i];
                }
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_level_is_the_largest_power_of_two_step_within_the_stable_one() {
        assert_eq!(level_of(1.0, 1.0, 4), 0);
        assert_eq!(level_of(1.99, 1.0, 4), 0);
        assert_eq!(level_of(2.0, 1.0, 4), 1);
        assert_eq!(level_of(7.9, 1.0, 4), 2);
        assert_eq!(level_of(100.0, 1.0, 4), 4);
        assert_eq!(level_of(100.0, 1.0, 2), 2);
        assert_eq!(level_of(100.0, 1.0, 0), 0);
    }
}
