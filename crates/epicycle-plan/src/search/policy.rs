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

use super::graph::{SearchGraph, StateIndex};
use super::label::Labels;
use super::Search;
use crate::heuristics::{AdditiveHeuristic, INFINITE};
use epicycle_task::{ActionId, KnowledgeState};
use rustc_hash::{FxHashMap, FxHashSet};
use std::cmp::Reverse;
use std::collections::BinaryHeap;

/// Why the policy search stopped without a policy.
pub(super) enum PolicyEnd {
    /// The initial state is a dead end (proved, unless the search forbade steps heuristically).
    Dead,
    /// A time or memory limit.
    Limit,
}

/// The open list of steps by helpful actions.
const PREFERRED: usize = 0;
/// The open list of all steps.
const ALL: usize = 1;
/// How many pops the preferred list gets ahead after progress (Fast Downward's default).
const BOOST: i64 = 1000;
/// Marks an open entry's step as a lazy step number rather than a transition index.
const LAZY: u32 = 1 << 31;

/// An open entry: heuristic value, age, state, step (see [`LAZY`]).
type OpenEntry = (u32, u32, StateIndex, u32);

/// The weak searches' two open lists of (state, step) entries, by heuristic value then age.
#[derive(Default)]
struct OpenLists {
    heaps: [BinaryHeap<Reverse<OpenEntry>>; 2],
    priority: [i64; 2],
    counter: u32,
}

impl OpenLists {
    fn push(&mut self, h: u32, x: StateIndex, step: u32, preferred: bool) {
        self.counter += 1;
        self.heaps[ALL].push(Reverse((h, self.counter, x, step)));
        if preferred {
            self.heaps[PREFERRED].push(Reverse((h, self.counter, x, step)));
        }
    }

    /// Pops from the list with the lower priority count. An entry popped from one list stays
    /// in the other; following a step twice finds its successors visited.
    fn pop(&mut self) -> Option<(StateIndex, u32)> {
        let q = match (self.heaps[PREFERRED].is_empty(), self.heaps[ALL].is_empty()) {
            (true, true) => return None,
            (false, true) => PREFERRED,
            (true, false) => ALL,
            (false, false) if self.priority[PREFERRED] <= self.priority[ALL] => PREFERRED,
            (false, false) => ALL,
        };
        self.priority[q] += 1;
        self.heaps[q]
            .pop()
            .map(|Reverse((_, _, x, step))| (x, step))
    }

    /// Progress: serve the preferred list for a while.
    fn boost(&mut self) {
        self.priority[PREFERRED] -= BOOST;
    }
}

pub(super) struct PolicySearch {
    pub(super) policy: FxHashMap<StateIndex, u32>,
    pub(super) forbidden: FxHashSet<(StateIndex, u32)>,
    /// Policy-graph predecessors: the states whose chosen step has this state as an outcome.
    parents: FxHashMap<StateIndex, Vec<StateIndex>>,
    open: Vec<StateIndex>,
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
    /// In partial-state mode, the policy's nodes are regressed partial states, and a state is
    /// handled when it knows all of one (see `partial.rs`).
    pub(super) nodes: Option<super::partial::Nodes>,
    /// While closing an outcome of a partial-state node: only nodes fewer steps from the goal
    /// than this handle a state by what they know.
    pub(super) bound: Option<u32>,
    /// Whether outcomes are closed under a bound (after a policy with loops was rejected).
    pub(super) bounded: bool,
    // Scratch space for the weak searches.
    stamp: Vec<u32>,
    round: u32,
}

impl PolicySearch {
    /// Returns whether a generalised forbidden pair rules `step` out in `state`.
    fn forbids(&self, step: &[ActionId], state: &KnowledgeState) -> bool {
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
            Some(nodes) => nodes
                .find(graph, &graph.states[c as usize], self.bound)
                .is_some(),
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
            nodes: None,
            bound: None,
            bounded: false,
            stamp: Vec::new(),
            round: 0,
        }
    }
}

