//! `demlab validate`: run the paper's tests and compare with its reported values.

use crate::lab::Summary;
use crate::session::{Progress, RunOptions, Session, SessionError};
use crate::specimen::{Specimen, SpecimenError};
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

/// Sphere count of `--quick` runs.
pub const QUICK_SPHERES: usize = 2000;

/// One row of the validation table.
#[derive(Clone, Debug, serde::Serialize)]
pub struct Row {
    pub specimen: String,
    pub quantity: String,
    pub experiment: Option<f64>,
    pub paper_dem: Option<f64>,
    pub demlab: Option<f64>,
    pub spheres: usize,
    pub error_pct: Option<f64>,
    pub alpha: f64,
    pub alpha_mode: String,
    pub porosity: f64,
    pub coordination: f64,
    pub wall_s: f64,
}

#[derive(Debug, thiserror::Error)]
pub enum ValidateError {
    #[error(transparent)]
    Specimen(#[from] SpecimenError),
    #[error(transparent)]
    Session(#[from] SessionError),
}

/// Run one specimen file to its end; returns its summary.
pub fn run_to_end(
    spec: Specimen,
    spheres: Option<usize>,
    alpha: Option<crate::specimen::AlphaMode>,
) -> Result<Summary, ValidateError> {
    let mut session = Session::new(
        spec,
        &RunOptions {
            spheres,
            alpha,
            ..RunOptions::default()
        },
    )?;
    loop {
        match session.advance(1000) {
            Ok(Progress::Finished) | Err(_) => break,
            Ok(Progress::Running) => {}
        }
    }
    Ok(session.summary())
}

/// The rows of one run: one per reference value the file gives, and the peak stress if it
/// gives none.
pub fn rows_for(spec: &Specimen, summary: &Summary) -> Vec<Row> {
    let measured = |q: &str| match q {
        "peak_stress_mpa" => Some(summary.peak_stress_mpa),
        "young_modulus_gpa" => summary.young_modulus_gpa,
        "poisson_ratio" => summary.poisson_ratio,
        _ => None,
    };
    let row = |quantity: &str, experiment: Option<f64>, paper_dem: Option<f64>| {
        let demlab = measured(quantity);
        Row {
            specimen: summary.specimen.clone(),
            quantity: quantity.to_string(),
            experiment,
            paper_dem,
            demlab,
            spheres: summary.spheres,
            error_pct: match (demlab, experiment) {
                (Some(d), Some(e)) if e != 0.0 => Some(100.0 * (d - e) / e),
                _ => None,
            },
            alpha: summary.alpha,
            alpha_mode: summary.alpha_mode.clone(),
            porosity: summary.porosity,
            coordination: summary.coordination,
            wall_s: summary.wall_s,
        }
    };
    let mut rows: Vec<Row> = spec
        .file
        .reference
        .iter()
        .map(|r| row(&r.quantity, r.experiment, r.paper_dem))
        .collect();
    if rows.is_empty() {
        rows.push(row("peak_stress_mpa", None, None));
    }
    rows
}

/// Validate every paper test found in `dir` (those containing `only`, if given), calling
/// `on_row` for each row as it completes.
pub fn validate(
    dir: &Path,
    quick: bool,
    alpha: Option<crate::specimen::AlphaMode>,
    only: Option<&str>,
    mut on_row: impl FnMut(&Row),
) -> Result<Vec<Row>, ValidateError> {
    let mut all = Vec::new();
    for name in PAPER_TESTS
        .iter()
        .filter(|n| only.is_none_or(|o| n.contains(o)))
    {
        let spec = Specimen::load(&dir.join(format!("{name}.toml")))?;
        let spheres = quick.then(|| QUICK_SPHERES.min(spec.file.packing.spheres));
        let summary = run_to_end(spec.clone(), spheres, alpha)?;
        for r in rows_for(&spec, &summary) {
            on_row(&r);
            all.push(r);
        }
    }
    Ok(all)
}

fn opt(v: Option<f64>, digits: usize) -> String {
    v.map_or("-".into(), |x| format!("{x:.digits$}"))
}

pub const TABLE_HEADER: &str = "| specimen | quantity | experiment | paper DEM | demlab | spheres | error vs experiment | α | P | N_c | run time |";
pub const TABLE_RULE: &str = "|---|---|---|---|---|---|---|---|---|---|---|";

/// A Markdown row of the validation table.
pub fn table_row(r: &Row) -> String {
    format!(
        "| {} | {} | {} | {} | {} | {} | {} | {:.2} | {:.3} | {:.2} | {:.0} s |",
        r.specimen,
        r.quantity,
        opt(r.experiment, 2),
        opt(r.paper_dem, 2),
        opt(r.demlab, 2),
        r.spheres,
        r.error_pct.map_or("-".into(), |e| format!("{e:+.1} %")),
        r.alpha,
        r.porosity,
        r.coordination,
        r.wall_s
    )
}
