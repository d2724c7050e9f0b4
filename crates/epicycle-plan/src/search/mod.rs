//! Search over the knowledge-state graph, built lazily from the initial state.
//!
//! The search expands states best-first by the additive heuristic on the all-outcomes
//! determinisation, never expanding a state the relaxation proves to be a dead end. Every so
//! often (whenever the explicit graph has grown by a quarter, and when the frontier is empty) it
//! labels the graph built so far with the fixpoints of [`label`]: strong (acyclic, least
//! worst-case steps), strong cyclic with fairness, or weak. It stops as soon as the initial state
//! is solved for the requested guarantee; under `auto` it keeps looking for a strong plan for a
//! while after finding a strong cyclic one.

pub mod cases;
mod certify;
mod contingent;
pub mod graph;
pub mod label;
mod partial;
mod policy;
mod symmetry;

pub use certify::{certify, Certificate};

use crate::heuristics::AdditiveHeuristic;
use crate::plan::{Guarantee, NodeId, Plan, PlanEdge, PlanNode};
use epicycle_task::{ActionId, Budget, Exhausted, KnowledgeState, Task};
use graph::{SearchGraph, StateIndex, Transition};
use std::cmp::Reverse;
use std::collections::BinaryHeap;
use std::time::{Duration, Instant};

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
}

/// The result of [`solve`].
#[derive(Clone, Debug)]
pub struct SolveResult {
    /// How it ended.
    pub outcome: SolveOutcome,
    /// Counters.
    pub stats: SearchStats,
}

/// Searches `task` for a plan.
///
/// The knowledge-level search runs first. When it finds no plan and the initial state leaves
/// fluents unknown, its answer may be no proof (a plan may need reasoning by cases): a
/// deterministic task with few initial worlds goes to the by-cases search ([`cases`]) for the
/// time left; for any other, `Unsolvable` becomes `Incomplete` unless the knowledge level is
/// exact for it ([`cases::knowledge_is_exact`]).
pub fn solve(task: &Task, config: &SearchConfig) -> SolveResult {
    let mut result = solve_task(task, config);
    if task.approximate {
        // No plan for an approximation is no proof for the task it approximates.
        if let SolveOutcome::Unsolvable = result.outcome {
            result.outcome = SolveOutcome::Incomplete;
        }
        result.stats.strong_impossible = false;
    }
    result
}

fn solve_task(task: &Task, config: &SearchConfig) -> SolveResult {
    let mut result = Search::new(task, config).run();
    // Exhausting the knowledge states proves that no strong plan exists only where the
    // knowledge level is exact (found by the differential fuzzer: a strong plan by cases).
    if cases::has_unknowns(task) && !cases::knowledge_is_exact(task) {
        result.stats.strong_impossible = false;
    }
    let no_plan = matches!(
        result.outcome,
        SolveOutcome::Unsolvable | SolveOutcome::Incomplete
    );
    if !no_plan || !cases::has_unknowns(task) {
        return result;
    }
    match cases::qualify(task) {
        Ok(worlds) => {
            let (outcome, stats) = cases::solve(task, config, worlds);
            let s = &mut result.stats;
            s.expanded += stats.expanded;
            s.states += stats.beliefs;
            s.dead_ends += stats.dead_ends;
            s.evaluations += stats.evaluations;
            s.elapsed += stats.elapsed;
            s.strong_impossible = matches!(outcome, SolveOutcome::Unsolvable);
            s.cases = Some(stats);
            result.outcome = outcome;
        }
        Err(_) if !cases::knowledge_is_exact(task) => {
            if let SolveOutcome::Unsolvable = result.outcome {
                result.outcome = SolveOutcome::Incomplete;
            }
        }
        Err(_) => {}
    }
    result
}

