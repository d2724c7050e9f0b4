//! The plan graph: nodes are knowledge states with the step to execute, edges are outcomes.

use epicycle_task::{ActionId, KnowledgeState, Literal, StepOutcome, Task};
use serde::{Deserialize, Serialize};

/// A node of a [`Plan`].
#[derive(Clone, Copy, Debug, PartialEq, Eq, PartialOrd, Ord, Hash, Serialize, Deserialize)]
#[serde(transparent)]
pub struct NodeId(pub u32);

impl NodeId {
    /// Returns the id as an index into [`Plan::nodes`].
    pub fn index(self) -> usize {
        self.0 as usize
    }
}

/// What a plan guarantees.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum Guarantee {
    /// Every outcome reaches the goal in a bounded number of steps (the plan is acyclic).
    Strong,
    /// Loops are allowed; every run that terminates is at the goal, the goal stays reachable
    /// from every node, and every loop can be left through an outcome that may change when
    /// tried again (the paper's *partially strong* plans).
    StrongCyclic,
    /// Some sequence of outcomes reaches the goal.
    Weak,
}

impl Guarantee {
    /// Returns the name used by the CLI and the JSON format.
    pub fn name(self) -> &'static str {
        match self {
            Guarantee::Strong => "strong",
            Guarantee::StrongCyclic => "strong-cyclic",
            Guarantee::Weak => "weak",
        }
    }

    /// Parses a name produced by [`Guarantee::name`].
    pub fn from_name(name: &str) -> Option<Guarantee> {
        match name {
            "strong" => Some(Guarantee::Strong),
            "strong-cyclic" => Some(Guarantee::StrongCyclic),
            "weak" => Some(Guarantee::Weak),
            _ => None,
        }
    }
}

impl std::fmt::Display for Guarantee {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(self.name())
    }
}

/// How the robot reasons in a plan's nodes: what a node's knowledge state means, and so how the
/// plan is verified.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, Default, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum Reasoning {
    /// Each node is a knowledge state and each edge's target is entailed by the 3-valued
    /// successor of its source: the verifier re-derives the successors.
    #[default]
    Knowledge,
    /// Each node stands for a set of possible worlds (reasoning by cases) and is labelled with
    /// what holds in all of them; the 3-valued successor of a label need not entail the next
    /// label, so the verifier simulates the plan in every initial world instead. Only for
    /// deterministic tasks.
    Cases,
}

impl Reasoning {
    /// Returns the name used by the JSON format.
    pub fn name(self) -> &'static str {
        match self {
            Reasoning::Knowledge => "knowledge",
            Reasoning::Cases => "cases",
        }
    }

    fn is_knowledge(&self) -> bool {
        *self == Reasoning::Knowledge
    }
}

/// An edge: after the node's step, this outcome leads to `to`.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct PlanEdge {
    /// The target node; its state is entailed by the successor state of the outcome.
    pub to: NodeId,
    /// Which outcome (observed literals, `oneof` choices).
    pub outcome: StepOutcome,
}

/// A node: an epistemic state, and either the step to execute or the goal.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct PlanNode {
    /// What the robot knows at this node.
    pub state: KnowledgeState,
    /// The actions to execute together; empty at a goal node.
    pub step: Vec<ActionId>,
    /// Whether the goal is known to hold here (the plan ends).
    pub goal: bool,
    /// One edge per outcome of the step.
    pub edges: Vec<PlanEdge>,
}

/// A plan as a transition graph over knowledge states.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct Plan {
    /// The guarantee the planner claims (the verifier checks it).
    pub guarantee: Guarantee,
    /// What the nodes' knowledge states mean.
    pub reasoning: Reasoning,
    /// The node to start from.
    pub initial: NodeId,
    /// The nodes; `NodeId(i)` is `nodes[i]`.
    pub nodes: Vec<PlanNode>,
}

impl Plan {
    /// Returns the node `id`.
    pub fn node(&self, id: NodeId) -> &PlanNode {
        &self.nodes[id.index()]
    }

    /// Returns the number of non-goal nodes, i.e. the number of steps the plan holds.
    pub fn step_count(&self) -> usize {
        self.nodes.iter().filter(|n| !n.goal).count()
    }

