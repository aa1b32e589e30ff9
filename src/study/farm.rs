//! Studies across ranks (issue 38): a study's whole runs handed out to the ranks of `mpirun`,
//! every rank ending with every run's result.
//!
//! A study (a validation, a sweep, a calibration's evaluations) is many small runs, each one
//! process's work; LAMMPS' `-partition` and PFC's distributed jobs hand them out the same way.
//! Who makes which run is fixed before the first is made ([`owners`]: Graham's
//! longest-processing-time rule on each run's estimated cost), so every rank knows it with no
//! message, and a run's result does not depend on where it was made: each run is the single
//! process's, bit for bit, on any thread count. The results travel once, at the end, as
//! postcard bytes (an `f64` as its 8 bytes), gathered to every rank in the runs' order; the
//! study then goes on alike on every rank (a calibration's next step), rank 0 printing and
//! writing. A run that fails fails the study on every rank alike, so no rank waits.

use crate::solver::Exchange;
use serde::Serialize;
use serde::de::DeserializeOwned;
use std::sync::Arc;

/// The ranks a study hands its runs to: this process alone, or the ranks of `mpirun` — each
/// a run at a time, or in groups that step each run together ([`StudyRanks::in_groups`]).
#[derive(Clone, Debug, Default)]
pub struct StudyRanks {
    exchange: Option<Arc<dyn Exchange>>,
    /// This rank's group, when a run takes more than one rank (its first rank reports).
    group: Option<Arc<dyn Exchange>>,
}

/// A run that failed on some rank, as every rank hears of it.
#[derive(Clone, Debug, thiserror::Error, serde::Serialize, serde::Deserialize)]
#[error("{message}{}", rank.map_or(String::new(), |r| format!(" (a run on rank {r})")))]
pub struct RankError {
    /// The rank it failed on; `None` in one process, whose message is the run's own.
    pub rank: Option<usize>,
    pub message: String,
}

impl StudyRanks {
    /// This process alone.
    pub fn one_process() -> StudyRanks {
        StudyRanks::default()
    }

    /// The ranks `exchange` connects (`None`: this process alone).
    pub fn new(exchange: Option<Arc<dyn Exchange>>) -> StudyRanks {
        StudyRanks {
            exchange,
            group: None,
        }
    }

    /// The same ranks in groups of `ranks_per_run`, each group stepping each of its runs
    /// across its ranks (the world distributed as `demlab run` distributes it), for studies
    /// of runs too large for one rank. A collective (`MPI_Comm_split`: rank r joins group
    /// r / `ranks_per_run`); the runs go to the groups as they go to ranks, the results come
    /// from each group's first rank. `ranks_per_run` must divide the ranks.
    pub fn in_groups(self, ranks_per_run: usize) -> Result<StudyRanks, String> {
        let ranks = self.ranks();
        if ranks_per_run == 0 || !ranks.is_multiple_of(ranks_per_run) {
            return Err(format!(
                "--ranks-per-run {ranks_per_run}: the {ranks} rank{} of this study do not make \
                 groups of {ranks_per_run} (give a divisor of {ranks}{})",
                if ranks == 1 { "" } else { "s" },
                if ranks == 1 {
                    "; more ranks need mpirun"
                } else {
                    ""
                }
            ));
        }
        let group = match &self.exchange {
            Some(e) if ranks_per_run > 1 => Some(e.clone().split(e.rank() / ranks_per_run)),
            _ => None,
        };
        Ok(StudyRanks { group, ..self })
    }

    /// The ranks that step this rank's runs together (`None`: each run is one rank's).
    pub fn run_ranks(&self) -> Option<Arc<dyn Exchange>> {
        self.group.clone()
    }

    /// How many ranks step each run.
    pub fn ranks_per_run(&self) -> usize {
        self.group.as_ref().map_or(1, |g| g.ranks())
    }

    /// Whether this rank reports its runs' results: each run's first rank (every rank when
    /// runs are one rank's).
    pub fn reports(&self) -> bool {
        self.group.as_ref().is_none_or(|g| g.rank() == 0)
    }

    /// The groups the runs are handed to, and this rank's.
    fn groups(&self) -> (usize, usize) {
        let per = self.ranks_per_run();
        (self.ranks() / per, self.rank() / per)
    }

    pub fn rank(&self) -> usize {
        self.exchange.as_ref().map_or(0, |e| e.rank())
    }

    pub fn ranks(&self) -> usize {
        self.exchange.as_ref().map_or(1, |e| e.ranks())
    }

    /// Whether this rank prints and writes the study's own files (rank 0, or the only one).
    pub fn is_root(&self) -> bool {
        self.rank() == 0
    }

    /// The runs of `costs.len()` this rank makes (with its group), in order.
    pub fn mine(&self, costs: &[f64]) -> Vec<usize> {
        let (groups, me) = self.groups();
        owners(costs, groups)
            .into_iter()
            .enumerate()
            .filter(|&(_, r)| r == me)
            .map(|(i, _)| i)
            .collect()
    }

