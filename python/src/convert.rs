//! Values across the border: JSON (summaries, rows, file fields) to Python objects, Python
//! values to TOML (a specimen field a script sets), and the library's errors to the Python
//! exceptions a script expects, with the command line's messages.

use demlab::input::SpecimenError;
use demlab::output::OutputError;
use demlab::session::SessionError;
use demlab::session::checkpoint::CheckpointError;
use pyo3::exceptions::{PyFileNotFoundError, PyMemoryError, PyOSError, PyTypeError, PyValueError};
use pyo3::prelude::*;
use pyo3::types::{PyBool, PyDict, PyFloat, PyInt, PyList, PyString, PyTuple};

pyo3::create_exception!(
    demlab,
    InstabilityError,
    pyo3::exceptions::PyRuntimeError,
    "The run went numerically unstable; the session keeps its samples and outputs up to there."
);

/// A JSON value as the Python object it reads as (objects as dicts, arrays as lists).
pub fn json_to_py<'py>(py: Python<'py>, v: &serde_json::Value) -> PyResult<Bound<'py, PyAny>> {
    use serde_json::Value;
    Ok(match v {
        Value::Null => py.None().into_bound(py),
        Value::Bool(b) => PyBool::new(py, *b).to_owned().into_any(),
        Value::Number(n) => match (n.as_i64(), n.as_u64()) {
            (Some(i), _) => PyInt::new(py, i).into_any(),
            (None, Some(u)) => PyInt::new(py, u).into_any(),
            _ => PyFloat::new(py, n.as_f64().unwrap_or(f64::NAN)).into_any(),
        },
        Value::String(s) => PyString::new(py, s).into_any(),
        Value::Array(a) => {
            let items = a
                .iter()
                .map(|x| json_to_py(py, x))
                .collect::<PyResult<Vec<_>>>()?;
            PyList::new(py, items)?.into_any()
        }
        Value::Object(o) => {
            let d = PyDict::new(py);
            for (k, x) in o {
                d.set_item(k, json_to_py(py, x)?)?;
            }
            d.into_any()
        }
    })
}

/// Anything serde writes, as Python objects.
pub fn to_py<'py, T: serde::Serialize>(py: Python<'py>, v: &T) -> PyResult<Bound<'py, PyAny>> {
    let json = serde_json::to_value(v).map_err(|e| PyValueError::new_err(e.to_string()))?;
    json_to_py(py, &json)
}

/// A Python value as the TOML value a specimen file would hold.
pub fn py_to_toml(field: &str, v: &Bound<'_, PyAny>) -> PyResult<toml_edit::Value> {
    // bool before int: Python's True is an int too.
    if let Ok(b) = v.cast::<PyBool>() {
        return Ok(b.is_true().into());
    }
    if v.is_instance_of::<PyInt>() {
        return Ok(v.extract::<i64>()?.into());
    }
    if v.is_instance_of::<PyFloat>() {
        return Ok(v.extract::<f64>()?.into());
    }
    if let Ok(s) = v.extract::<String>() {
        return Ok(s.into());
    }
    if v.is_instance_of::<PyList>() || v.is_instance_of::<PyTuple>() {
        let mut a = toml_edit::Array::new();
        for x in v.try_iter()? {
            a.push(py_to_toml(field, &x?)?);
        }
        return Ok(a.into());
    }
    if let Ok(d) = v.cast::<PyDict>() {
        let mut t = toml_edit::InlineTable::new();
        for (k, x) in d.iter() {
            t.insert(&k.extract::<String>()?, py_to_toml(field, &x)?);
        }
        return Ok(t.into());
    }
    // NumPy scalars and anything else that reads as a float.
    if let Ok(x) = v.extract::<f64>() {
        return Ok(x.into());
    }
    Err(PyTypeError::new_err(format!(
        "`{field}`: a specimen field takes a number, a string, a bool or a list of them, not {}",
        v.get_type().name()?
    )))
}

/// A specimen file's error: a missing file as `FileNotFoundError`, the others as `ValueError`
/// (the file, the field and its range in the message, as the command line prints it).
pub fn specimen_error(e: SpecimenError) -> PyErr {
    match &e {
        SpecimenError::Read { source, .. } if source.kind() == std::io::ErrorKind::NotFound => {
            PyFileNotFoundError::new_err(e.to_string())
        }
        SpecimenError::Read { .. } => PyOSError::new_err(e.to_string()),
        _ => PyValueError::new_err(e.to_string()),
    }
}

pub fn session_error(e: SessionError) -> PyErr {
    match e {
        SessionError::Specimen(e) => specimen_error(e),
        e @ SessionError::TooLarge { .. } => PyMemoryError::new_err(e.to_string()),
        e => PyValueError::new_err(e.to_string()),
    }
}

pub fn checkpoint_error(e: CheckpointError) -> PyErr {
    match &e {
        CheckpointError::Io { source, .. } if source.kind() == std::io::ErrorKind::NotFound => {
            PyFileNotFoundError::new_err(e.to_string())
        }
        CheckpointError::Io { .. } => PyOSError::new_err(e.to_string()),
        _ => PyValueError::new_err(e.to_string()),
    }
}

pub fn output_error(e: OutputError) -> PyErr {
    PyOSError::new_err(e.to_string())
}

/// A keyword argument's bad value, named as the keyword.
pub fn bad_argument(name: &str, message: impl std::fmt::Display) -> PyErr {
    PyValueError::new_err(format!("{name}: {message}"))
}