struct Search<'a> {
    task: &'a Task,
    config: &'a SearchConfig,
    graph: SearchGraph,
    heuristic: AdditiveHeuristic,
    open: BinaryHeap<Reverse<(u32, u32, StateIndex)>>,
    stats: SearchStats,
    start: Instant,
    incomplete: bool,
    compatible: rustc_hash::FxHashMap<(u32, u32), bool>,
    /// Set when a time or memory limit stopped the search.
    limit: Option<Limit>,
    /// Whether the explicit best-first search runs (it keeps the global open list).
    explicit: bool,
    budget_checks: u32,
    last_progress: Instant,
    /// Helpful actions of the states evaluated by the policy search, sorted.
    helpful: rustc_hash::FxHashMap<StateIndex, Box<[ActionId]>>,
    helpful_scratch: Vec<ActionId>,
    /// Learned forbidden pairs the relaxation respects: the action needs one of the literals
    /// (with none, it is never taken). Only where every reachable state is fully known, so that not
    /// knowing a literal's complement means knowing the literal.
    required: Vec<(ActionId, Vec<epicycle_task::Literal>)>,
    /// Whether every reachable state is fully known (see [`states_fully_known`]): then learned
    /// forbidden pairs are compiled into the relaxation (see `required`) and partial-state
    /// policies apply.
    compile_forbidden: bool,
    /// At-most-one groups, for dead-end generalisation where states are fully known.
    mutex: Option<crate::heuristics::MutexGroups>,
    /// Classes of interchangeable objects, for the weak searches.
    symmetry: Option<symmetry::Symmetry>,
    /// For [`certify`]: every state's heuristic value is 0, so no state is pruned as a dead
    /// end, and the explicit search runs.
    no_pruning: bool,
}

#[derive(Clone, Copy, Debug, PartialEq, Eq)]
enum Limit {
    Time,
    Memory,
    Cancelled,
}

/// The heuristic value of a state not evaluated yet.
const NOT_EVALUATED: u32 = u32::MAX - 1;

/// At most this many steps are enumerated per state when actions run in parallel.
const MAX_STEPS_PER_STATE: usize = 100_000;

impl<'a> Search<'a> {
    fn new(task: &'a Task, config: &'a SearchConfig) -> Self {
        let fully_known = states_fully_known(task);
        Search {
            task,
            config,
            graph: SearchGraph::default(),
            heuristic: AdditiveHeuristic::new(task),
            open: BinaryHeap::new(),
            stats: SearchStats::default(),
            start: Instant::now(),
            incomplete: false,
            compatible: Default::default(),
            limit: None,
            explicit: false,
            budget_checks: 0,
            last_progress: Instant::now(),
            helpful: Default::default(),
            helpful_scratch: Vec::new(),
            required: Vec::new(),
            compile_forbidden: fully_known,
            mutex: fully_known.then(|| crate::heuristics::MutexGroups::new(task)),
            symmetry: symmetry::Symmetry::new(task),
            no_pruning: false,
        }
    }

    fn run(mut self) -> SolveResult {
        self.explicit = self.no_pruning
            || self.config.optimal
            || matches!(
                self.config.request,
                Request::Exactly(Guarantee::Strong) | Request::Exactly(Guarantee::Weak)
            );
        let init = self.add_state(self.task.initial.clone(), 0, 0);
        if self.evaluate(init) == crate::heuristics::INFINITE {
            self.stats.states = self.graph.len();
            return SolveResult {
                outcome: SolveOutcome::Unsolvable,
                stats: self.stats,
            };
        }
        let outcome = if self.explicit {
            self.run_explicit(init)
        } else {
            self.run_policy_mode(init)
        };
        self.stats.states = self.graph.len();
        self.stats.elapsed = self.start.elapsed();
        self.stats.graph_bytes = self.stats.graph_bytes.max(self.graph.approximate_bytes());
        SolveResult {
            outcome,
            stats: self.stats,
        }
    }

    /// Returns true when a time or memory limit is reached; reports progress.
    fn out_of_budget(&mut self) -> bool {
        if self.limit.is_some() {
            return true;
        }
        if let Some(why) = self.config.budget.out_of_time() {
            self.limit = Some(match why {
                Exhausted::Cancelled => Limit::Cancelled,
                _ => Limit::Time,
            });
            return true;
        }
        self.budget_checks = self.budget_checks.wrapping_add(1);
        if self.budget_checks.is_multiple_of(256) {
            let bytes = self.graph.approximate_bytes();
            self.stats.graph_bytes = self.stats.graph_bytes.max(bytes);
            if self.config.budget.over_memory(bytes) {
                self.limit = Some(Limit::Memory);
                return true;
            }
            if let Some(cb) = &self.config.progress {
                if self.last_progress.elapsed() >= Duration::from_secs(1) {
                    self.last_progress = Instant::now();
                    cb(Progress {
                        expanded: self.stats.expanded,
                        states: self.graph.len(),
                        frontier: self.open.len(),
                        elapsed: self.start.elapsed(),
                    });
                }
            }
        }
        false
    }

