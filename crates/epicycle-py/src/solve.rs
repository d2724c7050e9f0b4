//! `solve`: the search on a thread of its own, stopped by Ctrl-C, and its result.

use crate::json_to_py;
use crate::lang::Task;
use crate::plan::Plan;
use crate::vocab::word;
use epicycle_plan::vocab::OutcomeKind;
use epicycle_plan::{Guarantee, Request, SearchConfig};
use epicycle_task::Task as RustTask;
use pyo3::prelude::*;
use std::sync::Arc;
use std::time::Duration;

/// How a search ended, its plan if any, and its counters.
#[pyclass(frozen, module = "epicycle._native", name = "SolveResult")]
pub struct SolveResult {
    /// How the search ended (see [`SolveResult::status`]).
    kind: OutcomeKind,
    /// The plan when `status == "solved"`, else `None`.
    #[pyo3(get)]
    plan: Option<Py<Plan>>,
    stats: serde_json::Value,
}

#[pymethods]
impl SolveResult {
    /// An `epicycle.Outcome`: `solved`, `unsolvable`, `incomplete`, `timeout`,
    /// `out-of-memory` (it compares equal to the old word, `memory-limit`) or `cancelled`.
    #[getter]
    fn status(&self, py: Python<'_>) -> PyResult<Py<PyAny>> {
        word(py, "Outcome", self.kind.name())
    }

    /// Whether a plan was found.
    #[getter]
    fn solved(&self) -> bool {
        self.plan.is_some()
    }

    /// The search counters (`expanded`, `states`, `seconds`, …, the `engine` that answered and
    /// `engines`, every engine the portfolio ran with its time and how it ended, as in
    /// `--json-summary`).
    #[getter]
    fn stats(&self, py: Python<'_>) -> PyResult<Py<PyAny>> {
        json_to_py(py, &self.stats)
    }

    fn __bool__(&self) -> bool {
        self.plan.is_some()
    }

    fn __repr__(&self, py: Python<'_>) -> String {
        match &self.plan {
            Some(p) => format!("<SolveResult solved: {}>", p.get().__repr__()),
            None => {
                let _ = py;
                format!("<SolveResult {}>", self.kind)
            }
        }
    }
}

/// Searches `task` for a plan; the GIL is released while it runs. `partial_states=False`
/// plans over full knowledge states (the CLI's `--full-states`). Ctrl-C (any Python signal
/// handler that raises) stops the search and raises within a second.
#[pyfunction]
#[pyo3(signature = (task, guarantee = "auto", *, time_limit = None, memory_limit_mb = None, optimal = false, max_parallel = 1, partial_states = true))]
#[allow(clippy::too_many_arguments)] // the keyword arguments of the Python function
fn solve(
    py: Python<'_>,
    task: &Task,
    guarantee: &str,
    time_limit: Option<f64>,
    memory_limit_mb: Option<u64>,
    optimal: bool,
    max_parallel: usize,
    partial_states: bool,
) -> PyResult<SolveResult> {
    // The limit counts from the call, as the CLI's counts from the process start: copying the
    // task and everything after it is inside it.
    let start = std::time::Instant::now();
    let request = match guarantee {
        "auto" => Request::Auto,
        other => match other.parse::<Guarantee>() {
            Ok(g) => Request::Exactly(g),
            Err(e) => {
                return Err(pyo3::exceptions::PyValueError::new_err(format!(
                    "{e} (or auto)"
                )))
            }
        },
    };
    if !(1..=8).contains(&max_parallel) {
        return Err(pyo3::exceptions::PyValueError::new_err(
            "max_parallel must be between 1 and 8",
        ));
    }
    // The CLI's range (`--time-limit`): 0 to 1e9 seconds.
    let time_limit = match time_limit {
        Some(t) if !(t.is_finite() && (0.0..=1e9).contains(&t)) => {
            return Err(pyo3::exceptions::PyValueError::new_err(
                "time_limit must be a number of seconds from 0 to 1e9",
            ))
        }
        t => t.map(Duration::from_secs_f64),
    };
    let mut budget = epicycle_task::Budget::unlimited();
    if let Some(limit) = time_limit {
        budget = budget.with_deadline(start.checked_add(limit));
    }
    if let Some(mb) = memory_limit_mb {
        budget = budget.with_memory_limit((mb as usize).saturating_mul(1024 * 1024));
    }
    let config = SearchConfig {
        request,
        optimal,
        max_parallel,
        budget,
        progress: None,
        partial_states,
    };
    let rust_task = task.task.clone();
    let result = search_until_signal(py, rust_task.clone(), config)?;
    let s = &result.stats;
    let kind = result.outcome.kind();
    let plan = match result.outcome {
        epicycle_plan::SolveOutcome::Solved(plan) => Some(plan),
        _ => None,
    };
    let stats = serde_json::json!({
        "guarantee": plan.as_ref().map(|p| p.guarantee.name()),
        "strong_impossible": s.strong_impossible,
        "plan_nodes": plan.as_ref().map_or(0, |p| p.nodes.len()),
        "expanded": s.expanded,
        "states": s.states,
        "transitions": s.transitions,
        "successors": s.successors,
        "evaluations": s.evaluations,
        "dead_ends": s.dead_ends,
        "restarts": s.restarts,
        "forbidden_pairs": s.forbidden_pairs,
        "worlds": s.cases.as_ref().map(|c| c.worlds),
        "beliefs": s.cases.as_ref().map(|c| c.beliefs),
        "labellings": s.labellings,
        "graph_bytes": s.graph_bytes,
        // memory (issue #16 item 3): nodes and bytes per node where the graph's accounting peaked
        "graph_nodes": s.graph_nodes,
        "bytes_per_node": s.bytes_per_node(),
        "seconds": s.elapsed.as_secs_f64(),
        "engine": s.engine,
        "engines": s.runs.iter().map(|r| r.to_json()).collect::<Vec<_>>(),
    });
    let plan = match plan {
        Some(p) => Some(Py::new(py, Plan::new(rust_task, Arc::new(p)))?),
        None => None,
    };
    Ok(SolveResult { kind, plan, stats })
}

/// Runs the search on a thread of its own, interrupted by Ctrl-C: the budget is cancelled and
/// the search stops at its next check ([`crate::interrupt::run_until_signal`]).
fn search_until_signal(
    py: Python<'_>,
    task: Arc<RustTask>,
    config: SearchConfig,
) -> PyResult<epicycle_plan::SolveResult> {
    let budget = config.budget.clone();
    crate::interrupt::run_until_signal(
        py,
        "epicycle-solve",
        move || epicycle_plan::solve(&task, &config),
        move || budget.cancel(),
    )
}

pub(crate) fn register(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add_class::<SolveResult>()?;
    m.add_function(wrap_pyfunction!(solve, m)?)?;
    Ok(())
}