    /// Returns whether no cycle is reachable from the initial node.
    pub fn is_acyclic(&self) -> bool {
        // Kahn's algorithm on the reachable part.
        let n = self.nodes.len();
        let mut reach = vec![false; n];
        let mut stack = vec![self.initial];
        while let Some(id) = stack.pop() {
            if !std::mem::replace(&mut reach[id.index()], true) {
                stack.extend(self.node(id).edges.iter().map(|e| e.to));
            }
        }
        let mut indegree = vec![0usize; n];
        for (i, node) in self.nodes.iter().enumerate().filter(|(i, _)| reach[*i]) {
            let _ = i;
            for e in &node.edges {
                indegree[e.to.index()] += 1;
            }
        }
        let mut ready: Vec<usize> = (0..n).filter(|&i| reach[i] && indegree[i] == 0).collect();
        let mut done = 0;
        while let Some(i) = ready.pop() {
            done += 1;
            for e in &self.nodes[i].edges {
                indegree[e.to.index()] -= 1;
                if indegree[e.to.index()] == 0 {
                    ready.push(e.to.index());
                }
            }
        }
        done == reach.iter().filter(|&&r| r).count()
    }

    /// Returns, for each node, the length of the shortest path to a goal node (`None` when the
    /// goal is unreachable from it).
    pub fn distances_to_goal(&self) -> Vec<Option<u32>> {
        let n = self.nodes.len();
        let mut preds: Vec<Vec<usize>> = vec![Vec::new(); n];
        for (i, node) in self.nodes.iter().enumerate() {
            for e in &node.edges {
                preds[e.to.index()].push(i);
            }
        }
        let mut dist = vec![None; n];
        let mut queue = std::collections::VecDeque::new();
        for (i, node) in self.nodes.iter().enumerate() {
            if node.goal {
                dist[i] = Some(0);
                queue.push_back(i);
            }
        }
        while let Some(i) = queue.pop_front() {
            let d = dist[i].expect("queued nodes have a distance");
            for &p in &preds[i] {
                if dist[p].is_none() {
                    dist[p] = Some(d + 1);
                    queue.push_back(p);
                }
            }
        }
        dist
    }

    /// Returns the outcome's label as text: `(area-free)`, `(not (area-free))`, `outcome 2`.
    pub fn outcome_label(task: &Task, outcome: &StepOutcome) -> String {
        let mut parts: Vec<String> = outcome
            .observed
            .iter()
            .map(|&l| task.literal_name(l))
            .collect();
        if outcome.choices.iter().any(|&c| c != 0)
            || (parts.is_empty() && !outcome.choices.is_empty())
        {
            let c: Vec<String> = outcome
                .choices
                .iter()
                .map(|c| (c + 1).to_string())
                .collect();
            parts.push(format!("outcome {}", c.join(",")));
        }
        parts.join(" ")
    }

    /// Returns the plan in the JSON format of `docs/plan-format.md`.
    pub fn to_json(&self, task: &Task) -> serde_json::Value {
        serde_json::to_value(PlanJsonView { plan: self, task }).expect("plans serialise")
    }

    /// Returns the plan in the JSON format of `docs/plan-format.md`, as indented text.
    ///
    /// Same document as [`Plan::to_json`], written node by node: no `serde_json::Value` tree
    /// and no vector of every node's names is built first (a 46 000-node plan is 60 MB of JSON).
    pub fn to_json_string(&self, task: &Task) -> String {
        serde_json::to_string_pretty(&PlanJsonView { plan: self, task }).expect("plans serialise")
    }

    /// The JSON form of node `i`: names resolved against `task`.
    fn node_json(&self, task: &Task, i: usize) -> PlanNodeJson {
        let n = &self.nodes[i];
        PlanNodeJson {
            id: i as u32,
            known: n
                .state
                .literals()
                .filter(|l| !task.fluents[l.fluent.index()].hidden)
                .map(|l| task.literal_name(l))
                .collect(),
            // Bookkeeping apart, so that `known` speaks only the input's vocabulary and a
            // plan read back is the same.
            internal: n
                .state
                .literals()
                .filter(|l| task.fluents[l.fluent.index()].hidden)
                .map(|l| task.literal_name(l))
                .collect(),
            actions: n
                .step
                .iter()
                .map(|&a| task.action(a).name.clone())
                .collect(),
            goal: n.goal,
            edges: n
                .edges
                .iter()
                .map(|e| EdgeJson {
                    to: e.to.0,
                    observed: e
                        .outcome
                        .observed
                        .iter()
                        .map(|&l| task.literal_name(l))
                        .collect(),
                    outcomes: e.outcome.choices.clone(),
                })
                .collect(),
        }
    }

