//! `verify`: the knowledge-level verifier, or with `worlds=True` the independent checker.

use crate::error;
use crate::lang::Task;
use crate::plan::Plan;
use crate::vocab::word;
use epicycle_plan::{Guarantee, Plan as RustPlan};
use pyo3::prelude::*;
use std::sync::Arc;

/// What the verifier found: whether the plan has the guarantee it claims.
#[pyclass(frozen, module = "epicycle._native", name = "Verification")]
pub struct Verification {
    /// Whether the plan is valid for the guarantee it claims.
    #[pyo3(get)]
    ok: bool,
    /// The guarantee checked (the one the plan claims).
    guarantee: Guarantee,
    /// The strongest guarantee the plan has, when valid.
    strongest: Option<Guarantee>,
    /// Nodes reachable from the initial node, when valid.
    #[pyo3(get)]
    reachable_nodes: Option<usize>,
    /// The violation found, if any (the verifier stops at the first).
    #[pyo3(get)]
    errors: Vec<String>,
    /// With `worlds=True`: the initial worlds checked.
    #[pyo3(get)]
    worlds_checked: Option<usize>,
    /// With `worlds=True`: how many of them fail.
    #[pyo3(get)]
    worlds_failing: Option<usize>,
    /// With `worlds=True`: whether every initial world was checked (else a seeded sample).
    #[pyo3(get)]
    exhaustive: Option<bool>,
}

#[pymethods]
impl Verification {
    /// The guarantee checked (the one the plan claims), an `epicycle.Guarantee`.
    #[getter]
    fn guarantee(&self, py: Python<'_>) -> PyResult<Py<PyAny>> {
        word(py, "Guarantee", self.guarantee.name())
    }

    /// The strongest guarantee the plan has, when valid.
    #[getter]
    fn strongest(&self, py: Python<'_>) -> PyResult<Option<Py<PyAny>>> {
        self.strongest
            .map(|g| word(py, "Guarantee", g.name()))
            .transpose()
    }

    fn __bool__(&self) -> bool {
        self.ok
    }

    fn __repr__(&self) -> String {
        match self.errors.first() {
            None => format!("<Verification ok: {}>", self.guarantee),
            Some(e) => format!("<Verification invalid: {e}>"),
        }
    }
}

/// Checks that `plan` has the guarantee it claims for `task`: by re-deriving every successor
/// or, with `worlds=True`, with the independent checker that runs the plan in every initial
/// world (at most `max_worlds`, else a seeded sample; `docs/answers.md`). `task` is a `Task`
/// or a `(domain, problem)` pair of paths. Raises `UnsupportedError` when the checker cannot
/// interpret the problem.
#[pyfunction]
#[pyo3(signature = (task, plan, *, worlds = false, max_worlds = 4096))]
fn verify(
    py: Python<'_>,
    task: &Bound<'_, PyAny>,
    plan: &Plan,
    worlds: bool,
    max_worlds: usize,
) -> PyResult<Verification> {
    let owned;
    let task: &Task = match task.cast::<Task>() {
        Ok(t) => {
            owned = t.clone().unbind();
            owned.get()
        }
        Err(_) => {
            let (d, p): (std::path::PathBuf, std::path::PathBuf) = task.extract()?;
            owned = Py::new(py, crate::lang::ground(py, d, p)?)?;
            owned.get()
        }
    };
    if worlds {
        return verify_worlds(py, task, plan, max_worlds);
    }
    verify_knowledge(py, task, plan)
}

fn verify_worlds(
    py: Python<'_>,
    task: &Task,
    plan: &Plan,
    max_worlds: usize,
) -> PyResult<Verification> {
    let json = plan.plan.to_json(&plan.task).to_string();
    let model = task.model.clone();
    let options = epicycle_check::Options {
        max_worlds: max_worlds.max(1),
        ..Default::default()
    };
    // Verification has no budget checks: Ctrl-C returns at once and leaves it to finish.
    let report = crate::interrupt::run_until_signal(
        py,
        "epicycle-verify",
        move || epicycle_check::check(&model, &json, &options),
        || {},
    )?;
    match report {
        Ok(r) => Ok(Verification {
            ok: r.valid(),
            guarantee: plan.plan.guarantee,
            strongest: None,
            reachable_nodes: None,
            errors: r
                .first_failure
                .as_ref()
                .map(|_| vec![epicycle_check::render(&r)])
                .unwrap_or_default(),
            worlds_checked: Some(r.worlds_checked),
            worlds_failing: Some(r.worlds_failing),
            exhaustive: Some(r.exhaustive),
        }),
        Err(e @ epicycle_check::CheckError::Unsupported(_)) => {
            Err(error(py, "UnsupportedError", (e.to_string(),)))
        }
        Err(e) => Err(error(py, "PlanFormatError", (e.to_string(),))),
    }
}

fn verify_knowledge(py: Python<'_>, task: &Task, plan: &Plan) -> PyResult<Verification> {
    let t = task.task.clone();
    // A plan of another task object is read back by name, so ids always match the task.
    let p = if Arc::ptr_eq(&t, &plan.task) {
        plan.plan.clone()
    } else {
        let json = plan.plan.to_json(&plan.task).to_string();
        match RustPlan::from_json(&t, &json) {
            Ok(p) => Arc::new(p),
            Err(e) => {
                return Ok(Verification {
                    ok: false,
                    guarantee: plan.plan.guarantee,
                    strongest: None,
                    reachable_nodes: None,
                    errors: vec![format!("the plan does not fit the task: {e}")],
                    worlds_checked: None,
                    worlds_failing: None,
                    exhaustive: None,
                })
            }
        }
    };
    let (task, plan_arc) = (t.clone(), p.clone());
    let verdict = crate::interrupt::run_until_signal(
        py,
        "epicycle-verify",
        move || epicycle_plan::verify(&task, &plan_arc),
        || {},
    )?;
    Ok(match verdict {
        Ok(v) => Verification {
            ok: true,
            guarantee: v.guarantee,
            strongest: Some(v.strongest),
            reachable_nodes: Some(v.reachable_nodes),
            errors: Vec::new(),
            worlds_checked: None,
            worlds_failing: None,
            exhaustive: None,
        },
        Err(e) => Verification {
            ok: false,
            guarantee: p.guarantee,
            strongest: None,
            reachable_nodes: None,
            errors: vec![e.to_string()],
            worlds_checked: None,
            worlds_failing: None,
            exhaustive: None,
        },
    })
}

pub(crate) fn register(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add_class::<Verification>()?;
    m.add_function(wrap_pyfunction!(verify, m)?)?;
    Ok(())
}
