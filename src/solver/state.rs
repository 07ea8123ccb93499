//! Particle state as structure of arrays: owned particles first, then halo copies from other
//! ranks, then mirror ghosts of symmetry planes. Halo and ghost entries hold only what the
//! stage that last refreshed them needs.

use crate::geometry::Point;
use crate::materials::{History, HISTORY};

/// Per-particle boundary role, fixed at the start of a run.
pub mod flag {
    /// Velocity held at zero.
    pub const FIXED: u8 = 1;
    /// Edge layer of an absorbing boundary (dashpot).
    pub const ABSORBING: u8 = 2;
}

#[derive(Clone, Debug, Default)]
pub struct State {
    /// Number of owned particles (the first entries).
    pub owned: usize,
    pub id: Vec<u64>,
    pub x: Vec<Point>,
    /// Velocity at the half step (v^(n−1/2) at the start of a step).
    pub v: Vec<Point>,
    pub rho: Vec<f64>,
    pub mass: Vec<f64>,
    /// Specific internal energy.
    pub e: Vec<f64>,
    /// Deviatoric stress (xx, yy, xy, zz).
    pub s: Vec<[f64; 4]>,
    pub p: Vec<f64>,
    pub c: Vec<f64>,
    pub material: Vec<u16>,
    pub history: Vec<History>,
    /// Smoothing length.
    pub h: Vec<f64>,
    /// Boundary role (see [`flag`]).
    pub flags: Vec<u8>,
    /// Whether the material reports the particle as failed (refreshed with the forces fields).
    pub failed: Vec<bool>,
    /// Multi-rate stepping (`run.time_levels`, see `solver::multirate`): the particle steps
    /// every 2^level base steps of its block (0 with single-rate stepping).
    pub level: Vec<u8>,
    /// The particle's own previous step (s), for its kick (0 before its first).
    pub dt_own: Vec<f64>,
    /// Multi-rate: the position at the start of the present step of each coarser level
    /// (entry L − 1 for level L), which a coarser partner's velocity gradient needs.
    pub x_start: Vec<[Point; MAX_LEVEL]>,
}

/// The largest step level of multi-rate stepping (`run.time_levels` at most).
pub const MAX_LEVEL: usize = crate::config::MAX_TIME_LEVEL;

/// Values per particle in a migration record.
pub const RECORD: usize = 1 + 2 + 2 + 4 + 5 + 1 + HISTORY + 3 + 2 + 2 * MAX_LEVEL;

impl State {
    /// Number of owned + halo + ghost entries.
    pub fn len(&self) -> usize {
        self.id.len()
    }

    pub fn is_empty(&self) -> bool {
        self.id.is_empty()
    }

    /// Drop halo and ghost entries.
    pub fn truncate_to_owned(&mut self) {
        let n = self.owned;
        self.id.truncate(n);
        self.x.truncate(n);
        self.v.truncate(n);
        self.rho.truncate(n);
        self.mass.truncate(n);
        self.e.truncate(n);
        self.s.truncate(n);
        self.p.truncate(n);
        self.c.truncate(n);
        self.material.truncate(n);
        self.history.truncate(n);
        self.h.truncate(n);
        self.flags.truncate(n);
        self.failed.truncate(n);
        self.level.truncate(n);
        self.dt_own.truncate(n);
        self.x_start.truncate(n);
    }

    /// Append one entry with the fields a halo or ghost starts with.
    pub fn push_partial(&mut self, id: u64, x: Point, v: Point, mass: f64, rho: f64, h: f64) {
        self.id.push(id);
        self.x.push(x);
        self.v.push(v);
        self.rho.push(rho);
        self.mass.push(mass);
        self.h.push(h);
        self.e.push(0.0);
        self.s.push([0.0; 4]);
        self.p.push(0.0);
        self.c.push(0.0);
        self.material.push(0);
        self.history.push([0.0; HISTORY]);
        self.flags.push(0);
        self.failed.push(false);
        self.level.push(0);
        self.dt_own.push(0.0);
        self.x_start.push([[0.0; 2]; MAX_LEVEL]);
    }

    /// Full record of owned particle `i` for migration (and restart packing).
    pub fn pack(&self, i: usize, b: &mut Vec<f64>) {
        b.push(f64::from_bits(self.id[i]));
        b.extend_from_slice(&self.x[i]);
        b.extend_from_slice(&self.v[i]);
        b.extend_from_slice(&self.s[i]);
        b.extend_from_slice(&[self.rho[i], self.mass[i], self.e[i], self.p[i], self.c[i]]);
        b.push(self.material[i] as f64);
        b.extend_from_slice(&self.history[i]);
        b.push(self.h[i]);
        b.push(self.flags[i] as f64);
        // A particle arrives failed or not: multi-rate stepping (and the first step after a
        // restart) takes forces before its material next updates the flag.
        b.push(if self.failed[i] { 1.0 } else { 0.0 });
        b.push(self.level[i] as f64);
        b.push(self.dt_own[i]);
        for x in &self.x_start[i] {
            b.extend_from_slice(x);
        }
    }