    fn limit_outcome(&self) -> SolveOutcome {
        match self.limit {
            Some(Limit::Memory) => SolveOutcome::OutOfMemory,
            Some(Limit::Cancelled) => SolveOutcome::Cancelled,
            _ => SolveOutcome::Timeout,
        }
    }

    /// The default: policy search by weak plans, then a strong plan if the policy is acyclic
    /// (or the explored graph has one).
    fn run_policy_mode(&mut self, init: StateIndex) -> SolveOutcome {
        if self.graph.info[init as usize].dead {
            return SolveOutcome::Unsolvable;
        }
        let mut ps = policy::PolicySearch::new();
        let found = if self.partial_states_apply() {
            self.run_partial_policy(init, &mut ps)
        } else if self.and_or_applies() {
            self.run_and_or(init)
        } else {
            self.run_policy(init, &mut ps)
                .map(|labels| self.extract(init, Guarantee::StrongCyclic, &labels))
        };
        if let Some(nodes) = &ps.nodes {
            self.stats.policy_nodes = nodes.len();
        }
        match found {
            Ok(mut plan) => {
                if plan.is_acyclic() {
                    plan.guarantee = Guarantee::Strong;
                } else if self.config.request == Request::Auto {
                    // A strong plan is preferred: look for one in the whole reachable graph, if
                    // it can be built in a quarter of the time the policy took (at least 50 ms,
                    // at most 2 s and 20 000 expansions), so that small problems get a proof
                    // and large ones stay fast. (With the time the policy took, the wide
                    // first-responders states doubled the run and filled 4 GiB.)
                    let spend = (self.start.elapsed() / 4)
                        .clamp(Duration::from_millis(50), Duration::from_secs(2));
                    let deadline = Instant::now() + spend;
                    let complete = self.expand_reachable(init, 20_000, deadline);
                    self.stats.labellings += 1;
                    let strong = label::strong(&self.graph);
                    if strong.solved[init as usize] {
                        plan = self.extract(init, Guarantee::Strong, &strong);
                    } else if complete {
                        self.stats.strong_impossible = true;
                    }
                }
                SolveOutcome::Solved(plan)
            }
            Err(policy::PolicyEnd::Limit) => self.limit_outcome(),
            Err(policy::PolicyEnd::Dead) => {
                if ps.heuristic_forbids || self.incomplete {
                    SolveOutcome::Incomplete
                } else {
                    SolveOutcome::Unsolvable
                }
            }
        }
    }

    /// Expands every state reachable from `init` (dead ends excepted), at most `budget` more
    /// expansions, until `deadline`. Returns whether the reachable graph is now complete.
    fn expand_reachable(&mut self, init: StateIndex, budget: usize, deadline: Instant) -> bool {
        let limit = self.stats.expanded + budget;
        let mut seen = vec![false; self.graph.len()];
        let mut stack = vec![init];
        while let Some(s) = stack.pop() {
            if seen.len() <= s as usize {
                seen.resize(self.graph.len().max(s as usize + 1), false);
            }
            if std::mem::replace(&mut seen[s as usize], true) {
                continue;
            }
            if self.graph.info[s as usize].goal || self.evaluate(s) == crate::heuristics::INFINITE {
                continue;
            }
            if !self.graph.info[s as usize].expanded {
                if self.stats.expanded >= limit
                    || Instant::now() >= deadline
                    || self.out_of_budget()
                {
                    return false;
                }
                self.expand(s);
            }
            for t in &self.graph.info[s as usize].transitions {
                stack.extend(t.succ.iter().copied());
            }
        }
        true
    }

