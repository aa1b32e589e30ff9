//! `demlab.validate` and `demlab.calibrate`: the studies of `demlab validate` and `demlab
//! calibrate`, their tables as lists of dicts (pandas-ready records) and dicts.

use crate::convert::{bad_argument, specimen_error, to_py};
use crate::session::pool;
use crate::specimen::PySpecimen;
use demlab::input::AlphaMode;
use demlab::study::calibrate::{self as calibration, Parameter, Response, Setup};
use demlab::study::validate::{self as validation, SphereCounts};
use pyo3::exceptions::PyValueError;
use pyo3::prelude::*;
use pyo3::types::{PyDict, PyList};
use std::path::PathBuf;

/// Run the paper's tests found in `specimens` and compare with the paper's values, as
/// `demlab validate` does: one dict a row (specimen, quantity, experiment, paper_dem, demlab,
/// spheres, error_pct, ...). `quick=True` runs each at 2,000 spheres, `scale=k` at k times the
/// file's count, neither at the file's; `only` keeps the tests whose name contains it;
/// `seeds` packings each.
#[pyfunction]
#[pyo3(signature = (specimens = PathBuf::from("specimens"), *, quick = false, scale = None,
    only = None, seeds = 1, alpha = None, threads = None))]
#[allow(clippy::too_many_arguments)]
pub fn validate<'py>(
    py: Python<'py>,
    specimens: PathBuf,
    quick: bool,
    scale: Option<f64>,
    only: Option<String>,
    seeds: usize,
    alpha: Option<String>,
    threads: Option<usize>,
) -> PyResult<Bound<'py, PyList>> {
    let counts = match (quick, scale) {
        (true, Some(_)) => return Err(bad_argument("scale", "give quick=True or scale, not both")),
        (true, None) => SphereCounts::Quick,
        (false, Some(k)) => SphereCounts::Scaled(k),
        (false, None) => SphereCounts::Files,
    };
    let alpha = alpha
        .map(|a| AlphaMode::parse(&a).map_err(|e| bad_argument("alpha", e)))
        .transpose()?;
    let pool = pool(threads)?;
    let rows = py
        .detach(|| {
            pool.install(|| {
                validation::validate(
                    &specimens,
                    counts,
                    alpha,
                    only.as_deref(),
                    seeds,
                    &demlab::study::farm::StudyRanks::one_process(),
                    |_| {},
                )
            })
        })
        .map_err(|e| PyValueError::new_err(e.to_string()))?;
    let list = PyList::empty(py);
    for r in &rows {
        list.append(to_py(py, r)?)?;
    }
    Ok(list)
}

/// Calibrate a material's parameters on its tests, as `demlab calibrate` does: `targets` a
/// dict of response to value (`{"ucs_mpa": 17.0}`; the files' experiment values if `None`),
/// `fit` the parameters (one per target by default). Returns the outcome (start and end
/// values, responses, errors, one packing's spread, sensitivity, history) as a dict;
/// `converged` says whether to trust it. `cache` is the file of runs a calibration resumes
/// from. `out`: a folder to write the calibrated files of the material's tests into, with
/// `calibration.json`, as `demlab calibrate --out` does (drafts, so marked in their header,
/// when it did not converge).
#[pyfunction]
#[pyo3(signature = (*, ucs = None, bts = None, usc = None, targets = None, fit = None,
    spheres = Some(2000), seeds = 1, tolerance = 0.02, max_iterations = 8, cache = None,
    threads = None, progress = None, out = None))]
#[allow(clippy::too_many_arguments)]
pub fn calibrate<'py>(
    py: Python<'py>,
    ucs: Option<PySpecimen>,
    bts: Option<PySpecimen>,
    usc: Option<PySpecimen>,
    targets: Option<Bound<'py, PyDict>>,
    fit: Option<Vec<String>>,
    spheres: Option<usize>,
    seeds: usize,
    tolerance: f64,
    max_iterations: usize,
    cache: Option<PathBuf>,
    threads: Option<usize>,
    progress: Option<Bound<'py, PyAny>>,
    out: Option<PathBuf>,
) -> PyResult<Bound<'py, PyAny>> {
    let (ucs, bts, usc) = (
        ucs.map(|s| s.inner),
        bts.map(|s| s.inner),
        usc.map(|s| s.inner),
    );
    if ucs.is_none() && bts.is_none() && usc.is_none() {
        return Err(PyValueError::new_err(
            "give the material's ucs= file, its bts= file, its usc= file, or several",
        ));
    }
    let targets: Vec<(Response, f64)> = match targets {
        Some(d) => d
            .iter()
            .map(|(k, v)| {
                let key: String = k.extract()?;
                let r = Response::parse(&key).map_err(|e| bad_argument("targets", e))?;
                Ok((r, v.extract::<f64>()?))
            })
            .collect::<PyResult<_>>()?,
        None => calibration::default_targets(ucs.as_ref(), bts.as_ref(), usc.as_ref()),
    };
    let parameters: Vec<Parameter> = match fit {
        Some(f) => f
            .iter()
            .map(|s| Parameter::parse(s.trim()).map_err(|e| bad_argument("fit", e)))
            .collect::<PyResult<_>>()?,
        None => targets.iter().map(|(r, _)| r.default_parameter()).collect(),
    };
    let setup = Setup {
        ucs,
        bts,
        usc,
        targets,
        parameters,
        spheres,
        seeds,
        tolerance,
        max_iterations,
        cache,
        check_noise: true,
        ranks: demlab::study::farm::StudyRanks::one_process(),
    };
    let pool = pool(threads)?;
    // The iterations are reported after the run: the study holds no Python objects while
    // the GIL is released.
    let t0 = std::time::Instant::now();
    let error = |e| match e {
        calibration::CalibrateError::Specimen(e) => specimen_error(e),
        e => PyValueError::new_err(e.to_string()),
    };
    let outcome = py
        .detach(|| pool.install(|| calibration::calibrate(&setup, |_| {})))
        .map_err(error)?;
    if let Some(dir) = &out {
        let material = setup.reference().expect("one file, checked");
        calibration::write_calibrated_files(dir, material, &outcome, t0.elapsed().as_secs_f64())
            .map_err(error)?;
    }
    let out = to_py(py, &outcome)?;
    if let Some(callback) = progress {
        for it in &outcome.history {
            callback.call1((to_py(py, it)?,))?;
        }
    }
    Ok(out)
}
