//! Runs across machines: the MPI ranks of a distributed run (issue 29).
//!
//! `mpirun -np R demlab run …` starts R processes; each finds its rank here ([`launch`]) and
//! steps its part of one world ([`crate::solver::World::distribute`]) through MPI's
//! collectives. MPI comes with the cargo feature `mpi` (rsmpi over the system's Open MPI or
//! MPICH); without it nothing here needs MPI, and a run started under `mpirun` says how to get
//! it instead of running R copies of the same test.

use crate::solver::Exchange;
use std::sync::Arc;

/// Whether this process was started by `mpirun`/`mpiexec` (Open MPI, MPICH or a PMIx
/// launcher set these for every rank).
pub fn under_mpirun() -> bool {
    ["OMPI_COMM_WORLD_SIZE", "PMI_SIZE", "PMIX_RANK"]
        .iter()
        .any(|v| std::env::var_os(v).is_some())
}

/// The ranks of this run: `None` in a plain process; under `mpirun`, MPI's (and with the
/// feature off, an error that says how to build it).
pub fn launch() -> Result<Option<Arc<dyn Exchange>>, String> {
    if !under_mpirun() {
        return Ok(None);
    }
    #[cfg(feature = "mpi")]
    {
        mpi_ranks::MpiRanks::init().map(|r| Some(Arc::new(r) as Arc<dyn Exchange>))
    }
    #[cfg(not(feature = "mpi"))]
    {
        Err(
            "this demlab was built without MPI, and `mpirun` would run the same test once per \
             rank: build it with `cargo build --release --features mpi` (it needs Open MPI: \
             Debian's libopenmpi-dev, openmpi-bin and libclang-dev)"
                .to_string(),
        )
    }
}

#[cfg(feature = "mpi")]
mod mpi_ranks {
    use crate::solver::Exchange;
    use mpi::Count;
    use mpi::collective::SystemOperation;
    use mpi::datatype::{Partition, PartitionMut};
    use mpi::environment::Universe;
    use mpi::topology::{Color, SimpleCommunicator};
    use mpi::traits::*;
    use std::sync::{Arc, Mutex, MutexGuard};

    /// Every MPI call of the process, on any communicator, one at a time (`Serialized`: the
    /// world's and its groups' calls must not overlap either).
    static SERIAL: Mutex<()> = Mutex::new(());

    /// MPI's world communicator as the solver's [`Exchange`].
    pub struct MpiRanks {
        rank: usize,
        ranks: usize,
        /// MPI was started `Serialized`: any thread may call it, one at a time, which the
        /// lock makes so (the stepping thread is the only caller in practice).
        inner: Mutex<Inner>,
        /// The exchange this one was split from ([`Exchange::split`]): dropped after this
        /// one's communicator, so MPI is finalised last.
        _parent: Option<Arc<MpiRanks>>,
    }

    struct Inner {
        world: SimpleCommunicator,
        counts: Vec<Count>,
        displs: Vec<Count>,
        recv_counts: Vec<Count>,
        recv_displs: Vec<Count>,
        numbers: Vec<u64>,
        /// Dropped last: MPI_Finalize (the world's exchange only; a group's has none).
        _universe: Option<Universe>,
    }

    impl Inner {
        fn of(world: SimpleCommunicator, universe: Option<Universe>) -> Inner {
            let ranks = world.size() as usize;
            Inner {
                world,
                counts: vec![0; ranks],
                displs: vec![0; ranks],
                recv_counts: vec![0; ranks],
                recv_displs: vec![0; ranks],
                numbers: vec![0; ranks],
                _universe: universe,
            }
        }
    }

