//! The soccer simulator's scenarios.

use crate::{error, to_py};
use epicycle_sim::{ScenarioOptions, SimError};
use pyo3::prelude::*;
use std::path::PathBuf;

fn raise(py: Python<'_>, e: SimError) -> PyErr {
    match e {
        SimError::UnknownScenario(..) => pyo3::exceptions::PyValueError::new_err(e.to_string()),
        other => error(py, "SimulationError", (other.to_string(),)),
    }
}

/// Runs a soccer scenario headless (`exchange`, `exchange-no-sensing`, `pass-back`, `stuck`,
/// `removal`) and returns its report as a dict; `record` writes the run as JSON lines, `html`
/// writes the self-contained replay viewer. The GIL is released while it runs.
#[pyfunction]
#[pyo3(signature = (name = "exchange", *, seed = 1, record = None, html = None, duration = None))]
fn run_scenario(
    py: Python<'_>,
    name: &str,
    seed: u64,
    record: Option<PathBuf>,
    html: Option<PathBuf>,
    duration: Option<f64>,
) -> PyResult<Py<PyAny>> {
    let options = ScenarioOptions {
        record: None,
        duration,
        ..ScenarioOptions::default()
    };
    let name = name.to_string();
    let run = py.detach(|| -> Result<_, SimError> {
        let (report, recording) = epicycle_sim::simulate(&name, seed, &options)?;
        if let Some(path) = &record {
            recording
                .write(path)
                .map_err(|e| SimError::Io(format!("cannot write {}: {e}", path.display())))?;
        }
        if let Some(path) = &html {
            epicycle_sim::write_replay_html(&recording, path)?;
        }
        let text = report.to_text();
        Ok((report, text))
    });
    let (report, text) = run.map_err(|e| raise(py, e))?;
    let value = to_py(py, &report)?;
    value.bind(py).set_item("text", text)?;
    Ok(value)
}

/// Returns a one-line description of a scenario.
#[pyfunction]
fn describe(name: &str) -> PyResult<&'static str> {
    epicycle_sim::describe(name).ok_or_else(|| {
        pyo3::exceptions::PyValueError::new_err(format!(
            "unknown scenario {name:?} (known: {})",
            epicycle_sim::SCENARIOS.join(", ")
        ))
    })
}

pub(crate) fn register(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add_function(wrap_pyfunction!(run_scenario, m)?)?;
    m.add_function(wrap_pyfunction!(describe, m)?)?;
    m.add("SCENARIOS", epicycle_sim::SCENARIOS.to_vec())?;
    Ok(())
}
