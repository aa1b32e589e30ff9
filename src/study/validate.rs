//! `demlab validate`: run the paper's tests and compare with its reported values.

use crate::input::{AlphaMode, Quantity, SPHERE_RANGE, Specimen, SpecimenError};
use crate::lab::Summary;
use crate::session::{RunOptions, Session, SessionError};
use crate::study::farm::{RankError, StudyRanks};
use std::path::Path;

/// The paper's tests, in the order of its §10.
pub const PAPER_TESTS: &[&str] = &[
    "cement-ucs",
    "cement-triaxial-500psi",
    "cement-triaxial-1000psi",
    "cement-triaxial-2000psi",
    "cement-triaxial-4000psi",
    "cement-usc",
    "cement-bts",
    "concrete-ucs",
    "concrete-triaxial-4.5mpa",
    "concrete-triaxial-9mpa",
    "concrete-triaxial-60mpa",
    "concrete-triaxial-40mpa-cycles",
    "concrete-bts",
    "shale-ucs",
    "shale-bts",
];

/// demlab's own tests beside the paper's (not in the paper: no experiment or paper DEM value to
/// compare with), run after them and marked so in the table.
pub const DEMLAB_TESTS: &[&str] = &["cement-direct-tension", "concrete-direct-tension"];

/// Sphere count of `--quick` runs.
pub const QUICK_SPHERES: usize = 2000;

/// How many spheres each test of a validation runs with.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum SphereCounts {
    /// The file's count (for the paper's files, the paper's).
    Files,
    /// [`QUICK_SPHERES`], or the file's count where it is smaller.
    Quick,
    /// The file's count times this factor, rounded: a convergence study (2 doubles every
    /// test's count, so a row that moves is not converged at the file's count).
    Scaled(f64),
}

impl SphereCounts {
    /// The count to run a file of `file_count` spheres with; `None` runs the file's own.
    /// A scaled count outside [`SPHERE_RANGE`] is an error naming the count.
    pub fn for_file(self, file_count: usize) -> Result<Option<usize>, usize> {
        match self {
            SphereCounts::Files => Ok(None),
            SphereCounts::Quick => Ok(Some(QUICK_SPHERES.min(file_count))),
            SphereCounts::Scaled(k) => {
                let n = (file_count as f64 * k).round();
                // A non-finite or negative product saturates; the range check catches it.
                let n = if n.is_finite() && n >= 0.0 {
                    n as usize
                } else {
                    0
                };
                if SPHERE_RANGE.contains(&n) {
                    Ok(Some(n))
                } else {
                    Err(n)
                }
            }
        }
    }
}

/// One row of the validation table.
#[derive(Clone, Debug, serde::Serialize, serde::Deserialize)]
pub struct Row {
    pub specimen: String,
    /// Whether the test is one of the paper's ([`PAPER_TESTS`]) or demlab's own
    /// ([`DEMLAB_TESTS`]).
    pub paper_test: bool,
    pub quantity: String,
    pub experiment: Option<f64>,
    pub paper_dem: Option<f64>,
    /// demlab's value; with several seeds, their mean.
    pub demlab: Option<f64>,
    /// The smallest and largest value over the seeds (equal to `demlab` for one seed).
    pub demlab_min: Option<f64>,
    pub demlab_max: Option<f64>,
    /// Packing seeds the value is averaged over (the file's seed and the next ones).
    pub seeds: usize,
    pub spheres: usize,
    pub error_pct: Option<f64>,
    pub alpha: f64,
    pub alpha_mode: String,
    pub porosity: f64,
    pub coordination: f64,
    /// The share of the broken bonds in the densest third of the height (the summary's
    /// `damage_localisation`); with several seeds, their mean. `None` for a disc.
    pub damage_localisation: Option<f64>,
    /// Total run time over the seeds.
    pub wall_s: f64,
    /// Why a run stopped before the end of its loading programme (numerical instability), if
    /// one did: its row then holds what was measured up to there.
    pub stopped: Option<String>,
}

