//! An independent plan verifier: it re-derives every successor from the task semantics and
//! shares no code with the search.

use crate::plan::{Guarantee, NodeId, Plan, Reasoning};
use epicycle_task::{ActionId, KnowledgeState, NotApplicable, StepOutcome, Task};

mod cases;
use cases::verify_cases;

/// Why a plan does not have the guarantee it claims.
#[derive(Clone, Debug, PartialEq, Eq)]
pub enum Violation {
    /// The initial node assumes something the initial state does not know.
    InitialNotEntailed {
        /// The literals assumed but not known initially.
        assumed: Vec<String>,
    },
    /// A node marked goal does not know the goal.
    FalseGoal {
        /// The node.
        node: NodeId,
    },
    /// A non-goal node has no step.
    NoStep {
        /// The node.
        node: NodeId,
    },
    /// Two actions of a step may not run together.
    IncompatibleStep {
        /// The node.
        node: NodeId,
        /// The two actions.
        actions: (String, String),
    },
    /// The node's step is not applicable in its state.
    Inapplicable {
        /// The node.
        node: NodeId,
        /// The action whose precondition is not known, or the whole step.
        action: String,
    },
    /// An outcome of the step has no edge to a node its successor state entails.
    MissingOutcome {
        /// The node.
        node: NodeId,
        /// The step.
        action: String,
        /// The outcome without an edge.
        outcome: String,
    },
    /// An edge's target assumes something the outcome's successor does not know.
    EdgeNotEntailed {
        /// The node.
        node: NodeId,
        /// The outcome.
        outcome: String,
        /// The edge's target.
        to: NodeId,
    },
    /// An edge is labelled with an outcome the step does not have.
    UnknownOutcome {
        /// The node.
        node: NodeId,
        /// The label.
        outcome: String,
    },
    /// A plan claimed strong has a cycle.
    Cycle {
        /// A node on the cycle.
        node: NodeId,
    },
    /// No goal node can be reached from this node.
    GoalUnreachable {
        /// The node.
        node: NodeId,
    },
    /// Every way out of a loop through this node depends on sensing a fluent that nothing can
    /// change, so the loop may repeat forever with the same answer.
    UnfairLoop {
        /// The node.
        node: NodeId,
    },
    /// A plan by cases for a task where a world may have several successors (a `oneof`
    /// outcome, an event, a causal rule or a non-inertial fluent), or with too many initial
    /// worlds to simulate.
    CasesNotApplicable {
        /// Why.
        reason: String,
    },
    /// A node's step breaks a declared state constraint `(always ψ)`, or is not known to
    /// respect it; at the initial node, the initial state itself may break it.
    BreaksConstraint {
        /// The node.
        node: NodeId,
        /// ψ, as PDDL.
        constraint: String,
        /// What breaks it: the step, or `the initial state`.
        by: String,
        /// True when ψ is known false (it certainly breaks); false when it is only not known
        /// to hold.
        certain: bool,
    },
    /// A plan by cases goes wrong in one initial world.
    WorldFails {
        /// The initial world: the values of the fluents the initial state leaves unknown.
        world: String,
        /// The node where it goes wrong.
        node: NodeId,
        /// What goes wrong.
        reason: String,
    },
}

