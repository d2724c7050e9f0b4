//! What an engine is: a name, what its answers prove, and a run over a task within a budget.

use super::{SearchConfig, SolveResult, Tuning};
use crate::plan::Guarantee;
use epicycle_task::{Budget, Task};

/// What an engine's `unsolvable` answer proves.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum UnsolvableIs {
    /// A proof for the task: no plan of the requested guarantee exists.
    Proof,
    /// A proof over knowledge states only: for the task where the knowledge level is exact
    /// ([`super::cases::knowledge_is_exact`]); elsewhere the portfolio answers `incomplete`.
    KnowledgeLevel,
}

/// What an engine can prove: the guarantees of the plans it returns and what its `unsolvable`
/// means. (`incomplete`, `timeout` and the other outcomes prove nothing, from any engine.)
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Proves {
    /// The guarantees its plans may have.
    pub guarantees: &'static [Guarantee],
    /// What its `unsolvable` proves.
    pub unsolvable: UnsolvableIs,
}

/// A search algorithm of the portfolio ([`super::portfolio::PORTFOLIO`]).
///
/// An engine owns no limits of its own: it stops when `budget` runs out (through the shared
/// meter) and returns its counters in the result; the portfolio names it in
/// [`super::SearchStats::engine`] and decides what its answer means for the task.
pub trait Engine: Sync {
    /// A short kebab-case name, printed by the CLI (`engine` in the JSON summary).
    fn name(&self) -> &'static str;
    /// What its answers prove.
    fn proves(&self) -> Proves;
    /// Searches `task` within `budget` (the portfolio's share for it, not `config.budget`).
    fn run(
        &self,
        task: &Task,
        config: &SearchConfig,
        budget: &Budget,
        tuning: &Tuning,
    ) -> SolveResult;
}

/// How one engine's run ended, for the split of the search by engine (`solve --stats`).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum RunEnd {
    /// A plan, or `unsolvable`.
    Answered,
    /// `incomplete`: it stopped without a plan or a proof.
    GaveUp,
    /// Its share of the budget ran out (time, memory or cancellation).
    OutOfBudget,
}

impl RunEnd {
    /// How `outcome` ends a run.
    pub fn of(outcome: &super::SolveOutcome) -> Self {
        use super::SolveOutcome::*;
        match outcome {
            Solved(_) | Unsolvable => RunEnd::Answered,
            Incomplete => RunEnd::GaveUp,
            Timeout | OutOfMemory | Cancelled => RunEnd::OutOfBudget,
        }
    }

    /// The name printed by the CLI and the Python package.
    pub fn name(self) -> &'static str {
        match self {
            RunEnd::Answered => "answered",
            RunEnd::GaveUp => "gave-up",
            RunEnd::OutOfBudget => "out-of-budget",
        }
    }
}

/// One engine the portfolio ran: which, for how long, how it ended and what it expanded.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct EngineRun {
    /// [`Engine::name`].
    pub engine: &'static str,
    /// Wall-clock time of the run, measured by the portfolio around it.
    pub elapsed: std::time::Duration,
    /// How it ended.
    pub end: RunEnd,
    /// States (or beliefs) it expanded.
    pub expanded: usize,
}

impl EngineRun {
    /// The run as the CLI's JSON summary and the Python package's stats give it:
    /// `{"engine", "seconds", "end", "expanded"}`.
    pub fn to_json(&self) -> serde_json::Value {
        serde_json::json!({
            "engine": self.engine,
            "seconds": self.elapsed.as_secs_f64(),
            "end": self.end.name(),
            "expanded": self.expanded,
        })
    }
}
