//! Declared state constraints: PDDL3's `(always ψ)`.
//!
//! The meaning (docs/language.md, "State constraints"): ψ holds in every state of every run the
//! plan allows, in every initial world. The robot's own steps must guarantee it; a change the
//! robot does not cause (the drift of a non-inertial fluent, an exogenous event, a teammate) is
//! assumed to respect it too, so such a change never breaks ψ.
//!
//! At the knowledge level a step is taken only where ψ is *known* to hold after it, in every
//! outcome, on the state the step's own effects and the causal rules give (non-inertial fluents
//! keep their values there: their drift comes after and is not the robot's doing). A step that
//! changes no fluent ψ reads keeps ψ as it was: by induction from the initial state it held in
//! every world, and still does. The 3-valued check may reject a step that is in fact safe (ψ
//! unknown although it holds in every world), so exhausting the knowledge states proves nothing
//! on a task with constraints unless its states are always fully known
//! ([`Task::constraints_are_decided`]).

use crate::ids::{ActionId, FluentId, Literal, Truth};
use crate::state::KnowledgeState;
use crate::task::{Condition, InitialConstraint, Task};

/// A declared state constraint `(always ψ)`, ψ ground to a DNF.
#[derive(Clone, Debug, PartialEq, Eq, Hash)]
pub struct StateConstraint {
    /// ψ printed as PDDL, for messages.
    pub name: String,
    /// ψ.
    pub condition: Condition,
}

/// Why a step breaks (or may break) a state constraint.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct ConstraintRejection {
    /// The index of the constraint in [`Task::constraints`].
    pub constraint: usize,
    /// True when ψ is known false after the step in some outcome (it certainly breaks it in
    /// the worlds of that outcome); false when ψ is only not known to hold.
    pub known_false: bool,
}

/// At most this many fluents of ψ unknown initially are enumerated to decide whether every
/// initial world satisfies it; beyond, the answer is [`Truth::Unknown`].
const MAX_INITIAL_SPLIT: usize = 12;

impl Task {
    /// Returns whether `step` respects every state constraint when taken in `state` (which is
    /// assumed to satisfy them in every world), or the first constraint it may break.
    pub fn step_respects_constraints(
        &self,
        state: &KnowledgeState,
        step: &[ActionId],
    ) -> Result<(), ConstraintRejection> {
        if self.constraints.is_empty() {
            return Ok(());
        }
        let writes = self.writes_of(step);
        let mut own: Option<Vec<KnowledgeState>> = None;
        for (i, c) in self.constraints.iter().enumerate() {
            let reads: Vec<FluentId> = c.condition.literals().map(|l| l.fluent).collect();
            if !reads.iter().any(|f| writes[f.index()]) {
                continue; // Nothing ψ reads changes: ψ holds as before.
            }
            let outcomes = own.get_or_insert_with(|| self.own_outcomes(state, step));
            for s in outcomes.iter() {
                if c.condition.known_in(s) {
                    continue;
                }
                // Every fluent ψ reads keeps its value in every world: ψ holds as before.
                let unchanged = reads.iter().all(|&f| {
                    !writes[f.index()]
                        || (state.truth(f) != Truth::Unknown && state.truth(f) == s.truth(f))
                });
                if !unchanged {
                    return Err(ConstraintRejection {
                        constraint: i,
                        known_false: c.condition.known_false_in(s),
                    });
                }
            }
        }
        Ok(())
    }

    /// Returns whether every initial world satisfies every state constraint: `True` when it is
    /// proved, `False` when some constraint is known false in the initial state (every world
    /// violates it), `Unknown` otherwise.
    pub fn initial_respects_constraints(&self) -> Truth {
        let mut all = Truth::True;
        for c in &self.constraints {
            match self.initial_truth(&c.condition) {
                Truth::False => return Truth::False,
                Truth::Unknown => all = Truth::Unknown,
                Truth::True => {}
            }
        }
        all
    }

