//! Stage 4: the ground operators. Every binding reachability accepted becomes an action, an
//! event or rules: conditions in DNF, effects as outcome lists, observations, resources; and
//! the goal becomes a DNF condition.

use super::expand::{tidy, AtomValue, Dnf};
use super::reach::UNBOUND;
use super::{GroundStopped, Grounder};
use crate::diagnostic::{Code, Diagnostic};
use crate::model::{Model, ResourceTerm, Schema};
use epicycle_task::{Action, Event, GroundOperator, Literal, ObjectId, Outcome, Rule, SchemaId};
use rustc_hash::FxHashMap;

/// The ground actions and events, with their signatures.
#[derive(Default)]
pub(super) struct Operators {
    pub(super) actions: Vec<Action>,
    pub(super) action_signatures: Vec<GroundOperator>,
    pub(super) events: Vec<Event>,
    pub(super) event_signatures: Vec<GroundOperator>,
    /// Resource names or objects, numbered as first met.
    pub(super) resource_ids: FxHashMap<String, u32>,
}

impl Operators {
    /// How many operators were built.
    pub(super) fn len(&self) -> usize {
        self.actions.len() + self.events.len()
    }
}

/// What the grounding of one operator gave: `Err` when the budget ran out, `Ok(None)` when a
/// diagnostic says why there is no task.
pub(super) type Stage<T> = Result<Option<T>, GroundStopped>;

pub(super) fn too_large(model: &Model, what: &str) -> Diagnostic {
    Diagnostic::file(
        Code::GroundingTooLarge,
        model.problem_name.clone(),
        format!("grounding {what} gives too many alternatives"),
    )
    .help(format!(
        "more than {} disjuncts or outcomes; simplify the formula",
        super::expand::MAX_ALTERNATIVES
    ))
}

fn ground_name(model: &Model, name: &str, args: &[u32]) -> String {
    let mut s = format!("({name}");
    for &a in args {
        s.push(' ');
        s.push_str(&model.objects[a as usize]);
    }
    s.push(')');
    s
}

/// Builds the actions and events of the bindings in `accepted` (indexed like
/// `model.actions` then `model.events`), looking at the budget before each.
pub(super) fn actions_and_events(
    g: &mut Grounder,
    model: &Model,
    accepted: &[Vec<Vec<u32>>],
    diagnostics: &mut Vec<Diagnostic>,
) -> Stage<Operators> {
    let mut ops = Operators::default();
    for (si, schema) in model.actions.iter().chain(&model.events).enumerate() {
        for params in &accepted[si] {
            if g.out_of_budget() {
                return Err(g.stopped_at(ops.len()).expect("stopped"));
            }
            if let Err(part) = operator(g, model, si, schema, params, &mut ops) {
                let what = match part {
                    TooLarge::Precondition => "precondition",
                    TooLarge::Effect => "effect",
                };
                diagnostics.push(too_large(
                    model,
                    &format!("the {what} of `{}`", schema.name),
                ));
                return Ok(None);
            }
        }
    }
    Ok(Some(ops))
}

/// Which formula of an operator had too many alternatives.
enum TooLarge {
    Precondition,
    Effect,
}

/// Builds the operator of schema `si` (an action, or an event past the actions) for `params`
/// into `ops`, unless its precondition can never hold.
fn operator(
    g: &mut Grounder,
    model: &Model,
    si: usize,
    schema: &Schema,
    params: &[u32],
    ops: &mut Operators,
) -> Result<(), TooLarge> {
    let mut binding = params.to_vec();
    binding.resize(schema.scope.vars.len(), UNBOUND);
    let pre = g
        .dnf(&schema.precondition, &schema.scope, &mut binding, true)
        .map_err(|_| TooLarge::Precondition)?;
    if pre.is_empty() {
        return Ok(());
    }
    let outs = g
        .outcomes(&schema.effect, &schema.scope, &mut binding)
        .map_err(|_| TooLarge::Effect)?;
    let mut outcomes: Vec<Outcome> = Vec::new();
    for o in outs {
        let o = Outcome { effects: tidy(o) };
        if !outcomes.contains(&o) {
            outcomes.push(o);
        }
    }
    if outcomes.is_empty() {
        outcomes.push(Outcome::default());
    }
    let name = ground_name(model, &schema.name, params);
    let precondition = Grounder::condition(pre);
    let signature = GroundOperator {
        schema: SchemaId(si as u32),
        args: params.iter().map(|&o| ObjectId(o)).collect(),
    };
    if si >= model.actions.len() {
        ops.event_signatures.push(signature);
        ops.events.push(Event {
            name,
            precondition,
            outcomes,
        });
        return Ok(());
    }
    let observes = observations(g, model, schema, &mut binding);
    let resources = resources(model, schema, params, &mut ops.resource_ids);
    ops.action_signatures.push(signature);
    ops.actions.push(Action {
        name,
        precondition,
        outcomes,
        observes,
        resources,
    });
    Ok(())
}

