//! Stage 5: the task. The fluents found, the initial state they give, the operators, the
//! constraints without duplicates, the goal and the signature go into a [`Task`], which
//! `finalize` closes.

use super::init::InitialFacts;
use super::operators::Operators;
use super::Grounder;
use crate::diagnostic::{Code, Diagnostic};
use crate::model::Model;
use epicycle_task::{
    Condition, FluentId, FluentOrigin, GroundAtom, GroundOperator, Literal, ObjectId, PredicateId,
    Rule, Signature, Task,
};
use rustc_hash::FxHashSet;

/// Builds and finalizes the task; `None` (with a diagnostic) when its initial state is
/// inconsistent.
pub(super) fn assemble(
    g: &Grounder,
    model: &Model,
    facts: InitialFacts,
    ops: Operators,
    rules: Vec<Rule>,
    goal: Condition,
    diagnostics: &mut Vec<Diagnostic>,
) -> Option<Task> {
    let names: Vec<String> = g
        .fluent_atoms
        .iter()
        .map(|(p, a)| model.atom_name(*p, a))
        .collect();
    let n = names.len();
    let mut task = Task::new(model.problem_name.clone(), names);
    let ni: FxHashSet<FluentId> = facts.non_inertial.iter().copied().collect();
    for i in 0..n {
        let id = FluentId(i as u32);
        if facts.known_true.contains(&id) {
            task.initial.set(Literal::pos(id));
        } else if facts.known_false.contains(&g.fluent_atoms[i])
            || !(facts.uncertain.contains(&id) || ni.contains(&id))
        {
            task.initial.set(Literal::neg(id));
        }
    }
    let Operators {
        actions,
        action_signatures,
        events,
        event_signatures,
        ..
    } = ops;
    task.signature = signature(g, model, action_signatures, event_signatures);
    task.actions = actions;
    task.events = events;
    task.rules = rules;
    let mut clauses = facts.clauses;
    // Duplicate constraints (`(or a b)` and `(or b a)`) would each cost a validity fluent.
    for c in &mut clauses {
        c.literals.sort();
        c.literals.dedup();
    }
    let mut seen_clauses = FxHashSet::default();
    clauses.retain(|c| {
        seen_clauses.insert((
            c.literals.clone(),
            c.kind == epicycle_task::ClauseKind::ExactlyOne,
        ))
    });
    task.clauses = clauses;
    task.initial_constraints = facts.initial_constraints;
    task.non_inertial = facts.non_inertial;
    task.partial_observability = model.partial_observability;
    task.approximate = model.approximate_sensing;
    task.goal = goal;
    if let Err(e) = task.finalize() {
        diagnostics.push(
            Diagnostic::file(
                Code::InconsistentInitialState,
                model.problem_name.clone(),
                e.to_string(),
            )
            .help("check the `oneof`/`or` constraints and the rules against the known facts"),
        );
        return None;
    }
    Some(task)
}

/// The signature: the model's names, each fluent's atom and each operator's binding.
/// (`finalize` adds the internal fluents.)
fn signature(
    g: &Grounder,
    model: &Model,
    actions: Vec<GroundOperator>,
    events: Vec<GroundOperator>,
) -> Signature {
    Signature {
        predicates: model.predicates.iter().map(|p| p.name.clone()).collect(),
        schemas: model
            .actions
            .iter()
            .chain(&model.events)
            .map(|s| s.name.clone())
            .collect(),
        objects: model.objects.clone(),
        fluents: g
            .fluent_atoms
            .iter()
            .map(|(p, args)| {
                FluentOrigin::Atom(GroundAtom {
                    predicate: PredicateId(*p),
                    args: args.iter().map(|&o| ObjectId(o)).collect(),
                })
            })
            .collect(),
        actions,
        events,
    }
}