    /// Reads a plan written by [`Plan::to_json`], resolving names against `task`.
    pub fn from_json(task: &Task, text: &str) -> Result<Plan, PlanFormatError> {
        let raw: PlanJson =
            serde_json::from_str(text).map_err(|e| PlanFormatError(format!("not a plan: {e}")))?;
        let literal = |s: &str| -> Result<Literal, PlanFormatError> {
            task.literal_by_name(s)
                .ok_or_else(|| PlanFormatError(format!("unknown fluent in `{}`", s.trim())))
        };
        let count = raw.nodes.len() as u32;
        if raw.initial >= count {
            return Err(PlanFormatError(format!(
                "initial node {} does not exist",
                raw.initial
            )));
        }
        let mut nodes = Vec::with_capacity(raw.nodes.len());
        for (i, n) in raw.nodes.iter().enumerate() {
            if n.id != i as u32 {
                return Err(PlanFormatError(format!(
                    "node {} is listed at position {i}",
                    n.id
                )));
            }
            let mut state = KnowledgeState::unknown(task.fluent_count());
            // Plans written before `internal` existed list bookkeeping literals in `known`.
            for k in n.known.iter().chain(&n.internal) {
                state.set(literal(k)?);
            }
            let step = n
                .actions
                .iter()
                .map(|a| {
                    task.action_by_name(a)
                        .ok_or_else(|| PlanFormatError(format!("unknown action `{a}`")))
                })
                .collect::<Result<Vec<_>, _>>()?;
            let mut edges = Vec::new();
            for e in &n.edges {
                if e.to >= count {
                    return Err(PlanFormatError(format!(
                        "node {i}: edge to missing node {}",
                        e.to
                    )));
                }
                let observed = e
                    .observed
                    .iter()
                    .map(|s| literal(s))
                    .collect::<Result<Vec<_>, _>>()?;
                edges.push(PlanEdge {
                    to: NodeId(e.to),
                    outcome: StepOutcome {
                        choices: e.outcomes.clone(),
                        observed,
                    },
                });
            }
            nodes.push(PlanNode {
                state,
                step,
                goal: n.goal,
                edges,
            });
        }
        Ok(Plan {
            guarantee: raw.guarantee,
            reasoning: raw.reasoning,
            initial: NodeId(raw.initial),
            nodes,
        })
    }
}

/// A plan file that cannot be read.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct PlanFormatError(pub String);

impl std::fmt::Display for PlanFormatError {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(&self.0)
    }
}

impl std::error::Error for PlanFormatError {}

#[derive(Serialize, Deserialize)]
struct PlanJson {
    format: String,
    #[serde(default)]
    task: String,
    guarantee: Guarantee,
    /// Absent in plans written before reasoning by cases existed.
    #[serde(default, skip_serializing_if = "Reasoning::is_knowledge")]
    reasoning: Reasoning,
    initial: u32,
    nodes: Vec<PlanNodeJson>,
}

#[derive(Serialize, Deserialize)]
struct PlanNodeJson {
    id: u32,
    known: Vec<String>,
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    internal: Vec<String>,
    actions: Vec<String>,
    goal: bool,
    edges: Vec<EdgeJson>,
}

#[derive(Serialize, Deserialize)]
struct EdgeJson {
    to: u32,
    #[serde(default)]
    observed: Vec<String>,
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    outcomes: Vec<u16>,
}

/// Serialises a plan as [`PlanJson`] does, one node at a time (the reader side stays the derived
/// [`PlanJson`]; `plan_json_view_writes_what_plan_json_reads` keeps the two in step).
struct PlanJsonView<'a> {
    plan: &'a Plan,
    task: &'a Task,
}

