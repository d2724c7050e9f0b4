//! `solve` and `verify`, and the `Plan` graph with its nodes and edges.

use crate::lang::Task;
use crate::{error, json_to_py};
use epicycle_plan::{Guarantee, Plan as RustPlan, Request, SearchConfig, SolveOutcome};
use epicycle_task::{Task as RustTask, Truth};
use pyo3::prelude::*;
use std::sync::{Arc, OnceLock};
use std::time::Duration;

/// An edge of a plan: after the source node's step, this outcome leads to the target node.
#[pyclass(frozen, module = "epicycle._native", name = "Edge")]
#[derive(Clone)]
pub struct Edge {
    /// The node whose step this is an outcome of.
    #[pyo3(get)]
    source: u32,
    /// The node execution continues from.
    #[pyo3(get)]
    target: u32,
    /// The source node's step (its actions joined by a space when it runs several).
    #[pyo3(get)]
    action: Option<String>,
    /// The literals observed by the step's sensing (`["(area-free)"]`), as in the JSON format.
    #[pyo3(get)]
    observed: Vec<String>,
    /// For `oneof` actions, the 0-based outcome of each action of the step; empty otherwise.
    #[pyo3(get)]
    outcomes: Vec<u16>,
    /// The outcome as text: `(area-free)`, `(not (area-free))`, `outcome 2`, or `""`.
    #[pyo3(get)]
    label: String,
}

#[pymethods]
impl Edge {
    /// The same as `observed` (the sensing branch).
    #[getter]
    fn observation(&self) -> Vec<String> {
        self.observed.clone()
    }

    /// The same as `outcomes` (the `oneof` branch).
    #[getter]
    fn outcome(&self) -> Vec<u16> {
        self.outcomes.clone()
    }

    fn __repr__(&self) -> String {
        format!("<Edge {} -> {} [{}]>", self.source, self.target, self.label)
    }
}

/// A node of a plan: what the robot knows there, and the step to run (none at a goal).
#[pyclass(frozen, module = "epicycle._native", name = "Node")]
pub struct Node {
    /// The node's id (its index in `Plan.nodes`).
    #[pyo3(get)]
    id: u32,
    /// Fluents known true here (internal bookkeeping fluents left out).
    #[pyo3(get)]
    known_true: Vec<String>,
    /// Fluents known false here (internal bookkeeping fluents left out).
    #[pyo3(get)]
    known_false: Vec<String>,
    /// Every literal known here, bookkeeping included, as in the JSON format's `known`.
    #[pyo3(get)]
    known: Vec<String>,
    /// The actions of the node's step, run together; empty at a goal node.
    #[pyo3(get)]
    actions: Vec<String>,
    /// Whether the goal is known here (execution ends).
    #[pyo3(get)]
    is_goal: bool,
    edges: Vec<Py<Edge>>,
}

#[pymethods]
impl Node {
    /// Whether the node's step senses and branches on what it observes.
    #[getter]
    fn is_sensing(&self) -> bool {
        self.edges.iter().any(|e| !e.get().observed.is_empty())
    }

    /// One edge per outcome of the step.
    #[getter]
    fn edges(&self, py: Python<'_>) -> Vec<Py<Edge>> {
        self.edges.iter().map(|e| e.clone_ref(py)).collect()
    }

    fn __repr__(&self) -> String {
        if self.is_goal {
            format!("<Node {}: goal>", self.id)
        } else {
            format!("<Node {}: {}>", self.id, self.actions.join(" "))
        }
    }
}

/// The Python objects of a plan's nodes and edges, made on first access.
type Graph = (Vec<Py<Node>>, Vec<Py<Edge>>);

/// A plan: a transition graph over knowledge states, with the guarantee it claims.
#[pyclass(frozen, module = "epicycle._native", name = "Plan")]
pub struct Plan {
    pub(crate) task: Arc<RustTask>,
    pub(crate) plan: Arc<RustPlan>,
    graph: OnceLock<Graph>,
}

impl Plan {
    /// Wraps a plan of `task`.
    pub(crate) fn new(task: Arc<RustTask>, plan: Arc<RustPlan>) -> Self {
        Plan {
            task,
            plan,
            graph: OnceLock::new(),
        }
    }

