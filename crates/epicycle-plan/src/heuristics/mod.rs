//! Heuristic estimates for the search, behind the [`Heuristic`] seam.
//!
//! The engines evaluate states only through [`Heuristic`]; which heuristic they get is
//! [`crate::search::Tuning::heuristic`]. To add one (a landmark or pattern heuristic), implement
//! the trait in a new file here and point `Tuning::heuristic` at a constructor: no engine
//! changes. Its dead ends ([`INFINITE`]) must be real: the engines prune them and their
//! `unsolvable` answers rely on it.

mod effect_groups;
mod groups;
mod hadd;
mod mutex;
mod queue;
mod relaxation;
mod sensing;

pub use hadd::{add_costs, AdditiveHeuristic, Estimate, Work, INFINITE, MAX_FINITE};
pub use mutex::MutexGroups;

use epicycle_task::{ActionId, Budget, KnowledgeState, Literal, Task};

/// A forbidden state–action pair learned from dead ends, as a heuristic may respect it: the
/// action needs one of the literals (with none, it is never taken).
pub type Requirement = (ActionId, Vec<Literal>);

/// Builds a heuristic for a task.
pub type MakeHeuristic = fn(&Task) -> Box<dyn Heuristic>;

/// A state evaluator for the engines.
pub trait Heuristic: Send {
    /// The estimate of `state`: [`INFINITE`] only when no plan of any guarantee passes through
    /// it (a dead end), else at most [`MAX_FINITE`].
    fn evaluate(&mut self, state: &KnowledgeState) -> u32;

    /// Both estimates the policy engines use: `add` (as [`Heuristic::evaluate`]) and `ff`, the
    /// value they order by; puts the helpful actions (tried first) in `helpful`, sorted. The
    /// default has no helpful actions and gives the same value twice.
    fn evaluate_helpful(
        &mut self,
        state: &KnowledgeState,
        helpful: &mut Vec<ActionId>,
    ) -> Estimate {
        helpful.clear();
        let h = self.evaluate(state);
        Estimate { add: h, ff: h }
    }

    /// Generalises a dead end: a part of `state` such that every state knowing it is a dead
    /// end, or `None` (the default: no generalisation, so nothing is learned). `mutex` holds
    /// at-most-one groups, given only where every reachable state is fully known.
    fn generalize_dead_end(
        &mut self,
        state: &KnowledgeState,
        mutex: Option<&MutexGroups>,
    ) -> Option<KnowledgeState> {
        let _ = (state, mutex);
        None
    }

    // The generalisation runs one relaxed exploration per literal (seconds on wide
    // states): it looks at the budget between them and learns nothing once it ran out.
    /// [`Heuristic::generalize_dead_end`] within `budget`: `None` (nothing learned, which is
    /// sound) once it runs out. The default does not look at it.
    fn generalize_dead_end_within(
        &mut self,
        state: &KnowledgeState,
        mutex: Option<&MutexGroups>,
        budget: &Budget,
    ) -> Option<KnowledgeState> {
        let _ = budget;
        self.generalize_dead_end(state, mutex)
    }

    /// Takes the forbidden pairs learned so far (all of them, the newest last) into account,
    /// so that estimates route around them. Only called where every reachable state is fully
    /// known (not knowing a literal's complement then means knowing the literal). The default
    /// ignores them, which is sound: they only ever make estimates larger.
    fn learn_forbidden(&mut self, task: &Task, forbidden: &[Requirement]) {
        let _ = (task, forbidden);
    }
}

// The budget-free form lives here: hadd.rs is at its 600-line limit.
impl AdditiveHeuristic {
    /// [`AdditiveHeuristic::generalize_dead_end_within`] with no budget.
    pub fn generalize_dead_end(
        &mut self,
        state: &KnowledgeState,
        mutex: Option<&MutexGroups>,
    ) -> Option<KnowledgeState> {
        self.generalize_dead_end_within(state, mutex, &Budget::unlimited())
    }
}

impl Heuristic for AdditiveHeuristic {
    fn evaluate(&mut self, state: &KnowledgeState) -> u32 {
        AdditiveHeuristic::evaluate(self, state)
    }

    fn evaluate_helpful(
        &mut self,
        state: &KnowledgeState,
        helpful: &mut Vec<ActionId>,
    ) -> Estimate {
        AdditiveHeuristic::evaluate_helpful(self, state, helpful)
    }

    fn generalize_dead_end(
        &mut self,
        state: &KnowledgeState,
        mutex: Option<&MutexGroups>,
    ) -> Option<KnowledgeState> {
        AdditiveHeuristic::generalize_dead_end(self, state, mutex)
    }

    fn generalize_dead_end_within(
        &mut self,
        state: &KnowledgeState,
        mutex: Option<&MutexGroups>,
        budget: &Budget,
    ) -> Option<KnowledgeState> {
        AdditiveHeuristic::generalize_dead_end_within(self, state, mutex, budget)
    }

    /// Rebuilds the relaxation with the pairs as extra preconditions
    /// ([`AdditiveHeuristic::restricted`]).
    fn learn_forbidden(&mut self, task: &Task, forbidden: &[Requirement]) {
        *self = AdditiveHeuristic::restricted(task, forbidden);
    }
}

#[cfg(test)]
mod groups_tests;