impl std::fmt::Display for Violation {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            Violation::InitialNotEntailed { assumed } => {
                write!(f, "the initial node assumes what is not known initially: {}", assumed.join(" "))
            }
            Violation::FalseGoal { node } => write!(f, "node {}: marked goal, but the goal is not known there", node.0),
            Violation::NoStep { node } => write!(f, "node {}: neither a goal nor a step", node.0),
            Violation::IncompatibleStep { node, actions } => {
                write!(f, "node {}: {} and {} cannot run in the same step", node.0, actions.0, actions.1)
            }
            Violation::Inapplicable { node, action } => {
                write!(f, "node {}: {action} is not applicable (its precondition is not known)", node.0)
            }
            Violation::MissingOutcome { node, action, outcome } => {
                write!(f, "node {}: outcome {outcome} of {action} has no edge", node.0)
            }
            Violation::EdgeNotEntailed { node, outcome, to } => write!(
                f,
                "node {}: after outcome {outcome} the robot does not know everything node {} assumes",
                node.0, to.0
            ),
            Violation::UnknownOutcome { node, outcome } => {
                write!(f, "node {}: edge labelled {outcome}, which the step cannot produce", node.0)
            }
            Violation::Cycle { node } => write!(f, "node {}: on a cycle, but the plan claims to be strong", node.0),
            Violation::GoalUnreachable { node } => write!(f, "node {}: no goal node is reachable from it", node.0),
            Violation::UnfairLoop { node } => write!(
                f,
                "node {}: on a loop that can only be left through sensing a fluent nothing can change",
                node.0
            ),
            Violation::BreaksConstraint { node, constraint, by, certain } => write!(
                f,
                "node {}: {by} {} the constraint (always {constraint})",
                node.0,
                if *certain { "breaks" } else { "is not known to respect" }
            ),
            Violation::CasesNotApplicable { reason } => {
                write!(f, "the plan reasons by cases, which this task does not allow: {reason}")
            }
            Violation::WorldFails { world, node, reason } => {
                write!(f, "node {}: in the initial world {world}: {reason}", node.0)
            }
        }
    }
}

impl std::error::Error for Violation {}

/// What the verifier established.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct Verdict {
    /// The guarantee checked (the one the plan claims).
    pub guarantee: Guarantee,
    /// The strongest guarantee the plan has (at least the claimed one).
    pub strongest: Guarantee,
    /// Nodes reachable from the initial node.
    pub reachable_nodes: usize,
    /// For a plan by cases, the initial worlds it was run in (0 for a knowledge-level plan).
    pub simulated_worlds: usize,
}

/// Checks that `plan` has the guarantee it claims for `task`.
///
/// A plan by cases ([`Reasoning::Cases`]) is checked by running it in every initial world.
pub fn verify(task: &Task, plan: &Plan) -> Result<Verdict, Violation> {
    if plan.nodes.is_empty() || plan.initial.index() >= plan.nodes.len() {
        return Err(Violation::GoalUnreachable { node: plan.initial });
    }
    if plan.reasoning == Reasoning::Cases {
        return verify_cases(task, plan);
    }
    let init = &plan.node(plan.initial).state;
    if !init.is_entailed_by(&task.initial) {
        let assumed = init
            .literals()
            .filter(|&l| !task.initial.knows(l))
            .map(|l| task.literal_name(l))
            .collect();
        return Err(Violation::InitialNotEntailed { assumed });
    }
    check_initial_constraints(task, plan)?;
    let require_all = plan.guarantee != Guarantee::Weak;
    let reachable = reachable(plan);
    // fair[i]: whether node i's branching is fair.
    let mut fair = vec![true; plan.nodes.len()];
    for &id in &reachable {
        let node = plan.node(id);
        if node.goal {
            if !task.is_goal(&node.state) {
                return Err(Violation::FalseGoal { node: id });
            }
            continue;
        }
        fair[id.index()] = check_node(task, plan, id, require_all)?;
    }
    let strongest = check_claim(plan, &reachable, &fair)?;
    Ok(Verdict {
        guarantee: plan.guarantee,
        strongest,
        reachable_nodes: reachable.len(),
        simulated_worlds: 0,
    })
}

/// Checks that every initial world satisfies the declared state constraints (the steps are
/// checked node by node, in `check_node`).
fn check_initial_constraints(task: &Task, plan: &Plan) -> Result<(), Violation> {
    if task.initial_respects_constraints() == epicycle_task::Truth::True {
        return Ok(());
    }
    let (i, certain) = task
        .constraints
        .iter()
        .enumerate()
        .find_map(|(i, c)| {
            if c.condition.known_false_in(&task.initial) {
                Some((i, true))
            } else {
                (!c.condition.known_in(&task.initial)).then_some((i, false))
            }
        })
        .unwrap_or((0, false));
    Err(Violation::BreaksConstraint {
        node: plan.initial,
        constraint: task.constraints[i].name.clone(),
        by: "the initial state".into(),
        certain,
    })
}

