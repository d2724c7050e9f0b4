//! The explicit search: best-first over the knowledge-state graph, labelled with fixpoints.
//!
//! It expands states best-first by h-add on the all-outcomes determinisation, never expanding a
//! state the relaxation proves to be a dead end. Every so often (whenever the explicit graph has
//! grown by a quarter, and when the frontier is empty) it labels the graph built so far with the
//! fixpoints of [`label`]: strong (acyclic, least worst-case steps), strong cyclic with
//! fairness, or weak. It stops as soon as the initial state is solved for the requested
//! guarantee; under `auto` it keeps looking for a strong plan for a while after finding a
//! strong cyclic one. Complete, and optimal with `optimal`: the engine for `--optimal`, strong
//! and weak requests, and (without pruning) the re-proof.

use super::engine::{Engine, Proves, UnsolvableIs};
use super::graph::StateIndex;
use super::{label, Request, Search, SearchConfig, SolveOutcome, SolveResult, Tuning};
use crate::heuristics::INFINITE;
use crate::plan::Guarantee;
use epicycle_task::{Budget, Task};

/// The explicit best-first search with fixpoint labelling.
pub struct Explicit;

impl Engine for Explicit {
    fn name(&self) -> &'static str {
        "explicit"
    }

    fn proves(&self) -> Proves {
        Proves {
            guarantees: &[Guarantee::Strong, Guarantee::StrongCyclic, Guarantee::Weak],
            unsolvable: UnsolvableIs::KnowledgeLevel,
        }
    }

    fn run(
        &self,
        task: &Task,
        config: &SearchConfig,
        budget: &Budget,
        tuning: &Tuning,
    ) -> SolveResult {
        Search::new(task, config, budget, tuning, true).run(Search::run_explicit)
    }
}

impl Search<'_> {
    /// Explores the graph best-first and labels it with fixpoints: complete, and optimal with
    /// `optimal`; used for strong and weak requests.
    pub(super) fn run_explicit(&mut self, init: StateIndex) -> SolveOutcome {
        let every = self.tuning.label_every;
        let mut next_label = every;
        let mut found: Option<(Guarantee, label::Labels)> = None;
        let mut found_at = 0usize;
        // How long the last labelling took: a labelling cannot be interrupted, and its cost
        // grows with the graph, so one that would not end before the budget is not started.
        let mut last_labelling = std::time::Duration::ZERO;
        loop {
            if self.out_of_budget() {
                let limited = self.meter.outcome();
                break found.map_or(limited, |(g, l)| {
                    SolveOutcome::Solved(self.extract(init, g, &l))
                });
            }
            let exhausted = self.open_is_empty();
            if exhausted || (!self.config.optimal && self.stats.expanded >= next_label) {
                let left = self.meter.budget().remaining();
                if !exhausted && found.is_none() && left.is_some_and(|l| l < 2 * last_labelling) {
                    break SolveOutcome::Timeout;
                }
                let labelling_start = self.meter.elapsed();
                next_label = (self.stats.expanded * 5 / 4).max(self.stats.expanded + every);
                self.stats.labellings += 1;
                let strong = label::strong(&self.graph);
                if strong.solved[init as usize] {
                    break SolveOutcome::Solved(self.extract(init, Guarantee::Strong, &strong));
                }
                match self.config.request {
                    Request::Exactly(Guarantee::Strong) => {}
                    Request::Exactly(Guarantee::Weak) => {
                        let weak = label::weak(&self.graph);
                        if weak.solved[init as usize] {
                            break SolveOutcome::Solved(self.extract(init, Guarantee::Weak, &weak));
                        }
                    }
                    Request::Exactly(Guarantee::StrongCyclic) | Request::Auto => {
                        if found.is_none() {
                            let cyclic = label::strong_cyclic(&self.graph);
                            if cyclic.solved[init as usize] {
                                found = Some((Guarantee::StrongCyclic, cyclic));
                                found_at = self.stats.expanded.max(1);
                            }
                        }
                        if found.is_some() {
                            // Keep looking for a strong plan for a while under `auto`.
                            let done_looking = self.config.request != Request::Auto
                                || exhausted
                                || (!self.config.optimal
                                    && self.stats.expanded
                                        >= 2 * found_at + self.tuning.strong_extra_expansions);
                            if done_looking {
                                self.stats.strong_impossible = exhausted && !self.incomplete;
                                let (g, l) = found.take().expect("found");
                                break SolveOutcome::Solved(self.extract(init, g, &l));
                            }
                        }
                    }
                }
                last_labelling = self.meter.elapsed().saturating_sub(labelling_start);
                if exhausted {
                    break if self.incomplete {
                        SolveOutcome::Incomplete
                    } else {
                        SolveOutcome::Unsolvable
                    };
                }
            }
            let Some(s) = self.pop_open() else {
                continue;
            };
            if self.graph.info[s as usize].expanded || self.evaluate(s) == INFINITE {
                continue;
            }
            self.expand(s);
        }
    }
}
