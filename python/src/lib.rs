//! demlab's Python face: `import demlab`. The third face of the one session API, beside the
//! command line (`src/bin/demlab`) and the desktop lab (`ui/`): no solver and no rule of its
//! own, only the library's types with NumPy arrays at the border.
//!
//! - [`specimen`]: `demlab.Specimen`, a checked specimen file with settable fields;
//! - [`session`]: `demlab.Session`, one run, stepped with the GIL released;
//! - [`law`]: `demlab.law`, the bond law's pure functions on arrays;
//! - [`study`]: `demlab.validate`, `demlab.calibrate`;
//! - [`convert`]: values and errors across the border.

mod convert;
mod law;
mod session;
mod specimen;
mod study;

use pyo3::prelude::*;

#[pymodule]
fn _lib(m: &Bound<'_, PyModule>) -> PyResult<()> {
    let py = m.py();
    m.add("__version__", env!("CARGO_PKG_VERSION"))?;
    m.add_class::<specimen::PySpecimen>()?;
    m.add_class::<session::PySession>()?;
    m.add(
        "InstabilityError",
        py.get_type::<convert::InstabilityError>(),
    )?;
    m.add_function(wrap_pyfunction!(study::validate, m)?)?;
    m.add_function(wrap_pyfunction!(study::calibrate, m)?)?;
    m.add(
        "TESTS",
        demlab::input::TestKind::ALL
            .iter()
            .map(|k| k.keyword())
            .collect::<Vec<_>>(),
    )?;
    m.add_submodule(&law::module(py)?)?;
    Ok(())
}
