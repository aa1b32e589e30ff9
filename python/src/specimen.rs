//! `demlab.Specimen`: a specimen file, read and checked by the library, its fields readable
//! and settable. A set field is written into the file's text and the text checked again
//! (`demlab::input::edit`), so the specimen a script runs is a file the command line could run.

use crate::convert::{json_to_py, py_to_toml, specimen_error};
use demlab::input::{AlphaMode, PSI, Specimen};
use pyo3::exceptions::{PyKeyError, PyTypeError};
use pyo3::prelude::*;
use std::path::PathBuf;

/// A specimen file (TOML), checked as `demlab run` checks it.
///
/// Read one with `Specimen.load(path)`; read and set fields as items
/// (`spec["material.tensile_strength_mpa"] = 4.5`) or through the properties of the common
/// ones (`spheres`, `seed`, `confinement_mpa`, `alpha`, ...). A bad value raises
/// `ValueError` naming the file, the field and the allowed range.
#[pyclass(name = "Specimen", module = "demlab", from_py_object)]
#[derive(Clone)]
pub struct PySpecimen {
    pub inner: Specimen,
}

impl PySpecimen {
    fn set(&mut self, field: &str, value: toml_edit::Value) -> PyResult<()> {
        self.inner = self
            .inner
            .with_fields(&[(field, value)])
            .map_err(specimen_error)?;
        Ok(())
    }
}

#[pymethods]
impl PySpecimen {
    /// Read and check a specimen file.
    #[staticmethod]
    fn load(path: PathBuf) -> PyResult<PySpecimen> {
        Ok(PySpecimen {
            inner: Specimen::load(&path).map_err(specimen_error)?,
        })
    }

    /// Parse and check specimen text; `origin` names it in messages.
    #[staticmethod]
    #[pyo3(signature = (text, origin = "<string>"))]
    fn parse(text: &str, origin: &str) -> PyResult<PySpecimen> {
        Ok(PySpecimen {
            inner: Specimen::parse(text, origin).map_err(specimen_error)?,
        })
    }

    /// The specimen `demlab run` runs with no file: the paper's cement UCS.
    #[staticmethod]
    fn default() -> PySpecimen {
        PySpecimen {
            inner: demlab::input::default_specimen(),
        }
    }

    /// A field as the file holds it (defaults included): `spec["packing.spheres"]`.
    fn __getitem__<'py>(&self, py: Python<'py>, field: &str) -> PyResult<Bound<'py, PyAny>> {
        match self.inner.field(field) {
            Some(v) => json_to_py(py, &v),
            None => Err(PyKeyError::new_err(format!(
                "{}: no field `{field}` (name it as the files write it, `section.key`)",
                self.inner.origin()
            ))),
        }
    }

    /// Set a field: written into the file's text and checked again.
    fn __setitem__(&mut self, field: &str, value: &Bound<'_, PyAny>) -> PyResult<()> {
        let v = py_to_toml(field, value)?;
        self.set(field, v)
    }

    /// The whole file as a dict (defaults included).
    fn to_dict<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyAny>> {
        json_to_py(py, &self.inner.fields())
    }

    /// A copy to change without changing this one.
    fn copy(&self) -> PySpecimen {
        self.clone()
    }

    /// The specimen's name (the outputs' file names).
    #[getter]
    fn name(&self) -> String {
        self.inner.name().to_string()
    }

    /// The lab test's keyword (`ucs`, `triaxial`, `usc`, `bts`, `direct-tension`).
    #[getter]
    fn test(&self) -> &'static str {
        self.inner.test().keyword()
    }

    /// Where the file came from.
    #[getter]
    fn origin(&self) -> String {
        self.inner.origin().to_string()
    }

    /// The file's text, with the fields a script set written in.
    #[getter]
    fn text(&self) -> String {
        self.inner.text().to_string()
    }

    /// Write the text (a file `demlab run` runs as this specimen).
    fn save(&self, path: PathBuf) -> PyResult<()> {
        std::fs::write(&path, self.inner.text()).map_err(|e| {
            pyo3::exceptions::PyOSError::new_err(format!("cannot write {}: {e}", path.display()))
        })
    }

    #[getter]
    fn spheres(&self) -> usize {
        self.inner.file().packing.spheres
    }

    #[setter]
    fn set_spheres(&mut self, n: i64) -> PyResult<()> {
        self.set("packing.spheres", n.into())
    }

    /// The packing's seed.
    #[getter]
    fn seed(&self) -> u64 {
        self.inner.file().packing.seed
    }

    #[setter]
    fn set_seed(&mut self, seed: i64) -> PyResult<()> {
        self.set("packing.seed", seed.into())
    }

    /// The confining (or jacket) pressure [MPa].
    #[getter]
    fn confinement_mpa(&self) -> f64 {
        self.inner.confinement() / 1e6
    }

    /// Set the confinement [MPa]: written in the file's unit, with the LCS of the file's
    /// confinement table at that pressure.
    #[setter]
    fn set_confinement_mpa(&mut self, mpa: f64) -> PyResult<()> {
        self.inner = self
            .inner
            .with_confinement_mpa(mpa)
            .map_err(specimen_error)?;
        Ok(())
    }

    /// The confinement [psi].
    #[getter]
    fn confinement_psi(&self) -> f64 {
        self.inner.confinement() / PSI
    }

    #[setter]
    fn set_confinement_psi(&mut self, psi: f64) -> PyResult<()> {
        self.set_confinement_mpa(psi * PSI / 1e6)
    }

    /// α of Eq. 21: a number, or "from-packing" (Eq. 22) or "calibrate-elastic".
    #[getter]
    fn alpha<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyAny>> {
        Ok(match self.inner.alpha() {
            AlphaMode::Value(a) => a.into_pyobject(py)?.into_any(),
            AlphaMode::FromPacking => "from-packing".into_pyobject(py)?.into_any(),
            AlphaMode::CalibrateElastic => "calibrate-elastic".into_pyobject(py)?.into_any(),
        })
    }

    #[setter]
    fn set_alpha(&mut self, alpha: &Bound<'_, PyAny>) -> PyResult<()> {
        if alpha.extract::<f64>().is_err() && alpha.extract::<String>().is_err() {
            return Err(PyTypeError::new_err(
                "alpha: a number, \"from-packing\" (Eq. 22) or \"calibrate-elastic\"",
            ));
        }
        let v = py_to_toml("model.alpha", alpha)?;
        self.set("model.alpha", v)
    }

    /// The axial strain rate of the loading [1/s].
    #[getter]
    fn axial_strain_rate_per_s(&self) -> f64 {
        self.inner.file().loading.axial_strain_rate_per_s
    }

    #[setter]
    fn set_axial_strain_rate_per_s(&mut self, rate: f64) -> PyResult<()> {
        self.set("loading.axial_strain_rate_per_s", rate.into())
    }

    /// The strain the run ends at, whatever happens before [-].
    #[getter]
    fn max_axial_strain(&self) -> f64 {
        self.inner.file().loading.max_axial_strain
    }

    #[setter]
    fn set_max_axial_strain(&mut self, strain: f64) -> PyResult<()> {
        self.set("loading.max_axial_strain", strain.into())
    }

    fn __repr__(&self) -> String {
        format!(
            "Specimen({:?}: {} of {} spheres, seed {}, confinement {:.3} MPa, from {})",
            self.inner.name(),
            self.inner.test().label(),
            self.inner.file().packing.spheres,
            self.inner.file().packing.seed,
            self.inner.confinement() / 1e6,
            self.inner.origin()
        )
    }
}
