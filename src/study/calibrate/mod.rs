//! Calibration: from a material's measured modulus, UCS and BTS to the model's micro
//! parameters, automatically (`demlab calibrate`).
//!
//! The paper calibrates by rules (§7.1: σ_t = 1.6 × BTS; §10.1: τ_f = ½ UCS; §9: LCS = 0.6 ×
//! the UCS yield stress) and its tables come from them; on another packing than the authors'
//! the same rules miss (docs/validation.md). This finds the parameters that make the
//! virtual specimens hit the targets instead.
//!
//! Method: a damped Newton iteration with Broyden updates on the logarithms of the parameters,
//! the residuals being the logarithms of response over target. The first Jacobian is a forward
//! difference (each parameter ×1.1); after an accepted step Broyden's rank-one update refines
//! it. Steps are Levenberg–Marquardt damped least squares (more responses than parameters are
//! allowed) and at most a factor 2 per parameter; a step that does not lower the residual is
//! halved, then damped more and more (λ = 0.1, 1, 10: towards steepest descent), then the
//! Jacobian is taken again by differences, and if that does not help either the iteration
//! stops and says so. Each evaluation is the mean over `seeds`
//! packings at `spheres` spheres; the runs of one iteration (seeds × tests × difference
//! points) are independent and run in parallel, one thread each. Every run is cached in the
//! output folder by its specimen text, count and seed, so an interrupted calibration resumes
//! where it stopped. At the solution the Jacobian is taken again by differences and reported
//! as sensitivities (% change of each response per % change of each parameter).

use super::farm::StudyRanks;
use super::validate::{ValidateError, run_on};
use crate::input::{AlphaMode, AlphaSpec, Quantity, Specimen, SpecimenError, TestKind};
use crate::lab::Summary;
use std::collections::HashMap;
use std::path::{Path, PathBuf};
use std::sync::Mutex;

mod cache;
mod files;
mod noise;
mod run;
mod solver;

use cache::*;
pub use files::{calibrated_text, material_files, write_calibrated_files};
pub use run::calibrate;
use solver::*;

/// Below this sensitivity (% of a response per % of the parameter) on every response, a
/// parameter cannot be fitted: the iteration stops.
const UNFITTABLE_SENSITIVITY: f64 = 0.02;
/// Below this one at the solution, the targets do not determine the parameter's value.
const INERT_SENSITIVITY: f64 = 0.05;

/// A micro parameter the calibration may move.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, serde::Serialize)]
pub enum Parameter {
    /// α of Eq. 21 (a number in the calibrated files): scales every bond's stiffness.
    Alpha,
    /// `model.alpha_factor`, a factor on α as the file sets it (Eq. 22 on each packing): the
    /// fit carries to other sphere counts.
    AlphaFactor,
    /// E0 [GPa].
    YoungModulus,
    /// σ_t^f [MPa].
    TensileStrength,
    /// τ_f [MPa].
    ShearStrength,
    /// A factor on LCS1–3 (and every row of the LCS-by-confinement table).
    LcsScale,
    /// A factor on τ_f and LCS1–3 together: the compressive strength's one knob.
    CompressiveScale,
}

/// A specimen file's field that a parameter sets or scales.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Field {
    /// `model.alpha`.
    Alpha,
    /// `model.alpha_factor`.
    AlphaFactor,
    /// `material.young_modulus_gpa`.
    YoungModulus,
    /// `material.tensile_strength_mpa`.
    TensileStrength,
    /// `material.shear_strength_mpa`.
    ShearStrength,
    /// `material.limit_compressive_stress_mpa` and every row of
    /// `limit_compressive_stress_by_confinement`.
    Lcs,
}

/// What a parameter does to a field: takes its value, or multiplies the file's.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Action {
    Set,
    Scale,
}

