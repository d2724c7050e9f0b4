//! `parse`, `ground`, `ground_str`: the front end, and the `Task` and `Diagnostic` classes.

use crate::error;
use epicycle_lang::{Diagnostic as RustDiagnostic, LoadError, Loaded, SourceMap};
use epicycle_task::{Budget, FluentId, Task as RustTask, Truth};
use pyo3::prelude::*;
use pyo3::types::PyList;
use std::path::PathBuf;
use std::sync::Arc;

/// One problem found in the input: a code, a place and a message.
#[pyclass(frozen, module = "epicycle._native", name = "Diagnostic")]
#[derive(Clone)]
pub struct Diagnostic {
    /// The stable code, e.g. `E0203`.
    #[pyo3(get)]
    code: String,
    /// The code's name, e.g. `unknown-predicate`.
    #[pyo3(get)]
    name: String,
    /// `error` or `warning`.
    #[pyo3(get)]
    severity: String,
    /// What is wrong.
    #[pyo3(get)]
    message: String,
    /// The file, as given.
    #[pyo3(get)]
    file: Option<String>,
    /// 1-based line of the start of the span.
    #[pyo3(get)]
    line: Option<usize>,
    /// 1-based column of the start of the span.
    #[pyo3(get)]
    column: Option<usize>,
    /// 1-based line of the end of the span.
    #[pyo3(get)]
    end_line: Option<usize>,
    /// 1-based column of the end of the span.
    #[pyo3(get)]
    end_column: Option<usize>,
    /// The label under the span.
    #[pyo3(get)]
    label: Option<String>,
    /// A hint at a fix.
    #[pyo3(get)]
    help: Option<String>,
    /// The diagnostic rendered as the CLI prints it (rustc style, with the source line).
    #[pyo3(get)]
    rendered: String,
}

#[pymethods]
impl Diagnostic {
    fn __str__(&self) -> String {
        self.rendered.clone()
    }

    fn __repr__(&self) -> String {
        format!(
            "<Diagnostic {} {} at {}:{}:{}: {}>",
            self.severity,
            self.code,
            self.file.as_deref().unwrap_or("?"),
            self.line.unwrap_or(0),
            self.column.unwrap_or(0),
            self.message
        )
    }
}

fn convert(diagnostics: &[RustDiagnostic], sources: &SourceMap) -> Vec<Diagnostic> {
    diagnostics
        .iter()
        .map(|d| {
            let j = epicycle_lang::to_json(d, sources);
            let severity = if d.is_error() { "error" } else { "warning" };
            Diagnostic {
                code: j.code.to_string(),
                name: j.name.to_string(),
                severity: severity.to_string(),
                message: j.message,
                file: j.file,
                line: j.line,
                column: j.column,
                end_line: j.end_line,
                end_column: j.end_column,
                label: j.label,
                help: j.help,
                rendered: epicycle_lang::render(d, sources),
            }
        })
        .collect()
}

/// Raises `ParseError` (syntax: codes E00xx, E01xx) or `GroundError` (names, types, grounding)
/// with every diagnostic, the message rendered as the CLI does.
fn raise(py: Python<'_>, diagnostics: &[RustDiagnostic], sources: &SourceMap) -> PyErr {
    let syntax = diagnostics
        .iter()
        .filter(|d| d.is_error())
        .any(|d| d.code.id().starts_with("E00") || d.code.id().starts_with("E01"));
    let converted = convert(diagnostics, sources);
    let rendered: String = converted.iter().map(|d| d.rendered.as_str()).collect();
    let list = match PyList::new(py, converted) {
        Ok(list) => list,
        Err(e) => return e,
    };
    let class = if syntax { "ParseError" } else { "GroundError" };
    error(py, class, (rendered.trim_end().to_string(), list))
}

/// A ground planning task: what `solve`, `verify` and the executor work on.
#[pyclass(frozen, module = "epicycle._native", name = "Task")]
pub struct Task {
    pub(crate) task: Arc<RustTask>,
    /// The lifted model, for `verify(..., worlds=True)`.
    pub(crate) model: Arc<epicycle_lang::Model>,
    warnings: Vec<Diagnostic>,
    ground_seconds: f64,
}