/// The (state, transition) pairs from `s` to `target` along `parent`.
fn path_to(
    parent: &FxHashMap<StateIndex, (StateIndex, u32)>,
    s: StateIndex,
    target: StateIndex,
) -> Vec<(StateIndex, u32)> {
    let mut path = Vec::new();
    let mut y = target;
    while y != s {
        let (p, t) = parent[&y];
        path.push((p, t));
        y = p;
    }
    path.reverse();
    path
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
                if self.limit.is_some() {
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

    /// Greedy best-first search on the all-outcomes determinisation from `s` to a goal state or
    /// a state the policy handles. Returns the (state, transition) pairs along the way.
    ///
    /// The search is lazy, like Fast Downward's lazy greedy search: open entries are steps of
    /// expanded states, and a step's successors are computed (and evaluated) only when the entry
    /// is selected, so the many successors of wide states cost nothing until needed.
    pub(super) fn weak_plan(
        &mut self,
        s: StateIndex,
        ps: &mut PolicySearch,
    ) -> Option<Vec<(StateIndex, u32)>> {
        ps.round = ps.round.wrapping_add(1);
        if ps.round == 0 {
            ps.stamp.fill(0);
            ps.round = 1;
        }
        let round = ps.round;
        let mut parent: FxHashMap<StateIndex, (StateIndex, u32)> = FxHashMap::default();
        // Two open lists, as in Fast Downward's lazy search with preferred operators: steps by a
        // helpful action also enter the preferred list, which is served more often (and for a
        // while exclusively after progress to a lower heuristic value).
        let mut open = OpenLists::default();
        let mut best = INFINITE;
        self.visit(ps, s, round);
        // Canonical forms of the states visited, with interchangeable objects (see
        // `symmetry.rs`): a state some permutation of which was visited is not searched again.
        let mut canonical: FxHashSet<Box<[u64]>> = FxHashSet::default();
        if let Some(sym) = &self.symmetry {
            canonical.insert(sym.canonical(&self.graph.states[s as usize]));
        }
        let hs = self.evaluate(s);
        if hs == INFINITE {
            return None;
        }
        if let Some((t, target)) = self.push_steps(s, hs, ps, &mut open) {
            parent.insert(target, (s, t));
            return Some(path_to(&parent, s, target));
        }
        while let Some((x, step)) = open.pop() {
            if self.out_of_budget() {
                return None;
            }
            let ti = if step & LAZY != 0 {
                match self.materialize(x, (step & !LAZY) as usize) {
                    Some(t) => t,
                    None => continue,
                }
            } else {
                step
            };
            if ps.forbidden.contains(&(x, ti)) {
                continue;
            }
            // Evaluate the successors first: a step with a dead outcome can be in no policy.
            let n = self.graph.info[x as usize].transitions[ti as usize]
                .succ
                .len();
            let mut dead = None;
            for k in 0..n {
                let c = self.graph.info[x as usize].transitions[ti as usize].succ[k];
                if self.graph.info[c as usize].goal || ps.handles(&self.graph, c) {
                    continue;
                }
                if self.evaluate(c) == INFINITE || self.graph.info[c as usize].dead {
                    dead = Some(k);
                    break;
                }
            }
            if let Some(k) = dead {
                self.learn_forbidden(x, ti, k, ps);
                ps.forbidden.insert((x, ti));
                continue;
            }
            for k in 0..n {
                let c = self.graph.info[x as usize].transitions[ti as usize].succ[k];
                if self.visited(ps, c, round) {
                    continue;
                }
                self.visit(ps, c, round);
                parent.insert(c, (x, ti));
                let ci = &self.graph.info[c as usize];
                if ci.goal || ps.handles(&self.graph, c) {
                    return Some(path_to(&parent, s, c));
                }
                if let Some(sym) = &self.symmetry {
                    if !canonical.insert(sym.canonical(&self.graph.states[c as usize])) {
                        continue;
                    }
                }
                let hc = self.graph.info[c as usize].h;
                if hc < best {
                    best = hc;
                    open.boost();
                }
                if let Some((t, target)) = self.push_steps(c, hc, ps, &mut open) {
                    parent.insert(target, (c, t));
                    return Some(path_to(&parent, s, target));
                }
            }
        }
        None
    }

    /// Expands `x` lazily and puts its steps on the open lists with priority `h`, except those
    /// the generalised forbidden pairs rule out. A step with an outcome that is a goal state or
    /// handled by the policy ends the search at once: it is returned (as a transition and that
    /// outcome) instead. Finding those computes every step's successors, but only the hit is
    /// interned.
    fn push_steps(
        &mut self,
        x: StateIndex,
        h: u32,
        ps: &PolicySearch,
        open: &mut OpenLists,
    ) -> Option<(u32, StateIndex)> {
        self.expand_lazily(x);
        let state = &self.graph.states[x as usize];
        let info = &self.graph.info[x as usize];
        let forbidden = |step: &[ActionId]| ps.forbids(step, state);
        let usable = |t: u32| {
            !ps.forbidden.contains(&(x, t))
                && info.transitions[t as usize]
                    .succ
                    .iter()
                    .all(|&c| !self.graph.info[c as usize].dead)
        };
        let handled =
            |c: StateIndex| self.graph.info[c as usize].goal || ps.handles(&self.graph, c);
        for (ti, tr) in info.transitions.iter().enumerate() {
            if let Some(&c) = tr.succ.iter().find(|&&c| handled(c)) {
                if usable(ti as u32) && !forbidden(&tr.step) {
                    return Some((ti as u32, c));
                }
            }
        }
        let mut hit = None;
        if let Some(lazy) = &info.lazy {
            for k in 0..lazy.len() {
                if lazy.transition[k] != super::graph::PENDING || forbidden(lazy.step(k)) {
                    continue;
                }
                let Ok(succ) = self.task.successors(state, lazy.step(k)) else {
                    continue;
                };
                self.stats.successors += succ.items.len();
                if succ.items.iter().any(|item| {
                    self.task.is_goal(&item.state) || ps.handles_state(&self.graph, &item.state)
                }) {
                    hit = Some(k);
                    break;
                }
            }
        }
        if let Some(k) = hit {
            if let Some(t) = self.materialize(x, k) {
                let info = &self.graph.info[x as usize];
                let tr = &info.transitions[t as usize];
                let dead = tr.succ.iter().any(|&c| self.graph.info[c as usize].dead);
                if !dead && !ps.forbidden.contains(&(x, t)) {
                    let c = *tr
                        .succ
                        .iter()
                        .find(|&&c| self.graph.info[c as usize].goal || ps.handles(&self.graph, c))
                        .expect("the hit's outcome is interned now");
                    return Some((t, c));
                }
            }
        }
        let helpful = self.helpful.get(&x);
        let state = &self.graph.states[x as usize];
        let info = &self.graph.info[x as usize];
        let forbidden = |step: &[ActionId]| ps.forbids(step, state);
        let is_helpful = |step: &[ActionId]| {
            helpful.is_some_and(|h| step.iter().any(|a| h.binary_search(a).is_ok()))
        };
        // Materialised transitions (the forget transition, steps followed before) by index;
        // pending lazy steps by step number.
        for (ti, tr) in info.transitions.iter().enumerate() {
            if !forbidden(&tr.step) {
                open.push(h, x, ti as u32, is_helpful(&tr.step));
            }
        }
        if let Some(lazy) = &info.lazy {
            for k in 0..lazy.len() {
                if lazy.transition[k] == super::graph::PENDING && !forbidden(lazy.step(k)) {
                    open.push(h, x, k as u32 | LAZY, is_helpful(lazy.step(k)));
                }
            }
        }
        None
    }

    /// Learns from the relaxed dead end `succ[k]` of transition `t` of `x`: generalises the dead
    /// end, regresses it through the step's outcome and forbids the action in every state that
    /// knows the regressed partial state. Does nothing when the successor is not a dead end of
    /// the relaxation or the step does not regress simply (several actions, sensing, rules,
    /// conditional effects on the dead end's fluents, non-inertial fluents).
    pub(super) fn learn_forbidden(
        &mut self,
        x: StateIndex,
        t: u32,
        k: usize,
        ps: &mut PolicySearch,
    ) {
        if !ps.regressable {
            return;
        }
        let tr = &self.graph.info[x as usize].transitions[t as usize];
        let c = tr.succ[k];
        let [a] = *tr.step else { return };
        if self.graph.info[c as usize].h != INFINITE {
            return;
        }
        let action = self.task.action(a);
        if action.is_sensing() || (self.task.partial_observability && action.outcomes.len() > 1) {
            return;
        }
        let o = tr.outcomes[k].choices.first().map_or(0, |&o| o as usize);
        let Some(dead) = self
            .heuristic
            .generalize_dead_end(&self.graph.states[c as usize], self.mutex.as_ref())
        else {
            return;
        };
        let effects = &action.outcomes[o].effects;
        let mut regressed = KnowledgeState::unknown(self.task.fluent_count());
        for l in dead.literals() {
            let touched = |conditional: bool| {
                effects.iter().any(|e| {
                    e.condition.is_empty() != conditional
                        && e.literals.iter().any(|m| m.fluent == l.fluent)
                })
            };
            if touched(true) {
                return; // a conditional effect may change it: no simple regression
            }
            if touched(false) {
                if effects
                    .iter()
                    .any(|e| e.condition.is_empty() && e.literals.contains(&l))
                {
                    continue; // the outcome makes it true
                }
                return; // the outcome makes it false: not how the dead end was reached
            }
            if self.task.is_non_inertial(l.fluent) {
                return;
            }
            regressed.set(l);
        }
        let known = ps.generalized.entry(a).or_default();
        if !known.iter().any(|p| p.is_entailed_by(&regressed)) {
            known.retain(|p| !regressed.is_entailed_by(p));
            // The relaxation learns it too, so that heuristic values route around it: the
            // action needs the complement of one of the literals (a state that does not know
            // all of them knows such a complement, as every state is fully known here).
            let alternatives: Vec<_> = regressed.literals().map(|l| l.negated()).collect();
            known.push(regressed);
            self.stats.forbidden_pairs += 1;
            if self.compile_forbidden {
                self.required.push((a, alternatives));
                self.heuristic = AdditiveHeuristic::restricted(self.task, &self.required);
            }
        }
    }

    fn visit(&self, ps: &mut PolicySearch, s: StateIndex, round: u32) {
        if ps.stamp.len() <= s as usize {
            ps.stamp.resize(self.graph.len().max(s as usize + 1) * 2, 0);
        }
        ps.stamp[s as usize] = round;
    }

    fn visited(&self, ps: &PolicySearch, s: StateIndex, round: u32) -> bool {
        ps.stamp.get(s as usize).is_some_and(|&r| r == round)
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

/// The strong cyclic fixpoint with fairness on a policy graph: `nodes` are the reachable
/// nodes (indices below `n`), `step_of` gives a node's successors and whether its branching is
/// fair. νY. μX. goal ∪ {nodes with all successors in Y and, when fair, one in X, otherwise all in
/// X}. Returns which nodes are solved and the layer each was solved in.
pub(super) fn fair_fixpoint<'g>(
    n: usize,
    nodes: &[StateIndex],
    is_goal: impl Fn(StateIndex) -> bool,
    step_of: impl Fn(StateIndex) -> Option<(&'g [StateIndex], bool)>,
) -> (Vec<bool>, Vec<u32>) {
    let mut preds: FxHashMap<StateIndex, Vec<StateIndex>> = FxHashMap::default();
    for &s in nodes {
        if let Some((succ, _)) = step_of(s) {
            for &c in succ {
                preds.entry(c).or_default().push(s);
            }
        }
    }
    let mut y: FxHashSet<StateIndex> = nodes
        .iter()
        .copied()
        .filter(|&s| is_goal(s) || step_of(s).is_some())
        .collect();
    loop {
        let mut rank = vec![u32::MAX; n];
        let mut x: FxHashSet<StateIndex> = FxHashSet::default();
        let mut remaining: FxHashMap<StateIndex, usize> = FxHashMap::default();
        let mut queue = std::collections::VecDeque::new();
        for &s in nodes {
            if is_goal(s) {
                x.insert(s);
                rank[s as usize] = 0;
                queue.push_back(s);
            }
        }
        while let Some(s) = queue.pop_front() {
            for &q in preds.get(&s).map(Vec::as_slice).unwrap_or(&[]) {
                if x.contains(&q) || !y.contains(&q) {
                    continue;
                }
                let (succ, fair) = step_of(q).expect("policy nodes have a step");
                if !succ.iter().all(|c| y.contains(c)) {
                    continue;
                }
                let progress = if fair && succ.len() > 1 {
                    true
                } else {
                    let r = remaining.entry(q).or_insert(succ.len());
                    *r -= 1;
                    *r == 0
                };
                if progress {
                    x.insert(q);
                    rank[q as usize] = rank[s as usize] + 1;
                    queue.push_back(q);
                }
            }
        }
        if x == y {
            let mut solved = vec![false; n];
            for &s in &x {
                solved[s as usize] = true;
            }
            return (solved, rank);
        }
        y = x;
    }
}