/// The fluents an action observes: its `:observe` atoms and what its sensing model (or the
/// domain's default one) stands for, sorted.
fn observations(
    g: &mut Grounder,
    model: &Model,
    schema: &Schema,
    binding: &mut Vec<u32>,
) -> Vec<epicycle_task::FluentId> {
    let mut observes = Vec::new();
    for f in &schema.observe {
        g.observed(f, &schema.scope, binding, &mut observes);
    }
    let model_sensing = schema
        .sensing_model
        .as_ref()
        .map(|e| (&schema.scope, e))
        .or(model.default_sensing_model.as_ref().map(|(s, e)| (s, e)));
    if let Some((scope, e)) = model_sensing {
        let mut b = binding.clone();
        b.resize(b.len().max(scope.vars.len()), UNBOUND);
        g.sensing(e, scope, &mut b, None, &mut observes);
    }
    observes.sort();
    observes.dedup();
    observes
}

/// The resource ids an action occupies, sorted.
fn resources(
    model: &Model,
    schema: &Schema,
    params: &[u32],
    resource_ids: &mut FxHashMap<String, u32>,
) -> Vec<u32> {
    let mut resources: Vec<u32> = schema
        .resources
        .iter()
        .map(|r| {
            let key = match r {
                ResourceTerm::Name(n) => n.clone(),
                ResourceTerm::Var(v) => model.objects[params[*v as usize] as usize].clone(),
            };
            let next = resource_ids.len() as u32;
            *resource_ids.entry(key).or_insert(next)
        })
        .collect();
    resources.sort_unstable();
    resources.dedup();
    resources
}

/// Builds the causal rules of the accepted rule bindings (`accepted[first..]`, indexed like
/// `model.rules`), one per disjunct of the condition; `built` operators came before.
pub(super) fn rules(
    g: &mut Grounder,
    model: &Model,
    accepted: &[Vec<Vec<u32>>],
    built: usize,
    diagnostics: &mut Vec<Diagnostic>,
) -> Stage<Vec<Rule>> {
    let mut rules = Vec::new();
    for (r, bindings) in model.rules.iter().zip(accepted) {
        for params in bindings {
            if g.out_of_budget() {
                return Err(g.stopped_at(built + rules.len()).expect("stopped"));
            }
            let mut binding = params.clone();
            binding.resize(r.scope.vars.len(), UNBOUND);
            let Ok(cond) = g.dnf(&r.condition, &r.scope, &mut binding, true) else {
                diagnostics.push(too_large(
                    model,
                    &format!("the condition of rule `{}`", r.name),
                ));
                return Ok(None);
            };
            let mut literals = Vec::new();
            for (a, positive) in &r.literals {
                match g.value(a, &binding) {
                    AtomValue::Fluent(id) => literals.push(Literal {
                        fluent: id,
                        positive: *positive,
                    }),
                    AtomValue::Const(_) if *positive => {
                        literals.push(Literal::pos(g.intern_bound(a, &binding)))
                    }
                    AtomValue::Const(_) => {}
                }
            }
            let name = ground_name(model, &r.name, params);
            for condition in cond {
                rules.push(Rule {
                    name: name.clone(),
                    condition,
                    literals: literals.clone(),
                });
            }
        }
    }
    Ok(Some(rules))
}

/// The goal as a DNF; `None` (with a diagnostic) when it has too many alternatives. A goal
/// that can never hold is reported as a warning.
pub(super) fn goal(
    g: &mut Grounder,
    model: &Model,
    diagnostics: &mut Vec<Diagnostic>,
) -> Option<Dnf> {
    let scope = &model.goal.0;
    let mut binding = vec![UNBOUND; scope.vars.len()];
    let Ok(goal) = g.dnf(&model.goal.1, scope, &mut binding, true) else {
        diagnostics.push(too_large(model, "the goal"));
        return None;
    };
    if goal.is_empty() {
        diagnostics.push(Diagnostic::file(
            Code::UnreachableGoal,
            model.problem_name.clone(),
            "the goal can never hold: it needs atoms no action can make true",
        ));
    }
    Some(goal)
}
