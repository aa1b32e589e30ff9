//! What the ranks of a distributed run say to each other ([`Exchange`]), and the ranks of one
//! process in threads ([`ThreadRanks`]) that the tests drive it with.
//!
//! The solver needs only a handful of collectives: every rank's count, every rank's values
//! concatenated in rank order, a maximum and a broadcast. MPI gives them over a cluster
//! (`demlab::parallel`, feature `mpi`); [`ThreadRanks`] gives them between threads, so the
//! decomposition's bits are tested by `cargo test` without MPI installed.

use std::sync::{Arc, Barrier, Mutex};

/// The collectives a distributed world uses. Every rank calls each in the same order; every
/// call returns the same values on every rank.
pub trait Exchange: Send + Sync + std::fmt::Debug {
    /// This rank (0-based).
    fn rank(&self) -> usize;
    /// How many ranks run.
    fn ranks(&self) -> usize;
    /// Every rank's `mine` into `counts` (one entry a rank).
    fn all_gather_count(&self, mine: usize, counts: &mut [usize]);
    /// Every rank's `mine` concatenated in rank order into `all`; `counts` are the lengths
    /// (as [`Exchange::all_gather_count`] gave them), `all` their sum long.
    fn all_gather_values(&self, mine: &[f64], counts: &[usize], all: &mut [f64]);
    /// Every rank's `mine` concatenated in rank order into rank 0's `all` (`counts` as
    /// [`Exchange::all_gather_count`] gave them, `all` their sum long on rank 0; untouched on
    /// the others, which receive nothing).
    fn gather_values_to_root(&self, mine: &[f64], counts: &[usize], all: &mut [f64]);
    /// The same for bytes (a study's results, encoded): every rank's `mine` concatenated in
    /// rank order into `all`, `counts` the lengths.
    fn all_gather_bytes(&self, mine: &[u8], counts: &[usize], all: &mut [u8]);
    /// Personal messages: `send` holds, in rank order, `send_counts[r]` values for rank r;
    /// `recv` receives, in rank order, `recv_counts[r]` values from rank r (both sides know
    /// the counts).
    fn all_to_all_values(
        &self,
        send: &[f64],
        send_counts: &[usize],
        recv: &mut [f64],
        recv_counts: &[usize],
    );
    /// The largest of the ranks' `mine`.
    fn max(&self, mine: u64) -> u64;
    /// Each entry of `values` the largest of the ranks' entries there (every rank the same
    /// length).
    fn max_each(&self, values: &mut [u64]);
    /// Rank 0's `bytes` on every rank.
    fn broadcast(&self, bytes: &mut Vec<u8>);
    /// The ranks whose `group` is this rank's, as ranks of their own (numbered in this
    /// exchange's order): a collective, every rank naming its group (`MPI_Comm_split`). A
    /// study hands a run to each group (issue 38); the group keeps this exchange alive.
    fn split(self: Arc<Self>, group: usize) -> Arc<dyn Exchange>;
    /// End every rank's process now with `code` (an error on one rank would leave the others
    /// waiting in the next collective).
    fn abort(&self, code: i32) -> !;
}

/// One rank of a process whose ranks are threads: the same collectives as MPI's, between
/// threads of this process, for tests and for measuring the decomposition on one machine.
#[derive(Clone, Debug)]
pub struct ThreadRanks {
    rank: usize,
    shared: Arc<Shared>,
}

#[derive(Debug)]
struct Shared {
    barrier: Barrier,
    values: Vec<Mutex<Vec<f64>>>,
    /// Rank a's message to rank b at `a * ranks + b`.
    mail: Vec<Mutex<Vec<f64>>>,
    numbers: Mutex<Vec<u64>>,
    /// Each rank's entries of `max_each`.
    lists: Vec<Mutex<Vec<u64>>>,
    bytes: Mutex<Vec<u8>>,
    /// Each rank's bytes of `all_gather_bytes`.
    byte_slots: Vec<Mutex<Vec<u8>>>,
    /// The groups of a `split`, at their first rank's slot.
    splits: Vec<Mutex<Option<Arc<Shared>>>>,
}

impl Shared {
    fn new(ranks: usize) -> Shared {
        fn slots<T>(ranks: usize) -> Vec<Mutex<Vec<T>>> {
            (0..ranks).map(|_| Mutex::new(Vec::new())).collect()
        }
        Shared {
            barrier: Barrier::new(ranks),
            values: slots(ranks),
            mail: (0..ranks * ranks).map(|_| Mutex::new(Vec::new())).collect(),
            numbers: Mutex::new(vec![0; ranks]),
            lists: slots(ranks),
            byte_slots: slots(ranks),
            bytes: Mutex::new(Vec::new()),
            splits: (0..ranks).map(|_| Mutex::new(None)).collect(),
        }
    }
}

impl ThreadRanks {
    /// `ranks` ranks, one for each thread that steps a world.
    pub fn new(ranks: usize) -> Vec<ThreadRanks> {
        assert!(ranks >= 1, "at least one rank");
        let shared = Arc::new(Shared::new(ranks));
        (0..ranks)
            .map(|rank| ThreadRanks {
                rank,
                shared: shared.clone(),
            })
            .collect()
    }