    // Built once: `plan.nodes[i]` in a loop must not rebuild every node each time.
    fn graph(&self, py: Python<'_>) -> PyResult<&Graph> {
        if let Some(g) = self.graph.get() {
            return Ok(g);
        }
        let (mut nodes, mut edges) = (Vec::new(), Vec::new());
        for i in 0..self.plan.nodes.len() {
            let (node, node_edges) = self.node(i);
            let node_edges: Vec<Py<Edge>> = node_edges
                .into_iter()
                .map(|e| Py::new(py, e))
                .collect::<PyResult<_>>()?;
            edges.extend(node_edges.iter().map(|e| e.clone_ref(py)));
            nodes.push(Py::new(
                py,
                Node {
                    edges: node_edges,
                    ..node
                },
            )?);
        }
        let _ = self.graph.set((nodes, edges));
        Ok(self.graph.get().expect("just set"))
    }

    fn node(&self, i: usize) -> (Node, Vec<Edge>) {
        let t = &self.task;
        let n = &self.plan.nodes[i];
        let visible = |truth: Truth| {
            let fluents = t.fluents.iter().enumerate();
            let picked = fluents.filter(|(f, fl)| {
                !fl.hidden && n.state.truth(epicycle_task::FluentId(*f as u32)) == truth
            });
            picked.map(|(_, fl)| fl.name.clone()).collect()
        };
        let actions: Vec<String> = n.step.iter().map(|&a| t.action(a).name.clone()).collect();
        let action = (!actions.is_empty()).then(|| actions.join(" "));
        let edges: Vec<Edge> = n
            .edges
            .iter()
            .map(|e| Edge {
                source: i as u32,
                target: e.to.0,
                action: action.clone(),
                observed: e
                    .outcome
                    .observed
                    .iter()
                    .map(|&l| t.literal_name(l))
                    .collect(),
                outcomes: e.outcome.choices.clone(),
                label: RustPlan::outcome_label(t, &e.outcome),
            })
            .collect();
        let node = Node {
            id: i as u32,
            known_true: visible(Truth::True),
            known_false: visible(Truth::False),
            known: n.state.literals().map(|l| t.literal_name(l)).collect(),
            actions,
            is_goal: n.goal,
            edges: Vec::new(),
        };
        (node, edges)
    }
}

#[pymethods]
impl Plan {
    /// Reads a plan in the JSON format (`docs/plan-format.md`), resolving names against `task`.
    #[staticmethod]
    fn from_json(py: Python<'_>, task: &Task, text: &str) -> PyResult<Plan> {
        match RustPlan::from_json(&task.task, text) {
            Ok(plan) => Ok(Plan::new(task.task.clone(), Arc::new(plan))),
            Err(e) => Err(error(py, "PlanFormatError", (e.0,))),
        }
    }

    /// `strong`, `strong-cyclic` or `weak`: what the planner claims (`verify` checks it).
    #[getter]
    fn guarantee(&self) -> &'static str {
        self.plan.guarantee.name()
    }

    /// `knowledge`, or `cases` when the nodes stand for sets of possible worlds (reasoning by
    /// cases; `verify` then runs the plan in every initial world).
    #[getter]
    fn reasoning(&self) -> &'static str {
        self.plan.reasoning.name()
    }

    /// The id of the node execution starts from.
    #[getter]
    fn initial(&self) -> u32 {
        self.plan.initial.0
    }

    /// The nodes; `nodes[i].id == i`.
    #[getter]
    fn nodes(&self, py: Python<'_>) -> PyResult<Vec<Py<Node>>> {
        let nodes = &self.graph(py)?.0;
        Ok(nodes.iter().map(|n| n.clone_ref(py)).collect())
    }

    /// Every edge of every node.
    #[getter]
    fn edges(&self, py: Python<'_>) -> PyResult<Vec<Py<Edge>>> {
        let edges = &self.graph(py)?.1;
        Ok(edges.iter().map(|e| e.clone_ref(py)).collect())
    }

    /// The number of non-goal nodes (steps).
    #[getter]
    fn step_count(&self) -> usize {
        self.plan.step_count()
    }

    /// Whether no cycle is reachable from the initial node.
    fn is_acyclic(&self) -> bool {
        self.plan.is_acyclic()
    }

    /// The plan in the JSON format of `docs/plan-format.md` (what `epicycle solve --format json`
    /// writes).
    fn to_json(&self) -> String {
        let mut s = serde_json::to_string_pretty(&self.plan.to_json(&self.task)).expect("json");
        s.push('\n');
        s
    }

    /// The plan as Graphviz DOT.
    fn to_dot(&self) -> String {
        self.plan.to_dot(&self.task)
    }

    /// The plan as a readable program (what `epicycle solve` prints).
    fn to_text(&self) -> String {
        self.plan.to_text(&self.task)
    }

    /// The plan drawn as SVG by Graphviz `dot`; raises `UnsupportedError` when `dot` is not
    /// installed.
    fn to_svg(&self, py: Python<'_>) -> PyResult<String> {
        let dot = self.plan.to_dot(&self.task);
        py.detach(|| dot_to_svg(&dot))
            .map_err(|message| error(py, "UnsupportedError", (message,)))
    }

    /// The SVG drawing, for Jupyter.
    fn _repr_svg_(&self, py: Python<'_>) -> PyResult<String> {
        self.to_svg(py)
    }

    fn __len__(&self) -> usize {
        self.plan.nodes.len()
    }

    fn __repr__(&self) -> String {
        format!(
            "<Plan {}: {} nodes, {} steps>",
            self.plan.guarantee,
            self.plan.nodes.len(),
            self.plan.step_count()
        )
    }
}

