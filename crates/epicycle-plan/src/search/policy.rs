//! Policy search by repeated weak plans (in the style of FIP and PRP): the default for strong
//! cyclic and `auto` requests.
//!
//! Starting from the initial state, every open state gets a weak plan on the all-outcomes
//! determinisation (greedy best-first on h-add) to the goal or to a state the policy already
//! handles; the plan's steps enter the policy and the outcomes it does not follow become open
//! states. A state with no weak plan is a dead end: every policy step with an outcome leading to
//! it is forbidden and its state is planned again. When no state is open, the policy graph is
//! checked with the strong cyclic fixpoint under fairness; steps at states it rejects are
//! forbidden and planned again. All states and transitions live in the shared [`SearchGraph`],
//! so a state is expanded once however many weak searches pass through it.

use super::engine::{Engine, Proves, UnsolvableIs};
use super::graph::{SearchGraph, StateIndex};
use super::label::{self, fair_fixpoint, Labels};
use super::{Request, Search, SearchConfig, SolveOutcome, SolveResult, Tuning};
use crate::heuristics::INFINITE;
use crate::plan::{Guarantee, Plan};
use epicycle_task::{ActionId, Budget, KnowledgeState, Literal, Task};
use rustc_hash::{FxHashMap, FxHashSet};

/// Why the policy search stopped without a policy.
pub(super) enum PolicyEnd {
    /// The initial state is a dead end (proved, unless the search forbade steps heuristically).
    Dead,
    /// A time or memory limit.
    Limit,
}

/// The full-state policy search: weak plans over full knowledge states, checked with the fair
/// strong cyclic fixpoint (the fallback of the policy engines).
pub struct Policy;

impl Engine for Policy {
    fn name(&self) -> &'static str {
        "policy"
    }

    fn proves(&self) -> Proves {
        Proves {
            guarantees: &[Guarantee::Strong, Guarantee::StrongCyclic],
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
        Search::new(task, config, budget, tuning, false).run(|search, init| {
            search.policy_mode(init, |search, init, ps| {
                search
                    .run_policy(init, ps)
                    .map(|labels| search.extract(init, Guarantee::StrongCyclic, &labels))
            })
        })
    }
}

pub(super) struct PolicySearch {
    pub(super) policy: FxHashMap<StateIndex, u32>,
    pub(super) forbidden: FxHashSet<(StateIndex, u32)>,
    /// Policy-graph predecessors: the states whose chosen step has this state as an outcome.
    parents: FxHashMap<StateIndex, Vec<StateIndex>>,
    pub(super) open: Vec<StateIndex>,
    /// A step was forbidden by the fixpoint check, not by a dead end: dead ends found afterwards
    /// are not proofs.
    pub heuristic_forbids: bool,
    /// A dead end was found since the last restart.
    pub(super) dirty: bool,
    /// Generalised forbidden state–action pairs (PRP), by action: the action is forbidden in
    /// every state that knows all of one of these partial states.
    pub(super) generalized: FxHashMap<ActionId, Vec<KnowledgeState>>,
    /// Whether the task's successor function is simple enough for regression (no rules or
    /// clauses).
    pub(super) regressable: bool,
    /// By literal, the actions (with the outcome) that make it true unconditionally; built the
    /// first time a dead end is generalised (`dead_ends.rs`).
    pub(super) adders: Option<FxHashMap<Literal, Vec<(ActionId, usize)>>>,
    /// In partial-state mode, the policy's nodes are regressed partial states, and a state is
    /// handled when it knows all of one (see `partial.rs`).
    pub(super) nodes: Option<super::nodes::Nodes>,
    /// While closing an outcome of a partial-state node: only nodes fewer steps from the goal
    /// than this handle a state by what they know.
    pub(super) bound: Option<u32>,
    /// Whether outcomes are closed under a bound (after a policy with loops was rejected).
    pub(super) bounded: bool,
    // Scratch space for the weak searches.
    pub(super) stamp: Vec<u32>,
    pub(super) round: u32,
}

impl PolicySearch {
    /// Returns whether a generalised forbidden pair rules `step` out in `state`.
    pub(super) fn forbids(&self, step: &[ActionId], state: &KnowledgeState) -> bool {
        match *step {
            [a] => self
                .generalized
                .get(&a)
                .is_some_and(|ps| ps.iter().any(|p| p.is_entailed_by(state))),
            _ => false,
        }
    }