/// Checks that the actions of `step` (at node `id`) may run in one step.
fn check_compatible(task: &Task, id: NodeId, step: &[ActionId]) -> Result<(), Violation> {
    for (i, &a) in step.iter().enumerate() {
        for &b in &step[i + 1..] {
            if !task.compatible(a, b) {
                return Err(Violation::IncompatibleStep {
                    node: id,
                    actions: (task.action(a).name.clone(), task.action(b).name.clone()),
                });
            }
        }
    }
    Ok(())
}

/// Re-derives the successors of the non-goal node `id` and checks its edges against them:
/// each edge is a real outcome, each outcome has an edge (unless the plan is weak), and each
/// edge's target is entailed. Returns whether the node's branching is fair.
fn check_node(task: &Task, plan: &Plan, id: NodeId, require_all: bool) -> Result<bool, Violation> {
    let node = plan.node(id);
    if node.step.is_empty() {
        return Err(Violation::NoStep { node: id });
    }
    let step_name = node
        .step
        .iter()
        .map(|&a| task.action(a).name.clone())
        .collect::<Vec<_>>()
        .join(" || ");
    check_compatible(task, id, &node.step)?;
    let succ = match task.successors(&node.state, &node.step) {
        Ok(s) => s,
        Err(NotApplicable::Precondition(a)) => {
            return Err(Violation::Inapplicable {
                node: id,
                action: task.action(a).name.clone(),
            })
        }
        Err(NotApplicable::Inconsistent) => {
            return Err(Violation::Inapplicable {
                node: id,
                action: step_name,
            })
        }
        Err(NotApplicable::Constraint(r)) => {
            return Err(Violation::BreaksConstraint {
                node: id,
                constraint: task.constraints[r.constraint].name.clone(),
                by: step_name,
                certain: r.known_false,
            })
        }
    };
    for e in &node.edges {
        if !succ
            .items
            .iter()
            .any(|s| same_outcome(&s.outcome, &e.outcome))
        {
            return Err(Violation::UnknownOutcome {
                node: id,
                outcome: Plan::outcome_label(task, &e.outcome),
            });
        }
    }
    for s in &succ.items {
        let edges: Vec<_> = node
            .edges
            .iter()
            .filter(|e| same_outcome(&e.outcome, &s.outcome))
            .collect();
        if edges.is_empty() {
            if require_all {
                return Err(Violation::MissingOutcome {
                    node: id,
                    action: step_name,
                    outcome: Plan::outcome_label(task, &s.outcome),
                });
            }
            continue;
        }
        for e in edges {
            if !entails(&s.state, &plan.node(e.to).state) {
                return Err(Violation::EdgeNotEntailed {
                    node: id,
                    outcome: Plan::outcome_label(task, &s.outcome),
                    to: e.to,
                });
            }
        }
    }
    Ok(succ.fair)
}