impl Serialize for PlanJsonView<'_> {
    fn serialize<S: serde::Serializer>(&self, s: S) -> Result<S::Ok, S::Error> {
        use serde::ser::SerializeStruct;
        let mut m = s.serialize_struct("PlanJson", 6)?;
        m.serialize_field("format", "epicycle-plan/1")?;
        m.serialize_field("task", &self.task.name)?;
        m.serialize_field("guarantee", &self.plan.guarantee)?;
        if self.plan.reasoning.is_knowledge() {
            m.skip_field("reasoning")?;
        } else {
            m.serialize_field("reasoning", &self.plan.reasoning)?;
        }
        m.serialize_field("initial", &self.plan.initial.0)?;
        m.serialize_field("nodes", &NodesView(self))?;
        m.end()
    }
}

/// The `nodes` array of a [`PlanJsonView`].
struct NodesView<'v, 'a>(&'v PlanJsonView<'a>);

impl Serialize for NodesView<'_, '_> {
    fn serialize<S: serde::Serializer>(&self, s: S) -> Result<S::Ok, S::Error> {
        use serde::ser::SerializeSeq;
        let PlanJsonView { plan, task } = self.0;
        let mut seq = s.serialize_seq(Some(plan.nodes.len()))?;
        for i in 0..plan.nodes.len() {
            seq.serialize_element(&plan.node_json(task, i))?;
        }
        seq.end()
    }
}

/// Why [`dot_to_svg`] drew nothing.
#[derive(Clone, Debug, PartialEq, Eq)]
pub enum SvgError {
    /// Graphviz `dot` is not on `PATH`.
    DotMissing,
    /// `dot` ran and failed (its message), or could not be talked to.
    DotFailed(String),
}

/// Draws DOT text (e.g. [`Plan::to_dot`]) as SVG with Graphviz `dot -Tsvg`.
pub fn dot_to_svg(dot: &str) -> Result<String, SvgError> {
    use std::io::Write;
    use std::process::{Command, Stdio};
    let mut child = Command::new("dot")
        .arg("-Tsvg")
        .stdin(Stdio::piped())
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
        .map_err(|_| SvgError::DotMissing)?;
    let failed = |e: std::io::Error| SvgError::DotFailed(e.to_string());
    let mut stdin = child.stdin.take().expect("stdin is piped");
    stdin.write_all(dot.as_bytes()).map_err(failed)?;
    drop(stdin);
    let out = child.wait_with_output().map_err(failed)?;
    if !out.status.success() {
        return Err(SvgError::DotFailed(
            String::from_utf8_lossy(&out.stderr).into_owned(),
        ));
    }
    Ok(String::from_utf8_lossy(&out.stdout).into_owned())
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::examples::{goalkeeper, slippery, two_doors};
    use crate::{solve, SearchConfig, SolveOutcome};

    fn plan_of(task: &Task) -> Plan {
        match solve(task, &SearchConfig::default()).outcome {
            SolveOutcome::Solved(plan) => plan,
            other => panic!("no plan: {other:?}"),
        }
    }

    /// The hand-written writer and the derived reader describe one format: what the view
    /// writes is what the derived `PlanJson` would write, and it reads back as the same plan.
    #[test]
    fn plan_json_view_writes_what_plan_json_reads() {
        for task in [goalkeeper(), two_doors(), slippery()] {
            let mut plan = plan_of(&task);
            for reasoning in [Reasoning::Knowledge, Reasoning::Cases] {
                plan.reasoning = reasoning;
                let derived = serde_json::to_value(PlanJson {
                    format: "epicycle-plan/1".into(),
                    task: task.name.clone(),
                    guarantee: plan.guarantee,
                    reasoning: plan.reasoning,
                    initial: plan.initial.0,
                    nodes: (0..plan.nodes.len())
                        .map(|i| plan.node_json(&task, i))
                        .collect(),
                })
                .unwrap();
                assert_eq!(plan.to_json(&task), derived);
                let text = plan.to_json_string(&task);
                assert_eq!(
                    serde_json::from_str::<serde_json::Value>(&text).unwrap(),
                    derived
                );
                assert_eq!(Plan::from_json(&task, &text).unwrap(), plan);
            }
        }
    }
}