    /// Returns whether the policy handles `c`: it has a step for `c`, or in partial-state mode
    /// `c` knows all of a node.
    pub(super) fn handles(&self, graph: &SearchGraph, c: StateIndex) -> bool {
        match &self.nodes {
            Some(nodes) => nodes.find(graph, graph.state(c), self.bound).is_some(),
            None => self.policy.contains_key(&c),
        }
    }

    /// [`handles`](Self::handles) for a state that need not be interned.
    pub(super) fn handles_state(&self, graph: &SearchGraph, state: &KnowledgeState) -> bool {
        match &self.nodes {
            Some(nodes) => nodes.find(graph, state, self.bound).is_some(),
            None => graph
                .find(state)
                .is_some_and(|c| self.policy.contains_key(&c)),
        }
    }

    pub fn new() -> Self {
        PolicySearch {
            policy: FxHashMap::default(),
            forbidden: FxHashSet::default(),
            parents: FxHashMap::default(),
            open: Vec::new(),
            heuristic_forbids: false,
            dirty: false,
            generalized: FxHashMap::default(),
            regressable: false,
            adders: None,
            nodes: None,
            bound: None,
            bounded: false,
            stamp: Vec::new(),
            round: 0,
        }
    }
}

impl Search<'_> {
    /// Runs the policy search; on success returns labels describing the policy.
    pub(super) fn run_policy(
        &mut self,
        init: StateIndex,
        ps: &mut PolicySearch,
    ) -> Result<Labels, PolicyEnd> {
        ps.regressable = self.task.rules.is_empty() && self.task.clauses.is_empty();
        ps.open.push(init);
        loop {
            while let Some(s) = ps.open.pop() {
                if self.out_of_budget() {
                    return Err(PolicyEnd::Limit);
                }
                let info = &self.graph.info[s as usize];
                if info.goal || info.dead || ps.policy.contains_key(&s) {
                    continue;
                }
                let planned = self.weak_plan(s, ps);
                if self.stopped() {
                    return Err(PolicyEnd::Limit);
                }
                match planned {
                    Some(path) => {
                        for (state, t) in path {
                            ps.policy.insert(state, t);
                            let succ = self.graph.info[state as usize].transitions[t as usize]
                                .succ
                                .clone();
                            for &c in succ.iter() {
                                ps.parents.entry(c).or_default().push(state);
                                let ci = &self.graph.info[c as usize];
                                if !ci.goal && !ci.dead && !ps.policy.contains_key(&c) {
                                    ps.open.push(c);
                                }
                            }
                        }
                    }
                    None => {
                        if s == init {
                            return Err(PolicyEnd::Dead);
                        }
                        self.mark_dead(s, ps);
                    }
                }
            }
            // Every open state is handled: check the policy graph.
            let labels = self.policy_labels(init, ps);
            if labels.solved[init as usize] {
                return Ok(labels);
            }
            let mut rejected = Vec::new();
            for &s in &self.policy_reachable(init, ps) {
                if !labels.solved[s as usize] && !self.graph.info[s as usize].goal {
                    rejected.push(s);
                }
            }
            if rejected.is_empty() {
                return Err(PolicyEnd::Dead);
            }
            if ps.dirty {
                // Dead ends found in this round removed steps the rest of the policy was built
                // on: build it again from scratch, keeping what was learned (PRP's restart).
                ps.dirty = false;
                ps.policy.clear();
                ps.parents.clear();
                ps.open.clear();
                ps.open.push(init);
                self.stats.restarts += 1;
                continue;
            }
            ps.heuristic_forbids = true;
            for s in rejected {
                if let Some(t) = ps.policy.remove(&s) {
                    ps.forbidden.insert((s, t));
                }
                ps.open.push(s);
            }
        }
    }

    /// Marks `s` a dead end and forbids the policy steps that lead to it.
    fn mark_dead(&mut self, s: StateIndex, ps: &mut PolicySearch) {
        ps.dirty = true;
        if !self.graph.info[s as usize].dead {
            self.graph.info[s as usize].dead = true;
            self.stats.dead_ends += 1;
        }
        for p in ps.parents.remove(&s).unwrap_or_default() {
            if let Some(&t) = ps.policy.get(&p) {
                if let Some(k) = self.graph.info[p as usize].transitions[t as usize]
                    .succ
                    .iter()
                    .position(|&c| c == s)
                {
                    self.learn_forbidden(p, t, k, ps);
                    ps.policy.remove(&p);
                    ps.forbidden.insert((p, t));
                    ps.open.push(p);
                }
            }
        }
    }

    fn policy_reachable(&self, init: StateIndex, ps: &PolicySearch) -> Vec<StateIndex> {
        let mut seen = FxHashSet::default();
        let mut stack = vec![init];
        let mut out = Vec::new();
        while let Some(s) = stack.pop() {
            if !seen.insert(s) {
                continue;
            }
            out.push(s);
            if let Some(&t) = ps.policy.get(&s) {
                stack.extend(
                    self.graph.info[s as usize].transitions[t as usize]
                        .succ
                        .iter()
                        .copied(),
                );
            }
        }
        out
    }

    /// The strong cyclic fixpoint with fairness on the policy graph reachable from `init`.
    fn policy_labels(&self, init: StateIndex, ps: &PolicySearch) -> Labels {
        let nodes = self.policy_reachable(init, ps);
        let (solved, rank) = fair_fixpoint(
            self.graph.len(),
            &nodes,
            |s| self.graph.info[s as usize].goal,
            |s| {
                ps.policy.get(&s).map(|&t| {
                    let tr = &self.graph.info[s as usize].transitions[t as usize];
                    (&*tr.succ, tr.fair)
                })
            },
        );
        let policy = (0..self.graph.len())
            .map(|s| {
                if solved[s] {
                    ps.policy.get(&(s as StateIndex)).copied()
                } else {
                    None
                }
            })
            .collect();
        Labels {
            solved,
            policy,
            rank,
        }
    }
}

