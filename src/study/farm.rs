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

/// The ranks a study hands its runs to: this process alone, or the ranks of `mpirun`.
#[derive(Clone, Debug, Default)]
pub struct StudyRanks {
    exchange: Option<Arc<dyn Exchange>>,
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
        StudyRanks { exchange }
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

    /// The runs of `costs.len()` this rank makes, in order.
    pub fn mine(&self, costs: &[f64]) -> Vec<usize> {
        let me = self.rank();
        owners(costs, self.ranks())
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
    pub fn gather<T: Serialize + DeserializeOwned>(
        &self,
        runs: usize,
        made: Vec<(usize, Result<T, String>)>,
    ) -> Result<Vec<T>, RankError> {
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

    /// `run` for every index of `costs` across the ranks, each rank making its own in order;
    /// every result on every rank. A run's error stops that rank's remaining runs (the study
    /// fails there anyway) and is every rank's error.
    pub fn map<T: Serialize + DeserializeOwned, E: std::fmt::Display>(
        &self,
        costs: &[f64],
        mut run: impl FnMut(usize) -> Result<T, E>,
    ) -> Result<Vec<T>, RankError> {
        let mut made = Vec::new();
        for i in self.mine(costs) {
            match run(i) {
                Ok(v) => made.push((i, Ok(v))),
                Err(e) => {
                    made.push((i, Err(e.to_string())));
                    break;
                }
            }
        }
        self.gather(costs.len(), made)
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

    fn square(i: usize) -> Result<(usize, f64), String> {
        if i == 5 {
            Err("run five fails".into())
        } else {
            Ok((i, (i as f64).sqrt()))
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
}
