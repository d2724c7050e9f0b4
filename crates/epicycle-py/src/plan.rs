//! The `Plan` graph with its nodes and edges.

use crate::error;
use crate::lang::Task;
use crate::vocab::word;
use epicycle_plan::Plan as RustPlan;
use epicycle_task::{Task as RustTask, Truth};
use pyo3::prelude::*;
use std::sync::{Arc, OnceLock};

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

    /// `Guarantee.STRONG`, `STRONG_CYCLIC` or `WEAK` (a `str`: `strong`, `strong-cyclic`,
    /// `weak`): what the planner claims (`verify` checks it).
    #[getter]
    fn guarantee(&self, py: Python<'_>) -> PyResult<Py<PyAny>> {
        word(py, "Guarantee", self.plan.guarantee.name())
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
        let mut s = self.plan.to_json_string(&self.task);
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

    pub(crate) fn __repr__(&self) -> String {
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

pub(crate) fn register(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add_class::<Edge>()?;
    m.add_class::<Node>()?;
    m.add_class::<Plan>()?;
    Ok(())
}