    /// Every run's result on every rank, in the runs' order, from each rank's `made` (the
    /// results of [`StudyRanks::mine`]'s runs, by run index; an error ends that rank's list).
    /// One collective: every rank calls it once for the same `runs`. The first failed run
    /// (in the runs' order) is every rank's error; a run no rank reported is an error too.
    /// In groups, a run's result is its first rank's, an error any rank's of its group.
    pub fn gather<T: Serialize + DeserializeOwned>(
        &self,
        runs: usize,
        mut made: Vec<(usize, Result<T, String>)>,
    ) -> Result<Vec<T>, RankError> {
        if !self.reports() {
            made.retain(|(_, r)| r.is_err());
        }
        let mut slots: Vec<Option<Result<T, RankError>>> = (0..runs).map(|_| None).collect();
        match &self.exchange {
            Some(e) if e.ranks() > 1 => {
                let mine = postcard::to_stdvec(&made).map_err(|err| RankError {
                    rank: Some(e.rank()),
                    message: format!("cannot encode the study's results: {err}"),
                })?;
                let mut counts = vec![0usize; e.ranks()];
                e.all_gather_count(mine.len(), &mut counts);
                let mut all = vec![0u8; counts.iter().sum()];
                e.all_gather_bytes(&mine, &counts, &mut all);
                let mut at = 0;
                for (rank, &n) in counts.iter().enumerate() {
                    let theirs: Vec<(usize, Result<T, String>)> =
                        postcard::from_bytes(&all[at..at + n]).map_err(|err| RankError {
                            rank: Some(rank),
                            message: format!("the study's results do not decode: {err}"),
                        })?;
                    at += n;
                    place(&mut slots, Some(rank), theirs);
                }
            }
            _ => place(&mut slots, None, made),
        }
        // A rank stops at its first failed run, so its later runs are missing only after an
        // error that comes first in the runs' order.
        let rank = (self.ranks() > 1).then(|| self.rank());
        slots
            .into_iter()
            .enumerate()
            .map(|(i, slot)| {
                slot.unwrap_or_else(|| {
                    Err(RankError {
                        rank,
                        message: format!("run {i} of the study was not made"),
                    })
                })
            })
            .collect()
    }

    /// `run` for every index of `costs` across the ranks, each rank (or group) making its own
    /// in order; every result on every rank ([`StudyRanks::make`], then
    /// [`StudyRanks::gather`]).
    pub fn map<T: Serialize + DeserializeOwned, E: std::fmt::Display>(
        &self,
        costs: &[f64],
        run: impl FnMut(usize) -> Result<Option<T>, E>,
    ) -> Result<Vec<T>, RankError> {
        let made = self.make(&self.mine(costs), run);
        self.gather(costs.len(), made)
    }

    /// `run` for each of `runs` (this rank's, [`StudyRanks::mine`]) in order, for
    /// [`StudyRanks::gather`]: `run` gives its result, or `None` on a group's rank that does
    /// not report it. A run's error stops the remaining runs (the study fails anyway) and is
    /// every rank's error. A group goes on to its next run only together: an error on any of
    /// its ranks (an output its first rank alone could not write) fails the run on all.
    pub fn make<T, E: std::fmt::Display>(
        &self,
        runs: &[usize],
        mut run: impl FnMut(usize) -> Result<Option<T>, E>,
    ) -> Vec<(usize, Result<T, String>)> {
        let mut made = Vec::new();
        for &i in runs {
            let result = run(i).map_err(|e| e.to_string());
            let failed = self.failed_in_group(result.is_err());
            match result {
                Ok(_) if failed => {
                    // The failed rank's message, gathered after this one's, is the run's.
                    if self.reports() {
                        let e = "the run failed on another rank of its group".to_string();
                        made.push((i, Err(e)));
                    }
                    break;
                }
                Ok(Some(v)) => made.push((i, Ok(v))),
                Ok(None) => {}
                Err(e) => {
                    made.push((i, Err(e)));
                    break;
                }
            }
        }
        made
    }

    /// Whether any rank of this rank's group failed its run (`mine`: this one did); a
    /// collective of the group, nothing when runs are one rank's.
    fn failed_in_group(&self, mine: bool) -> bool {
        match &self.group {
            Some(g) => g.max(u64::from(mine)) != 0,
            None => mine,
        }
    }
}

fn place<T>(
    slots: &mut [Option<Result<T, RankError>>],
    rank: Option<usize>,
    made: Vec<(usize, Result<T, String>)>,
) {
    for (i, r) in made {
        if let Some(slot) = slots.get_mut(i) {
            *slot = Some(r.map_err(|message| RankError { rank, message }));
        }
    }
}

