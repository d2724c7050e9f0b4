//! The Python bindings of epicycle: thin PyO3 wrappers over the Rust crates, imported by the
//! `epicycle` package (`python/epicycle`) as `epicycle._native`.
//!
//! Every stage of parse → lower → ground → solve → verify → execute is one Python function
//! here, spelled as in Rust and the CLI. The work stays in Rust: the search runs with the GIL
//! released; Python is called back only for what the user writes in Python (world models,
//! behaviours, utility functions). Errors in the user's input raise the exceptions of
//! `epicycle.errors` (defined in Python so they can be subclassed and typed); planning outcomes
//! are values (`SolveResult.status`, an `epicycle.Outcome`), never exceptions.
//!
//! Built by maturin (`pip install .` at the repository root, which turns on the
//! `extension-module` feature); there are no Rust tests here, the pytest suite in
//! `python/tests` is this crate's test suite.

use pyo3::prelude::*;

mod coord;
mod exec;
mod interrupt;
mod lang;
mod plan;
mod sim;
mod solve;
mod verify;
mod vocab;

/// Raises `epicycle.errors.<class>(message, *args)`.
pub(crate) fn error<'py>(
    py: Python<'py>,
    class: &str,
    args: impl pyo3::call::PyCallArgs<'py>,
) -> PyErr {
    let made = py
        .import("epicycle.errors")
        .and_then(|m| m.getattr(class))
        .and_then(|c| c.call1(args));
    match made {
        Ok(instance) => PyErr::from_value(instance),
        Err(e) => e,
    }
}

/// Converts a JSON value to the equivalent Python object (dict, list, str, int, float, bool, None).
pub(crate) fn json_to_py(py: Python<'_>, value: &serde_json::Value) -> PyResult<Py<PyAny>> {
    use pyo3::types::{PyDict, PyList};
    use serde_json::Value;
    Ok(match value {
        Value::Null => py.None(),
        Value::Bool(b) => b.into_pyobject(py)?.to_owned().into_any().unbind(),
        Value::Number(n) => match (n.as_i64(), n.as_u64()) {
            (Some(i), _) => i.into_pyobject(py)?.into_any().unbind(),
            (None, Some(u)) => u.into_pyobject(py)?.into_any().unbind(),
            _ => n
                .as_f64()
                .unwrap_or(f64::NAN)
                .into_pyobject(py)?
                .into_any()
                .unbind(),
        },
        Value::String(s) => s.into_pyobject(py)?.into_any().unbind(),
        Value::Array(items) => {
            let list = PyList::empty(py);
            for item in items {
                list.append(json_to_py(py, item)?)?;
            }
            list.into_any().unbind()
        }
        Value::Object(map) => {
            let dict = PyDict::new(py);
            for (k, v) in map {
                dict.set_item(k, json_to_py(py, v)?)?;
            }
            dict.into_any().unbind()
        }
    })
}

/// Serialises `value` and converts it to Python objects.
pub(crate) fn to_py(py: Python<'_>, value: &impl serde::Serialize) -> PyResult<Py<PyAny>> {
    let json = serde_json::to_value(value)
        .map_err(|e| pyo3::exceptions::PyRuntimeError::new_err(e.to_string()))?;
    json_to_py(py, &json)
}

/// The native module.
#[pymodule]
fn _native(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add("__version__", env!("CARGO_PKG_VERSION"))?;
    lang::register(m)?;
    plan::register(m)?;
    solve::register(m)?;
    verify::register(m)?;
    vocab::register(m)?;
    exec::register(m)?;
    coord::register(m)?;
    sim::register(m)?;
    Ok(())
}
