//! The single-process implementation of [`Comm`].

use super::Comm;

#[derive(Clone, Copy, Debug, Default)]
pub struct Serial;

impl Comm for Serial {
    fn rank(&self) -> usize {
        0
    }
    fn size(&self) -> usize {
        1
    }
    fn barrier(&self) {}
    fn min_f64(&self, x: f64) -> f64 {
        x
    }
    fn max_f64(&self, x: f64) -> f64 {
        x
    }
    fn sum_u64(&self, xs: &[u64]) -> Vec<u64> {
        xs.to_vec()
    }
    fn sum_i64(&self, xs: &[i64]) -> Vec<i64> {
        xs.to_vec()
    }
    fn all_gather_f64(&self, local: &[f64]) -> Vec<Vec<f64>> {
        vec![local.to_vec()]
    }
    fn all_gather_u64(&self, local: &[u64]) -> Vec<Vec<u64>> {
        vec![local.to_vec()]
    }
    fn max_f64s(&self, xs: &[f64]) -> Vec<f64> {
        xs.to_vec()
    }
    fn exchange_f64(&self, send: Vec<Vec<f64>>) -> Vec<Vec<f64>> {
        send
    }
    fn broadcast_bytes(&self, _root: usize, _data: &mut Vec<u8>) {}
    fn mpi_raw(&self) -> Option<mpi::ffi::MPI_Comm> {
        None
    }
    fn first_failed(&self, failed: bool) -> Option<usize> {
        failed.then_some(0)
    }
    fn meet_at_exit(&self, key: u64, _patience: Option<std::time::Duration>) -> Option<u64> {
        Some(key)
    }
    fn abort(&self, code: i32) -> ! {
        std::process::exit(code)
    }
}
