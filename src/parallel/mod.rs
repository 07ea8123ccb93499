//! The one communication layer: physics and generation call [`Comm`] for every exchange and
//! reduction and never see MPI. [`Serial`] runs on one process; [`MpiComm`] on many.
//!
//! Reductions are exact so that results do not depend on the number of ranks: minima and
//! maxima are exact by nature, integer sums are exact, and floating-point sums go through
//! [`ExactSum`] (a fixed-point superaccumulator whose value is independent of summation order).

mod exact;
mod failure;
mod halo;
mod mpi_comm;
mod serial;
mod strips;

pub use exact::ExactSum;
pub use failure::{agree, finish, EXIT_PATIENCE};
pub use halo::{migrate, HaloPlan};
pub use mpi_comm::MpiComm;
pub use serial::Serial;
pub use strips::Strips;

/// Point-to-point traffic a rank has sent so far (exchanges; collectives not counted).
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct Traffic {
    pub exchanges: u64,
    pub messages: u64,
    pub bytes: u64,
}

/// Collective operations over all ranks. Every rank must call each method in the same order.
pub trait Comm: Sync {
    fn rank(&self) -> usize;
    fn size(&self) -> usize;
    fn barrier(&self);
    fn min_f64(&self, x: f64) -> f64;
    fn max_f64(&self, x: f64) -> f64;
    /// Element-wise sums (exact for integers).
    fn sum_u64(&self, xs: &[u64]) -> Vec<u64>;
    fn sum_i64(&self, xs: &[i64]) -> Vec<i64>;
    /// Every rank's `local`, indexed by rank.
    fn all_gather_f64(&self, local: &[f64]) -> Vec<Vec<f64>>;
    fn all_gather_u64(&self, local: &[u64]) -> Vec<Vec<u64>>;
    /// Element-wise maxima.
    fn max_f64s(&self, xs: &[f64]) -> Vec<f64>;
    /// Sparse personalised exchange, point to point: `send[r]` goes to rank r (an empty
    /// buffer sends nothing); returns what each rank sent here (empty where nothing came).
    /// A rank's cost grows with the ranks it exchanges with, not with the number of ranks
    /// (the end is found by a non-blocking barrier: log P rounds of empty messages).
    fn exchange_f64(&self, send: Vec<Vec<f64>>) -> Vec<Vec<f64>>;
    /// [`Comm::exchange_f64`] when this rank knows how many values each rank sends it
    /// (`recv_counts[r]`, e.g. from an earlier exchange of the same pattern): no barrier.
    fn exchange_f64_known(&self, send: Vec<Vec<f64>>, recv_counts: &[usize]) -> Vec<Vec<f64>> {
        let got = self.exchange_f64(send);
        debug_assert!(got.iter().map(Vec::len).eq(recv_counts.iter().copied()));
        got
    }
    /// Copy rank `root`'s bytes to every rank.
    fn broadcast_bytes(&self, root: usize, data: &mut Vec<u8>);
    /// The MPI communicator, for parallel HDF5 only (None when serial).
    fn mpi_raw(&self) -> Option<mpi::ffi::MPI_Comm>;
    /// The lowest rank whose `failed` is true, or None if no rank's is (see [`agree`]).
    fn first_failed(&self, failed: bool) -> Option<usize>;
    /// The exit meeting of [`finish`], on a communicator reserved for it: once every rank has
    /// arrived, the minimum of `key` over the ranks. Waits at most `patience` (None: as long
    /// as it takes) and returns None if some rank did not arrive in that time.
    fn meet_at_exit(&self, key: u64, patience: Option<std::time::Duration>) -> Option<u64>;
    /// End every rank of the job now with exit status `code` (MPI_Abort).
    fn abort(&self, code: i32) -> !;
    /// What this rank's exchanges have sent so far (nothing on one process).
    fn traffic(&self) -> Traffic {
        Traffic::default()
    }

    /// Order-independent global sums of accumulators.
    fn sum_exact(&self, local: &[ExactSum]) -> Vec<f64> {
        let mut limbs = Vec::with_capacity(local.len() * ExactSum::LIMBS);
        for acc in local {
            limbs.extend_from_slice(&acc.normalized_limbs());
        }
        let total = self.sum_i64(&limbs);
        total
            .chunks(ExactSum::LIMBS)
            .map(ExactSum::value_of_limbs)
            .collect()
    }

    /// Order-independent global sum of `xs` over all ranks.
    fn sum_f64(&self, xs: &[f64]) -> f64 {
        let mut acc = ExactSum::new();
        for &x in xs {
            acc.add(x);
        }
        self.sum_exact(&[acc])[0]
    }

    /// Number of elements each rank holds, and the offset of this rank's first in rank order.
    fn offsets(&self, local: usize) -> (usize, usize) {
        let counts = self.all_gather_u64(&[local as u64]);
        let before: u64 = counts[..self.rank()].iter().map(|c| c[0]).sum();
        let total: u64 = counts.iter().map(|c| c[0]).sum();
        (total as usize, before as usize)
    }
}