#[derive(Debug, thiserror::Error)]
pub enum ValidateError {
    #[error(transparent)]
    Specimen(#[from] SpecimenError),
    #[error(transparent)]
    Session(#[from] SessionError),
    #[error(
        "{file}: {spheres} spheres times the scale {scale} is {count}, outside {lo}..={hi}",
        lo = SPHERE_RANGE.start(),
        hi = SPHERE_RANGE.end()
    )]
    SphereCount {
        file: String,
        spheres: usize,
        scale: f64,
        count: usize,
    },
    #[error(transparent)]
    Rank(#[from] RankError),
}

/// Run one specimen file to its end; returns its summary.
/// A run that goes unstable ends there; its summary says why (`stopped_reason`).
pub fn run_to_end(
    spec: Specimen,
    spheres: Option<usize>,
    seed: Option<u64>,
    alpha: Option<AlphaMode>,
) -> Result<Summary, ValidateError> {
    let mut session = Session::new(
        spec,
        &RunOptions {
            spheres,
            seed,
            alpha,
            ..RunOptions::default()
        },
    )?;
    // An unstable run's row holds what it measured up to there (its summary says why).
    let _ = session.run_to_end();
    Ok(session.summary())
}

/// One run of a study on `ranks`: this rank's alone ([`run_to_end`]), or stepped by its group
/// of ranks together ([`StudyRanks::in_groups`]: the session made across them,
/// [`Session::new_across`], sampled by the world's ordered reductions, its end state gathered
/// to the group's first rank alone for its summary, [`Session::gather_end_on_root`] — the
/// single process's, bit for bit, with no rank made whole). The summary on the rank that
/// reports the run; `None` on its group's other ranks.
pub fn run_on(
    ranks: &StudyRanks,
    spec: Specimen,
    spheres: Option<usize>,
    seed: Option<u64>,
    alpha: Option<AlphaMode>,
) -> Result<Option<Summary>, ValidateError> {
    let Some(group) = ranks.run_ranks() else {
        return run_to_end(spec, spheres, seed, alpha).map(Some);
    };
    let options = RunOptions {
        spheres,
        seed,
        alpha,
        ..RunOptions::default()
    };
    let mut session = Session::new_across(spec, &options, group)?;
    session.set_whole_after_advance(false);
    // An unstable run (every rank of the group at the same step) keeps what it measured.
    let _ = session.run_to_end();
    session.gather_end_on_root();
    Ok(ranks.reports().then(|| session.summary()))
}

/// Error of demlab against the experiment [%], where both exist.
fn error_pct(demlab: Option<f64>, experiment: Option<f64>) -> Option<f64> {
    match (demlab, experiment) {
        (Some(d), Some(e)) if e != 0.0 => Some(100.0 * (d - e) / e),
        _ => None,
    }
}

/// The rows of one run: one per reference value the file gives, and the peak stress if it
/// gives none.
pub fn rows_for(spec: &Specimen, summary: &Summary) -> Vec<Row> {
    let measured = |q: Quantity| match q {
        Quantity::PeakStressMpa => Some(summary.peak_stress_mpa),
        Quantity::YoungModulusGpa => summary.young_modulus_gpa,
        Quantity::PoissonRatio => summary.poisson_ratio,
        Quantity::UscPlateauMpa => summary.usc_plateau_mpa,
    };
    let row = |quantity: Quantity, experiment: Option<f64>, paper_dem: Option<f64>| {
        let demlab = measured(quantity);
        Row {
            specimen: summary.specimen.clone(),
            paper_test: PAPER_TESTS.contains(&summary.specimen.as_str()),
            quantity: quantity.key().to_string(),
            experiment,
            paper_dem,
            demlab,
            demlab_min: demlab,
            demlab_max: demlab,
            seeds: 1,
            spheres: summary.spheres,
            error_pct: error_pct(demlab, experiment),
            alpha: summary.alpha,
            alpha_mode: summary.alpha_mode.clone(),
            porosity: summary.porosity,
            coordination: summary.coordination,
            damage_localisation: summary.damage_localisation,
            wall_s: summary.wall_s,
            stopped: summary.stopped_reason.clone(),
        }
    };
    let mut rows: Vec<Row> = spec
        .file()
        .reference
        .iter()
        .map(|r| row(r.quantity, r.experiment, r.paper_dem))
        .collect();
    if rows.is_empty() {
        rows.push(row(Quantity::PeakStressMpa, None, None));
    }
    rows
}

/// Merge the rows of the same file run on several packing seeds (same order of quantities):
/// the mean, the range, the mean packing statistics and the total time.
pub fn merge_seeds(runs: &[Vec<Row>]) -> Vec<Row> {
    let Some(first) = runs.first() else {
        return Vec::new();
    };
    let k = runs.len() as f64;
    let mean = |f: &dyn Fn(&Row) -> f64, i: usize| runs.iter().map(|r| f(&r[i])).sum::<f64>() / k;
    (0..first.len())
        .map(|i| {
            let values: Vec<f64> = runs.iter().filter_map(|r| r[i].demlab).collect();
            // A quantity one seed could not measure (e.g. no modulus) is reported as missing.
            let all = values.len() == runs.len();
            let demlab = all.then(|| values.iter().sum::<f64>() / k);
            let mut row = first[i].clone();
            row.demlab = demlab;
            row.demlab_min = all.then(|| values.iter().copied().fold(f64::INFINITY, f64::min));
            row.demlab_max = all.then(|| values.iter().copied().fold(f64::NEG_INFINITY, f64::max));
            row.seeds = runs.len();
            row.error_pct = error_pct(demlab, row.experiment);
            row.alpha = mean(&|r| r.alpha, i);
            row.porosity = mean(&|r| r.porosity, i);
            row.coordination = mean(&|r| r.coordination, i);
            let local: Vec<f64> = runs
                .iter()
                .filter_map(|r| r[i].damage_localisation)
                .collect();
            row.damage_localisation =
                (local.len() == runs.len()).then(|| local.iter().sum::<f64>() / k);
            row.wall_s = runs.iter().map(|r| r[i].wall_s).sum();
            row.stopped = runs.iter().find_map(|r| r[i].stopped.clone());
            row
        })
        .collect()
}

/// Validate every paper test found in `dir`, then demlab's own ([`DEMLAB_TESTS`]) (those
/// containing `only`, if given; the tests whose file the folder lacks are skipped) on `seeds`
/// packings each (the file's seed and the next ones), calling `on_row` for each row as it
/// completes. Across `ranks`, each run (a file on a seed) is made by one rank (or one group of
/// ranks, [`StudyRanks::in_groups`]) and the rows come at the end, the same on every rank (but
/// `wall_s`).
pub fn validate(
    dir: &Path,
    counts: SphereCounts,
    alpha: Option<AlphaMode>,
    only: Option<&str>,
    seeds: usize,
    ranks: &StudyRanks,
    mut on_row: impl FnMut(&Row),
) -> Result<Vec<Row>, ValidateError> {
    // Every file is read and every count checked before the first run, so a bad file or
    // count is reported at once and not after an hour of the others.
    let mut tests = Vec::new();
    for name in PAPER_TESTS
        .iter()
        .chain(DEMLAB_TESTS)
        .filter(|n| only.is_none_or(|o| n.contains(o)))
    {
        let path = dir.join(format!("{name}.toml"));
        // A folder may hold some of the tests only (a calibrated material's files).
        if !path.exists() {
            continue;
        }
        let spec = Specimen::load(&path)?;
        let file_count = spec.file().packing.spheres;
        let spheres = counts
            .for_file(file_count)
            .map_err(|count| ValidateError::SphereCount {
                file: path.display().to_string(),
                spheres: file_count,
                scale: match counts {
                    SphereCounts::Scaled(k) => k,
                    _ => 1.0,
                },
                count,
            })?;
        tests.push((spec, spheres));
    }
    if ranks.ranks() > 1 {
        return validate_across(&tests, alpha, seeds.max(1), ranks, on_row);
    }
    let mut all = Vec::new();
    for (spec, spheres) in tests {
        let first_seed = spec.file().packing.seed;
        let mut runs = Vec::with_capacity(seeds.max(1));
        for k in 0..seeds.max(1) as u64 {
            let summary = run_to_end(spec.clone(), spheres, Some(first_seed + k), alpha)?;
            runs.push(rows_for(&spec, &summary));
        }
        for r in merge_seeds(&runs) {
            on_row(&r);
            all.push(r);
        }
    }
    Ok(all)
}

/// The validation's runs (each file on each seed) made across `ranks`, then merged by file as
/// in one process.
fn validate_across(
    tests: &[(Specimen, Option<usize>)],
    alpha: Option<AlphaMode>,
    seeds: usize,
    ranks: &StudyRanks,
    mut on_row: impl FnMut(&Row),
) -> Result<Vec<Row>, ValidateError> {
    let runs: Vec<(usize, u64)> = (0..tests.len())
        .flat_map(|t| (0..seeds as u64).map(move |k| (t, k)))
        .collect();
    // A run's cost grows as N^(4/3): N spheres over a number of steps that grows as 1/dt,
    // which falls as the spheres' size, N^(-1/3).
    let costs: Vec<f64> = runs
        .iter()
        .map(|&(t, _)| {
            let (spec, spheres) = &tests[t];
            (spheres.unwrap_or(spec.file().packing.spheres) as f64).powf(4.0 / 3.0)
        })
        .collect();
    let rows = ranks.map(&costs, |i| -> Result<Option<Vec<Row>>, ValidateError> {
        let (t, k) = runs[i];
        let (spec, spheres) = &tests[t];
        let seed = spec.file().packing.seed + k;
        // A group's other ranks report nothing (its first rank does).
        let summary = run_on(ranks, spec.clone(), *spheres, Some(seed), alpha)?;
        Ok(summary.map(|s| rows_for(spec, &s)))
    })?;
    let mut all = Vec::new();
    for by_seed in rows.chunks(seeds) {
        for r in merge_seeds(by_seed) {
            on_row(&r);
            all.push(r);
        }
    }
    Ok(all)
}

fn opt(v: Option<f64>, digits: usize) -> String {
    v.map_or("-".into(), |x| format!("{x:.digits$}"))
}

pub const TABLE_HEADER: &str = "| specimen | quantity | experiment | paper DEM | demlab | spheres | error vs experiment | α | P | N_c | broken in densest third | run time |";
pub const TABLE_RULE: &str = "|---|---|---|---|---|---|---|---|---|---|---|---|";

/// demlab's value; with several seeds "mean (min–max, K seeds)"; marked when a run stopped early.
fn demlab_cell(r: &Row) -> String {
    let mut cell = opt(r.demlab, 2);
    if r.seeds > 1
        && let (Some(lo), Some(hi)) = (r.demlab_min, r.demlab_max)
    {
        cell += &format!(" ({lo:.2}–{hi:.2}, {} seeds)", r.seeds);
    }
    if r.stopped.is_some() {
        cell += " (stopped early)";
    }
    cell
}

/// A Markdown row of the validation table.
pub fn table_row(r: &Row) -> String {
    format!(
        "| {}{} | {} | {} | {} | {} | {} | {} | {:.2} | {:.3} | {:.2} | {} | {:.0} s |",
        r.specimen,
        if r.paper_test {
            ""
        } else {
            " (demlab's own test, not the paper's)"
        },
        r.quantity,
        opt(r.experiment, 2),
        opt(r.paper_dem, 2),
        demlab_cell(r),
        r.spheres,
        r.error_pct.map_or("-".into(), |e| format!("{e:+.1} %")),
        r.alpha,
        r.porosity,
        r.coordination,
        r.damage_localisation
            .map_or("-".into(), |v| format!("{:.0} %", 100.0 * v)),
        r.wall_s
    )
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn sphere_counts_follow_the_file_the_quick_cap_or_the_scale() {
        assert_eq!(SphereCounts::Files.for_file(42_000), Ok(None));
        assert_eq!(
            SphereCounts::Quick.for_file(42_000),
            Ok(Some(QUICK_SPHERES))
        );
        assert_eq!(SphereCounts::Quick.for_file(600), Ok(Some(600)));
        assert_eq!(SphereCounts::Scaled(2.0).for_file(16_000), Ok(Some(32_000)));
        assert_eq!(SphereCounts::Scaled(0.5).for_file(27_001), Ok(Some(13_501)));
        // Out of the packing's range: the count is returned for the message.
        assert_eq!(SphereCounts::Scaled(0.05).for_file(600), Err(30));
        assert_eq!(SphereCounts::Scaled(200.0).for_file(42_000), Err(8_400_000));
    }
}
