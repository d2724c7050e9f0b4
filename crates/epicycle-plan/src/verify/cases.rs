//! Verifying a plan by cases: running it in every initial world of a deterministic task.

use super::{check_compatible, find_cycle, reachable, Verdict, Violation};
use crate::plan::{Guarantee, NodeId, Plan, PlanNode};
use epicycle_task::{ClauseKind, FluentId, Literal, Task, Truth};

/// The verifier simulates at most this many initial worlds.
const MAX_SIMULATED_WORLDS: usize = 1 << 16;

/// Checks a plan by cases by running it in every initial world.
///
/// Sound for deterministic tasks: the worlds that reach a node are exactly those the robot
/// cannot tell apart there, so a plan that reaches a goal node, with every node's literals and
/// every step's precondition holding on the way, in every initial world is a plan. The robot
/// needs nothing but the node it is at and what it observes: the observed values select the
/// edge.
pub(super) fn verify_cases(task: &Task, plan: &Plan) -> Result<Verdict, Violation> {
    let not_applicable = |reason: &str| Violation::CasesNotApplicable {
        reason: reason.to_string(),
    };
    if task.actions.iter().any(|a| a.outcomes.len() != 1) {
        return Err(not_applicable("an action has several outcomes"));
    }
    if !task.events.is_empty() {
        return Err(not_applicable("the task has exogenous events"));
    }
    if !task.rules.is_empty() {
        return Err(not_applicable("the task has causal rules"));
    }
    if !task.non_inertial.is_empty() {
        return Err(not_applicable("the task has non-inertial fluents"));
    }
    let worlds = enumerate_worlds(task).ok_or_else(|| {
        not_applicable(&format!(
            "more than {MAX_SIMULATED_WORLDS} initial worlds to simulate"
        ))
    })?;
    let reachable = reachable(plan);
    if plan.guarantee == Guarantee::Strong {
        if let Some(node) = find_cycle(plan, &reachable) {
            return Err(Violation::Cycle { node });
        }
    }
    for world in &worlds {
        run_world(task, plan, world)?;
    }
    let strongest = if find_cycle(plan, &reachable).is_none() {
        Guarantee::Strong
    } else {
        Guarantee::StrongCyclic
    };
    Ok(Verdict {
        guarantee: plan.guarantee,
        strongest,
        reachable_nodes: reachable.len(),
        simulated_worlds: worlds.len(),
    })
}

/// Returns the full assignments that keep what the initial state knows and satisfy the
/// `:init` constraints, built breadth-first one unknown fluent at a time; `None` when there
/// are too many.
fn enumerate_worlds(task: &Task) -> Option<Vec<Vec<bool>>> {
    let n = task.fluent_count();
    let mut start = vec![false; n];
    let mut unknown = Vec::new();
    for (f, value) in start.iter_mut().enumerate() {
        match task.initial.truth(FluentId(f as u32)) {
            Truth::True => *value = true,
            Truth::False => {}
            Truth::Unknown => unknown.push(f),
        }
    }
    let mut decided = vec![true; n];
    for &f in &unknown {
        decided[f] = false;
    }
    // Can the clause still hold once the undecided fluents get values?
    let possible = |w: &[bool], decided: &[bool]| {
        task.clauses.iter().all(|c| {
            if c.validity
                .is_some_and(|v| !task.initial.knows(Literal::pos(v)))
            {
                return true;
            }
            let yes = c
                .literals
                .iter()
                .filter(|l| decided[l.fluent.index()] && w[l.fluent.index()] == l.positive)
                .count();
            let open = c
                .literals
                .iter()
                .filter(|l| !decided[l.fluent.index()])
                .count();
            match c.kind {
                ClauseKind::ExactlyOne => yes == 1 || (yes == 0 && open > 0),
                ClauseKind::AtLeastOne => yes > 0 || open > 0,
            }
        })
    };
    let mut layer = vec![start];
    for &f in &unknown {
        decided[f] = true;
        let mut next = Vec::with_capacity(2 * layer.len());
        for w in layer {
            let mut t = w.clone();
            t[f] = true;
            if possible(&t, &decided) {
                next.push(t);
            }
            let mut e = w;
            e[f] = false;
            if possible(&e, &decided) {
                next.push(e);
            }
        }
        if next.len() > MAX_SIMULATED_WORLDS {
            return None;
        }
        layer = next;
    }
    // `oneof`s of conjunctions are not clauses: they still say which worlds exist.
    layer.retain(|w| {
        task.initial_constraints
            .iter()
            .all(|c| c.holds_in(|l| w[l.fluent.index()] == l.positive))
    });
    Some(layer)
}

