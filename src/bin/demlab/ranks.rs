//! The command line under `mpirun`: which rank this process is, what only rank 0 does (pack,
//! print, write), and the few decisions every rank must take alike (how far to step, whether
//! Ctrl-C came).

use anyhow::Result;
use demlab::session::{RunOptions, Session, SessionError, checkpoint};
use demlab::solver::Exchange;
use std::sync::{Arc, Mutex};

/// This process's ranks, set by [`launch`] and dropped by [`finish`] (none in a plain
/// process).
static RANKS: Mutex<Option<Arc<dyn Exchange>>> = Mutex::new(None);

/// Start MPI if `mpirun` started this process (an error if this build has no MPI).
pub fn launch() -> Result<()> {
    let ranks = demlab::parallel::launch().map_err(anyhow::Error::msg)?;
    *RANKS.lock().unwrap_or_else(|e| e.into_inner()) = ranks;
    Ok(())
}

/// Let MPI go (`MPI_Finalize`, once the sessions holding it are dropped): before a rank exits.
pub fn finish() {
    RANKS.lock().unwrap_or_else(|e| e.into_inner()).take();
}

fn exchange() -> Option<Arc<dyn Exchange>> {
    RANKS.lock().unwrap_or_else(|e| e.into_inner()).clone()
}

/// Whether this process prints and writes: rank 0, or the only process.
pub fn is_root() -> bool {
    exchange().is_none_or(|e| e.rank() == 0)
}

/// (rank, ranks).
pub fn rank() -> (usize, usize) {
    exchange().map_or((0, 1), |e| (e.rank(), e.ranks()))
}

/// Worker threads of a rank when `--threads` is not given: one under MPI (`mpirun` places
/// a rank a core), all cores in one process.
pub fn default_threads(threads: Option<usize>) -> Option<usize> {
    threads.or(exchange().map(|_| 1))
}

/// The ranks a study (validate, sweep, calibrate) hands its runs to.
pub fn study_ranks() -> demlab::study::farm::StudyRanks {
    demlab::study::farm::StudyRanks::new(exchange())
}

/// `options` for a session this rank makes to step its part of (issue 38): under MPI the
/// world stores only the rank's bonds from the start ([`RunOptions::stored_for_rank`]).
pub fn for_this_rank(options: RunOptions) -> RunOptions {
    let (rank, ranks) = rank();
    RunOptions {
        stored_for_rank: (ranks > 1).then_some((rank, ranks)),
        ..options
    }
}

/// The checkpoint at `path` as this rank steps it: under MPI a checkpoint in pieces is read
/// with the rank's own bonds stored only (the others' never held, issue 38).
pub fn read_checkpoint(path: &std::path::Path) -> Result<checkpoint::Checkpoint> {
    let (rank, ranks) = rank();
    Ok(checkpoint::read_for_rank(path, rank, ranks)?)
}

/// Rank 0's `value` on every rank.
pub fn from_root(value: u64) -> u64 {
    match exchange() {
        Some(e) => e.max(if e.rank() == 0 { value } else { 0 }),
        None => value,
    }
}

/// The largest of the ranks' `value`.
pub fn max(value: u64) -> u64 {
    exchange().map_or(value, |e| e.max(value))
}

/// The sum of the ranks' `value`.
pub fn sum(value: u64) -> u64 {
    match exchange() {
        Some(e) => {
            let mut each = vec![0usize; e.ranks()];
            e.all_gather_count(value as usize, &mut each);
            each.iter().map(|&v| v as u64).sum()
        }
        None => value,
    }
}

/// Whether `flag` is raised on any rank.
pub fn any(flag: bool) -> bool {
    match exchange() {
        Some(e) => e.max(u64::from(flag)) != 0,
        None => flag,
    }
}

/// The session rank 0 prepared (`prepared`: `Some` there, `None` elsewhere) on every rank, each
/// stepping its part of it. In one process, `prepared` itself.
///
/// The other ranks build it themselves with `rebuild` once rank 0 has (its packing is then in
/// the cache, and a session is a pure function of its file and options), so no rank holds the
/// session twice: sending it as a checkpoint's bytes held the bytes beside the world on every
/// rank (a peak of twice a process's memory, three times on rank 0; issue 38). The ranks then
/// agree that they made the same session ([`Session::distribute_made`]: a fingerprint of their
/// world and rig; a packing cache another node cannot read is every rank's error).
pub fn share(
    prepared: Option<Session>,
    rebuild: impl FnOnce() -> Result<Session, SessionError>,
) -> Result<Session> {
    let Some(e) = exchange() else {
        return prepared.ok_or_else(|| anyhow::anyhow!("no session was prepared"));
    };
    // Rank 0 has built it (and cached its packing) when this returns.
    e.broadcast(&mut vec![1]);
    let made = match prepared {
        Some(s) => Ok(s),
        None => rebuild(),
    };
    Ok(Session::distribute_made(made, e)?)
}

/// A session every rank built alike (from the same checkpoint file), stepped in parts.
pub fn distribute(mut session: Session) -> Result<Session> {
    if let Some(e) = exchange() {
        session.check_distributable().map_err(anyhow::Error::msg)?;
        session.distribute(e);
    }
    Ok(session)
}

/// An error every rank reached at the same step (an instability, an agreed Ctrl-C): the run
/// ends on every rank by itself, with no `MPI_Abort`.
#[derive(Debug)]
pub struct Collective(pub String);

impl std::fmt::Display for Collective {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(&self.0)
    }
}

impl std::error::Error for Collective {}

/// An error every rank of a study reached alike (a file refused before the runs, a run that
/// failed and was gathered, a calibration that did not converge): ended on every rank with
/// no `MPI_Abort`. In one process, the error itself.
pub fn alike(e: anyhow::Error) -> anyhow::Error {
    if rank().1 > 1 {
        anyhow::Error::new(Collective(format!("{e:#}")))
    } else {
        e
    }
}

/// After an error on one rank: end every rank (the others would wait in the next
/// collective). In one process, nothing.
pub fn abort_all(code: i32) {
    if let Some(e) = exchange()
        && e.ranks() > 1
    {
        e.abort(code);
    }
}
