//! The portfolio: which engines exist, in which order they run, when, and with what share of
//! the budget. Read [`PORTFOLIO`] top to bottom; [`solve_with`] does what it says.
//!
//! The knowledge-level engines (the `Instead` slots) are alternatives: the first whose
//! condition holds runs, and no other of them. The depth-first search is a second strategy: it
//! runs after one of them gave up or used its share of the time. The by-cases search is a
//! fallback: it runs after them when they found no plan (`unsolvable` or `incomplete`) and the
//! task qualifies. The engine whose answer is returned is named in [`SearchStats::engine`];
//! every engine that ran is in [`SearchStats::runs`].
//!
//! What an answer means for the task follows from the answering engine's [`Proves`]: an
//! `unsolvable` that is a proof over knowledge states only becomes `incomplete` where the
//! knowledge level is not exact for the task, and an approximated task (a sensing model
//! compiled away) never gets `unsolvable`.
//!
//! [`Proves`]: super::Proves

use super::by_cases::ByCases;
use super::certify::Certify;
use super::contingent::AndOr;
use super::depth_first::DepthFirst;
use super::engine::{Engine, EngineRun, RunEnd, UnsolvableIs};
use super::explicit::Explicit;
use super::partial::PartialPolicy;
use super::policy::Policy;
use super::{
    cases, states_fully_known, Request, SearchConfig, SearchStats, SolveOutcome, SolveResult,
    Tuning,
};
use crate::plan::Guarantee;
use epicycle_task::{Budget, Task, Truth};
use std::time::Duration;

/// When a slot runs.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Runs {
    /// If no earlier slot ran and the condition holds.
    Instead,
    /// If an earlier slot ran and found no plan (`unsolvable` or `incomplete`), and the
    /// condition holds; its answer replaces the earlier one.
    AfterNoPlan,
    /// If an earlier slot ran and gave up (`incomplete`) or ran out of its share of the time
    /// while the run has time left, and the condition holds; its answer replaces the earlier
    /// one.
    AfterGiveUp,
}

/// The time a slot may spend.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Share {
    /// What is left of the run's budget.
    Rest,
    /// `factor` times the time the search took, clamped to `min..=max`, and within what is
    /// left.
    OfSearch {
        /// Multiple of the search's time.
        factor: u32,
        /// At least this.
        min: Duration,
        /// At most this.
        max: Duration,
    },
}

impl Share {
    /// The time of the share after a search that took `spent`; `None` for the rest.
    pub fn duration(&self, spent: Duration) -> Option<Duration> {
        match *self {
            Share::Rest => None,
            Share::OfSearch { factor, min, max } => Some((spent * factor).clamp(min, max)),
        }
    }

    /// The share of `budget` for a slot, after a search that took `spent`.
    pub fn of(&self, budget: &Budget, spent: Duration) -> Budget {
        match self.duration(spent) {
            None => budget.clone(),
            Some(share) => budget.share(share),
        }
    }
}

/// A condition on the task and the configuration.
pub type Condition = fn(&Task, &SearchConfig, &Tuning) -> bool;

/// One entry of the portfolio.
pub struct Slot {
    /// The engine.
    pub engine: &'static dyn Engine,
    /// Whether it is an alternative or a fallback.
    pub runs: Runs,
    /// The condition under which it runs: one of the functions below, all in this file.
    pub when: Condition,
    /// What it may spend.
    pub share: Share,
}

/// The engines in the order they are considered.
pub const PORTFOLIO: &[Slot] = &[
    // Optimal plans, and plans of exactly strong or weak: complete best-first search.
    Slot {
        engine: &Explicit,
        runs: Runs::Instead,
        when: explicit_requested,
        share: Share::Rest,
    },
    // FOND (every state fully known): PRP-style policies over regressed partial states. It
    // keeps the whole budget: given three quarters, the depth-first search after it solved
    // none of the instances it then timed out on (docs/engines.md).
    Slot {
        engine: &PartialPolicy,
        runs: Runs::Instead,
        when: partial_states_apply,
        share: Share::Rest,
    },
    // FOND, when the policy search gave up (or used a share, were it given one): iterative
    // depth-first AND/OR.
    Slot {
        engine: &DepthFirst,
        runs: Runs::AfterGiveUp,
        when: depth_first_applies,
        share: Share::Rest,
    },
    // Deterministic with sensing: depth-first AND-OR with regressed solved states.
    Slot {
        engine: &AndOr,
        runs: Runs::Instead,
        when: and_or_applies,
        share: Share::Rest,
    },
    // Anything else: the policy search over full knowledge states.
    Slot {
        engine: &Policy,
        runs: Runs::Instead,
        when: always,
        share: Share::Rest,
    },
    // No plan over knowledge states and few initial worlds: strong plans by cases.
    Slot {
        engine: &ByCases,
        runs: Runs::AfterNoPlan,
        when: by_cases_qualifies,
        share: Share::Rest,
    },
];

/// The re-proof of an `unsolvable` answer, which the CLI runs after [`PORTFOLIO`] (`epicycle
/// solve`, `docs/answers.md`): with `--certify` or a time limit for the rest of the budget,
/// otherwise for this share.
pub const REPROOF: Slot = Slot {
    engine: &Certify,
    runs: Runs::AfterNoPlan,
    when: always,
    share: Share::OfSearch {
        factor: 2,
        min: Duration::from_secs(1),
        max: Duration::from_secs(60),
    },
};

/// `--optimal`, or a request for exactly a strong or a weak plan.
pub fn explicit_requested(_: &Task, config: &SearchConfig, _: &Tuning) -> bool {
    config.optimal
        || matches!(
            config.request,
            Request::Exactly(Guarantee::Strong) | Request::Exactly(Guarantee::Weak)
        )
}

