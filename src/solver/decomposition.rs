//! Strips, migration and halo exchange for the state. Each stage's exchange carries only the
//! fields that stage reads: positions, velocities, masses, densities, smoothing lengths,
//! materials and sound speeds (for the impedance between materials) for the kinematics;
//! density, pressure, sound speed, stress and the failure flag for the forces.

use super::state::{State, MAX_LEVEL};
use crate::parallel::{migrate, Comm, HaloPlan, Strips};

/// Values per halo record of the kinematics stage: id, x, v, mass, rho, h, material, c.
const KINEMATIC: usize = 10;
/// Values per halo record of the forces stage: rho, p, c, s (4), failed.
const STRESS: usize = 8;

#[derive(Clone, Debug)]
pub struct Decomposition {
    pub strips: Strips,
    pub halo: HaloPlan,
    /// Halo entries occupy `state.owned..halo_end`; ghosts follow.
    pub halo_end: usize,
    /// Whether the strips have been balanced once (the generator's split is not assumed).
    balanced: bool,
}

impl Decomposition {
    pub fn new() -> Decomposition {
        Decomposition {
            strips: Strips::single(),
            halo: HaloPlan::default(),
            halo_end: 0,
            balanced: false,
        }
    }

    /// Re-balance if needed, migrate, and fill the halo with the kinematics fields of every
    /// particle within `width` of this rank's strip. `st` must hold owned particles only.
    /// Strips balance the particles' updates per coarse step: 2^(levels − level) with
    /// `levels` step levels of multi-rate stepping (0: single rate, every particle 1).
    pub fn refresh(
        &mut self,
        comm: &dyn Comm,
        st: &mut State,
        width: f64,
        threshold: f64,
        levels: u8,
    ) {
        debug_assert_eq!(st.len(), st.owned);
        if comm.size() > 1 {
            let cost: Vec<u64> = st
                .level
                .iter()
                .map(|&l| 1u64 << levels.saturating_sub(l))
                .collect();
            let imbalance = Strips::imbalance(comm, cost.iter().sum());
            if !self.balanced || imbalance > threshold {
                let xs: Vec<f64> = st.x.iter().map(|p| p[0]).collect();
                let lo = comm.min_f64(xs.iter().copied().fold(f64::INFINITY, f64::min));
                let hi = comm.max_f64(xs.iter().copied().fold(f64::NEG_INFINITY, f64::max));
                self.strips = Strips::rebalance(comm, &xs, &cost, lo, hi.max(lo));
                self.balanced = true;
            }
            let xs: Vec<f64> = st.x.iter().map(|p| p[0]).collect();
            let (gone, arrived) = migrate(comm, &self.strips, &xs, |i, b| st.pack(i, b));
            st.remove_owned(&gone);
            for r in arrived.chunks_exact(super::state::RECORD) {
                st.unpack(r);
            }
        }
        self.halo = if comm.size() > 1 {
            HaloPlan::build(&self.strips, comm.rank(), st.x.iter().map(|p| p[0]), width)
        } else {
            HaloPlan::default()
        };
        if comm.size() > 1 {
            let got = self
                .halo
                .exchange(comm, KINEMATIC, |i, b| pack_kinematics(st, i, b));
            for r in got.chunks_exact(KINEMATIC) {
                st.push_partial(r[0].to_bits(), [r[1], r[2]], [r[3], r[4]], r[5], r[6], r[7]);
                *st.material.last_mut().unwrap() = r[8] as u16;
                *st.c.last_mut().unwrap() = r[9];
            }
        }
        self.halo_end = st.len();
    }

    /// Refresh the kinematics fields of the same halo particles (no migration, same plan),
    /// between rebuilds of the neighbour lists.
    pub fn refresh_kinematics(&self, comm: &dyn Comm, st: &mut State) {
        if comm.size() == 1 {
            return;
        }
        let got = self
            .halo
            .exchange(comm, KINEMATIC, |i, b| pack_kinematics(st, i, b));
        debug_assert_eq!(got.len() / KINEMATIC, self.halo_end - st.owned);
        for (k, r) in got.chunks_exact(KINEMATIC).enumerate() {
            let i = st.owned + k;
            st.x[i] = [r[1], r[2]];
            st.v[i] = [r[3], r[4]];
            st.rho[i] = r[6];
            st.h[i] = r[7];
            st.c[i] = r[9];
        }
    }

    /// Bring the halo's stress fields up to date (after the material update), and the
    /// smoothing lengths when `with_h` (they change with the material update when fluid h
    /// follows the density).
    pub fn refresh_stress(&self, comm: &dyn Comm, st: &mut State, with_h: bool) {
        if comm.size() == 1 {
            return;
        }
        let width = STRESS + usize::from(with_h);
        let got = self.halo.exchange(comm, width, |i, b| {
            b.extend_from_slice(&[st.rho[i], st.p[i], st.c[i]]);
            b.extend_from_slice(&st.s[i]);
            b.push(if st.failed[i] { 1.0 } else { 0.0 });
            if with_h {
                b.push(st.h[i]);
            }
        });
        debug_assert_eq!(got.len() / width, self.halo_end - st.owned);
        for (k, r) in got.chunks_exact(width).enumerate() {
            let i = st.owned + k;
            st.rho[i] = r[0];
            st.p[i] = r[1];
            st.c[i] = r[2];
            st.s[i] = [r[3], r[4], r[5], r[6]];
            st.failed[i] = r[7] != 0.0;
            if with_h {
                st.h[i] = r[8];
            }
        }
    }
}

impl Decomposition {
    /// Multi-rate stepping: bring the halo's step levels and step-start positions up to date
    /// (a coarser partner's velocity gradient reads them).
    pub fn refresh_levels(&self, comm: &dyn Comm, st: &mut State) {
        if comm.size() == 1 {
            return;
        }
        let width = 1 + 2 * MAX_LEVEL;
        let got = self.halo.exchange(comm, width, |i, b| {
            b.push(st.level[i] as f64);
            for x in &st.x_start[i] {
                b.extend_from_slice(x);
            }
        });
        debug_assert_eq!(got.len() / width, self.halo_end - st.owned);
        for (k, r) in got.chunks_exact(width).enumerate() {
            let i = st.owned + k;
            st.level[i] = r[0] as u8;
            for (l, x) in st.x_start[i].iter_mut().enumerate() {
                *x = [r[1 + 2 * l], r[2 + 2 * l]];
            }
        }
    }
}

/// The kinematics-stage record of entry `i` (layout: [`KINEMATIC`]).
fn pack_kinematics(st: &State, i: usize, b: &mut Vec<f64>) {
    b.push(f64::from_bits(st.id[i]));
    b.extend_from_slice(&st.x[i]);
    b.extend_from_slice(&st.v[i]);
    b.extend_from_slice(&[
        st.mass[i],
        st.rho[i],
        st.h[i],
        st.material[i] as f64,
        st.c[i],
    ]);
}

impl Default for Decomposition {
    fn default() -> Self {
        Self::new()
    }
}