    /// An exchange's communicator, held with the process' MPI lock.
    struct Locked<'a> {
        _serial: MutexGuard<'static, ()>,
        inner: MutexGuard<'a, Inner>,
    }

    impl std::ops::Deref for Locked<'_> {
        type Target = Inner;
        fn deref(&self) -> &Inner {
            &self.inner
        }
    }

    impl std::ops::DerefMut for Locked<'_> {
        fn deref_mut(&mut self) -> &mut Inner {
            &mut self.inner
        }
    }

    // SAFETY: MPI runs at `Threading::Serialized` (checked in `init`), which allows calls from
    // any thread as long as no two are concurrent; every call goes through `inner`'s lock.
    unsafe impl Send for Inner {}

    impl std::fmt::Debug for MpiRanks {
        fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
            write!(f, "MPI rank {} of {}", self.rank, self.ranks)
        }
    }

    /// MPI's counts and displacements of a message of `lengths`: C ints, so a message of 2³¹
    /// values or more ends the run with a message rather than wrapping.
    fn layout(
        world: &SimpleCommunicator,
        lengths: &[usize],
        counts: &mut [Count],
        displs: &mut [Count],
    ) {
        let mut at = 0usize;
        for (r, &n) in lengths.iter().enumerate() {
            let (Ok(c), Ok(d)) = (Count::try_from(n), Count::try_from(at)) else {
                eprintln!(
                    "error: an exchange of {} values exceeds MPI's 2^31 per message",
                    at + n
                );
                world.abort(2);
            };
            counts[r] = c;
            displs[r] = d;
            at += n;
        }
    }

    impl MpiRanks {
        pub fn init() -> Result<MpiRanks, String> {
            let (universe, threading) = mpi::initialize_with_threading(mpi::Threading::Serialized)
                .ok_or("MPI was initialised already")?;
            if threading < mpi::Threading::Serialized {
                return Err(format!(
                    "this MPI library offers only {threading:?} threading; demlab needs Serialized"
                ));
            }
            let world = universe.world();
            let (rank, ranks) = (world.rank() as usize, world.size() as usize);
            Ok(MpiRanks {
                rank,
                ranks,
                inner: Mutex::new(Inner::of(world, Some(universe))),
                _parent: None,
            })
        }

        fn lock(&self) -> Locked<'_> {
            Locked {
                _serial: SERIAL.lock().unwrap_or_else(|e| e.into_inner()),
                inner: self.inner.lock().unwrap_or_else(|e| e.into_inner()),
            }
        }
    }

    impl Exchange for MpiRanks {
        fn rank(&self) -> usize {
            self.rank
        }

        fn ranks(&self) -> usize {
            self.ranks
        }

        fn all_gather_count(&self, mine: usize, counts: &mut [usize]) {
            let inner = &mut *self.lock();
            inner.numbers.resize(self.ranks, 0);
            inner
                .world
                .all_gather_into(&(mine as u64), &mut inner.numbers[..]);
            for (c, &n) in counts.iter_mut().zip(&inner.numbers) {
                *c = n as usize;
            }
        }

        fn all_gather_values(&self, mine: &[f64], counts: &[usize], all: &mut [f64]) {
            let inner = &mut *self.lock();
            layout(&inner.world, counts, &mut inner.counts, &mut inner.displs);
            let mut partition = PartitionMut::new(all, &inner.counts[..], &inner.displs[..]);
            inner.world.all_gather_varcount_into(mine, &mut partition);
        }

        fn gather_values_to_root(&self, mine: &[f64], counts: &[usize], all: &mut [f64]) {
            let inner = &mut *self.lock();
            let root = inner.world.process_at_rank(0);
            if self.rank == 0 {
                layout(&inner.world, counts, &mut inner.counts, &mut inner.displs);
                let mut partition = PartitionMut::new(all, &inner.counts[..], &inner.displs[..]);
                root.gather_varcount_into_root(mine, &mut partition);
            } else {
                root.gather_varcount_into(mine);
            }
        }

        fn all_gather_bytes(&self, mine: &[u8], counts: &[usize], all: &mut [u8]) {
            let inner = &mut *self.lock();
            layout(&inner.world, counts, &mut inner.counts, &mut inner.displs);
            let mut partition = PartitionMut::new(all, &inner.counts[..], &inner.displs[..]);
            inner.world.all_gather_varcount_into(mine, &mut partition);
        }

        fn all_to_all_values(
            &self,
            send: &[f64],
            send_counts: &[usize],
            recv: &mut [f64],
            recv_counts: &[usize],
        ) {
            let inner = &mut *self.lock();
            layout(
                &inner.world,
                send_counts,
                &mut inner.counts,
                &mut inner.displs,
            );
            layout(
                &inner.world,
                recv_counts,
                &mut inner.recv_counts,
                &mut inner.recv_displs,
            );
            let out = Partition::new(send, &inner.counts[..], &inner.displs[..]);
            let mut into = PartitionMut::new(recv, &inner.recv_counts[..], &inner.recv_displs[..]);
            inner.world.all_to_all_varcount_into(&out, &mut into);
        }

        fn max(&self, mine: u64) -> u64 {
            let inner = self.lock();
            let mut out = 0u64;
            inner
                .world
                .all_reduce_into(&mine, &mut out, SystemOperation::max());
            out
        }

        fn max_each(&self, values: &mut [u64]) {
            let inner = &mut *self.lock();
            inner.numbers.clear();
            inner.numbers.extend_from_slice(values);
            inner
                .world
                .all_reduce_into(&inner.numbers[..], values, SystemOperation::max());
        }

        fn broadcast(&self, bytes: &mut Vec<u8>) {
            let inner = self.lock();
            let root = inner.world.process_at_rank(0);
            let mut len = bytes.len() as u64;
            root.broadcast_into(&mut len);
            bytes.resize(len as usize, 0);
            // MPI refuses an empty buffer's pointer (MPI_ERR_ARG): nothing more to send.
            if len > 0 {
                root.broadcast_into(&mut bytes[..]);
            }
        }

        fn split(self: Arc<Self>, group: usize) -> Arc<dyn Exchange> {
            let colour = Color::with_value(i32::try_from(group).unwrap_or(i32::MAX));
            let part = {
                let inner = self.lock();
                match inner.world.split_by_color(colour) {
                    Some(part) => part,
                    None => {
                        eprintln!("error: MPI could not split the ranks into groups");
                        inner.world.abort(2)
                    }
                }
            };
            let (rank, ranks) = (part.rank() as usize, part.size() as usize);
            Arc::new(MpiRanks {
                rank,
                ranks,
                inner: Mutex::new(Inner::of(part, None)),
                _parent: Some(self),
            })
        }

        fn abort(&self, code: i32) -> ! {
            self.lock().world.abort(code)
        }
    }
}
