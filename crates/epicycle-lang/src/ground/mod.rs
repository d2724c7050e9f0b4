//! Grounds a lifted [`Model`] into a [`Task`] the planner can search. Stage 3 of parse → lower
//! → ground → solve.
//!
//! 1. Predicates no effect, rule, event, `:non-inertial` or initial uncertainty touches are
//!    *static*: their atoms (and equality) are evaluated now and vanish from the task.
//! 2. Relaxed reachability from the known and possibly-true initial facts finds the fluents and
//!    the bindings of every action, event and rule that can ever apply.
//! 3. Conditions become DNF [`Condition`]s, effects become outcome lists (`oneof` flattened by
//!    cross product, `forall` and `when` expanded, a disjunctive `when` split per disjunct).

mod expand;
mod reach;

use crate::diagnostic::{Code, Diagnostic};
use crate::model::{GroundAtom, MEffect, MFormula, MInit, Model, ResourceTerm, Scope};
use epicycle_task::{
    Action, Budget, Clause, ClauseKind, Condition, Conjunction, Event, Exhausted, FluentId,
    FluentOrigin, GroundOperator, InitialConstraint, Literal, ObjectId, Outcome, PredicateId, Rule,
    SchemaId, Signature, Task,
};
use expand::{bound_args, for_each_assignment, tidy, AtomValue, Dnf};
use reach::{Reachable, UNBOUND};
use rustc_hash::{FxHashMap, FxHashSet};
use std::cell::Cell;
use std::time::{Duration, Instant};

/// Steps between two looks at the budget: a clock read every 256 bindings is cheap.
const CHECK_EVERY: u32 = 256;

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

pub(crate) struct Grounder {
    is_static: Vec<bool>,
    static_true: FxHashSet<GroundAtom>,
    fluents: FxHashMap<GroundAtom, FluentId>,
    fluent_atoms: Vec<GroundAtom>,
    /// Per predicate, the atoms that may hold (static true ones and reachable fluents).
    by_pred: Vec<Vec<Vec<u32>>>,
    /// (predicate, argument position, object) → indices into `by_pred[predicate]`.
    fact_index: FxHashMap<(u32, u32, u32), Vec<u32>>,
    no_facts: Vec<u32>,
    scratch: Vec<u32>,
    budget: Budget,
    steps: Cell<u64>,
    stopped: Cell<Option<Exhausted>>,
}

impl Grounder {
    /// Counts a step; every [`CHECK_EVERY`] steps looks at the budget. Once it ran out, stays
    /// out: every loop that asks unwinds.
    pub(crate) fn out_of_budget(&self) -> bool {
        if self.stopped.get().is_some() {
            return true;
        }
        let n = self.steps.get().wrapping_add(1);
        self.steps.set(n);
        if n.is_multiple_of(CHECK_EVERY.into()) {
            self.stopped.set(self.budget.exhausted());
        }
        self.stopped.get().is_some()
    }

    /// Returns what is known of an atom under `binding`.
    pub(crate) fn value(&mut self, a: &crate::model::MAtom, binding: &[u32]) -> AtomValue {
        let mut args = std::mem::take(&mut self.scratch);
        bound_args(a, binding, &mut args);
        let key = (a.predicate, args);
        let v = if self.is_static[a.predicate as usize] {
            AtomValue::Const(self.static_true.contains(&key))
        } else {
            match self.fluents.get(&key) {
                Some(&id) => AtomValue::Fluent(id),
                None => AtomValue::Const(false),
            }
        };
        self.scratch = key.1;
        v
    }

    /// Returns the fluent id of an atom, adding it if new.
    pub(crate) fn intern(&mut self, atom: GroundAtom) -> FluentId {
        if let Some(&id) = self.fluents.get(&atom) {
            return id;
        }
        let id = FluentId(self.fluent_atoms.len() as u32);
        self.add_fact(&atom);
        self.fluent_atoms.push(atom.clone());
        self.fluents.insert(atom, id);
        id
    }

    /// Adds an atom to the fact lists used for matching.
    fn add_fact(&mut self, atom: &GroundAtom) {
        let facts = &mut self.by_pred[atom.0 as usize];
        let j = facts.len() as u32;
        facts.push(atom.1.clone());
        for (i, &o) in atom.1.iter().enumerate() {
            self.fact_index
                .entry((atom.0, i as u32, o))
                .or_default()
                .push(j);
        }
    }

    pub(crate) fn intern_bound(&mut self, a: &crate::model::MAtom, binding: &[u32]) -> FluentId {
        let mut args = Vec::new();
        bound_args(a, binding, &mut args);
        self.intern((a.predicate, args))
    }

