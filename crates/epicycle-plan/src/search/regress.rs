//! Regression through a step, and the knowledge a target asks for: what the partial-state
//! engines (`partial.rs`, `contingent.rs`) build their nodes from.

use super::graph::StateIndex;
use super::partial::Target;
use super::Search;
use epicycle_task::{ActionId, KnowledgeState, Literal};

impl Search<'_> {
    /// The knowledge a target asks for: a node's partial state, or the goal's literals.
    pub(super) fn target_state(&self, target: Target) -> KnowledgeState {
        match target {
            Target::Node(r) => self.graph.state(r).to_state(),
            Target::Goal(c) => self.goal_literals(c),
        }
    }

    /// The literals of the first goal disjunct goal state `c` knows.
    pub(super) fn goal_literals(&self, c: StateIndex) -> KnowledgeState {
        let state = &self.graph.state(c);
        let mut out = KnowledgeState::unknown(self.task.fluent_count());
        if let Some(d) = self
            .task
            .goal
            .disjuncts
            .iter()
            .find(|d| d.literals.iter().all(|&l| state.knows(l)))
        {
            for &l in &d.literals {
                out.set(l);
            }
        }
        out
    }

    /// Regresses `target` through outcome `j` of transition `t` of `x`: what a state must know,
    /// of what `x` knows, for the step to be applicable and for that outcome to know `target`.
    pub(super) fn regress(
        &self,
        target: &KnowledgeState,
        x: StateIndex,
        t: u32,
        j: usize,
    ) -> KnowledgeState {
        let xs = &self.graph.state(x);
        let tr = &self.graph.info[x as usize].transitions[t as usize];
        let outcome = &tr.outcomes[j];
        let mut out = KnowledgeState::unknown(self.task.fluent_count());
        let keep = |out: &mut KnowledgeState, l: Literal| {
            for v in [l, l.negated()] {
                if xs.knows(v) {
                    out.set(v);
                }
            }
        };
        for &a in tr.step.iter() {
            let pre = &self.task.action(a).precondition;
            if let Some(d) = pre
                .disjuncts
                .iter()
                .find(|d| d.literals.iter().all(|&l| xs.knows(l)))
            {
                for &l in &d.literals {
                    out.set(l);
                }
            }
        }
        for l in target.literals() {
            if outcome.observed.iter().any(|o| o.fluent == l.fluent) {
                continue; // the observation tells it
            }
            let mut made_true = false;
            for (i, &a) in tr.step.iter().enumerate() {
                let o = outcome.choices.get(i).map_or(0, |&o| o as usize);
                for eff in &self.task.action(a).outcomes[o].effects {
                    if !eff.literals.iter().any(|m| m.fluent == l.fluent) {
                        continue;
                    }
                    if eff.condition.is_empty() {
                        made_true |= eff.literals.contains(&l);
                    } else {
                        // Whether it fires must be known as it was in `x`.
                        for &c in &eff.condition {
                            keep(&mut out, c);
                        }
                    }
                }
            }
            if !made_true {
                keep(&mut out, l);
            }
        }
        out
    }

    /// The transition of `step` at `s`, generating it if needed.
    pub(super) fn transition_for(&mut self, s: StateIndex, step: &[ActionId]) -> Option<u32> {
        self.expand_lazily(s);
        let info = &self.graph.info[s as usize];
        if let Some(t) = info.transitions.iter().position(|tr| *tr.step == *step) {
            return Some(t as u32);
        }
        let lazy = info.lazy.as_ref()?;
        let k = (0..lazy.len()).find(|&k| lazy.step(k) == step)?;
        self.materialize(s, k)
    }
}