impl Parameter {
    /// The fields the parameter sets or scales, in order: the one table [`apply`] makes the
    /// runs' specimens by and the calibrated files are written from.
    pub fn effects(self) -> &'static [(Field, Action)] {
        match self {
            Parameter::Alpha => &[(Field::Alpha, Action::Set)],
            Parameter::AlphaFactor => &[(Field::AlphaFactor, Action::Set)],
            Parameter::YoungModulus => &[(Field::YoungModulus, Action::Set)],
            Parameter::TensileStrength => &[(Field::TensileStrength, Action::Set)],
            Parameter::ShearStrength => &[(Field::ShearStrength, Action::Set)],
            Parameter::LcsScale => &[(Field::Lcs, Action::Scale)],
            Parameter::CompressiveScale => &[
                (Field::ShearStrength, Action::Scale),
                (Field::Lcs, Action::Scale),
            ],
        }
    }

    pub const ALL: [Parameter; 7] = [
        Parameter::Alpha,
        Parameter::AlphaFactor,
        Parameter::YoungModulus,
        Parameter::TensileStrength,
        Parameter::ShearStrength,
        Parameter::LcsScale,
        Parameter::CompressiveScale,
    ];

    pub fn key(self) -> &'static str {
        match self {
            Parameter::Alpha => "alpha",
            Parameter::AlphaFactor => "alpha_factor",
            Parameter::YoungModulus => "young_modulus",
            Parameter::TensileStrength => "tensile_strength",
            Parameter::ShearStrength => "shear_strength",
            Parameter::LcsScale => "lcs_scale",
            Parameter::CompressiveScale => "compressive_scale",
        }
    }

    pub fn parse(s: &str) -> Result<Parameter, String> {
        Parameter::ALL
            .into_iter()
            .find(|p| p.key() == s)
            .ok_or_else(|| {
                format!(
                    "{s}: not a parameter; the parameters are {}",
                    Parameter::ALL.map(|p| p.key()).join(", ")
                )
            })
    }

    /// The unit the value is shown in.
    pub fn unit(self) -> &'static str {
        match self {
            Parameter::Alpha
            | Parameter::AlphaFactor
            | Parameter::LcsScale
            | Parameter::CompressiveScale => "",
            Parameter::YoungModulus => "GPa",
            Parameter::TensileStrength | Parameter::ShearStrength => "MPa",
        }
    }
}

/// A macroscopic response of the virtual specimens.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, serde::Serialize)]
pub enum Response {
    /// The UCS's secant modulus between 20 % and 50 % of its peak [GPa].
    YoungModulusGpa,
    /// The UCS's peak axial stress [MPa].
    UcsMpa,
    /// The Brazilian test's σ_t = 2P/(πDt) at its peak [MPa].
    BtsMpa,
    /// The uniaxial strain test's mean differential stress over 2–5 % axial strain, Fig. 13's
    /// plateau [MPa].
    UscPlateauMpa,
}

impl Response {
    pub const ALL: [Response; 4] = [
        Response::YoungModulusGpa,
        Response::UcsMpa,
        Response::BtsMpa,
        Response::UscPlateauMpa,
    ];

    pub fn key(self) -> &'static str {
        match self {
            Response::YoungModulusGpa => "young_modulus_gpa",
            Response::UcsMpa => "ucs_mpa",
            Response::BtsMpa => "bts_mpa",
            Response::UscPlateauMpa => "usc_plateau_mpa",
        }
    }

    pub fn parse(s: &str) -> Result<Response, String> {
        Response::ALL
            .into_iter()
            .find(|r| r.key() == s)
            .ok_or_else(|| {
                format!(
                    "{s}: not a response; the targets are {}",
                    Response::ALL.map(|r| r.key()).join(", ")
                )
            })
    }

    /// The parameter that moves this response most directly (one per target by default).
    pub fn default_parameter(self) -> Parameter {
        match self {
            Response::YoungModulusGpa => Parameter::Alpha,
            Response::UcsMpa => Parameter::CompressiveScale,
            Response::BtsMpa => Parameter::TensileStrength,
            // The plateau is the bonds on Fig. 10's branches (`demlab affine`): their limits.
            Response::UscPlateauMpa => Parameter::LcsScale,
        }
    }

    /// The test that measures this response.
    pub fn test(self) -> TestKind {
        match self {
            Response::YoungModulusGpa | Response::UcsMpa => TestKind::Ucs,
            Response::BtsMpa => TestKind::Bts,
            Response::UscPlateauMpa => TestKind::Usc,
        }
    }
}