impl Task {
    fn from_loaded(loaded: Loaded) -> Self {
        let warnings = convert(&loaded.diagnostics, &loaded.sources);
        Task {
            task: Arc::new(loaded.task),
            model: Arc::new(loaded.model),
            warnings,
            ground_seconds: loaded.stats.ground_time.as_secs_f64(),
        }
    }

    fn visible(&self) -> impl Iterator<Item = (FluentId, &str)> {
        self.task
            .fluents
            .iter()
            .enumerate()
            .filter(|(_, f)| !f.hidden)
            .map(|(i, f)| (FluentId(i as u32), f.name.as_str()))
    }
}

#[pymethods]
impl Task {
    /// The problem's name.
    #[getter]
    fn name(&self) -> String {
        self.task.name.clone()
    }

    /// The ground fluents, as PDDL atoms (`(near-area r2)`); internal bookkeeping fluents are
    /// left out.
    #[getter]
    fn fluents(&self) -> Vec<String> {
        self.visible().map(|(_, n)| n.to_string()).collect()
    }

    /// The ground actions, as PDDL (`(go-near-area r2)`).
    #[getter]
    fn actions(&self) -> Vec<String> {
        self.task.actions.iter().map(|a| a.name.clone()).collect()
    }

    /// The ground actions that sense (observe) a fluent.
    #[getter]
    fn sensing_actions(&self) -> Vec<String> {
        let actions = self.task.actions.iter();
        actions
            .filter(|a| a.is_sensing())
            .map(|a| a.name.clone())
            .collect()
    }

    /// For each sensing action, the fluents it observes.
    #[getter]
    fn observations(&self) -> Vec<(String, Vec<String>)> {
        let t = &self.task;
        t.actions
            .iter()
            .filter(|a| a.is_sensing())
            .map(|a| {
                let fluents = a.observes.iter();
                let names = fluents.map(|&f| t.fluents[f.0 as usize].name.clone());
                (a.name.clone(), names.collect())
            })
            .collect()
    }

    /// Fluents whose value may change on its own (`:non-inertial`, or touched by an event).
    #[getter]
    fn non_inertial(&self) -> Vec<String> {
        let t = &self.task;
        let names = t.non_inertial.iter();
        names
            .map(|&f| t.fluents[f.0 as usize].name.clone())
            .collect()
    }

    /// The fluents known true in the initial state.
    #[getter]
    fn initial_true(&self) -> Vec<String> {
        let init = &self.task.initial;
        let known = self
            .visible()
            .filter(|(f, _)| init.truth(*f) == Truth::True);
        known.map(|(_, n)| n.to_string()).collect()
    }

    /// The fluents known false in the initial state.
    #[getter]
    fn initial_false(&self) -> Vec<String> {
        let init = &self.task.initial;
        let known = self
            .visible()
            .filter(|(f, _)| init.truth(*f) == Truth::False);
        known.map(|(_, n)| n.to_string()).collect()
    }

    /// The fluents unknown in the initial state.
    #[getter]
    fn initial_unknown(&self) -> Vec<String> {
        let init = &self.task.initial;
        let known = self.visible().filter(|(f, _)| init.is_unknown(*f));
        known.map(|(_, n)| n.to_string()).collect()
    }

    /// Warnings of the front end (errors raise instead).
    #[getter]
    fn warnings(&self) -> Vec<Diagnostic> {
        self.warnings.clone()
    }

    /// Ground sizes, as `epicycle ground --format json` prints them.
    #[getter]
    fn stats(&self, py: Python<'_>) -> PyResult<Py<PyAny>> {
        let t = &self.task;
        let outcomes: usize = t.actions.iter().map(|a| a.outcomes.len()).sum();
        let value = serde_json::json!({
            "task": t.name,
            "fluents": self.visible().count(),
            "actions": t.actions.len(),
            "outcomes": outcomes,
            "nondeterministic_actions": t.actions.iter().filter(|a| a.is_nondeterministic()).count(),
            "sensing_actions": t.actions.iter().filter(|a| a.is_sensing()).count(),
            "rules": t.rules.len(),
            "events": t.events.len(),
            "clauses": t.clauses.len(),
            "non_inertial": t.non_inertial.len(),
            "initially_unknown": self.visible().filter(|(f, _)| t.initial.is_unknown(*f)).count(),
            "ground_seconds": self.ground_seconds,
        });
        crate::json_to_py(py, &value)
    }