    /// Explores the graph best-first and labels it with fixpoints: complete, and optimal with
    /// `optimal`; used for strong and weak requests.
    fn run_explicit(&mut self, init: StateIndex) -> SolveOutcome {
        let mut next_label = 64usize;
        let mut found: Option<(Guarantee, label::Labels)> = None;
        let mut found_at = 0usize;
        loop {
            if self.out_of_budget() {
                let limited = self.limit_outcome();
                break found.map_or(limited, |(g, l)| {
                    SolveOutcome::Solved(self.extract(init, g, &l))
                });
            }
            let exhausted = self.open.is_empty();
            if exhausted || (!self.config.optimal && self.stats.expanded >= next_label) {
                next_label = (self.stats.expanded * 5 / 4).max(self.stats.expanded + 64);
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
                                    && self.stats.expanded >= 2 * found_at + 256);
                            if done_looking {
                                self.stats.strong_impossible = exhausted && !self.incomplete;
                                let (g, l) = found.take().expect("found");
                                break SolveOutcome::Solved(self.extract(init, g, &l));
                            }
                        }
                    }
                }
                if exhausted {
                    break if self.incomplete {
                        SolveOutcome::Incomplete
                    } else {
                        SolveOutcome::Unsolvable
                    };
                }
            }
            let Some(Reverse((_, _, s))) = self.open.pop() else {
                continue;
            };
            if self.graph.info[s as usize].expanded
                || self.evaluate(s) == crate::heuristics::INFINITE
            {
                continue;
            }
            self.expand(s);
        }
    }

    /// Interns `state`. Its heuristic is computed lazily, when the state is first selected
    /// (deferred evaluation): most generated states are never selected.
    fn add_state(&mut self, state: KnowledgeState, g: u32, parent_h: u32) -> StateIndex {
        let (i, new) = self.graph.intern(state);
        if new {
            let goal = self.task.is_goal(&self.graph.states[i as usize]);
            let info = &mut self.graph.info[i as usize];
            info.goal = goal;
            info.h = if goal { 0 } else { NOT_EVALUATED };
            info.g = g;
            if self.explicit && !goal {
                self.open.push(Reverse((parent_h, g, i)));
            }
        }
        i
    }

    /// Returns the heuristic value of `s`, computing it on first use; marks dead ends.
    fn evaluate(&mut self, s: StateIndex) -> u32 {
        let h = self.graph.info[s as usize].h;
        if h != NOT_EVALUATED {
            return h;
        }
        if self.no_pruning {
            self.graph.info[s as usize].h = 0;
            return 0;
        }
        let h = if self.explicit {
            self.heuristic.evaluate(&self.graph.states[s as usize])
        } else {
            // The policy search orders by h-FF and tries helpful actions first.
            let mut helpful = std::mem::take(&mut self.helpful_scratch);
            let e = self
                .heuristic
                .evaluate_helpful(&self.graph.states[s as usize], &mut helpful);
            if !helpful.is_empty() {
                self.helpful.insert(s, helpful.as_slice().into());
            }
            self.helpful_scratch = helpful;
            e.ff
        };
        self.stats.evaluations += 1;
        let info = &mut self.graph.info[s as usize];
        info.h = h;
        if h == crate::heuristics::INFINITE {
            info.dead = true;
            self.stats.dead_ends += 1;
        }
        h
    }

    /// Expands `s` completely: every applicable step becomes a transition.
    fn expand(&mut self, s: StateIndex) {
        if self.graph.info[s as usize].expanded {
            return;
        }
        self.expand_lazily(s);
        let steps = self.graph.info[s as usize]
            .lazy
            .as_ref()
            .map_or(0, |l| l.len());
        for k in 0..steps {
            self.materialize(s, k);
        }
        let info = &mut self.graph.info[s as usize];
        info.expanded = true;
        if self.explicit {
            info.lazy = None; // only the policy search refers to steps by number
        }
    }

    /// Finds the applicable steps of `s` without computing their successors (the forget
    /// transition, which is free, is added at once).
    fn expand_lazily(&mut self, s: StateIndex) {
        let info = &self.graph.info[s as usize];
        if info.expanded || info.lazy.is_some() {
            return;
        }
        self.stats.expanded += 1;
        let state = self.graph.states[s as usize].clone();
        let g = self.graph.info[s as usize].g;
        // The free forget transition: stale knowledge of non-inertial fluents may be dropped.
        let mut forgotten = state.clone();
        forgotten.forget_mask(self.task.non_inertial_mask());
        if forgotten != state {
            let h = self.graph.info[s as usize].h;
            let f = self.add_state(forgotten, g, h);
            self.graph.info[s as usize].transitions.push(Transition {
                step: Box::new([]),
                succ: Box::new([f]),
                outcomes: Box::new([Default::default()]),
                fair: true,
            });
            self.graph.transition_count += 1;
            self.stats.transitions += 1;
        }
        let mut applicable: Vec<ActionId> = Vec::new();
        self.task.applicable_actions(&state, &mut applicable);
        let mut lazy = graph::LazySteps::default();
        lazy.starts.push(0);
        for step in self.steps(&applicable) {
            lazy.actions.extend(&step);
            lazy.starts.push(lazy.actions.len() as u32);
        }
        lazy.transition = vec![graph::PENDING; lazy.starts.len() - 1];
        lazy.pending = lazy.transition.len();
        self.graph.lazy_bytes += 8 * lazy.pending + 4 * lazy.actions.len();
        let info = &mut self.graph.info[s as usize];
        if lazy.pending == 0 {
            info.expanded = true;
        }
        info.lazy = Some(Box::new(lazy));
    }

    /// Turns lazy step `k` of `s` into a transition; returns its index, or `None` when the
    /// step changes nothing.
    fn materialize(&mut self, s: StateIndex, k: usize) -> Option<u32> {
        let lazy = self.graph.info[s as usize]
            .lazy
            .as_ref()
            .expect("materialize follows expand_lazily");
        match lazy.transition[k] {
            graph::PENDING => {}
            graph::USELESS => return None,
            t => return Some(t),
        }
        let step = lazy.step(k).to_vec();
        let state = &self.graph.states[s as usize];
        let result = self.task.successors(state, &step);
        let g = self.graph.info[s as usize].g;
        let parent_h = self.graph.info[s as usize].h;
        let mut made = None;
        if let Ok(succ) = result {
            self.stats.successors += succ.items.len();
            let state = &self.graph.states[s as usize];
            // A step that changes nothing and learns nothing is no transition.
            if !succ.items.iter().all(|x| &x.state == state) {
                let mut ids = Vec::with_capacity(succ.items.len());
                let mut outcomes = Vec::with_capacity(succ.items.len());
                for item in succ.items {
                    ids.push(self.add_state(item.state, g + 1, parent_h));
                    outcomes.push(item.outcome);
                }
                let info = &mut self.graph.info[s as usize];
                made = Some(info.transitions.len() as u32);
                info.transitions.push(Transition {
                    step: step.into_boxed_slice(),
                    succ: ids.into_boxed_slice(),
                    outcomes: outcomes.into_boxed_slice(),
                    fair: succ.fair,
                });
                self.graph.transition_count += 1;
                self.stats.transitions += 1;
            }
        }
        let info = &mut self.graph.info[s as usize];
        let lazy = info.lazy.as_mut().expect("lazy steps");
        lazy.transition[k] = made.unwrap_or(graph::USELESS);
        lazy.pending -= 1;
        if lazy.pending == 0 {
            info.expanded = true;
        }
        made
    }

    /// Enumerates the steps of up to `max_parallel` pairwise compatible applicable actions.
    fn steps(&mut self, applicable: &[ActionId]) -> Vec<Vec<ActionId>> {
        let mut out: Vec<Vec<ActionId>> = applicable.iter().map(|&a| vec![a]).collect();
        if self.config.max_parallel <= 1 {
            return out;
        }
        let mut frontier: Vec<(Vec<ActionId>, usize)> = (0..applicable.len())
            .map(|i| (vec![applicable[i]], i))
            .collect();
        for _ in 1..self.config.max_parallel {
            let mut next = Vec::new();
            for (set, last) in &frontier {
                for (j, &b) in applicable.iter().enumerate().skip(last + 1) {
                    if set.iter().all(|&a| self.is_compatible(a, b)) {
                        let mut bigger = set.clone();
                        bigger.push(b);
                        out.push(bigger.clone());
                        next.push((bigger, j));
                        if out.len() >= MAX_STEPS_PER_STATE {
                            self.incomplete = true;
                            return out;
                        }
                    }
                }
            }
            frontier = next;
        }
        out
    }

    fn is_compatible(&mut self, a: ActionId, b: ActionId) -> bool {
        let key = (a.0.min(b.0), a.0.max(b.0));
        let task = self.task;
        *self
            .compatible
            .entry(key)
            .or_insert_with(|| task.compatible(a, b))
    }

    /// Builds the plan graph of the policy in `labels` from the initial state.
    fn extract(&self, init: StateIndex, guarantee: Guarantee, labels: &label::Labels) -> Plan {
        let mut node_of: rustc_hash::FxHashMap<StateIndex, NodeId> = Default::default();
        let mut nodes: Vec<PlanNode> = Vec::new();
        let mut pending: Vec<(StateIndex, NodeId)> = Vec::new();
        let resolve = |mut s: StateIndex| -> StateIndex {
            // Splice out forget transitions: edges point at the forgotten state directly, also
            // when the forgotten state is solved with no higher rank (this is what makes the
            // sensing loop go back to the sensing node itself).
            loop {
                let info = &self.graph.info[s as usize];
                if info.goal {
                    return s;
                }
                match info.transitions.first() {
                    Some(tr) if tr.is_forget() => {
                        let f = tr.succ[0];
                        let chosen = labels.policy[s as usize] == Some(0);
                        let no_worse = labels.solved[f as usize]
                            && labels.rank[f as usize] <= labels.rank[s as usize];
                        if chosen || no_worse {
                            s = f;
                            continue;
                        }
                        return s;
                    }
                    _ => return s,
                }
            }
        };
        let mut node_for = |s: StateIndex,
                            nodes: &mut Vec<PlanNode>,
                            pending: &mut Vec<(StateIndex, NodeId)>|
         -> NodeId {
            *node_of.entry(s).or_insert_with(|| {
                let id = NodeId(nodes.len() as u32);
                nodes.push(PlanNode {
                    state: self.graph.states[s as usize].clone(),
                    step: Vec::new(),
                    goal: self.graph.info[s as usize].goal,
                    edges: Vec::new(),
                });
                pending.push((s, id));
                id
            })
        };
        let root = node_for(resolve(init), &mut nodes, &mut pending);
        let mut k = 0;
        while k < pending.len() {
            let (s, id) = pending[k];
            k += 1;
            let info = &self.graph.info[s as usize];
            if info.goal {
                continue;
            }
            let Some(t) = labels.policy[s as usize] else {
                continue;
            };
            let tr = &info.transitions[t as usize];
            let mut edges = Vec::with_capacity(tr.succ.len());
            for (i, &c) in tr.succ.iter().enumerate() {
                if guarantee == Guarantee::Weak && !labels.solved[c as usize] {
                    continue;
                }
                let to = node_for(resolve(c), &mut nodes, &mut pending);
                edges.push(PlanEdge {
                    to,
                    outcome: tr.outcomes[i].clone(),
                });
            }
            sort_edges(&mut edges);
            let node = &mut nodes[id.index()];
            node.step = tr.step.to_vec();
            node.edges = edges;
        }
        Plan {
            guarantee,
            reasoning: crate::plan::Reasoning::Knowledge,
            initial: root,
            nodes,
        }
    }
}

/// Orders a node's edges with positive observations first: `if (p) … else …` reads naturally.
fn sort_edges(edges: &mut [PlanEdge]) {
    edges.sort_by_key(|e: &PlanEdge| {
        e.outcome
            .observed
            .iter()
            .map(|l| !l.positive)
            .collect::<Vec<_>>()
    });
}

/// Whether every reachable state is fully known: the initial state is, outcomes are observed
/// and knowledge never lapses. (Sensing actions may exist: in a fully known state they observe
/// nothing and give no transition, as in myND's blocksworld-nd-sense.)
pub(crate) fn states_fully_known(task: &Task) -> bool {
    task.initial.known_count() == task.fluent_count()
        && !task.partial_observability
        && task.non_inertial_mask().iter().all(|&w| w == 0)
}