    /// Returns whether the knowledge level decides every state constraint exactly: the task has
    /// none, or its states are always fully known (nothing unknown initially, no non-inertial
    /// fluent, every `oneof` outcome observed), so that ψ is never merely unknown and a
    /// rejected step certainly breaks it.
    pub fn constraints_are_decided(&self) -> bool {
        self.constraints.is_empty()
            || (self.initial.known_count() == self.fluent_count()
                && self.non_inertial.is_empty()
                && !(self.partial_observability
                    && self.actions.iter().any(|a| a.outcomes.len() > 1)))
    }

    /// For each fluent, whether `step` may change it: its actions' effect literals in any
    /// outcome, and, through the causal rules, every literal of a rule whose condition reads a
    /// fluent that may change.
    fn writes_of(&self, step: &[ActionId]) -> Vec<bool> {
        let mut writes = vec![false; self.fluent_count()];
        for &a in step {
            for o in &self.action(a).outcomes {
                for e in &o.effects {
                    for l in &e.literals {
                        writes[l.fluent.index()] = true;
                    }
                }
            }
        }
        loop {
            let mut changed = false;
            for r in &self.rules {
                if r.condition.iter().any(|l| writes[l.fluent.index()]) {
                    for l in &r.literals {
                        changed |= !std::mem::replace(&mut writes[l.fluent.index()], true);
                    }
                }
            }
            if !changed {
                return writes;
            }
        }
    }

    /// The states the step's own effects and the rules give from `state`, one per consistent
    /// combination of `oneof` outcomes, with the non-inertial fluents kept (their drift is not
    /// the robot's doing).
    fn own_outcomes(&self, state: &KnowledgeState, step: &[ActionId]) -> Vec<KnowledgeState> {
        let counts: Vec<usize> = step
            .iter()
            .map(|&a| self.action(a).outcomes.len())
            .collect();
        let mut out = Vec::new();
        let mut choice = vec![0usize; step.len()];
        loop {
            if let Some(s) = self.apply_effects(state, step, &choice, false) {
                out.push(s);
            }
            if !crate::successor::next_combination(&mut choice, &counts) {
                return out;
            }
        }
    }

    /// Whether ψ holds in every initial world: known in the initial state, or every assignment
    /// of its unknown fluents that falsifies it contradicts what the initial state knows, the
    /// `:init` constraints or the rules.
    fn initial_truth(&self, psi: &Condition) -> Truth {
        if psi.known_in(&self.initial) {
            return Truth::True;
        }
        if psi.known_false_in(&self.initial) {
            return Truth::False;
        }
        let mut open: Vec<FluentId> = psi
            .literals()
            .map(|l| l.fluent)
            .filter(|&f| self.initial.is_unknown(f))
            .collect();
        open.sort();
        open.dedup();
        if open.len() > MAX_INITIAL_SPLIT {
            return Truth::Unknown;
        }
        for bits in 0u32..(1 << open.len()) {
            let mut world = self.initial.clone();
            for (k, &f) in open.iter().enumerate() {
                world.set(Literal {
                    fluent: f,
                    positive: bits >> k & 1 == 1,
                });
            }
            if psi.known_in(&world) {
                continue;
            }
            let refuted = !self.close(&mut world, None)
                || self
                    .initial_constraints
                    .iter()
                    .any(|c| violated_in(c, &world));
            if !refuted {
                return Truth::Unknown;
            }
        }
        Truth::True
    }
}

/// Returns whether `c` fails in every world of `state`.
fn violated_in(c: &InitialConstraint, state: &KnowledgeState) -> bool {
    match c {
        InitialConstraint::AtLeastOne(literals) => {
            literals.iter().all(|&l| state.knows(l.negated()))
        }
        InitialConstraint::ExactlyOne(alternatives) => {
            let surely = alternatives
                .iter()
                .filter(|a| a.iter().all(|&l| state.knows(l)))
                .count();
            let possible = alternatives
                .iter()
                .filter(|a| a.iter().all(|&l| !state.knows(l.negated())))
                .count();
            surely > 1 || possible == 0
        }
    }
}
