//! The grounder's working state: the fluents found so far, the facts to match bindings
//! against, and the budget.

use super::expand::{bound_args, for_each_assignment, AtomValue, Dnf};
use super::GroundStopped;
use crate::model::{GroundAtom, MEffect, MFormula, Scope};
use epicycle_task::{Budget, Condition, Conjunction, Exhausted, FluentId};
use rustc_hash::{FxHashMap, FxHashSet};
use std::cell::Cell;

/// Steps between two looks at the budget: a clock read every 256 bindings is cheap.
const CHECK_EVERY: u32 = 256;

/// What grounding has found so far, and its budget.
pub(crate) struct Grounder {
    pub(super) is_static: Vec<bool>,
    pub(super) static_true: FxHashSet<GroundAtom>,
    pub(super) fluents: FxHashMap<GroundAtom, FluentId>,
    pub(super) fluent_atoms: Vec<GroundAtom>,
    /// Per predicate, the atoms that may hold (static true ones and reachable fluents).
    pub(super) by_pred: Vec<Vec<Vec<u32>>>,
    /// (predicate, argument position, object) → indices into `by_pred[predicate]`.
    pub(super) fact_index: FxHashMap<(u32, u32, u32), Vec<u32>>,
    pub(super) no_facts: Vec<u32>,
    pub(super) scratch: Vec<u32>,
    pub(super) budget: Budget,
    pub(super) steps: Cell<u64>,
    pub(super) stopped: Cell<Option<Exhausted>>,
}

impl Grounder {
    /// Starts grounding with `is_static` telling the static predicates.
    pub(super) fn new(is_static: Vec<bool>, budget: &Budget) -> Self {
        let predicates = is_static.len();
        Grounder {
            is_static,
            static_true: FxHashSet::default(),
            fluents: FxHashMap::default(),
            fluent_atoms: Vec::new(),
            by_pred: vec![Vec::new(); predicates],
            fact_index: FxHashMap::default(),
            no_facts: Vec::new(),
            scratch: Vec::new(),
            budget: budget.clone(),
            steps: Cell::new(0),
            stopped: Cell::new(budget.exhausted()),
        }
    }

    /// The stop report once the budget ran out, with `bindings` operators built or accepted.
    pub(super) fn stopped_at(&self, bindings: usize) -> Option<GroundStopped> {
        self.stopped.get().map(|reason| GroundStopped {
            reason,
            fluents: self.fluent_atoms.len(),
            bindings,
            steps: self.steps.get(),
        })
    }

    /// Counts a step; every [`CHECK_EVERY`] steps looks at the budget. Once it ran out, stays
    /// out: every loop that asks unwinds.
    #[track_caller] // `solve --stats` names the loop that checked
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
    pub(super) fn add_fact(&mut self, atom: &GroundAtom) {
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

    /// Returns the fluent id of `a` under `binding`, adding it if new.
    pub(crate) fn intern_bound(&mut self, a: &crate::model::MAtom, binding: &[u32]) -> FluentId {
        let mut args = Vec::new();
        bound_args(a, binding, &mut args);
        self.intern((a.predicate, args))
    }

    /// Appends the atoms `e` can make true under `binding`.
    pub(super) fn atoms_of(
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

    /// Appends the fluents `f` mentions under `binding`: what observing it observes.
    pub(super) fn observed(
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
    pub(super) fn sensing(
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

    /// Turns a DNF into a [`Condition`].
    pub(super) fn condition(dnf: Dnf) -> Condition {
        Condition {
            disjuncts: dnf
                .into_iter()
                .map(|literals| Conjunction { literals })
                .collect(),
        }
    }
}