/// Checks the plan's claimed guarantee on its graph (no cycle for strong; the goal reachable
/// from every node and every loop fair for strong cyclic; the goal reachable for weak), and
/// returns the strongest guarantee it has.
fn check_claim(plan: &Plan, reachable: &[NodeId], fair: &[bool]) -> Result<Guarantee, Violation> {
    let acyclic = find_cycle(plan, reachable).is_none();
    let good = fair_solved(plan, fair);
    let all_good = reachable.iter().all(|id| good[id.index()]);
    match plan.guarantee {
        Guarantee::Strong => {
            if let Some(node) = find_cycle(plan, reachable) {
                return Err(Violation::Cycle { node });
            }
        }
        Guarantee::StrongCyclic => {
            let dist = plan.distances_to_goal();
            if let Some(&id) = reachable.iter().find(|id| dist[id.index()].is_none()) {
                return Err(Violation::GoalUnreachable { node: id });
            }
            if let Some(&id) = reachable.iter().find(|id| !good[id.index()]) {
                return Err(Violation::UnfairLoop { node: id });
            }
        }
        Guarantee::Weak => {
            if plan.distances_to_goal()[plan.initial.index()].is_none() {
                return Err(Violation::GoalUnreachable { node: plan.initial });
            }
        }
    }
    let complete = plan.guarantee != Guarantee::Weak;
    let strongest = if complete && acyclic {
        Guarantee::Strong
    } else if complete && all_good {
        Guarantee::StrongCyclic
    } else {
        Guarantee::Weak
    };
    Ok(strongest)
}

fn entails(successor: &KnowledgeState, target: &KnowledgeState) -> bool {
    target.is_entailed_by(successor)
}

fn same_outcome(a: &StepOutcome, b: &StepOutcome) -> bool {
    let norm = |o: &StepOutcome| -> (Vec<u16>, Vec<epicycle_task::Literal>) {
        let mut obs = o.observed.clone();
        obs.sort();
        let choices = if o.choices.iter().all(|&c| c == 0) {
            Vec::new()
        } else {
            o.choices.clone()
        };
        (choices, obs)
    };
    norm(a) == norm(b)
}

pub(super) fn reachable(plan: &Plan) -> Vec<NodeId> {
    let mut seen = vec![false; plan.nodes.len()];
    let mut stack = vec![plan.initial];
    let mut out = Vec::new();
    while let Some(id) = stack.pop() {
        if std::mem::replace(&mut seen[id.index()], true) {
            continue;
        }
        out.push(id);
        stack.extend(plan.node(id).edges.iter().map(|e| e.to));
    }
    out
}

/// Returns a node on a cycle among `nodes`, if any (iterative three-colour DFS).
pub(super) fn find_cycle(plan: &Plan, nodes: &[NodeId]) -> Option<NodeId> {
    let n = plan.nodes.len();
    let mut colour = vec![0u8; n]; // 0 white, 1 on stack, 2 done
    for &root in nodes {
        if colour[root.index()] != 0 {
            continue;
        }
        let mut stack: Vec<(NodeId, usize)> = vec![(root, 0)];
        colour[root.index()] = 1;
        while let Some(&mut (id, ref mut next)) = stack.last_mut() {
            let edges = &plan.node(id).edges;
            if *next < edges.len() {
                let to = edges[*next].to;
                *next += 1;
                match colour[to.index()] {
                    0 => {
                        colour[to.index()] = 1;
                        stack.push((to, 0));
                    }
                    1 => return Some(to),
                    _ => {}
                }
            } else {
                colour[id.index()] = 2;
                stack.pop();
            }
        }
    }
    None
}

/// The strong cyclic fixpoint with fairness: νY. μX. goal ∪ {fair nodes with all successors in Y
/// and one in X} ∪ {unfair nodes with all successors in X}.
fn fair_solved(plan: &Plan, fair: &[bool]) -> Vec<bool> {
    let n = plan.nodes.len();
    let mut y = vec![true; n];
    loop {
        let mut x: Vec<bool> = plan.nodes.iter().map(|node| node.goal).collect();
        loop {
            let mut changed = false;
            for (i, node) in plan.nodes.iter().enumerate() {
                if x[i] || node.goal || node.edges.is_empty() {
                    continue;
                }
                let ok = if fair[i] {
                    node.edges.iter().all(|e| y[e.to.index()])
                        && node.edges.iter().any(|e| x[e.to.index()])
                } else {
                    node.edges.iter().all(|e| x[e.to.index()])
                };
                if ok {
                    x[i] = true;
                    changed = true;
                }
            }
            if !changed {
                break;
            }
        }
        if x == y {
            return x;
        }
        y = x;
    }
}
