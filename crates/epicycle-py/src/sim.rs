//! The soccer simulator's scenarios.

use crate::{error, to_py};
use epicycle_sim::agent::UtilityFunction;
use epicycle_sim::params::{Noise, Params};
use epicycle_sim::world_model::Perception;
use epicycle_sim::{ScenarioOptions, SimError};
use pyo3::prelude::*;
use pyo3::types::PyDict;
use std::path::PathBuf;
use std::sync::{Arc, Mutex};

/// Returns the parameters of a file (or the defaults) with `loss` and `noise` applied.
fn params(
    config: Option<PathBuf>,
    loss: Option<f64>,
    noise: Option<f64>,
) -> Result<Params, SimError> {
    let mut params = match config {
        Some(path) => Params::load(&path)?,
        None => Params::default(),
    };
    if let Some(loss) = loss {
        params.world.message_loss = loss;
    }
    if let Some(noise) = noise {
        params.noise = Noise::level(noise);
    }
    params
        .check()
        .map_err(|m| SimError::Config(format!("error in the arguments: {m}")))?;
    Ok(params)
}

fn raise(py: Python<'_>, e: SimError) -> PyErr {
    match e {
        SimError::UnknownScenario(..) => pyo3::exceptions::PyValueError::new_err(e.to_string()),
        other => error(py, "SimulationError", (other.to_string(),)),
    }
}

/// The perception handed to a Python utility function, as a dict.
fn perception_dict<'py>(py: Python<'py>, p: &Perception) -> PyResult<Bound<'py, PyDict>> {
    let xy = |v: epicycle_sim::field::Vec2| (v.x, v.y);
    let d = PyDict::new(py);
    d.set_item("robot", p.me.0)?;
    d.set_item("time", p.now)?;
    d.set_item("position", xy(p.pose.position))?;
    d.set_item("heading", p.pose.heading)?;
    d.set_item("ball", p.ball_position().map(xy))?;
    d.set_item("ball_rest", p.ball_rest_point().map(xy))?;
    d.set_item("ball_in_view", p.ball_in_view)?;
    let mates: Vec<(u16, (f64, f64))> = p
        .teammates
        .iter()
        .map(|(r, e)| (r.0, xy(e.position)))
        .collect();
    d.set_item(
        "teammates",
        PyDict::from_sequence(&pyo3::types::PyList::new(py, mates)?.into_any())?,
    )?;
    d.set_item("goal_position", xy(p.config.goal_position()))?;
    d.set_item("defence_position", xy(p.config.defence_position()))?;
    d.set_item("field", (p.config.field_length, p.config.field_width))?;
    d.set_item("default", epicycle_sim::agent::utilities(p).to_vec())?;
    Ok(d)
}

/// Reads `[attacker, goalkeeper, defender]` or a dict by role name.
fn read_utilities(value: &Bound<'_, PyAny>) -> PyResult<[f32; 3]> {
    const ROLES: [&str; 3] = ["attacker", "goalkeeper", "defender"];
    if let Ok(map) = value.cast::<PyDict>() {
        let mut out = [0.0f32; 3];
        for (k, v) in map.iter() {
            let name: String = k.extract()?;
            let i = ROLES.iter().position(|r| *r == name).ok_or_else(|| {
                pyo3::exceptions::PyKeyError::new_err(format!(
                    "no role named {name:?} (the roles are attacker, goalkeeper, defender)"
                ))
            })?;
            out[i] = v.extract()?;
        }
        return Ok(out);
    }
    let values: Vec<f32> = value.extract()?;
    <[f32; 3]>::try_from(values.as_slice()).map_err(|_| {
        pyo3::exceptions::PyValueError::new_err(format!(
            "the utility function must return 3 values (attacker, goalkeeper, defender), not {}",
            values.len()
        ))
    })
}

/// Runs a soccer scenario headless (`exchange`, `exchange-no-sensing`, `pass-back`, `stuck`,
/// `removal`) and returns its report as a dict; `record` writes the run as JSON lines, `html`
/// writes the self-contained replay viewer. The GIL is released while it runs (and taken for
/// each call of `utility`).
///
/// `utility(perception)` replaces every robot's utility function: it gets a dict (`robot`,
/// `time`, `position`, `heading`, `ball`, `ball_rest`, `ball_in_view`, `teammates`,
/// `goal_position`, `defence_position`, `field`, and `default`, the built-in values) and
/// returns `[attacker, goalkeeper, defender]` or a dict by role name, values in [0, 1].
///
/// `config` is a parameter file (`examples/soccer/experiment.toml`); `loss` and `noise` override
/// it as `epicycle sim --loss --noise` do.
#[pyfunction]
#[pyo3(signature = (name = "exchange", *, seed = 1, record = None, html = None, duration = None, utility = None, loss = None, noise = None, config = None))]
#[allow(clippy::too_many_arguments)] // keyword arguments of one Python function
fn run_scenario(
    py: Python<'_>,
    name: &str,
    seed: u64,
    record: Option<PathBuf>,
    html: Option<PathBuf>,
    duration: Option<f64>,
    utility: Option<Py<PyAny>>,
    loss: Option<f64>,
    noise: Option<f64>,
    config: Option<PathBuf>,
) -> PyResult<Py<PyAny>> {
    let params = params(config, loss, noise).map_err(|e| raise(py, e))?;
    let failed: Arc<Mutex<Option<PyErr>>> = Arc::default();
    let hook = utility.map(|f| {
        let failed = failed.clone();
        let hook: UtilityFunction = Arc::new(move |p: &Perception| {
            Python::attach(|py| {
                let mut slot = failed.lock().unwrap_or_else(|e| e.into_inner());
                if slot.is_some() {
                    return [0.0; 3];
                }
                let result = perception_dict(py, p)
                    .and_then(|d| f.bind(py).call1((d,)))
                    .and_then(|v| read_utilities(&v));
                result.unwrap_or_else(|e| {
                    *slot = Some(e);
                    [0.0; 3]
                })
            })
        });
        hook
    });
    let options = ScenarioOptions {
        record: None,
        duration,
        utility: hook,
        ..ScenarioOptions::from_params(&params)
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
    if let Some(e) = failed.lock().unwrap_or_else(|e| e.into_inner()).take() {
        return Err(e);
    }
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