    fn __repr__(&self) -> String {
        format!(
            "<Task {}: {} fluents, {} actions>",
            self.task.name,
            self.visible().count(),
            self.task.actions.len()
        )
    }
}

fn loaded(py: Python<'_>, result: Result<Loaded, LoadError>) -> PyResult<Task> {
    match result {
        Ok(l) => Ok(Task::from_loaded(l)),
        Err(e) => Err(raise(py, &e.diagnostics, &e.sources)),
    }
}

/// Parses, lowers and grounds a domain file and a problem file.
#[pyfunction]
pub(crate) fn ground(py: Python<'_>, domain: PathBuf, problem: PathBuf) -> PyResult<Task> {
    load_until_signal(py, move |budget| {
        epicycle_lang::load_with_budget(&domain, &problem, budget)
    })
}

/// Runs `load` on a thread of its own with a budget that Ctrl-C cancels
/// ([`crate::interrupt::run_until_signal`]), and makes its result a `Task` or the exception.
fn load_until_signal(
    py: Python<'_>,
    load: impl FnOnce(&Budget) -> Result<Loaded, LoadError> + Send + 'static,
) -> PyResult<Task> {
    let budget = Budget::unlimited();
    let cancel = budget.clone();
    let result = crate::interrupt::run_until_signal(
        py,
        "epicycle-ground",
        move || load(&budget),
        move || cancel.cancel(),
    )?;
    loaded(py, result)
}

/// Like `ground`, from PDDL text; the names are used in diagnostics.
#[pyfunction]
#[pyo3(signature = (domain, problem, domain_name = "domain.pddl", problem_name = "problem.pddl"))]
fn ground_str(
    py: Python<'_>,
    domain: &str,
    problem: &str,
    domain_name: &str,
    problem_name: &str,
) -> PyResult<Task> {
    let (domain, problem) = (domain.to_owned(), problem.to_owned());
    let (domain_name, problem_name) = (domain_name.to_owned(), problem_name.to_owned());
    load_until_signal(py, move |budget| {
        epicycle_lang::load_bytes_with_budget(
            domain.as_bytes(),
            &domain_name,
            problem.as_bytes(),
            &problem_name,
            budget,
        )
    })
}

/// Parses one PDDL file (a path) or PDDL text; returns the warnings, raises `ParseError` with
/// every diagnostic when there are errors. Only the syntax is checked: names and types are
/// checked by `ground`.
#[pyfunction]
#[pyo3(signature = (source, name = None))]
fn parse(
    py: Python<'_>,
    source: &Bound<'_, PyAny>,
    name: Option<String>,
) -> PyResult<Vec<Diagnostic>> {
    let mut sources = SourceMap::new();
    let text: Option<String> = match source.extract::<String>() {
        Ok(s) if s.contains('(') => Some(s),
        _ => None,
    };
    let diagnostics = match text {
        Some(text) => {
            let name = name.unwrap_or_else(|| "<string>".to_string());
            epicycle_lang::parse_definitions(&mut sources, &name, text.as_bytes()).1
        }
        None => {
            let path: PathBuf = source.extract()?;
            epicycle_lang::parse_file(&mut sources, &path).1
        }
    };
    if epicycle_lang::has_errors(&diagnostics) {
        return Err(raise(py, &diagnostics, &sources));
    }
    Ok(convert(&diagnostics, &sources))
}

pub(crate) fn register(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add_class::<Diagnostic>()?;
    m.add_class::<Task>()?;
    m.add_function(wrap_pyfunction!(parse, m)?)?;
    m.add_function(wrap_pyfunction!(ground, m)?)?;
    m.add_function(wrap_pyfunction!(ground_str, m)?)?;
    Ok(())
}
