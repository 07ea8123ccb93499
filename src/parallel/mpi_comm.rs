//! [`Comm`] over MPI (rsmpi). Rank 0 of `MPI_COMM_WORLD` reads inputs; all ranks take part in
//! every collective. Dropping the `MpiComm` finalizes MPI, so it must outlive every HDF5 handle.

use super::{Comm, Traffic};
use mpi::collective::SystemOperation;
use mpi::datatype::PartitionMut;
use mpi::environment::{Threading, Universe};
use mpi::request::{scope, Request};
use mpi::topology::SimpleCommunicator;
use mpi::traits::*;
use mpi::{Count, Rank, Tag};
use std::sync::atomic::{AtomicU32, AtomicU64, Ordering};
use std::time::{Duration, Instant};

pub struct MpiComm {
    world: SimpleCommunicator,
    /// A duplicate of `world` for the exit meeting only, so that a failing rank's meeting
    /// cannot be matched with a collective the other ranks are waiting in.
    exit: SimpleCommunicator,
    /// A duplicate of `world` for the point-to-point exchanges and the barriers that end them.
    peers: SimpleCommunicator,
    /// Exchanges so far (their tags), and the messages and bytes they sent.
    exchanges: AtomicU32,
    messages: AtomicU64,
    bytes: AtomicU64,
    /// Ranks of the job on this node (MPI_Comm_split_type shared), whatever the MPI.
    node_ranks: usize,
    _universe: Universe,
}

// rsmpi's communicator is used from the main thread only; rayon workers never call MPI.
unsafe impl Sync for MpiComm {}

impl MpiComm {
    /// Initialise MPI for a process whose rayon threads never call MPI (MPI_THREAD_FUNNELED:
    /// only the main thread does); `None` if it was already initialised.
    pub fn init() -> Option<MpiComm> {
        let (universe, _provided) = mpi::initialize_with_threading(Threading::Funneled)?;
        let world = universe.world();
        let exit = world.duplicate();
        let peers = world.duplicate();
        let node_ranks = world.split_shared(world.rank()).size().max(1) as usize;
        Some(MpiComm {
            world,
            exit,
            peers,
            exchanges: AtomicU32::new(0),
            messages: AtomicU64::new(0),
            bytes: AtomicU64::new(0),
            node_ranks,
            _universe: universe,
        })
    }

    /// Number of ranks of this job on this node (the MPI's own count: OpenMPI, MPICH, srun).
    pub fn node_ranks(&self) -> usize {
        self.node_ranks
    }
}

fn displacements(counts: &[Count]) -> Vec<Count> {
    counts
        .iter()
        .scan(0, |acc, &c| {
            let d = *acc;
            *acc += c;
            Some(d)
        })
        .collect()
}

impl MpiComm {
    /// The tag of the next exchange. A rank can be a few exchanges ahead of a partner still
    /// ending the last one (between two reductions of a step), never thousands.
    fn next_tag(&self) -> Tag {
        1 + (self.exchanges.fetch_add(1, Ordering::Relaxed) % 30_000) as Tag
    }

    /// `send[r]` to rank r, point to point; `counts[r]` values from rank r when known.
    fn exchange<T: Equivalence + Copy + Default>(
        &self,
        mut send: Vec<Vec<T>>,
        counts: Option<&[usize]>,
    ) -> Vec<Vec<T>> {
        let (n, me) = (self.size(), self.rank());
        assert_eq!(send.len(), n, "exchange: one send buffer per rank");
        let tag = self.next_tag();
        let mut recv: Vec<Vec<T>> = vec![Vec::new(); n];
        recv[me] = std::mem::take(&mut send[me]);
        let sent = send.iter().filter(|b| !b.is_empty());
        let (messages, values) = sent.fold((0, 0), |(m, v), b| (m + 1, v + b.len() as u64));
        self.messages.fetch_add(messages, Ordering::Relaxed);
        let size = std::mem::size_of::<T>() as u64;
        self.bytes.fetch_add(values * size, Ordering::Relaxed);
        match counts {
            Some(counts) => self.exchange_known(&send, &mut recv, counts, tag),
            None => self.exchange_sparse(&send, &mut recv, tag),
        }
        recv
    }

    /// Receives of known sizes posted first, then the sends; waits for all of them.
    fn exchange_known<T: Equivalence + Copy + Default>(
        &self,
        send: &[Vec<T>],
        recv: &mut [Vec<T>],
        counts: &[usize],
        tag: Tag,
    ) {
        let me = self.rank();
        scope(|scope| {
            let mut pending = Vec::new();
            for (r, buf) in recv.iter_mut().enumerate() {
                if r != me && counts[r] > 0 {
                    buf.resize(counts[r], T::default());
                    let from = self.peers.process_at_rank(r as Rank);
                    let request = from.immediate_receive_into_with_tag(scope, &mut buf[..], tag);
                    pending.push((request, Some(counts[r])));
                }
            }
            for (r, buf) in send.iter().enumerate() {
                if r != me && !buf.is_empty() {
                    let to = self.peers.process_at_rank(r as Rank);
                    pending.push((to.immediate_send_with_tag(scope, &buf[..], tag), None));
                }
            }
            for (request, expected) in pending {
                let status = request.wait();
                if let Some(count) = expected {
                    let got = status.count(T::equivalent_datatype()) as usize;
                    assert_eq!(got, count, "exchange: a partner sent another count");
                }
            }
        });
    }

