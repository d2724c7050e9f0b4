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