    fn atoms_of(
        &mut self,
        e: &MEffect,
        scope: &Scope,
        binding: &mut Vec<u32>,
        out: &mut Vec<GroundAtom>,
    ) {
        match e {
            MEffect::Literal(a, _) => {
                let mut args = Vec::new();
                bound_args(a, binding, &mut args);
                out.push((a.predicate, args));
            }
            MEffect::And(es) | MEffect::OneOf(es) => es
                .iter()
                .for_each(|e| self.atoms_of(e, scope, binding, out)),
            MEffect::When(c, body) => {
                if self.possible(c, scope, binding, true) {
                    self.atoms_of(body, scope, binding, out);
                }
            }
            MEffect::Forall(vars, body) => {
                let _ = for_each_assignment::<()>(vars, scope, binding, &mut |b| {
                    self.atoms_of(body, scope, b, out);
                    Ok(())
                });
            }
        }
    }

    fn observed(
        &mut self,
        f: &MFormula,
        scope: &Scope,
        binding: &mut Vec<u32>,
        out: &mut Vec<FluentId>,
    ) {
        match f {
            MFormula::Atom(a) => {
                if let AtomValue::Fluent(id) = self.value(a, binding) {
                    out.push(id);
                }
            }
            MFormula::Not(g) => self.observed(g, scope, binding, out),
            MFormula::And(gs) | MFormula::Or(gs) => gs
                .iter()
                .for_each(|g| self.observed(g, scope, binding, out)),
            MFormula::Forall(vars, g) | MFormula::Exists(vars, g) => {
                let _ = for_each_assignment::<()>(vars, scope, binding, &mut |b| {
                    self.observed(g, scope, b, out);
                    Ok(())
                });
            }
            MFormula::True | MFormula::Equal(..) => {}
        }
    }

    /// Sensing-model approximation: an observation atom stands for its condition's fluents; a
    /// state atom is observed itself.
    fn sensing(
        &mut self,
        e: &MEffect,
        scope: &Scope,
        binding: &mut Vec<u32>,
        cond: Option<&MFormula>,
        out: &mut Vec<FluentId>,
    ) {
        match e {
            MEffect::Literal(a, _) => {
                if self.is_static[a.predicate as usize] {
                    if let Some(c) = cond {
                        self.observed(c, scope, binding, out);
                    }
                } else if let AtomValue::Fluent(id) = self.value(a, binding) {
                    out.push(id);
                }
            }
            MEffect::And(es) | MEffect::OneOf(es) => es
                .iter()
                .for_each(|e| self.sensing(e, scope, binding, cond, out)),
            MEffect::When(c, body) => {
                if self.possible(c, scope, binding, true) {
                    self.sensing(body, scope, binding, Some(c), out);
                }
            }
            MEffect::Forall(vars, body) => {
                let _ = for_each_assignment::<()>(vars, scope, binding, &mut |b| {
                    self.sensing(body, scope, b, cond, out);
                    Ok(())
                });
            }
        }
    }