/// The tests a calibration runs, each with the command-line option that names its file.
const TESTS: [(TestKind, &str); 3] = [
    (TestKind::Ucs, "--ucs"),
    (TestKind::Bts, "--bts"),
    (TestKind::Usc, "--usc"),
];

/// What to calibrate and how.
#[derive(Clone, Debug)]
pub struct Setup {
    /// The material's UCS file (modulus and compressive strength), BTS file and uniaxial
    /// strain (USC) file.
    pub ucs: Option<Specimen>,
    pub bts: Option<Specimen>,
    pub usc: Option<Specimen>,
    /// (response, target value in its unit).
    pub targets: Vec<(Response, f64)>,
    pub parameters: Vec<Parameter>,
    /// Sphere count of every run (the files' own if `None`).
    pub spheres: Option<usize>,
    /// Packings per evaluation: the files' seed and the next ones.
    pub seeds: usize,
    /// Every target within this relative error ends the calibration.
    pub tolerance: f64,
    pub max_iterations: usize,
    /// The cache of runs (a calibration resumes from it).
    pub cache: Option<PathBuf>,
    /// Measure one packing's spread of each response at the start (on at least three
    /// packings) and iterate on no target whose tolerance lies inside the mean's scatter. Off
    /// only where the targets were made on the calibration's own packings (its tests), whose
    /// noise they share.
    pub check_noise: bool,
    /// The ranks the runs of each evaluation are handed out to (study::farm): one process,
    /// or `mpirun`'s, every rank iterating alike on the gathered responses.
    pub ranks: StudyRanks,
}

impl Setup {
    /// The file of a test (`Ucs`, `Bts` or `Usc`).
    pub fn file(&self, test: TestKind) -> Option<&Specimen> {
        match test {
            TestKind::Bts => self.bts.as_ref(),
            TestKind::Usc => self.usc.as_ref(),
            _ => self.ucs.as_ref(),
        }
    }

    /// The file the start values are read from: the UCS's, else the BTS's, else the USC's.
    pub fn reference(&self) -> Option<&Specimen> {
        TESTS.iter().find_map(|&(t, _)| self.file(t))
    }
}

