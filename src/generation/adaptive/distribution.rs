//! Distribution over the ranks: migration of points that left the strip, the halo, the
//! (region, column) keys a rebuild fixes, and dropping points.

use super::{PointState, Relaxer, HALO, TILE_MARGIN};
use crate::parallel::{migrate, HaloPlan};

/// Values per point in a migration or halo record (before the migrating point's state).
const RECORD: usize = 5;

impl Relaxer<'_> {
    pub(super) fn drop_halo(&mut self) {
        self.id.truncate(self.owned);
        self.region.truncate(self.owned);
        self.pos.truncate(self.owned);
        self.scale.truncate(self.owned);
    }

    /// Keep the owned points flagged in `keep` (halo dropped).
    pub(super) fn keep_owned(&mut self, keep: &[bool]) {
        self.drop_halo();
        let mut k = 0..;
        self.id.retain(|_| keep[k.next().unwrap()]);
        let mut k = 0..;
        self.region.retain(|_| keep[k.next().unwrap()]);
        let mut k = 0..;
        self.pos.retain(|_| keep[k.next().unwrap()]);
        let mut k = 0..;
        self.scale.retain(|_| keep[k.next().unwrap()]);
        let mut k = 0..;
        self.state.retain(|_| keep[k.next().unwrap()]);
        self.owned = self.id.len();
    }

    /// A point's id, region, position and scale, as sent to another rank.
    fn record(&self, i: usize) -> [f64; RECORD] {
        let p = self.pos[i];
        [
            self.id[i] as f64,
            self.region[i] as f64,
            p[0],
            p[1],
            self.scale[i],
        ]
    }

    /// Append the point of a [`Relaxer::record`].
    fn push_record(&mut self, rec: &[f64]) {
        self.id.push(rec[0] as u64);
        self.region.push(rec[1] as u16);
        self.pos.push([rec[2], rec[3]]);
        self.scale.push(rec[4]);
    }

    /// Send owned points that left this rank's strip to their new owner, with their state.
    pub(super) fn migrate(&mut self) {
        self.drop_halo();
        let xs: Vec<f64> = self.pos.iter().map(|p| p[0]).collect();
        let (leaving, arrived) = migrate(self.comm, self.strips, &xs, |i, b| {
            b.extend_from_slice(&self.record(i));
            self.state[i].pack(b);
        });
        let mut keep = vec![true; self.owned];
        leaving.iter().for_each(|&i| keep[i] = false);
        self.keep_owned(&keep);
        for rec in arrived.chunks_exact(RECORD + PointState::LEN) {
            self.push_record(rec);
            self.state.push(PointState::unpack(&rec[RECORD..]));
        }
        self.owned = self.id.len();
    }

    /// Migrate and rebuild the halo (positions and membership).
    pub(super) fn refresh_halo(&mut self) {
        self.migrate();
        let me = self.comm.rank();
        self.plan = HaloPlan::build(
            self.strips,
            me,
            self.pos.iter().map(|p| p[0]),
            HALO * self.dx,
        );
        let halo = self.plan.exchange(self.comm, RECORD, |i, b| {
            b.extend_from_slice(&self.record(i))
        });
        for rec in halo.chunks_exact(RECORD) {
            self.push_record(rec);
        }
    }

    /// Migrate, rebuild the halo and triangulate every region.
    pub(super) fn rebuild(&mut self) {
        self.refresh_halo();
        for i in 0..self.owned {
            self.state[i].at_rebuild = self.pos[i];
        }
        self.awake.clear();
        self.drift_max.iter_mut().for_each(|d| *d = 0.0);
        self.marked = vec![false; self.owned];
        self.assign_keys();
        self.retriangulate(&vec![true; self.region_bars.len()]);
    }

    /// The (region, column) keys of the owned points and each key's triangulation members,
    /// from the positions at this rebuild (a point drifts at most `REBUILD`·dx before the
    /// next one, well inside the column margin).
    pub(super) fn assign_keys(&mut self) {
        let margin = TILE_MARGIN * self.dx;
        self.key_owned.iter_mut().for_each(Vec::clear);
        self.key_members.iter_mut().for_each(Vec::clear);
        self.key_of = (0..self.owned).map(|i| self.key(i) as u32).collect();
        for (i, &k) in self.key_of.iter().enumerate() {
            self.key_owned[k as usize].push(i as u32);
        }
        for (i, &k) in self.region.iter().enumerate() {
            let x = self.pos[i][0];
            for t in self.tile_of(x - margin)..=self.tile_of(x + margin) {
                self.key_members[k as usize * self.tiles + t].push(i as u32);
            }
        }
    }

    pub(super) fn tile_of(&self, x: f64) -> usize {
        (((x - self.tile_lo) / self.tile_width).floor().max(0.0) as usize).min(self.tiles - 1)
    }

    /// The (region, column) an owned point's bars are built in.
    pub(super) fn key(&self, i: usize) -> usize {
        self.region[i] as usize * self.tiles + self.tile_of(self.state[i].at_rebuild[0])
    }
}