    fn condition(dnf: Dnf) -> Condition {
        Condition {
            disjuncts: dnf
                .into_iter()
                .map(|literals| Conjunction { literals })
                .collect(),
        }
    }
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

fn mark_effect(e: &MEffect, non_static: &mut [bool]) {
    match e {
        MEffect::Literal(a, _) => non_static[a.predicate as usize] = true,
        MEffect::And(es) | MEffect::OneOf(es) => es.iter().for_each(|e| mark_effect(e, non_static)),
        MEffect::When(_, b) | MEffect::Forall(_, b) => mark_effect(b, non_static),
    }
}

fn too_large(model: &Model, what: &str) -> Diagnostic {
    Diagnostic::file(
        Code::GroundingTooLarge,
        model.problem_name.clone(),
        format!("grounding {what} gives too many alternatives"),
    )
    .help(format!(
        "more than {} disjuncts or outcomes; simplify the formula",
        expand::MAX_ALTERNATIVES
    ))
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
    let np = model.predicates.len();
    let mut non_static = vec![false; np];
    for s in model.actions.iter().chain(&model.events) {
        mark_effect(&s.effect, &mut non_static);
    }
    for r in &model.rules {
        r.literals
            .iter()
            .for_each(|(a, _)| non_static[a.predicate as usize] = true);
    }
    for (_, a) in &model.non_inertial {
        non_static[a.predicate as usize] = true;
    }
    for v in model.variables.iter().filter(|v| !v.observation) {
        mark_effect(&v.values, &mut non_static);
    }
    for i in &model.init {
        match i {
            MInit::Unknown(a) => non_static[a.0 as usize] = true,
            MInit::OneOf(alts) | MInit::Or(alts) => alts
                .iter()
                .flatten()
                .for_each(|(a, _)| non_static[a.0 as usize] = true),
            MInit::Known(..) => {}
        }
    }
    let mut g = Grounder {
        is_static: non_static.iter().map(|n| !n).collect(),
        static_true: FxHashSet::default(),
        fluents: FxHashMap::default(),
        fluent_atoms: Vec::new(),
        by_pred: vec![Vec::new(); np],
        fact_index: FxHashMap::default(),
        no_facts: Vec::new(),
        scratch: Vec::new(),
        budget: budget.clone(),
        steps: Cell::new(0),
        stopped: Cell::new(budget.exhausted()),
    };
    let stopped = |g: &Grounder, bindings: usize| {
        g.stopped.get().map(|reason| GroundStopped {
            reason,
            fluents: g.fluent_atoms.len(),
            bindings,
            steps: g.steps.get(),
        })
    };

    // Initial facts: known, uncertain, and clauses.
    let mut init_true: FxHashSet<FluentId> = FxHashSet::default();
    let mut init_false: FxHashSet<GroundAtom> = FxHashSet::default();
    let mut uncertain: FxHashSet<FluentId> = FxHashSet::default();
    let mut clauses: Vec<Clause> = Vec::new();
    let mut initial_constraints: Vec<InitialConstraint> = Vec::new();
    for i in &model.init {
        match i {
            MInit::Known(a, true) if g.is_static[a.0 as usize] => {
                if g.static_true.insert(a.clone()) {
                    g.add_fact(a);
                }
            }
            MInit::Known(a, true) => {
                let id = g.intern(a.clone());
                init_true.insert(id);
            }
            MInit::Known(a, false) => {
                init_false.insert(a.clone());
            }
            MInit::Unknown(a) => {
                let id = g.intern(a.clone());
                uncertain.insert(id);
            }
            MInit::OneOf(alts) | MInit::Or(alts) => {
                let mut literals = Vec::new();
                let mut conjunctions = Vec::new();
                for alt in alts {
                    let mut conjunction = Vec::new();
                    for (a, positive) in alt {
                        let id = g.intern(a.clone());
                        uncertain.insert(id);
                        conjunction.push(Literal {
                            fluent: id,
                            positive: *positive,
                        });
                    }
                    literals.extend(conjunction.iter().copied());
                    conjunctions.push(conjunction);
                }
                // Not a clause, but it still says which initial worlds exist.
                if matches!(i, MInit::OneOf(_)) && alts.iter().any(|a| a.len() != 1) {
                    initial_constraints.push(InitialConstraint::ExactlyOne(conjunctions));
                }
                if alts.iter().all(|a| a.len() == 1) {
                    let kind = if matches!(i, MInit::OneOf(_)) {
                        ClauseKind::ExactlyOne
                    } else {
                        ClauseKind::AtLeastOne
                    };
                    clauses.push(Clause {
                        literals,
                        kind,
                        validity: None,
                    });
                }
            }
        }
    }
    // Multi-valued state variables: exactly one value holds.
    for v in model.variables.iter().filter(|v| !v.observation) {
        let params: Vec<u32> = (0..v.scope.params as u32).collect();
        let mut binding = vec![UNBOUND; v.scope.vars.len()];
        let mut groups: Vec<Vec<GroundAtom>> = Vec::new();
        let _ = for_each_assignment::<()>(&params, &v.scope, &mut binding, &mut |b| {
            let mut atoms = Vec::new();
            g.atoms_of(&v.values, &v.scope, b, &mut atoms);
            groups.push(atoms);
            Ok(())
        });
        for atoms in groups {
            let ids: Vec<FluentId> = atoms.into_iter().map(|a| g.intern(a)).collect();
            let unknown: Vec<FluentId> = ids
                .iter()
                .copied()
                .filter(|id| !init_true.contains(id))
                .collect();
            uncertain.extend(unknown);
            if ids.len() > 1 {
                clauses.push(Clause {
                    literals: ids.into_iter().map(Literal::pos).collect(),
                    kind: ClauseKind::ExactlyOne,
                    validity: None,
                });
            }
        }
    }
    // Non-inertial atoms start unknown and may always be true.
    let mut non_inertial: Vec<FluentId> = Vec::new();
    for (scope, atom) in &model.non_inertial {
        let vars: Vec<u32> = (0..scope.vars.len() as u32).collect();
        let mut binding = vec![UNBOUND; scope.vars.len()];
        let mut atoms = Vec::new();
        let _ = for_each_assignment::<()>(&vars, scope, &mut binding, &mut |b| {
            let mut args = Vec::new();
            bound_args(atom, b, &mut args);
            atoms.push((atom.predicate, args));
            Ok(())
        });
        non_inertial.extend(atoms.into_iter().map(|a| g.intern(a)));
    }

    // Relaxed reachability over actions, events and rules.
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
    let accepted = g.reach(&schemas);
    if let Some(s) = stopped(&g, accepted.iter().map(Vec::len).sum()) {
        return Err(s);
    }

    // Build the ground operators.
    let mut actions = Vec::new();
    let mut events = Vec::new();
    let mut rules = Vec::new();
    let mut action_sigs = Vec::new();
    let mut event_sigs = Vec::new();
    let mut resource_ids: FxHashMap<String, u32> = FxHashMap::default();
    let n_actions = model.actions.len();
    for (si, schema) in model.actions.iter().chain(&model.events).enumerate() {
        for params in &accepted[si] {
            if g.out_of_budget() {
                return Err(stopped(&g, actions.len() + events.len()).expect("stopped"));
            }
            let mut binding = params.clone();
            binding.resize(schema.scope.vars.len(), UNBOUND);
            let Ok(pre) = g.dnf(&schema.precondition, &schema.scope, &mut binding, true) else {
                diagnostics.push(too_large(
                    model,
                    &format!("the precondition of `{}`", schema.name),
                ));
                return Ok(None);
            };
            if pre.is_empty() {
                continue;
            }
            let Ok(outs) = g.outcomes(&schema.effect, &schema.scope, &mut binding) else {
                diagnostics.push(too_large(
                    model,
                    &format!("the effect of `{}`", schema.name),
                ));
                return Ok(None);
            };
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
            let sig = GroundOperator {
                schema: SchemaId(si as u32),
                args: params.iter().map(|&o| ObjectId(o)).collect(),
            };
            if si >= n_actions {
                event_sigs.push(sig);
                events.push(Event {
                    name,
                    precondition,
                    outcomes,
                });
                continue;
            }
            let mut observes = Vec::new();
            for f in &schema.observe {
                g.observed(f, &schema.scope, &mut binding, &mut observes);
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
            action_sigs.push(sig);
            actions.push(Action {
                name,
                precondition,
                outcomes,
                observes,
                resources,
            });
        }
    }
    for (ri, r) in model.rules.iter().enumerate() {
        for params in &accepted[model.actions.len() + model.events.len() + ri] {
            if g.out_of_budget() {
                let built = actions.len() + events.len() + rules.len();
                return Err(stopped(&g, built).expect("stopped"));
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
    let mut scope = model.goal.0.clone();
    let mut binding = vec![UNBOUND; scope.vars.len()];
    let Ok(goal) = g.dnf(&model.goal.1, &scope, &mut binding, true) else {
        diagnostics.push(too_large(model, "the goal"));
        return Ok(None);
    };
    scope.vars.clear();
    if goal.is_empty() {
        diagnostics.push(Diagnostic::file(
            Code::UnreachableGoal,
            model.problem_name.clone(),
            "the goal can never hold: it needs atoms no action can make true",
        ));
    }

    // Assemble the task.
    g.stopped
        .set(g.stopped.get().or_else(|| budget.exhausted()));
    if let Some(s) = stopped(&g, actions.len() + events.len() + rules.len()) {
        return Err(s);
    }
    let names: Vec<String> = g
        .fluent_atoms
        .iter()
        .map(|(p, a)| model.atom_name(*p, a))
        .collect();
    let n = names.len();
    let mut task = Task::new(model.problem_name.clone(), names);
    let ni: FxHashSet<FluentId> = non_inertial.iter().copied().collect();
    for i in 0..n {
        let id = FluentId(i as u32);
        if init_true.contains(&id) {
            task.initial.set(Literal::pos(id));
        } else if init_false.contains(&g.fluent_atoms[i])
            || !(uncertain.contains(&id) || ni.contains(&id))
        {
            task.initial.set(Literal::neg(id));
        }
    }
    task.actions = actions;
    task.events = events;
    task.rules = rules;
    // Duplicate constraints (`(or a b)` and `(or b a)`) would each cost a validity fluent.
    for c in &mut clauses {
        c.literals.sort();
        c.literals.dedup();
    }
    let mut seen_clauses = FxHashSet::default();
    clauses.retain(|c| seen_clauses.insert((c.literals.clone(), c.kind == ClauseKind::ExactlyOne)));
    task.clauses = clauses;
    task.initial_constraints = initial_constraints;
    task.non_inertial = non_inertial;
    task.partial_observability = model.partial_observability;
    task.approximate = model.approximate_sensing;
    task.goal = Grounder::condition(goal);
    task.signature = Signature {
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
                FluentOrigin::Atom(epicycle_task::GroundAtom {
                    predicate: PredicateId(*p),
                    args: args.iter().map(|&o| ObjectId(o)).collect(),
                })
            })
            .collect(),
        actions: action_sigs,
        events: event_sigs,
    };
    if let Err(e) = task.finalize() {
        diagnostics.push(
            Diagnostic::file(
                Code::InconsistentInitialState,
                model.problem_name.clone(),
                e.to_string(),
            )
            .help("check the `oneof`/`or` constraints and the rules against the known facts"),
        );
        return Ok(None);
    }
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