/// Whether partial-state policies apply: to tasks whose states are all fully known (FOND
/// tasks), unless the configuration asks for full states. The forget transition of
/// non-inertial fluents has no regression here; and with sensing, a node that forgets what it
/// sensed may sense it again in a loop of its own (contingent doors), which this search does
/// not yet avoid.
pub fn partial_states_apply(task: &Task, config: &SearchConfig, _: &Tuning) -> bool {
    // s7-constraints: a regressed partial state does not hold what a state constraint reads.
    config.partial_states && states_fully_known(task) && task.constraints.is_empty()
}

/// Whether the depth-first policy search applies: to the tasks of the partial-state policies
/// ([`partial_states_apply`]), for strong cyclic plans (`auto` or exactly strong cyclic; the
/// other requests go to the explicit search).
pub fn depth_first_applies(task: &Task, config: &SearchConfig, tuning: &Tuning) -> bool {
    partial_states_apply(task, config, tuning) && !explicit_requested(task, config, tuning)
}

/// Whether the depth-first AND-OR search applies: partial states are on and the task has
/// sensing, deterministic actions and only inertial fluents, with outcomes observed. It comes
/// after [`partial_states_apply`] in the table, so it is asked only about tasks whose states are
/// not all fully known (the others are FOND tasks, for the partial-state policies).
pub fn and_or_applies(task: &Task, config: &SearchConfig, _: &Tuning) -> bool {
    config.partial_states
        && task.constraints.is_empty() // s7-constraints: as for the partial-state policies.
        && task.actions.iter().any(|a| a.is_sensing())
        && task.actions.iter().all(|a| !a.is_nondeterministic())
        && !task.partial_observability
        && task.non_inertial_mask().iter().all(|&w| w == 0)
}

/// Always.
pub fn always(_: &Task, _: &SearchConfig, _: &Tuning) -> bool {
    true
}

/// The initial state leaves fluents unknown, the task is deterministic and it has at most
/// [`Tuning::max_worlds`] initial worlds ([`cases::qualify_within`]).
pub fn by_cases_qualifies(task: &Task, _: &SearchConfig, tuning: &Tuning) -> bool {
    // s7-constraints: the by-cases search does not check state constraints.
    task.constraints.is_empty()
        && cases::has_unknowns(task)
        && cases::qualify_within(task, tuning.max_worlds).is_ok()
}

/// The name of the answer given before any engine runs: the initial state breaks (or may
/// break) an `(always ψ)` constraint.
pub const INITIAL_CHECK: &str = "initial-check";

/// Runs [`PORTFOLIO`] on `task` with `tuning`.
pub fn solve_with(task: &Task, config: &SearchConfig, tuning: &Tuning) -> SolveResult {
    // s7-constraints: the engines check `(always ψ)` on steps; the initial state is checked here.
    let start = match task.initial_respects_constraints() {
        Truth::True => None,
        Truth::False => Some(SolveOutcome::Unsolvable),
        Truth::Unknown => Some(SolveOutcome::Incomplete),
    };
    if let Some(outcome) = start {
        return SolveResult {
            outcome,
            stats: SearchStats {
                engine: INITIAL_CHECK,
                ..SearchStats::default()
            },
        };
    }
    let mut answer: Option<(SolveResult, &'static dyn Engine)> = None;
    for slot in PORTFOLIO {
        let due = match (&slot.runs, &answer) {
            (Runs::Instead, None) => true,
            (Runs::AfterNoPlan, Some((result, _))) => matches!(
                result.outcome,
                SolveOutcome::Unsolvable | SolveOutcome::Incomplete
            ),
            (Runs::AfterGiveUp, Some((result, _))) => match result.outcome {
                SolveOutcome::Incomplete => true,
                SolveOutcome::Timeout => config.budget.out_of_time().is_none(),
                _ => false,
            },
            _ => false,
        };
        if !due || !(slot.when)(task, config, tuning) {
            continue;
        }
        let spent = answer
            .as_ref()
            .map_or(Duration::ZERO, |(r, _)| r.stats.elapsed);
        let budget = slot.share.of(&config.budget, spent);
        let started = std::time::Instant::now();
        let mut result = slot.engine.run(task, config, &budget, tuning);
        result.stats.engine = slot.engine.name();
        result.stats.runs.push(EngineRun {
            engine: slot.engine.name(),
            elapsed: started.elapsed(),
            end: RunEnd::of(&result.outcome),
            expanded: result.stats.expanded,
        });
        answer = Some(match answer {
            None => (result, slot.engine),
            Some((mut earlier, _)) => {
                earlier.stats.absorb(result.stats);
                earlier.outcome = result.outcome;
                (earlier, slot.engine)
            }
        });
    }
    let Some((mut result, engine)) = answer else {
        return SolveResult {
            outcome: SolveOutcome::Incomplete,
            stats: SearchStats::default(),
        };
    };
    let exact = (!cases::has_unknowns(task) || cases::knowledge_is_exact(task))
        && task.constraints_are_decided(); // s7-constraints: a step rejected on an unknown ψ.
    if engine.proves().unsolvable == UnsolvableIs::KnowledgeLevel && !exact {
        // Exhausting the knowledge states proves nothing where the knowledge level is not exact
        // (found by the differential fuzzer: a strong plan by cases).
        if let SolveOutcome::Unsolvable = result.outcome {
            result.outcome = SolveOutcome::Incomplete;
        }
        result.stats.strong_impossible = false;
    }
    if task.approximate {
        // No plan for an approximation is no proof for the task it approximates.
        if let SolveOutcome::Unsolvable = result.outcome {
            result.outcome = SolveOutcome::Incomplete;
        }
        result.stats.strong_impossible = false;
    }
    result
}