    /// Every rank's `mine` through its slot of `slots` into `all`, in rank order: on every
    /// rank, or on rank 0 alone (`everyone` false; the others' `all` untouched).
    fn all_gather<T: Copy>(
        &self,
        slots: &[Mutex<Vec<T>>],
        mine: &[T],
        counts: &[usize],
        all: &mut [T],
        everyone: bool,
    ) {
        post(&slots[self.rank], mine);
        self.shared.barrier.wait();
        if everyone || self.rank == 0 {
            let mut at = 0;
            for (r, &n) in counts.iter().enumerate() {
                let slot = slots[r].lock().unwrap_or_else(|e| e.into_inner());
                all[at..at + n].copy_from_slice(&slot[..n]);
                at += n;
            }
        }
        self.shared.barrier.wait();
    }

    /// Every rank's `mine` into `each` (no allocation: the count exchange runs every step).
    fn numbers(&self, mine: u64, mut each: impl FnMut(usize, u64)) {
        self.shared
            .numbers
            .lock()
            .unwrap_or_else(|e| e.into_inner())[self.rank] = mine;
        self.shared.barrier.wait();
        for (r, &n) in self
            .shared
            .numbers
            .lock()
            .unwrap_or_else(|e| e.into_inner())
            .iter()
            .enumerate()
        {
            each(r, n);
        }
        self.shared.barrier.wait();
    }
}

impl Exchange for ThreadRanks {
    fn rank(&self) -> usize {
        self.rank
    }

    fn ranks(&self) -> usize {
        self.shared.values.len()
    }

    fn all_gather_count(&self, mine: usize, counts: &mut [usize]) {
        self.numbers(mine as u64, |r, n| counts[r] = n as usize);
    }

    fn all_gather_values(&self, mine: &[f64], counts: &[usize], all: &mut [f64]) {
        self.all_gather(&self.shared.values, mine, counts, all, true);
    }

    fn gather_values_to_root(&self, mine: &[f64], counts: &[usize], all: &mut [f64]) {
        self.all_gather(&self.shared.values, mine, counts, all, false);
    }

    fn all_gather_bytes(&self, mine: &[u8], counts: &[usize], all: &mut [u8]) {
        self.all_gather(&self.shared.byte_slots, mine, counts, all, true);
    }

    fn all_to_all_values(
        &self,
        send: &[f64],
        send_counts: &[usize],
        recv: &mut [f64],
        recv_counts: &[usize],
    ) {
        let ranks = self.ranks();
        let mut at = 0;
        for (to, &n) in send_counts.iter().enumerate() {
            post(&self.shared.mail[self.rank * ranks + to], &send[at..at + n]);
            at += n;
        }
        self.shared.barrier.wait();
        let mut at = 0;
        for (from, &n) in recv_counts.iter().enumerate() {
            let slot = self.shared.mail[from * ranks + self.rank]
                .lock()
                .unwrap_or_else(|e| e.into_inner());
            recv[at..at + n].copy_from_slice(&slot[..n]);
            at += n;
        }
        self.shared.barrier.wait();
    }

    fn max(&self, mine: u64) -> u64 {
        let mut largest = mine;
        self.numbers(mine, |_, n| largest = largest.max(n));
        largest
    }

    fn max_each(&self, values: &mut [u64]) {
        post(&self.shared.lists[self.rank], values);
        self.shared.barrier.wait();
        for list in &self.shared.lists {
            let list = list.lock().unwrap_or_else(|e| e.into_inner());
            for (v, &o) in values.iter_mut().zip(list.iter()) {
                *v = (*v).max(o);
            }
        }
        self.shared.barrier.wait();
    }

    fn broadcast(&self, bytes: &mut Vec<u8>) {
        if self.rank == 0 {
            *self.shared.bytes.lock().unwrap_or_else(|e| e.into_inner()) = bytes.clone();
        }
        self.shared.barrier.wait();
        if self.rank != 0 {
            *bytes = self
                .shared
                .bytes
                .lock()
                .unwrap_or_else(|e| e.into_inner())
                .clone();
        }
        self.shared.barrier.wait();
    }

    fn split(self: Arc<Self>, group: usize) -> Arc<dyn Exchange> {
        let mut groups = vec![0usize; self.ranks()];
        self.numbers(group as u64, |r, g| groups[r] = g as usize);
        let members: Vec<usize> = (0..groups.len()).filter(|&r| groups[r] == group).collect();
        // The group's first rank makes its shared slots, the others take them.
        let first = members[0];
        if self.rank == first {
            *self.shared.splits[first]
                .lock()
                .unwrap_or_else(|e| e.into_inner()) = Some(Arc::new(Shared::new(members.len())));
        }
        self.shared.barrier.wait();
        let shared = self.shared.splits[first]
            .lock()
            .unwrap_or_else(|e| e.into_inner())
            .clone()
            .expect("the group's first rank made its slots");
        self.shared.barrier.wait();
        let rank = members.iter().position(|&r| r == self.rank).unwrap_or(0);
        Arc::new(ThreadRanks { rank, shared })
    }

    fn abort(&self, code: i32) -> ! {
        std::process::exit(code)
    }
}

/// Put `values` in a rank's slot for the others to read after the barrier.
fn post<T: Copy>(slot: &Mutex<Vec<T>>, values: &[T]) {
    let mut slot = slot.lock().unwrap_or_else(|e| e.into_inner());
    slot.clear();
    slot.extend_from_slice(values);
}