impl Search<'_> {
    /// Runs a policy engine's `search` from `init`; a policy found is a strong plan if it is
    /// acyclic (or, under `auto`, if the explored graph has one).
    pub(super) fn policy_mode(
        &mut self,
        init: StateIndex,
        search: impl FnOnce(&mut Self, StateIndex, &mut PolicySearch) -> Result<Plan, PolicyEnd>,
    ) -> SolveOutcome {
        if self.graph.info[init as usize].dead {
            return SolveOutcome::Unsolvable;
        }
        let mut ps = PolicySearch::new();
        let found = search(self, init, &mut ps);
        if let Some(nodes) = &ps.nodes {
            self.stats.policy_nodes = nodes.len();
        }
        let heuristic_forbids = ps.heuristic_forbids;
        super::space::free_later(ps, self.graph.len());
        match found {
            Ok(mut plan) => {
                if plan.is_acyclic() {
                    plan.guarantee = Guarantee::Strong;
                } else if self.config.request == Request::Auto {
                    // A strong plan is preferred: look for one in the whole reachable graph, if
                    // it can be built with a share of the work the policy took (see
                    // `Tuning::strong_retry_divisor`), so that small problems get a proof and
                    // large ones stay fast.
                    let t = self.tuning;
                    let work = (self.work() / u64::from(t.strong_retry_divisor.max(1)))
                        .clamp(t.strong_retry_min_work, t.strong_retry_max_work);
                    let share = self.meter.budget().share(t.strong_retry_max);
                    let limits = (t.strong_retry_expansions, work);
                    let complete = self.expand_reachable(init, limits, &share);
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
            Err(PolicyEnd::Limit) => self.meter.outcome(),
            Err(PolicyEnd::Dead) => {
                if heuristic_forbids || self.incomplete {
                    SolveOutcome::Incomplete
                } else {
                    SolveOutcome::Unsolvable
                }
            }
        }
    }

    /// Expands every state reachable from `init` (dead ends excepted), at most `expansions`
    /// more and `work` more units of [`Search::work`], within `share` (a share of the run's
    /// budget). Returns whether the reachable graph is now complete.
    fn expand_reachable(
        &mut self,
        init: StateIndex,
        (expansions, work): (usize, u64),
        share: &Budget,
    ) -> bool {
        let limit = self.stats.expanded + expansions;
        let work_limit = self.work().saturating_add(work);
        let mut seen = vec![false; self.graph.len()];
        let mut stack = vec![init];
        while let Some(s) = stack.pop() {
            if seen.len() <= s as usize {
                seen.resize(self.graph.len().max(s as usize + 1), false);
            }
            if std::mem::replace(&mut seen[s as usize], true) {
                continue;
            }
            if self.graph.info[s as usize].goal || self.evaluate(s) == INFINITE {
                continue;
            }
            if !self.graph.info[s as usize].expanded {
                if self.stats.expanded >= limit
                    || self.work() >= work_limit
                    || share.out_of_time().is_some()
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
}