/// Bad setups and runs that fail.
#[derive(Debug, thiserror::Error)]
pub enum CalibrateError {
    #[error("{0}")]
    Setup(String),
    #[error(transparent)]
    Specimen(#[from] SpecimenError),
    #[error(transparent)]
    Run(#[from] ValidateError),
    #[error("cannot use the cache {path}: {message}")]
    Cache { path: String, message: String },
}

/// One iteration as it is reported.
#[derive(Clone, Debug, serde::Serialize)]
pub struct Iteration {
    pub iteration: usize,
    /// Parameter values (the unit of each parameter).
    pub parameters: Vec<f64>,
    /// Responses, in the order of the targets.
    pub responses: Vec<f64>,
    /// Relative errors against the targets.
    pub errors: Vec<f64>,
    /// Runs made so far (cached ones included).
    pub runs: usize,
}

/// How a calibration ended.
#[derive(Clone, Debug, serde::Serialize)]
pub struct Outcome {
    pub parameters: Vec<Parameter>,
    pub start: Vec<f64>,
    pub end: Vec<f64>,
    pub targets: Vec<(Response, f64)>,
    pub responses: Vec<f64>,
    pub errors: Vec<f64>,
    /// One packing's relative standard deviation of each response at the start, measured on
    /// at least three packings: the noise the tolerance must stand above (empty when the
    /// setup did not check it).
    pub spread: Vec<f64>,
    pub converged: bool,
    /// Why it stopped.
    pub reason: String,
    pub iterations: usize,
    pub history: Vec<Iteration>,
    /// d ln(response)/d ln(parameter) at the end: rows the targets, columns the parameters.
    pub sensitivity: Vec<Vec<f64>>,
    /// Runs made (not counting those read from the cache).
    pub runs: usize,
    /// Runs read from the cache (made by an earlier invocation that stopped or failed).
    pub cached_runs: usize,
    /// Spheres per run; `None`: each test at its file's count (`--spheres files`).
    pub spheres: Option<usize>,
    pub seeds: usize,
}

impl Outcome {
    /// "N runs", and how many more came from the cache of an earlier invocation.
    pub fn runs_made(&self) -> String {
        if self.cached_runs == 0 {
            format!("{} runs", self.runs)
        } else {
            format!(
                "{} runs and {} from the cache of an earlier invocation",
                self.runs, self.cached_runs
            )
        }
    }
}

/// The parameter values a specimen file holds (α: the value Eq. 22 gives on `packing_alpha`).
fn file_value(spec: &Specimen, p: Parameter, packing_alpha: f64) -> f64 {
    let m = &spec.file().material;
    match p {
        Parameter::Alpha => match spec.alpha() {
            AlphaMode::Value(a) => a,
            _ => packing_alpha,
        },
        Parameter::AlphaFactor => spec.file().model.alpha_factor,
        Parameter::YoungModulus => m.young_modulus_gpa,
        Parameter::TensileStrength => m.tensile_strength_mpa,
        Parameter::ShearStrength => m.shear_strength_mpa,
        Parameter::LcsScale | Parameter::CompressiveScale => 1.0,
    }
}

/// `spec` with the parameters set (scales relative to the file's own values).
pub fn apply(spec: &Specimen, values: &[(Parameter, f64)]) -> Result<Specimen, SpecimenError> {
    let mut file = spec.file().clone();
    for &(p, v) in values {
        for &(field, action) in p.effects() {
            let m = &mut file.material;
            let f = |old: f64| match action {
                Action::Set => v,
                Action::Scale => old * v,
            };
            match field {
                Field::Alpha => file.model.alpha = AlphaSpec::Value(v),
                Field::AlphaFactor => file.model.alpha_factor = f(file.model.alpha_factor),
                Field::YoungModulus => m.young_modulus_gpa = f(m.young_modulus_gpa),
                Field::TensileStrength => m.tensile_strength_mpa = f(m.tensile_strength_mpa),
                Field::ShearStrength => m.shear_strength_mpa = f(m.shear_strength_mpa),
                Field::Lcs => {
                    m.limit_compressive_stress_mpa = m.limit_compressive_stress_mpa.map(f);
                    for row in &mut m.limit_compressive_stress_by_confinement {
                        row.limit_compressive_stress_mpa = row.limit_compressive_stress_mpa.map(f);
                    }
                }
            }
        }
    }
    let text = toml::to_string(&file).unwrap_or_else(|_| spec.text().to_string());
    Specimen::from_file(file, text, spec.origin())
}

/// The calibration's sphere count: the setup's, else the smaller file's.
fn spheres_of(setup: &Setup) -> usize {
    setup.spheres.unwrap_or_else(|| {
        TESTS
            .iter()
            .filter_map(|&(t, _)| setup.file(t).map(|s| s.file().packing.spheres))
            .min()
            .unwrap_or(0)
    })
}

/// Check a setup: targets positive and one file for each, parameters known and no more
/// than the targets, the files of one material.
fn check(setup: &Setup) -> Result<(), CalibrateError> {
    let bad = |m: String| Err(CalibrateError::Setup(m));
    if setup.targets.is_empty() {
        return bad("no target: give --target or files with experiment values".into());
    }
    for (r, v) in &setup.targets {
        if !(v.is_finite() && *v > 0.0) {
            return bad(format!(
                "--target {}={v}: a target must be a positive number",
                r.key()
            ));
        }
        if setup.file(r.test()).is_none() {
            let option = TESTS
                .iter()
                .find(|(t, _)| *t == r.test())
                .map_or("", |t| t.1);
            return bad(format!(
                "the target {} needs a {option} specimen file",
                r.key()
            ));
        }
    }
    if setup.parameters.is_empty() || setup.parameters.len() > setup.targets.len() {
        return bad(format!(
            "{} parameters for {} targets: fit at least one and at most one per target",
            setup.parameters.len(),
            setup.targets.len()
        ));
    }
    let mut seen = setup.parameters.clone();
    seen.sort_by_key(|p| p.key());
    seen.dedup();
    if seen.len() != setup.parameters.len() {
        return bad("a parameter is listed twice in --fit".into());
    }
    for (kind, option) in TESTS {
        if let Some(f) = setup.file(kind)
            && f.test() != kind
        {
            return bad(format!(
                "{}: {option} needs a {} file, this is a {}",
                f.origin(),
                kind.label(),
                f.test().label()
            ));
        }
    }
    let given: Vec<&Specimen> = TESTS.iter().filter_map(|&(t, _)| setup.file(t)).collect();
    for pair in given.windows(2) {
        if !same_material(pair[0], pair[1]) {
            return bad(format!(
                "{} and {} are of different materials (density, E0, ν, σ_t, τ_f, μ1, μ2 differ)",
                pair[0].origin(),
                pair[1].origin()
            ));
        }
    }
    if !(setup.tolerance > 0.0 && setup.tolerance < 1.0) {
        return bad(format!(
            "--tolerance {}: must be between 0 and 1",
            setup.tolerance
        ));
    }
    if setup.seeds == 0 {
        return bad("--seeds must be at least 1".into());
    }
    Ok(())
}

/// Two files of one material: the same constants of Tables 2, 5, 6 (the LCS rows may differ:
/// Table 4 gives the triaxials their own).
pub fn same_material(a: &Specimen, b: &Specimen) -> bool {
    let (x, y) = (&a.file().material, &b.file().material);
    (
        x.density_g_cc,
        x.young_modulus_gpa,
        x.poisson_ratio,
        x.tensile_strength_mpa,
        x.shear_strength_mpa,
        x.static_friction,
        x.dynamic_friction,
    ) == (
        y.density_g_cc,
        y.young_modulus_gpa,
        y.poisson_ratio,
        y.tensile_strength_mpa,
        y.shear_strength_mpa,
        y.static_friction,
        y.dynamic_friction,
    )
}

/// The targets a calibration takes when none is given: the experiment values the files'
/// references hold (E and the UCS of the UCS file, the BTS of the BTS file, the plateau of
/// the USC file).
pub fn default_targets(
    ucs: Option<&Specimen>,
    bts: Option<&Specimen>,
    usc: Option<&Specimen>,
) -> Vec<(Response, f64)> {
    let experiment = |s: Option<&Specimen>, q: Quantity| {
        s.and_then(|s| s.reference(q)).and_then(|r| r.experiment)
    };
    [
        (
            Response::YoungModulusGpa,
            experiment(ucs, Quantity::YoungModulusGpa),
        ),
        (Response::UcsMpa, experiment(ucs, Quantity::PeakStressMpa)),
        (Response::BtsMpa, experiment(bts, Quantity::PeakStressMpa)),
        (
            Response::UscPlateauMpa,
            experiment(usc, Quantity::UscPlateauMpa),
        ),
    ]
    .into_iter()
    .filter_map(|(r, v)| v.map(|v| (r, v)))
    .collect()
}

/// Relative errors as "+1.2 %, −0.4 %".
fn percentages(errors: &[f64]) -> String {
    errors
        .iter()
        .map(|e| format!("{:+.1} %", 100.0 * e))
        .collect::<Vec<_>>()
        .join(", ")
}

#[cfg(test)]
mod tests;
