//! The planner: engines over knowledge states and belief states, run by a portfolio.
//!
//! Which engines exist, in which order they run, under which conditions and with what share of
//! the budget is the table in [`portfolio`]; each engine is a type implementing [`Engine`], in
//! its own file. They share the lazily built knowledge-state graph of `space.rs` (interning,
//! deferred evaluation, lazy steps, plan extraction), the one limit mechanism of `meter.rs`, the
//! heuristic seam ([`crate::heuristics::Heuristic`]) and the tuning constants of [`Tuning`].
//! [`solve`] runs the portfolio; the result names the engine that answered
//! ([`SearchStats::engine`]).

mod by_cases;
pub mod cases;
mod certify;
pub mod compact;
mod contingent;
mod dead_ends;
mod depth_first;
mod engine;
mod explicit;
pub mod graph;
pub mod label;
mod meter;
mod nodes;
mod partial;
mod policy;
pub mod portfolio;
mod regress;
mod space;
mod symmetry;
mod tuning;
mod weak;

pub use by_cases::ByCases;
pub use certify::{certify, Certificate, Certify};
pub use contingent::AndOr;
pub use depth_first::DepthFirst;
pub use engine::{Engine, EngineRun, Proves, RunEnd, UnsolvableIs};
pub use explicit::Explicit;
pub use partial::PartialPolicy;
pub use policy::Policy;
pub use tuning::Tuning;

pub(crate) use space::states_fully_known;
use space::Search;

use crate::plan::{Guarantee, Plan, PlanEdge};
use epicycle_task::{Budget, Task};
use std::time::Duration;

/// The guarantee a user asks for.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Default)]
pub enum Request {
    /// A strong plan when one exists, otherwise a strong cyclic plan.
    #[default]
    Auto,
    /// Only a given guarantee.
    Exactly(Guarantee),
}

/// Progress of a running search, reported about once a second.
#[derive(Clone, Copy, Debug)]
pub struct Progress {
    /// States expanded.
    pub expanded: usize,
    /// States generated.
    pub states: usize,
    /// Unexpanded states waiting.
    pub frontier: usize,
    /// Time since the search began.
    pub elapsed: Duration,
}

/// Search settings not yet bound to a task.
#[derive(Clone)]
pub struct SearchConfig {
    /// What guarantee to look for.
    pub request: Request,
    /// Explore the whole reachable graph and return a plan with the fewest worst-case steps
    /// (strong) or steps along the best path (strong cyclic). For small problems.
    pub optimal: bool,
    /// At most this many actions per step.
    pub max_parallel: usize,
    /// The run's deadline, memory cap and cancellation flag: the search stops with
    /// [`SolveOutcome::Timeout`], [`SolveOutcome::OutOfMemory`] or [`SolveOutcome::Cancelled`].
    /// Memory is what the process holds when a probe is installed
    /// ([`epicycle_task::set_memory_probe`]), otherwise the search graph's own estimate.
    pub budget: Budget,
    /// Called about once a second.
    pub progress: Option<std::sync::Arc<dyn Fn(Progress) + Send + Sync>>,
    /// Regress weak plans to partial states, so that one plan node serves every state that
    /// knows what its part of the plan needs (PRP's partial policies; see `search/partial.rs`).
    /// On by default; off gives plans over full knowledge states.
    pub partial_states: bool,
}

impl Default for SearchConfig {
    fn default() -> Self {
        SearchConfig {
            request: Request::Auto,
            optimal: false,
            max_parallel: 1,
            budget: Budget::unlimited(),
            progress: None,
            partial_states: true,
        }
    }
}

/// How a search ended.
#[derive(Clone, Debug)]
pub enum SolveOutcome {
    /// A plan; its `guarantee` says which kind.
    Solved(Plan),
    /// The whole reachable graph was explored: no plan of the requested guarantee exists.
    Unsolvable,
    /// The search stopped without a proof (e.g. steps were not all enumerated).
    Incomplete,
    /// The time limit was reached.
    Timeout,
    /// The memory limit was reached.
    OutOfMemory,
    /// The budget was cancelled ([`Budget::cancel`]).
    Cancelled,
}