    /// Append a record written by [`State::pack`] as an owned particle (before any halo).
    pub fn unpack(&mut self, r: &[f64]) {
        debug_assert_eq!(r.len(), RECORD);
        let mut history = [0.0; HISTORY];
        history.copy_from_slice(&r[15..15 + HISTORY]);
        self.id.push(r[0].to_bits());
        self.x.push([r[1], r[2]]);
        self.v.push([r[3], r[4]]);
        self.s.push([r[5], r[6], r[7], r[8]]);
        self.rho.push(r[9]);
        self.mass.push(r[10]);
        self.e.push(r[11]);
        self.p.push(r[12]);
        self.c.push(r[13]);
        self.material.push(r[14] as u16);
        self.history.push(history);
        self.h.push(r[15 + HISTORY]);
        self.flags.push(r[16 + HISTORY] as u8);
        self.failed.push(r[17 + HISTORY] != 0.0);
        self.level.push(r[18 + HISTORY] as u8);
        self.dt_own.push(r[19 + HISTORY]);
        let mut x_start = [[0.0; 2]; MAX_LEVEL];
        for (l, x) in x_start.iter_mut().enumerate() {
            let k = 20 + HISTORY + 2 * l;
            *x = [r[k], r[k + 1]];
        }
        self.x_start.push(x_start);
        self.owned += 1;
    }

    /// Remove the owned particles at the ascending indices `gone` (no halo present).
    pub fn remove_owned(&mut self, gone: &[usize]) {
        debug_assert_eq!(self.len(), self.owned);
        if gone.is_empty() {
            return;
        }
        let mut keep = vec![true; self.owned];
        for &i in gone {
            keep[i] = false;
        }
        fn retain<T: Copy>(v: &mut Vec<T>, keep: &[bool]) {
            let mut k = 0;
            v.retain(|_| {
                k += 1;
                keep[k - 1]
            });
        }
        retain(&mut self.id, &keep);
        retain(&mut self.x, &keep);
        retain(&mut self.v, &keep);
        retain(&mut self.rho, &keep);
        retain(&mut self.mass, &keep);
        retain(&mut self.e, &keep);
        retain(&mut self.s, &keep);
        retain(&mut self.p, &keep);
        retain(&mut self.c, &keep);
        retain(&mut self.material, &keep);
        retain(&mut self.history, &keep);
        retain(&mut self.h, &keep);
        retain(&mut self.flags, &keep);
        retain(&mut self.failed, &keep);
        retain(&mut self.level, &keep);
        retain(&mut self.dt_own, &keep);
        retain(&mut self.x_start, &keep);
        self.owned -= gone.len();
    }

    /// Owned particles sorted by id (a canonical order for outputs and comparisons).
    pub fn sort_owned_by_id(&mut self) {
        debug_assert_eq!(self.len(), self.owned);
        let mut order: Vec<usize> = (0..self.owned).collect();
        order.sort_unstable_by_key(|&i| self.id[i]);
        fn permute<T: Copy>(v: &mut Vec<T>, order: &[usize]) {
            *v = order.iter().map(|&i| v[i]).collect();
        }
        permute(&mut self.id, &order);
        permute(&mut self.x, &order);
        permute(&mut self.v, &order);
        permute(&mut self.rho, &order);
        permute(&mut self.mass, &order);
        permute(&mut self.e, &order);
        permute(&mut self.s, &order);
        permute(&mut self.p, &order);
        permute(&mut self.c, &order);
        permute(&mut self.material, &order);
        permute(&mut self.history, &order);
        permute(&mut self.h, &order);
        permute(&mut self.flags, &order);
        permute(&mut self.failed, &order);
        permute(&mut self.level, &order);
        permute(&mut self.dt_own, &order);
        permute(&mut self.x_start, &order);
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn pack_unpack_round_trip() {
        let mut a = State::default();
        a.push_partial(42, [1.0, 2.0], [3.0, 4.0], 5.0, 6.0, 7.0);
        a.owned = 1;
        a.s[0] = [0.1, 0.2, 0.3, 0.4];
        a.history[0][3] = 9.5;
        a.material[0] = 3;
        a.flags[0] = flag::ABSORBING;
        a.level[0] = 2;
        a.failed[0] = true;
        a.dt_own[0] = 1.5e-8;
        a.x_start[0][1] = [0.25, -0.5];
        let mut buf = Vec::new();
        a.pack(0, &mut buf);
        assert_eq!(buf.len(), RECORD);
        let mut b = State::default();
        b.unpack(&buf);
        assert_eq!(b.id, a.id);
        assert_eq!(b.x, a.x);
        assert_eq!(b.s, a.s);
        assert_eq!(b.history, a.history);
        assert_eq!(
            (b.material[0], b.flags[0], b.h[0]),
            (3, flag::ABSORBING, 7.0)
        );
        assert_eq!(
            (b.level, b.dt_own, b.x_start),
            (a.level, a.dt_own, a.x_start)
        );
    }
}
