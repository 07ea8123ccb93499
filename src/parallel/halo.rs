//! Halo exchange and migration over strips. What a record holds is up to the caller (each
//! stage packs only the fields it needs); these functions only route records between ranks.

use super::{Comm, Strips};
use std::sync::OnceLock;

/// Which owned particles each other rank needs as halo copies.
#[derive(Clone, Debug, Default)]
pub struct HaloPlan {
    /// `send[r]`: local indices of owned particles copied to rank r.
    pub send: Vec<Vec<usize>>,
    /// Records received from each rank, known after the plan's first exchange: later ones
    /// post their receives at once (every rank exchanges over its plan the same times).
    received: OnceLock<Vec<usize>>,
}

impl HaloPlan {
    /// Particles within `width` of another rank's strip go to that rank.
    pub fn build(
        strips: &Strips,
        me: usize,
        xs: impl Iterator<Item = f64>,
        width: f64,
    ) -> HaloPlan {
        let mut send = vec![Vec::new(); strips.size()];
        for (i, x) in xs.enumerate() {
            for r in strips.ranks_near(x, width, me) {
                send[r].push(i);
            }
        }
        HaloPlan {
            send,
            received: OnceLock::new(),
        }
    }

    /// Number of halo records this rank sends in all.
    pub fn sent(&self) -> usize {
        self.send.iter().map(Vec::len).sum()
    }

    /// Send `stride` values per listed particle (written by `pack`); returns the records received,
    /// concatenated in rank order.
    pub fn exchange(
        &self,
        comm: &dyn Comm,
        stride: usize,
        pack: impl Fn(usize, &mut Vec<f64>),
    ) -> Vec<f64> {
        let bufs = self
            .send
            .iter()
            .map(|list| {
                let mut b = Vec::with_capacity(list.len() * stride);
                for &i in list {
                    pack(i, &mut b);
                }
                debug_assert_eq!(b.len(), list.len() * stride, "pack wrote the wrong stride");
                b
            })
            .collect();
        let got = match self.received.get() {
            Some(records) => {
                let counts: Vec<usize> = records.iter().map(|r| r * stride).collect();
                comm.exchange_f64_known(bufs, &counts)
            }
            None => {
                let got = comm.exchange_f64(bufs);
                let _ = self
                    .received
                    .set(got.iter().map(|b| b.len() / stride).collect());
                got
            }
        };
        got.concat()
    }
}

/// Send particles whose x now lies in another rank's strip to that rank. Returns the local
/// indices that left (ascending; the caller removes them) and the records that arrived.
pub fn migrate(
    comm: &dyn Comm,
    strips: &Strips,
    xs: &[f64],
    pack: impl Fn(usize, &mut Vec<f64>),
) -> (Vec<usize>, Vec<f64>) {
    let me = comm.rank();
    let mut bufs = vec![Vec::new(); comm.size()];
    let mut leaving = Vec::new();
    for (i, &x) in xs.iter().enumerate() {
        let r = strips.owner(x);
        if r != me {
            pack(i, &mut bufs[r]);
            leaving.push(i);
        }
    }
    let arrived = comm.exchange_f64(bufs).concat();
    (leaving, arrived)
}
