//! Re-proving an `unsolvable` answer: the explicit search over full knowledge states with no
//! heuristic at all (every state's value is 0, so nothing is pruned as a dead end and states
//! are expanded breadth-first), labelled with the same fixpoints, until the reachable graph is
//! exhausted or the budget ends. It shares the successor function with the search, not the
//! relaxation, the dead-end learning, the partial states or the policy search.

use super::engine::{Engine, Proves, UnsolvableIs};
use super::{cases, portfolio, Request, Search, SearchConfig, SolveOutcome, SolveResult, Tuning};
use crate::plan::{Guarantee, Plan};
use epicycle_task::{Budget, Task};
use std::time::Duration;

/// The re-proof: the explicit search without heuristic pruning (see the module's doc). Not in
/// the solving portfolio: the CLI runs it on an `unsolvable` answer ([`portfolio::REPROOF`]).
pub struct Certify;

impl Engine for Certify {
    fn name(&self) -> &'static str {
        "certify"
    }

    fn proves(&self) -> Proves {
        Proves {
            guarantees: &[Guarantee::Strong, Guarantee::StrongCyclic, Guarantee::Weak],
            unsolvable: UnsolvableIs::KnowledgeLevel,
        }
    }

    /// Searches for a plan of exactly the requested guarantee (`auto`: strong cyclic), over
    /// full states, with no pruning.
    fn run(
        &self,
        task: &Task,
        config: &SearchConfig,
        budget: &Budget,
        tuning: &Tuning,
    ) -> SolveResult {
        let guarantee = match config.request {
            Request::Auto => Guarantee::StrongCyclic,
            Request::Exactly(g) => g,
        };
        let config = SearchConfig {
            request: Request::Exactly(guarantee),
            optimal: false,
            max_parallel: config.max_parallel,
            budget: budget.clone(),
            progress: None,
            partial_states: false,
        };
        let mut search = Search::new(task, &config, budget, tuning, true);
        search.no_pruning = true;
        let mut result = search.run(Search::run_explicit);
        result.stats.engine = self.name();
        result
    }
}

/// What the re-proof found.
#[derive(Clone, Debug)]
pub enum Certificate {
    /// The whole reachable graph of this many knowledge states holds no plan of the guarantee.
    Reproved {
        /// Knowledge states in the exhausted graph.
        states: usize,
    },
    /// No verdict (a limit, or the knowledge level is not exact for the task).
    NotReproved {
        /// Why.
        reason: String,
    },
    /// The exhaustive search found a plan: the `unsolvable` answer was wrong.
    Disagreement {
        /// The plan found.
        plan: Plan,
    },
}

/// Re-proves that `task` has no plan of the guarantee `request` asks for (`auto`: no strong
/// cyclic plan), within `config`'s budget, or a `share` of it from now. `config` also gives
/// the step width.
pub fn certify(task: &Task, config: &SearchConfig, share: Option<Duration>) -> Certificate {
    // s7-constraints: no run at all satisfies a state constraint the initial state breaks.
    if task.initial_respects_constraints() == epicycle_task::Truth::False {
        return Certificate::Reproved { states: 0 };
    }
    let budget = match share {
        Some(share) => config.budget.share(share),
        None => config.budget.clone(),
    };
    let result = portfolio::REPROOF
        .engine
        .run(task, config, &budget, &Tuning::default());
    let states = result.stats.states;
    match result.outcome {
        SolveOutcome::Solved(plan) => Certificate::Disagreement { plan },
        SolveOutcome::Unsolvable if task.approximate => Certificate::NotReproved {
            reason: "the task approximates a sensing model".into(),
        },
        SolveOutcome::Unsolvable if !task.constraints_are_decided() => Certificate::NotReproved {
            reason: "a step was rejected where a state constraint is unknown".into(), // s7-constraints
        },
        SolveOutcome::Unsolvable
            if cases::has_unknowns(task) && !cases::knowledge_is_exact(task) =>
        {
            Certificate::NotReproved {
                reason: format!(
                    "no plan over {states} knowledge states, but the knowledge level is not \
                     exact for this task (a plan may need reasoning by cases)"
                ),
            }
        }
        SolveOutcome::Unsolvable => Certificate::Reproved { states },
        SolveOutcome::Incomplete => Certificate::NotReproved {
            reason: "the steps were not all enumerated".into(),
        },
        SolveOutcome::Timeout => Certificate::NotReproved {
            reason: format!("the time ran out after {states} states"),
        },
        SolveOutcome::OutOfMemory => Certificate::NotReproved {
            reason: format!("the memory limit was reached after {states} states"),
        },
        SolveOutcome::Cancelled => Certificate::NotReproved {
            reason: format!("cancelled after {states} states"),
        },
    }
}