/// Names a world by the values of the fluents the initial state leaves unknown.
fn world_name(task: &Task, world: &[bool]) -> String {
    let parts: Vec<String> = (0..task.fluent_count())
        .map(|f| FluentId(f as u32))
        .filter(|&f| task.initial.is_unknown(f))
        .map(|f| {
            task.literal_name(Literal {
                fluent: f,
                positive: world[f.index()],
            })
        })
        .collect();
    format!("{{{}}}", parts.join(" "))
}

fn holds(w: &[bool], l: Literal) -> bool {
    w[l.fluent.index()] == l.positive
}

/// Runs `plan` in the initial world `world` to a goal node.
fn run_world(task: &Task, plan: &Plan, world: &[bool]) -> Result<(), Violation> {
    let name = world_name(task, world);
    let fails = |node: NodeId, reason: String| Violation::WorldFails {
        world: name.clone(),
        node,
        reason,
    };
    let mut w = world.to_vec();
    let mut at = plan.initial;
    let mut seen: std::collections::HashSet<(NodeId, Vec<bool>)> = Default::default();
    loop {
        let node = plan.node(at);
        // Every state of the run, the initial one included, satisfies every `(always ψ)`.
        if let Some(c) = task.constraints.iter().find(|c| {
            !c.condition
                .disjuncts
                .iter()
                .any(|d| d.literals.iter().all(|&l| holds(&w, l)))
        }) {
            let reason = format!("the state breaks the constraint (always {})", c.name);
            return Err(fails(at, reason));
        }
        if let Some(l) = node.state.literals().find(|&l| !holds(&w, l)) {
            let reason = format!(
                "the node assumes {}, which does not hold",
                task.literal_name(l)
            );
            return Err(fails(at, reason));
        }
        if node.goal {
            let goal = task
                .goal
                .disjuncts
                .iter()
                .any(|c| c.literals.iter().all(|&l| holds(&w, l)));
            if !goal {
                return Err(fails(at, "marked goal, but the goal does not hold".into()));
            }
            return Ok(());
        }
        if node.step.is_empty() {
            return Err(Violation::NoStep { node: at });
        }
        let too_long = plan.guarantee == Guarantee::Strong && seen.len() >= plan.nodes.len();
        if !seen.insert((at, w.clone())) || too_long {
            return Err(fails(
                at,
                "the run loops: it never reaches a goal node".into(),
            ));
        }
        check_compatible(task, at, &node.step)?;
        let observed = apply_step(task, node, &mut w).map_err(|reason| fails(at, reason))?;
        at = next_node(task, at, node, &observed, &w, &fails)?;
    }
}

/// Applies the node's step in world `w`: effects are decided in the world before the step,
/// deletes then adds, per action. Returns the fluents the step observes, or why it cannot run.
fn apply_step(task: &Task, node: &PlanNode, w: &mut [bool]) -> Result<Vec<FluentId>, String> {
    let before = w.to_vec();
    let mut observed: Vec<FluentId> = Vec::new();
    for &a in &node.step {
        let action = task.action(a);
        let pre = action
            .precondition
            .disjuncts
            .iter()
            .any(|c| c.literals.iter().all(|&l| holds(&before, l)));
        if !pre {
            return Err(format!("the precondition of {} does not hold", action.name));
        }
        for positive in [false, true] {
            for e in &action.outcomes[0].effects {
                if e.condition.iter().all(|&l| holds(&before, l)) {
                    for l in e.literals.iter().filter(|l| l.positive == positive) {
                        w[l.fluent.index()] = l.positive;
                    }
                }
            }
        }
        observed.extend(action.observes.iter().copied());
    }
    Ok(observed)
}

/// The node the edge matching what the step observed in `w` leads to.
fn next_node(
    task: &Task,
    at: NodeId,
    node: &PlanNode,
    observed: &[FluentId],
    w: &[bool],
    fails: &dyn Fn(NodeId, String) -> Violation,
) -> Result<NodeId, Violation> {
    let mut next = None;
    for e in &node.edges {
        let foreign = e
            .outcome
            .observed
            .iter()
            .any(|l| !observed.contains(&l.fluent));
        if foreign || e.outcome.choices.iter().any(|&c| c != 0) {
            return Err(Violation::UnknownOutcome {
                node: at,
                outcome: Plan::outcome_label(task, &e.outcome),
            });
        }
        if e.outcome.observed.iter().all(|&l| holds(w, l)) {
            if next.is_some() {
                let reason = "two edges match what the step observes".to_string();
                return Err(fails(at, reason));
            }
            next = Some(e.to);
        }
    }
    next.ok_or_else(|| {
        let seen: Vec<String> = observed
            .iter()
            .map(|&f| {
                task.literal_name(Literal {
                    fluent: f,
                    positive: w[f.index()],
                })
            })
            .collect();
        fails(
            at,
            format!("no edge for what the step observes ({})", seen.join(" ")),
        )
    })
}