/// Counters of one search.
#[derive(Clone, Debug, Default)]
pub struct SearchStats {
    /// States expanded.
    pub expanded: usize,
    /// Distinct states generated.
    pub states: usize,
    /// Transitions generated.
    pub transitions: usize,
    /// Successor states computed (with duplicates).
    pub successors: usize,
    /// Dead ends detected (by the relaxation or by failed weak searches).
    pub dead_ends: usize,
    /// Heuristic evaluations.
    pub evaluations: usize,
    /// Times the policy search started again after learning dead ends.
    pub restarts: usize,
    /// Generalised forbidden state–action pairs learned from dead ends.
    pub forbidden_pairs: usize,
    /// Times the graph was labelled.
    pub labellings: usize,
    /// Live partial-state policy nodes at the end (0 with full states).
    pub policy_nodes: usize,
    /// Estimated bytes held by the search graph at its largest.
    pub graph_bytes: usize,
    /// Wall-clock time.
    pub elapsed: Duration,
    /// Whether the search proved that no strong plan exists (only meaningful for `auto`).
    pub strong_impossible: bool,
    /// The by-cases search's counters, when it ran (see [`cases`]).
    pub cases: Option<cases::CasesStats>,
    /// The engine that gave the answer ([`Engine::name`]; see [`portfolio`]). Empty when none
    /// ran.
    pub engine: &'static str,
    // Memory (issue #16 item 3): the graph's own accounting where it peaked.
    /// Nodes (interned states) in the search graph when its accounting peaked.
    pub graph_nodes: usize,
    /// The graph's accounting at its peak, by part; the total is `graph_bytes`.
    pub graph_memory: graph::GraphMemory,
    // Where the search's time went (the split by engine of `solve --stats`).
    /// Every engine the portfolio ran, in run order (the answering one last).
    pub runs: Vec<EngineRun>,
}

impl SearchStats {
    /// The graph's bytes per node where its accounting peaked (0 with no graph).
    pub fn bytes_per_node(&self) -> f64 {
        if self.graph_nodes == 0 {
            0.0
        } else {
            self.graph_bytes as f64 / self.graph_nodes as f64
        }
    }

    /// Adds the counters of `later`, an engine that ran after the one these are of and whose
    /// answer replaces it: counters add up, the answer's own flags are `later`'s.
    pub(crate) fn absorb(&mut self, later: SearchStats) {
        self.expanded += later.expanded;
        self.states += later.states;
        self.transitions += later.transitions;
        self.successors += later.successors;
        self.dead_ends += later.dead_ends;
        self.evaluations += later.evaluations;
        self.restarts += later.restarts;
        self.forbidden_pairs += later.forbidden_pairs;
        self.labellings += later.labellings;
        self.policy_nodes += later.policy_nodes;
        if later.graph_bytes >= self.graph_bytes {
            self.graph_nodes = later.graph_nodes;
            self.graph_memory = later.graph_memory;
        }
        self.graph_bytes = self.graph_bytes.max(later.graph_bytes);
        self.elapsed += later.elapsed;
        self.strong_impossible = later.strong_impossible;
        self.cases = later.cases.or(self.cases.take());
        self.engine = later.engine;
        self.runs.extend(later.runs);
    }
}

/// The result of [`solve`].
#[derive(Clone, Debug)]
pub struct SolveResult {
    /// How it ended.
    pub outcome: SolveOutcome,
    /// Counters.
    pub stats: SearchStats,
}

/// Searches `task` for a plan: runs the [`portfolio`] with the default [`Tuning`].
///
/// The knowledge-level engines come first (one of them runs, chosen by the request and the
/// task). When it finds no plan and the initial state leaves fluents unknown, its answer may be
/// no proof (a plan may need reasoning by cases): a deterministic task with few initial worlds
/// goes to the by-cases search ([`cases`]) for the time left; for any other, `Unsolvable`
/// becomes `Incomplete` unless the knowledge level is exact for it
/// ([`cases::knowledge_is_exact`]).
///
/// A plan found has its needless steps taken out ([`Plan::skip_needless_steps`]).
pub fn solve(task: &Task, config: &SearchConfig) -> SolveResult {
    let mut result = portfolio::solve_with(task, config, &Tuning::default());
    if let SolveOutcome::Solved(plan) = &mut result.outcome {
        plan.skip_needless_steps();
    }
    result
}

/// Orders a node's edges with positive observations first: `if (p) … else …` reads naturally.
pub(crate) fn sort_edges(edges: &mut [PlanEdge]) {
    edges.sort_by_key(|e: &PlanEdge| {
        e.outcome
            .observed
            .iter()
            .map(|l| !l.positive)
            .collect::<Vec<_>>()
    });
}
