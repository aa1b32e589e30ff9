//! A session made by the ranks of one exchange together, each then stepping its part: a run
//! under `mpirun` (`demlab run`, `bench`) and the runs of a study in groups of ranks (issue 38,
//! [`crate::study::farm::StudyRanks::in_groups`]).

use super::{RunOptions, Session, SessionError, checkpoint};
use crate::input::Specimen;
use crate::solver::Exchange;
use std::sync::Arc;

impl Session {
    /// The session of `specimen` and `options` made by every rank of `exchange` and
    /// distributed over them ([`Session::distribute_made`]), each rank storing its own bonds
    /// only from the start ([`RunOptions::stored_for_rank`]). A collective.
    ///
    /// Rank 0 makes it first (it packs, or reads the cached packing, and caches it), then the
    /// others from the cache — a session is a pure function of its file and options — so no
    /// two ranks of the group pack at once.
    pub fn new_across(
        specimen: Specimen,
        options: &RunOptions,
        exchange: Arc<dyn Exchange>,
    ) -> Result<Session, SessionError> {
        let (rank, ranks) = (exchange.rank(), exchange.ranks());
        let options = RunOptions {
            stored_for_rank: (ranks > 1).then_some((rank, ranks)),
            ..options.clone()
        };
        let first = (rank == 0).then(|| Session::new(specimen.clone(), &options));
        let mut made = vec![u8::from(first.as_ref().is_none_or(|r| r.is_ok()))];
        exchange.broadcast(&mut made);
        let session = match first {
            Some(result) => result,
            None if made[0] == 0 => Err(SessionError::Ranks(format!(
                "{}: rank 0 of this run's {ranks} ranks could not make its session",
                specimen.origin()
            ))),
            None => Session::new(specimen, &options),
        };
        Session::distribute_made(session, exchange)
    }

    /// The session every rank of `exchange` made from the same file and options (`made`: this
    /// rank's), checked alike on every rank and distributed over them. A collective: the ranks
    /// compare a fingerprint of their world and rig ([`checkpoint::fingerprint`]), and a
    /// failure on any rank (a file refused, a packing too large, different sessions: a packing
    /// cache another node cannot read) is every rank's error, so none waits.
    pub fn distribute_made(
        made: Result<Session, SessionError>,
        exchange: Arc<dyn Exchange>,
    ) -> Result<Session, SessionError> {
        let (rank, ranks) = (exchange.rank(), exchange.ranks());
        let mut made = made;
        let print = made.as_ref().map_or(0, checkpoint::fingerprint);
        // What no step reads (the other ranks' spheres' constants) goes before the ranks wait
        // for each other: rank 0 made its session first and waits here for the others' (its
        // peak at 10⁶ spheres on 4 ranks was this wait; issue 38).
        if let Ok(s) = made.as_mut() {
            s.state.world.keep_own_fixed_data();
        }
        // Any failure, and the largest and (as the largest complement) the smallest
        // fingerprint: every rank sees them apart when any two ranks differ.
        let mut agreed = [u64::from(made.is_err()), print, !print];
        exchange.max_each(&mut agreed);
        let mut session = made?;
        let origin = session.specimen.origin().to_string();
        if agreed[0] != 0 {
            return Err(SessionError::Ranks(format!(
                "{origin}: another of the run's {ranks} ranks could not make its session"
            )));
        }
        if agreed[1] != !agreed[2] {
            return Err(SessionError::Ranks(format!(
                "{origin}: the ranks made different sessions from the same file (rank {rank} of \
                 {ranks}): is the packing cache {} the same on every node? Set DEMLAB_CACHE to \
                 a shared directory",
                crate::packing::cache_dir().display()
            )));
        }
        session.check_distributable().map_err(SessionError::Ranks)?;
        session.distribute(exchange);
        Ok(session)
    }
}
