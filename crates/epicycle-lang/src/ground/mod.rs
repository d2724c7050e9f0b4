//! Grounds a lifted [`Model`] into a [`Task`] the planner can search. Stage 3 of parse → lower
//! → ground → solve.
//!
//! One stage per file, in the order [`ground_with_budget`] runs them:
//!
//! 1. `statics`: predicates no effect, rule, event, `:non-inertial` or initial uncertainty
//!    touches are *static*: their atoms (and equality) are evaluated now and vanish from the
//!    task.
//! 2. `init`: the initial facts (known, unknown, constraints, state variables, non-inertial
//!    atoms) become the first fluents.
//! 3. `reach`: relaxed reachability from the known and possibly-true initial facts finds the
//!    fluents and the bindings of every action, event and rule that can ever apply.
//! 4. `operators`: conditions become DNF [`Condition`](epicycle_task::Condition)s, effects become outcome lists (`oneof`
//!    flattened by cross product, `forall` and `when` expanded, a disjunctive `when` split per
//!    disjunct); rules and the goal likewise (`expand` holds the formula expansion), and the
//!    `(always ψ)` constraints (`constraints`).
//! 5. `assemble`: the task, its initial state and its signature, finalized.
//!
//! The budget is looked at every 256 steps at the head of the binding loops (`reach`,
//! `operators`, through [`Grounder::out_of_budget`]) and between the stages.

mod assemble;
mod constraints;
mod expand;
mod grounder;
mod init;
mod operators;
mod reach;
mod statics;

use crate::diagnostic::Diagnostic;
use crate::model::Model;
use epicycle_task::{Budget, Exhausted, Task};
use grounder::Grounder;
use reach::Reachable;
use std::time::{Duration, Instant};

/// Grounding stopped because its budget ran out, with how far it got.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct GroundStopped {
    /// Why the budget ran out.
    pub reason: Exhausted,
    /// Fluents found so far.
    pub fluents: usize,
    /// Ground operators (action, event and rule bindings) accepted or built so far.
    pub bindings: usize,
    /// Steps taken so far: candidate bindings enumerated and facts matched.
    pub steps: u64,
}

/// Sizes of a ground task and the time grounding took.
#[derive(Clone, Debug, Default, PartialEq, Eq, serde::Serialize)]
pub struct GroundStats {
    /// Fluents (including hidden clause-validity fluents).
    pub fluents: usize,
    /// Actions.
    pub actions: usize,
    /// Outcomes summed over the actions.
    pub outcomes: usize,
    /// Actions that observe something.
    pub sensing_actions: usize,
    /// Causal rules.
    pub rules: usize,
    /// Exogenous events.
    pub events: usize,
    /// Wall-clock time of grounding (including `finalize`).
    pub ground_time: Duration,
}

/// Grounds `model` into a finalized [`Task`]. Returns `None` (with an error in `diagnostics`)
/// when the task is too large or its initial state is inconsistent.
pub fn ground(model: &Model, diagnostics: &mut Vec<Diagnostic>) -> Option<(Task, GroundStats)> {
    ground_with_budget(model, diagnostics, &Budget::unlimited()).unwrap_or(None)
}

/// Like [`ground`], checking `budget` every few hundred bindings: `Err` when it ran out, with
/// the sizes reached so far.
pub fn ground_with_budget(
    model: &Model,
    diagnostics: &mut Vec<Diagnostic>,
    budget: &Budget,
) -> Result<Option<(Task, GroundStats)>, GroundStopped> {
    let start = Instant::now();
    let mut g = Grounder::new(statics::static_predicates(model), budget);
    let facts = init::initial_facts(&mut g, model);
    let accepted = g.reach(&reachable_schemas(model));
    if let Some(s) = g.stopped_at(accepted.iter().map(Vec::len).sum()) {
        return Err(s);
    }
    let Some(ops) = operators::actions_and_events(&mut g, model, &accepted, diagnostics)? else {
        return Ok(None);
    };
    let first_rule = model.actions.len() + model.events.len();
    let Some(rules) = operators::rules(
        &mut g,
        model,
        &accepted[first_rule..],
        ops.len(),
        diagnostics,
    )?
    else {
        return Ok(None);
    };
    let Some(goal) = operators::goal(&mut g, model, diagnostics) else {
        return Ok(None);
    };
    let Some(constraints) = constraints::constraints(&mut g, model, diagnostics) else {
        return Ok(None);
    };
    g.stopped
        .set(g.stopped.get().or_else(|| budget.exhausted()));
    if let Some(s) = g.stopped_at(ops.len() + rules.len()) {
        return Err(s);
    }
    let goal = Grounder::condition(goal);
    let Some(mut task) = assemble::assemble(&g, model, facts, ops, rules, goal, diagnostics) else {
        return Ok(None);
    };
    task.constraints = constraints;
    let stats = GroundStats {
        fluents: task.fluents.len(),
        actions: task.actions.len(),
        outcomes: task.actions.iter().map(|a| a.outcomes.len()).sum(),
        sensing_actions: task.actions.iter().filter(|a| a.is_sensing()).count(),
        rules: task.rules.len(),
        events: task.events.len(),
        ground_time: start.elapsed(),
    };
    Ok(Some((task, stats)))
}

/// What reachability runs over: the actions, then the events, then the rules of `model`.
fn reachable_schemas(model: &Model) -> Vec<Reachable<'_>> {
    let mut schemas: Vec<Reachable<'_>> = Vec::new();
    for s in model.actions.iter().chain(&model.events) {
        schemas.push(Reachable {
            scope: &s.scope,
            condition: &s.precondition,
            effect: Some(&s.effect),
            rule_adds: None,
        });
    }
    for r in &model.rules {
        schemas.push(Reachable {
            scope: &r.scope,
            condition: &r.condition,
            effect: None,
            rule_adds: Some(&r.literals),
        });
    }
    schemas
}