/// Runs Graphviz `dot -Tsvg`, with the Python API's messages.
fn dot_to_svg(dot: &str) -> Result<String, String> {
    epicycle_plan::dot_to_svg(dot).map_err(|e| match e {
        epicycle_plan::SvgError::DotMissing => {
            "drawing a plan needs Graphviz `dot`, which is not on PATH: install Graphviz \
             (Debian: apt-get install graphviz), or use Plan.to_dot()"
                .to_string()
        }
        epicycle_plan::SvgError::DotFailed(message) => format!("dot failed: {message}"),
    })
}

/// How a search ended, its plan if any, and its counters.
#[pyclass(frozen, module = "epicycle._native", name = "SolveResult")]
pub struct SolveResult {
    /// `solved`, `unsolvable`, `incomplete`, `timeout`, `memory-limit` or `cancelled`.
    #[pyo3(get)]
    status: &'static str,
    /// The plan when `status == "solved"`, else `None`.
    #[pyo3(get)]
    plan: Option<Py<Plan>>,
    stats: serde_json::Value,
}

#[pymethods]
impl SolveResult {
    /// Whether a plan was found.
    #[getter]
    fn solved(&self) -> bool {
        self.plan.is_some()
    }

    /// The search counters (`expanded`, `states`, `seconds`, …, as in `--json-summary`).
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
                format!("<SolveResult {}>", self.status)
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
        other => match Guarantee::from_name(other) {
            Some(g) => Request::Exactly(g),
            None => {
                return Err(pyo3::exceptions::PyValueError::new_err(format!(
                    "guarantee must be auto, strong, strong-cyclic or weak, not {other:?}"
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
    let (status, plan) = match result.outcome {
        SolveOutcome::Solved(plan) => ("solved", Some(plan)),
        SolveOutcome::Unsolvable => ("unsolvable", None),
        SolveOutcome::Incomplete => ("incomplete", None),
        SolveOutcome::Timeout => ("timeout", None),
        SolveOutcome::OutOfMemory => ("memory-limit", None),
        SolveOutcome::Cancelled => ("cancelled", None),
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
        "seconds": s.elapsed.as_secs_f64(),
    });
    let plan = match plan {
        Some(p) => Some(Py::new(py, Plan::new(rust_task, Arc::new(p)))?),
        None => None,
    };
    Ok(SolveResult {
        status,
        plan,
        stats,
    })
}

/// How often the waiting thread runs Python's signal handlers during a search.
const SIGNAL_POLL: Duration = Duration::from_millis(50);
/// How long a cancelled search may take to notice its flag before `solve` stops waiting.
const CANCEL_GRACE: Duration = Duration::from_millis(200);
/// The search thread's stack, as large as a main thread's could be (only used pages count).
const SEARCH_STACK_BYTES: usize = 64 << 20;

/// Runs the search on a thread of its own while this thread, without the GIL, wakes every
/// [`SIGNAL_POLL`] to run Python's signal handlers (`PyErr_CheckSignals`). When a handler
/// raises (Ctrl-C's `KeyboardInterrupt`), the search's budget is cancelled and the exception
/// is returned at once: the search stops at its next budget check, and if it has not within
/// [`CANCEL_GRACE`] its thread is left to finish on its own, so Ctrl-C never waits on it.
fn search_until_signal(
    py: Python<'_>,
    task: Arc<RustTask>,
    config: SearchConfig,
) -> PyResult<epicycle_plan::SolveResult> {
    use std::sync::mpsc::{channel, RecvTimeoutError};
    let budget = config.budget.clone();
    let (sender, receiver) = channel();
    let spawned = std::thread::Builder::new()
        .name("epicycle-solve".into())
        .stack_size(SEARCH_STACK_BYTES)
        .spawn(move || {
            // Sent as a `Result` so that a panic reaches the caller as a panic.
            let outcome = std::panic::catch_unwind(std::panic::AssertUnwindSafe(|| {
                epicycle_plan::solve(&task, &config)
            }));
            let _ = sender.send(outcome);
        });
    if spawned.is_err() {
        return Err(pyo3::exceptions::PyRuntimeError::new_err(
            "cannot start the search thread",
        ));
    }
    // `Receiver` is `Send` but not `Sync`: each wait takes it along and hands it back.
    let mut receiver = receiver;
    let wait = |receiver: std::sync::mpsc::Receiver<_>, timeout: Duration| {
        py.detach(move || {
            let received = receiver.recv_timeout(timeout);
            (received, receiver)
        })
    };
    loop {
        let (received, back) = wait(receiver, SIGNAL_POLL);
        receiver = back;
        match received {
            Ok(Ok(result)) => return Ok(result),
            Ok(Err(panic)) => std::panic::resume_unwind(panic),
            Err(RecvTimeoutError::Disconnected) => {
                return Err(pyo3::exceptions::PyRuntimeError::new_err(
                    "the search thread ended without a result",
                ))
            }
            Err(RecvTimeoutError::Timeout) => {
                if let Err(interrupt) = py.check_signals() {
                    budget.cancel();
                    let _ = wait(receiver, CANCEL_GRACE);
                    return Err(interrupt);
                }
            }
        }
    }
}

/// What the verifier found: whether the plan has the guarantee it claims.
#[pyclass(frozen, module = "epicycle._native", name = "Verification")]
pub struct Verification {
    /// Whether the plan is valid for the guarantee it claims.
    #[pyo3(get)]
    ok: bool,
    /// The guarantee checked (the one the plan claims).
    #[pyo3(get)]
    guarantee: &'static str,
    /// The strongest guarantee the plan has, when valid.
    #[pyo3(get)]
    strongest: Option<&'static str>,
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
    Ok(verify_knowledge(py, task, plan))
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
    let report = py.detach(|| epicycle_check::check(&model, &json, &options));
    match report {
        Ok(r) => Ok(Verification {
            ok: r.valid(),
            guarantee: plan.plan.guarantee.name(),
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

fn verify_knowledge(py: Python<'_>, task: &Task, plan: &Plan) -> Verification {
    let t = task.task.clone();
    // A plan of another task object is read back by name, so ids always match the task.
    let p = if Arc::ptr_eq(&t, &plan.task) {
        plan.plan.clone()
    } else {
        let json = plan.plan.to_json(&plan.task).to_string();
        match RustPlan::from_json(&t, &json) {
            Ok(p) => Arc::new(p),
            Err(e) => {
                return Verification {
                    ok: false,
                    guarantee: plan.plan.guarantee.name(),
                    strongest: None,
                    reachable_nodes: None,
                    errors: vec![format!("the plan does not fit the task: {e}")],
                    worlds_checked: None,
                    worlds_failing: None,
                    exhaustive: None,
                }
            }
        }
    };
    let verdict = py.detach(|| epicycle_plan::verify(&t, &p));
    match verdict {
        Ok(v) => Verification {
            ok: true,
            guarantee: v.guarantee.name(),
            strongest: Some(v.strongest.name()),
            reachable_nodes: Some(v.reachable_nodes),
            errors: Vec::new(),
            worlds_checked: None,
            worlds_failing: None,
            exhaustive: None,
        },
        Err(e) => Verification {
            ok: false,
            guarantee: p.guarantee.name(),
            strongest: None,
            reachable_nodes: None,
            errors: vec![e.to_string()],
            worlds_checked: None,
            worlds_failing: None,
            exhaustive: None,
        },
    }
}

pub(crate) fn register(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add_class::<Edge>()?;
    m.add_class::<Node>()?;
    m.add_class::<Plan>()?;
    m.add_class::<SolveResult>()?;
    m.add_class::<Verification>()?;
    m.add_function(wrap_pyfunction!(solve, m)?)?;
    m.add_function(wrap_pyfunction!(verify, m)?)?;
    Ok(())
}