    /// Synchronous sends of the nonempty buffers; every message that arrives is received
    /// until all of this rank's sends are matched and then every rank's are (non-blocking
    /// barrier, entered once the own sends are matched: Hoefler, Siebert & Lumsdaine 2010).
    fn exchange_sparse<T: Equivalence + Copy + Default>(
        &self,
        send: &[Vec<T>],
        recv: &mut [Vec<T>],
        tag: Tag,
    ) {
        let me = self.rank();
        scope(|scope| {
            let mut sends: Vec<_> = send
                .iter()
                .enumerate()
                .filter(|&(r, buf)| r != me && !buf.is_empty())
                .map(|(r, buf)| {
                    let to = self.peers.process_at_rank(r as Rank);
                    to.immediate_synchronous_send_with_tag(scope, &buf[..], tag)
                })
                .collect();
            let mut barrier: Option<Request<'static, ()>> = None;
            loop {
                let probe = self
                    .peers
                    .any_process()
                    .immediate_matched_probe_with_tag(tag);
                if let Some(matched) = probe {
                    let (data, status) = matched.matched_receive_vec::<T>();
                    recv[status.source_rank() as usize] = data;
                    continue;
                }
                match barrier.take() {
                    None => {
                        sends = sends.into_iter().filter_map(|s| s.test().err()).collect();
                        if sends.is_empty() {
                            barrier = Some(self.peers.immediate_barrier());
                        }
                    }
                    Some(b) => match b.test() {
                        Ok(_) => break,
                        Err(b) => barrier = Some(b),
                    },
                }
            }
        });
    }

    fn gather<T: Equivalence + Copy + Default>(&self, local: &[T]) -> Vec<Vec<T>> {
        let n = self.size();
        let count = local.len() as Count;
        let mut counts = vec![0 as Count; n];
        self.world.all_gather_into(&count, &mut counts[..]);
        let displ = displacements(&counts);
        let total: usize = counts.iter().map(|&c| c as usize).sum();
        let mut buf = vec![T::default(); total];
        {
            let mut p = PartitionMut::new(&mut buf[..], &counts[..], &displ[..]);
            self.world.all_gather_varcount_into(local, &mut p);
        }
        (0..n)
            .map(|r| {
                let s = displ[r] as usize;
                buf[s..s + counts[r] as usize].to_vec()
            })
            .collect()
    }
}

impl Comm for MpiComm {
    fn rank(&self) -> usize {
        self.world.rank() as usize
    }
    fn size(&self) -> usize {
        self.world.size() as usize
    }
    fn barrier(&self) {
        self.world.barrier();
    }
    fn min_f64(&self, x: f64) -> f64 {
        let mut y = 0.0;
        self.world
            .all_reduce_into(&x, &mut y, SystemOperation::min());
        y
    }
    fn max_f64(&self, x: f64) -> f64 {
        let mut y = 0.0;
        self.world
            .all_reduce_into(&x, &mut y, SystemOperation::max());
        y
    }
    fn sum_u64(&self, xs: &[u64]) -> Vec<u64> {
        let mut ys = vec![0u64; xs.len()];
        self.world
            .all_reduce_into(xs, &mut ys[..], SystemOperation::sum());
        ys
    }
    fn sum_i64(&self, xs: &[i64]) -> Vec<i64> {
        let mut ys = vec![0i64; xs.len()];
        self.world
            .all_reduce_into(xs, &mut ys[..], SystemOperation::sum());
        ys
    }
    fn all_gather_f64(&self, local: &[f64]) -> Vec<Vec<f64>> {
        self.gather(local)
    }
    fn all_gather_u64(&self, local: &[u64]) -> Vec<Vec<u64>> {
        self.gather(local)
    }
    fn max_f64s(&self, xs: &[f64]) -> Vec<f64> {
        let mut ys = vec![0.0; xs.len()];
        self.world
            .all_reduce_into(xs, &mut ys[..], SystemOperation::max());
        ys
    }
    fn exchange_f64(&self, send: Vec<Vec<f64>>) -> Vec<Vec<f64>> {
        self.exchange(send, None)
    }
    fn exchange_f64_known(&self, send: Vec<Vec<f64>>, recv_counts: &[usize]) -> Vec<Vec<f64>> {
        self.exchange(send, Some(recv_counts))
    }
    fn broadcast_bytes(&self, root: usize, data: &mut Vec<u8>) {
        let p = self.world.process_at_rank(root as i32);
        let mut len = data.len() as u64;
        p.broadcast_into(&mut len);
        data.resize(len as usize, 0);
        p.broadcast_into(&mut data[..]);
    }
    fn mpi_raw(&self) -> Option<mpi::ffi::MPI_Comm> {
        Some(self.world.as_raw())
    }
    fn first_failed(&self, failed: bool) -> Option<usize> {
        let n = self.size() as u64;
        let key = if failed { self.rank() as u64 } else { n };
        let mut first = n;
        self.world
            .all_reduce_into(&key, &mut first, SystemOperation::min());
        (first < n).then_some(first as usize)
    }
    fn meet_at_exit(&self, key: u64, patience: Option<Duration>) -> Option<u64> {
        let start = Instant::now();
        let mut request = self.exit.immediate_barrier();
        loop {
            match request.test() {
                Ok(_) => break,
                Err(pending) => {
                    if patience.is_some_and(|p| start.elapsed() > p) {
                        // The caller aborts; an incomplete rsmpi request must not be dropped.
                        std::mem::forget(pending);
                        return None;
                    }
                    request = pending;
                    std::thread::sleep(Duration::from_millis(1));
                }
            }
        }
        let mut min = 0u64;
        self.exit
            .all_reduce_into(&key, &mut min, SystemOperation::min());
        Some(min)
    }
    fn abort(&self, code: i32) -> ! {
        self.world.abort(code)
    }
    fn traffic(&self) -> Traffic {
        Traffic {
            exchanges: self.exchanges.load(Ordering::Relaxed) as u64,
            messages: self.messages.load(Ordering::Relaxed),
            bytes: self.bytes.load(Ordering::Relaxed),
        }
    }
}