/// The rank that makes each run: the costliest first, each to the rank with the least work so
/// far, ties to the lower rank and the earlier run (Graham 1969's LPT rule, within 4/3 of the
/// best balance). Every rank computes the same list from the same costs.
pub fn owners(costs: &[f64], ranks: usize) -> Vec<usize> {
    let ranks = ranks.max(1);
    let mut order: Vec<usize> = (0..costs.len()).collect();
    // A stable sort keeps equal costs in the runs' order; a NaN cost counts as none.
    let cost = |i: usize| if costs[i].is_finite() { costs[i] } else { 0.0 };
    order.sort_by(|&a, &b| cost(b).total_cmp(&cost(a)));
    let mut load = vec![0.0f64; ranks];
    let mut owner = vec![0usize; costs.len()];
    for i in order {
        let r = (0..ranks)
            .min_by(|&a, &b| load[a].total_cmp(&load[b]).then(a.cmp(&b)))
            .unwrap_or(0);
        owner[i] = r;
        load[r] += cost(i);
    }
    owner
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::solver::ThreadRanks;

    #[test]
    fn the_costliest_runs_go_first_each_to_the_least_loaded_rank() {
        // 7, 5, 4, 3, 1 on two ranks: 7 | 5, then 7 | 5+4, 7+3 | 9, 10 | 9+1 (LPT).
        assert_eq!(owners(&[3.0, 7.0, 1.0, 5.0, 4.0], 2), vec![0, 0, 1, 1, 1]);
        // Equal costs: round robin in the runs' order.
        assert_eq!(owners(&[1.0; 5], 3), vec![0, 1, 2, 0, 1]);
        assert_eq!(owners(&[2.0, 1.0], 1), vec![0, 0]);
        assert!(owners(&[], 4).is_empty());
    }

    fn square(i: usize) -> Result<Option<(usize, f64)>, String> {
        if i == 5 {
            Err("run five fails".into())
        } else {
            Ok(Some((i, (i as f64).sqrt())))
        }
    }

    #[test]
    fn every_rank_ends_with_every_result_in_order_and_the_same_error() {
        let costs: Vec<f64> = (0..5).map(|i| (i % 3) as f64).collect();
        let alone = StudyRanks::one_process().map(&costs, square).unwrap();
        for ranks in 2..=3 {
            let handles: Vec<_> = ThreadRanks::new(ranks)
                .into_iter()
                .map(|r| {
                    let costs = costs.clone();
                    std::thread::spawn(move || {
                        let study = StudyRanks::new(Some(Arc::new(r)));
                        let ok = study.map(&costs, square).unwrap();
                        let failed = study.map(&[1.0; 7], square).unwrap_err();
                        (ok, failed)
                    })
                })
                .collect();
            for h in handles {
                let (ok, failed) = h.join().unwrap();
                // The same values to the bit (sqrt's f64 through postcard's 8 bytes).
                assert_eq!(ok, alone);
                // Run five is rank 1's on two ranks (and on three: 0, 1, 2, 0, 1, 2, 0).
                let owner = owners(&[1.0; 7], ranks)[5];
                assert_eq!(
                    failed.to_string(),
                    format!("run five fails (a run on rank {owner})")
                );
            }
        }
        assert_eq!(
            StudyRanks::one_process()
                .map(&[1.0; 7], square)
                .unwrap_err()
                .to_string(),
            "run five fails"
        );
    }

    #[test]
    fn groups_of_ranks_make_each_run_together_and_its_first_rank_reports_it() {
        let costs = [4.0, 3.0, 2.0, 1.0, 1.0];
        let handles: Vec<_> = ThreadRanks::new(4)
            .into_iter()
            .map(|r| {
                std::thread::spawn(move || {
                    let study = StudyRanks::new(Some(Arc::new(r))).in_groups(2).unwrap();
                    let group = study.run_ranks().unwrap();
                    let mut seen = Vec::new();
                    let all = study
                        .map(&costs, |i| -> Result<Option<(usize, usize)>, String> {
                            seen.push(i);
                            // The group's ranks step the run together: every one takes part.
                            let together = group.max(i as u64) as usize;
                            Ok(study.reports().then_some((i, together)))
                        })
                        .unwrap();
                    // An error on a group's second rank alone is the run's, on every rank.
                    let failed = study
                        .map(&costs, |i| -> Result<Option<usize>, String> {
                            if i == 1 && !study.reports() {
                                return Err("the second rank could not".into());
                            }
                            Ok(study.reports().then_some(i))
                        })
                        .unwrap_err();
                    (
                        study.rank(),
                        study.ranks_per_run(),
                        seen,
                        all,
                        failed.to_string(),
                    )
                })
            })
            .collect();
        for h in handles {
            let (rank, per, seen, all, failed) = h.join().unwrap();
            assert_eq!(per, 2);
            // LPT over two groups: 4 | 3, then 4 | 3+2, 4+1 | 5, 5+1 | 5 (a tie to the first).
            let group_runs = if rank / 2 == 0 {
                vec![0, 3, 4]
            } else {
                vec![1, 2]
            };
            assert_eq!(seen, group_runs, "rank {rank}");
            assert_eq!(all, (0..5).map(|i| (i, i)).collect::<Vec<_>>());
            assert_eq!(failed, "the second rank could not (a run on rank 3)");
        }
        let refused = StudyRanks::one_process().in_groups(2).unwrap_err();
        assert!(refused.contains("more ranks need mpirun"), "{refused}");
    }
}
