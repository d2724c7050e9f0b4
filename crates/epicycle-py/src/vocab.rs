//! The vocabulary of `epicycle_plan::vocab` for Python: the words as `epicycle.vocab` enum
//! members, and the table those enums are checked against.

use epicycle_plan::vocab::{ExitCode, Limit, OutcomeKind};
use epicycle_plan::Guarantee;
use pyo3::prelude::*;
use pyo3::types::PyDict;

/// Returns the member `name` of the enum `epicycle.vocab.<class>` (a `str` subclass, so it
/// still compares equal to the word).
pub(crate) fn word(py: Python<'_>, class: &str, name: &str) -> PyResult<Py<PyAny>> {
    Ok(py
        .import("epicycle.vocab")?
        .getattr(class)?
        .call1((name,))?
        .unbind())
}

/// The vocabulary as defined in Rust: `outcomes` (word, exit code), `guarantees`,
/// `exit_codes` (name, code), `limits` (word, CLI flag, `solve` keyword). The enums of
/// `epicycle.vocab` are tested against it.
#[pyfunction]
fn vocabulary(py: Python<'_>) -> PyResult<Bound<'_, PyDict>> {
    let table = PyDict::new(py);
    let outcomes: Vec<(&str, u8)> = OutcomeKind::ALL
        .iter()
        .map(|k| (k.name(), k.exit_code().code()))
        .collect();
    table.set_item("outcomes", outcomes)?;
    table.set_item("guarantees", Guarantee::NAMES.to_vec())?;
    let codes: Vec<(&str, u8)> = ExitCode::ALL.iter().map(|e| (e.name(), e.code())).collect();
    table.set_item("exit_codes", codes)?;
    let limits: Vec<(&str, &str, &str)> = Limit::ALL
        .iter()
        .map(|l| (l.name(), l.flag(), l.python_keyword()))
        .collect();
    table.set_item("limits", limits)?;
    Ok(table)
}

pub(crate) fn register(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add_function(wrap_pyfunction!(vocabulary, m)?)?;
    Ok(())
}
