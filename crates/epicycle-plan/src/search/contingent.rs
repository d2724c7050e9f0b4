//! Depth-first AND-OR search with regressed solved states, for deterministic tasks with sensing.
//!
//! In a contingent task a knowledge state remembers every observation made on the way, so the
//! full-state plan is a tree with a leaf per combination of observations (contingent doors of
//! side 11: 11^5 of them), though what the rest of a plan needs is usually far less (not the
//! doors of the rows already passed). Here the AND-OR graph is searched depth first, and each
//! solved state is regressed to what its sub-plan needs: the steps' preconditions, the sensed
//! fluents it already knew, and what its outcomes' sub-plans need of it. The regressed state
//! becomes a *solved node*; a state found later that knows all of a solved node is solved by it
//! at once. This is the partial-state reuse of PRP and PO-PRP, for plans without loops: a node's
//! sub-plan is complete when the node is made, so nothing is ever strengthened or retired.
//!
//! A node's step is checked from the node's own knowledge: each of its outcomes must know all
//! of the node it leads to. Regression drops knowledge that the successor function derives
//! from state constraints or rules (the last closed door tells which door is open); when the
//! check fails, the node learns what the original state knew about the fluents the missing
//! literals depend on, and at worst it is the original state.
//!
//! Failure is remembered only when it is a proof (no branch below was cut because its state was
//! an ancestor); the plan is strong, as every sub-plan ends at the goal.

use super::engine::{Engine, Proves, UnsolvableIs};
use super::graph::StateIndex;
use super::nodes::Nodes;
use super::partial::Target;
use super::policy::{PolicyEnd, PolicySearch};
use super::weak::WeakEnd;
use super::{Search, SearchConfig, SolveResult, Tuning};
use crate::heuristics::INFINITE;
use crate::plan::{Guarantee, NodeId, Plan, PlanEdge, PlanNode, Reasoning};
use epicycle_task::{Budget, FluentId, KnowledgeState, Literal, StepOutcome, Task};

/// The depth-first AND-OR search with regressed solved states, for deterministic tasks with
/// sensing.
pub struct AndOr;

/// How many clauses far a solved state learns what its original state knew before it gives up
/// and keeps the whole original state ([`Search::learn_support`]). CLG's Wumpus world needs 3
/// (8×8: 4 493 plan nodes at 1, 1 815 at 2, 1 472 at 3 and beyond); the cap keeps the search for
/// support from walking the whole clause graph of tasks with thousands of clauses
/// (unknown-blocksworld) when nothing near helps.
const SUPPORT_DEPTH: usize = 4;

impl Engine for AndOr {
    fn name(&self) -> &'static str {
        "and-or"
    }

    fn proves(&self) -> Proves {
        Proves {
            guarantees: &[Guarantee::Strong],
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
        Search::new(task, config, budget, tuning, false)
            .run(|search, init| search.policy_mode(init, |search, init, _| search.run_and_or(init)))
    }
}

use rustc_hash::{FxHashMap, FxHashSet};

/// A state of the depth-first search: the transitions left to try and the outcomes solved so
/// far of the current one.
struct Frame {
    s: StateIndex,
    /// Transitions to try, best first.
    order: Vec<u32>,
    /// Index into `order` of the transition being tried.
    next: usize,
    /// What handles each solved outcome of the current transition, in order.
    children: Vec<Target>,
    /// Whether every failure below was a proof (none came from cutting a loop).
    exact: bool,
    /// Whether `order` holds only the weak plan's step so far: the other steps are expanded,
    /// evaluated and ordered only if it fails ([`Search::rest_order`]).
    rest_pending: bool,
}

/// The solved nodes: each partial state's transition and what handles each of its outcomes.
/// They are looked up through the weak searches' policy (`ps.nodes`), so that a weak plan ends
/// where a solved node takes over.
struct Solved {
    ps: PolicySearch,
    plan: FxHashMap<StateIndex, (u32, Vec<Target>)>,
    /// The transition a weak plan through a state took there: tried first.
    suggest: FxHashMap<StateIndex, u32>,
}

impl Solved {
    fn lookup(&mut self) -> &mut Nodes {
        self.ps.nodes.as_mut().expect("solved nodes")
    }
}

/// How a state stands before it is searched.
enum Status {
    Handled(Target),
    Failed { exact: bool },
    Open,
}

/// For each fluent, the fluents its knowledge may be derived from by the successor function:
/// the other fluents of the state constraints that mention it (and their validity fluents), and
/// the conditions of the rules that make it known.
fn support_index(task: &Task) -> Vec<Vec<FluentId>> {
    let mut support: Vec<FxHashSet<FluentId>> = vec![FxHashSet::default(); task.fluent_count()];
    for clause in &task.clauses {
        let fluents: Vec<FluentId> = clause
            .literals
            .iter()
            .map(|l| l.fluent)
            .chain(clause.validity)
            .collect();
        for l in &clause.literals {
            support[l.fluent.index()].extend(fluents.iter().copied());
        }
    }
    for rule in &task.rules {
        for l in &rule.literals {
            support[l.fluent.index()].extend(rule.condition.iter().map(|c| c.fluent));
        }
    }
    support
        .into_iter()
        .map(|s| {
            let mut v: Vec<FluentId> = s.into_iter().collect();
            v.sort();
            v
        })
        .collect()
}

/// Sets in `p` what `xs` knows of `f`, if anything.
fn keep_known(p: &mut KnowledgeState, xs: &KnowledgeState, f: FluentId) {
    for l in [Literal::pos(f), Literal::neg(f)] {
        if xs.knows(l) {
            p.set(l);
        }
    }
}

/// Whether two outcomes are the same: same choices, same observed literals in any order.
fn same_outcome(a: &StepOutcome, b: &StepOutcome) -> bool {
    a.choices == b.choices
        && a.observed.len() == b.observed.len()
        && a.observed.iter().all(|l| b.observed.contains(l))
}

impl Search<'_> {
    /// Searches for a strong plan depth first, reusing solved partial states.
    pub(super) fn run_and_or(&mut self, init: StateIndex) -> Result<Plan, PolicyEnd> {
        let support = support_index(self.task);
        let mut ps = PolicySearch::new();
        ps.nodes = Some(Nodes::default());
        let mut solved = Solved {
            ps,
            plan: FxHashMap::default(),
            suggest: FxHashMap::default(),
        };
        let mut failed: FxHashSet<StateIndex> = FxHashSet::default();
        let mut on_stack: FxHashSet<StateIndex> = FxHashSet::default();
        let root = match self.status(init, &solved, &failed, &on_stack) {
            Status::Handled(t) => return Ok(self.extract_and_or(t, &solved)),
            Status::Failed { .. } => return Err(PolicyEnd::Dead),
            Status::Open => self.frame(init, &mut solved),
        };
        on_stack.insert(init);
        let mut stack = vec![root];
        loop {
            if self.out_of_budget() {
                self.stats.policy_nodes = solved.plan.len();
                return Err(PolicyEnd::Limit);
            }
            let f = stack.last_mut().expect("a frame");
            if f.next == f.order.len() && f.rest_pending {
                // The weak plan's step failed: now the others.
                let (s, tried) = (f.s, f.order[0]);
                let rest = self.rest_order(s, Some(tried), None);
                let f = stack.last_mut().expect("a frame");
                f.order.extend(rest);
                f.rest_pending = false;
                continue;
            }
            if f.next == f.order.len() {
                // No transition works here.
                let f = stack.pop().expect("a frame");
                on_stack.remove(&f.s);
                if f.exact {
                    failed.insert(f.s);
                }
                let Some(parent) = stack.last_mut() else {
                    self.stats.policy_nodes = solved.plan.len();
                    if !f.exact {
                        self.incomplete = true;
                    }
                    return Err(PolicyEnd::Dead);
                };
                parent.exact &= f.exact;
                parent.next += 1;
                parent.children.clear();
                continue;
            }
            let t = f.order[f.next];
            let succ = &self.graph.info[f.s as usize].transitions[t as usize].succ;
            let k = f.children.len();
            if k == succ.len() {
                // Every outcome is solved: regress.
                let f = stack.pop().expect("a frame");
                on_stack.remove(&f.s);
                let target = self.solve_node(f.s, t, &f.children, &support, &mut solved);
                match stack.last_mut() {
                    Some(parent) => parent.children.push(target),
                    None => {
                        self.stats.policy_nodes = solved.plan.len();
                        return Ok(self.extract_and_or(target, &solved));
                    }
                }
                continue;
            }
            let c = succ[k];
            match self.status(c, &solved, &failed, &on_stack) {
                Status::Handled(target) => f.children.push(target),
                Status::Failed { exact } => {
                    f.exact &= exact;
                    f.next += 1;
                    f.children.clear();
                }
                Status::Open => {
                    on_stack.insert(c);
                    let frame = self.frame(c, &mut solved);
                    stack.push(frame);
                }
            }
        }
    }

    /// What stands for `c` before it is searched: the goal, a solved node it knows all of, a
    /// remembered failure, an ancestor (a loop, cut: no proof) or a relaxed dead end.
    fn status(
        &mut self,
        c: StateIndex,
        solved: &Solved,
        failed: &FxHashSet<StateIndex>,
        on_stack: &FxHashSet<StateIndex>,
    ) -> Status {
        if self.graph.info[c as usize].goal {
            return Status::Handled(Target::Goal(c));
        }
        let nodes = solved.ps.nodes.as_ref().expect("solved nodes");
        if let Some(r) = nodes.find(&self.graph, self.graph.state(c), None) {
            return Status::Handled(Target::Node(r));
        }
        if failed.contains(&c) || self.graph.info[c as usize].dead {
            return Status::Failed { exact: true };
        }
        if on_stack.contains(&c) {
            return Status::Failed { exact: false };
        }
        if self.evaluate(c) == INFINITE {
            return Status::Failed { exact: true };
        }
        Status::Open
    }

    /// Orders the transitions of `s`: the step of a weak plan from `s` (to the goal or a solved
    /// node) first, then helpful steps, then by the worst and the total heuristic value of the
    /// outcomes. Steps with a dead-end outcome are left out.
    ///
    /// The weak plan's step is usually the one that works, so when it has no outcome that loops
    /// back to `s` it is the frame's only step at first: the other steps are expanded and their
    /// outcomes evaluated only if it fails. On large grids with sensing (hazards, doors) those
    /// evaluations were most of the search.
    fn frame(&mut self, s: StateIndex, solved: &mut Solved) -> Frame {
        if !solved.suggest.contains_key(&s) {
            match self.weak_search(s, &mut solved.ps) {
                WeakEnd::Path(path) => {
                    for (x, t) in path {
                        solved.suggest.entry(x).or_insert(t);
                    }
                }
                // Every state the search saw is a dead end: without this the depth-first
                // search went round such a region along every path into it (ubw_p6-4: 208 000
                // frames over 340 states, each with its own failing weak search), as their
                // failures come from cut loops and are not remembered.
                WeakEnd::Dead(region) => {
                    for x in region {
                        let info = &mut self.graph.info[x as usize];
                        if !info.dead {
                            info.dead = true;
                            self.stats.dead_ends += 1;
                        }
                    }
                }
                WeakEnd::Limit => {}
            }
        }
        let first = solved.suggest.get(&s).copied();
        let alone = first.filter(|&t| {
            let tr = &self.graph.info[s as usize].transitions[t as usize];
            !tr.is_forget() && tr.succ.iter().all(|&c| c != s)
        });
        let (order, rest_pending) = match alone {
            Some(t) => (vec![t], true),
            None => (self.rest_order(s, None, first), false),
        };
        Frame {
            s,
            order,
            next: 0,
            children: Vec::new(),
            exact: true,
            rest_pending,
        }
    }

    /// Expands `s` and orders its transitions but `skip`, `first` first (see [`Search::frame`]).
    fn rest_order(&mut self, s: StateIndex, skip: Option<u32>, first: Option<u32>) -> Vec<u32> {
        self.expand(s);
        let helpful = self.helpful.get(&s).cloned().unwrap_or_default();
        let mut scored: Vec<(bool, u32, u64, u32)> = Vec::new();
        let count = self.graph.info[s as usize].transitions.len();
        'next: for t in 0..count {
            let tr = &self.graph.info[s as usize].transitions[t];
            if tr.is_forget() || Some(t as u32) == skip {
                continue;
            }
            let pref = tr.step.iter().any(|a| helpful.binary_search(a).is_ok());
            let succ = tr.succ.clone();
            let (mut worst, mut total) = (0u32, 0u64);
            for c in succ.iter().copied() {
                if c == s {
                    continue 'next;
                }
                let h = self.evaluate(c);
                if h == INFINITE {
                    continue 'next;
                }
                worst = worst.max(h);
                total += u64::from(h);
            }
            let t = t as u32;
            if Some(t) == first {
                (worst, total) = (0, 0);
            }
            scored.push((!pref && Some(t) != first, worst, total, t));
        }
        scored.sort_unstable();
        scored.into_iter().map(|(_, _, _, t)| t).collect()
    }

    /// Makes the solved node for state `x`, whose transition `t` has every outcome handled by
    /// `children`: the regression of `x` through the transition, checked from its own
    /// knowledge and strengthened until the check passes.
    fn solve_node(
        &mut self,
        x: StateIndex,
        t: u32,
        children: &[Target],
        support: &[Vec<FluentId>],
        solved: &mut Solved,
    ) -> Target {
        let step = self.graph.info[x as usize].transitions[t as usize]
            .step
            .clone();
        let xs = self.graph.state(x).to_state();
        let keep = |p: &mut KnowledgeState, f: FluentId| keep_known(p, &xs, f);
        let targets: Vec<KnowledgeState> = children.iter().map(|&c| self.target_state(c)).collect();
        let mut p = KnowledgeState::unknown(self.task.fluent_count());
        for &a in step.iter() {
            // Sensing what `x` knows gives one outcome; not knowing it would give two.
            for &f in &self.task.action(a).observes {
                keep(&mut p, f);
            }
        }
        for (j, target) in targets.iter().enumerate() {
            for l in self.regress(target, x, t, j).literals() {
                p.set(l);
            }
        }
        let dist = 1 + children
            .iter()
            .map(|c| match c {
                Target::Goal(_) => 0,
                Target::Node(r) => solved.lookup().dist(*r),
            })
            .max()
            .unwrap_or(0);
        let (g, h) = (self.graph.info[x as usize].g, self.graph.info[x as usize].h);
        let mut depth = 1;
        loop {
            let r = self.add_state(p.clone(), g, h);
            if solved.plan.contains_key(&r) {
                return Target::Node(r); // made below, from another state
            }
            if r == x {
                break;
            }
            let Some(rt) = self.transition_for(r, &step) else {
                break;
            };
            // Each outcome of the step at `r` must be one of `x`'s and know all of its target.
            let mut edges = Vec::new();
            let mut missing: Vec<FluentId> = Vec::new();
            let rtr = &self.graph.info[r as usize].transitions[rt as usize];
            let xtr = &self.graph.info[x as usize].transitions[t as usize];
            for (o, &c) in rtr.outcomes.iter().zip(rtr.succ.iter()) {
                match xtr.outcomes.iter().position(|xo| same_outcome(xo, o)) {
                    Some(j) => {
                        let cs = &self.graph.state(c);
                        missing.extend(
                            targets[j]
                                .literals()
                                .filter(|&l| !cs.knows(l))
                                .map(|l| l.fluent),
                        );
                        edges.push(children[j]);
                    }
                    None => missing.extend(o.observed.iter().map(|l| l.fluent)),
                }
            }
            if missing.is_empty() && edges.len() == xtr.succ.len() {
                solved.plan.insert(r, (rt, edges));
                let graph = &self.graph;
                solved.lookup().add(graph, r, dist);
                return Target::Node(r);
            }
            // Learn what `x` knew of what the missing knowledge derives from.
            if !self.learn_support(&mut p, &xs, &missing, &step, support, &mut depth) {
                break;
            }
        }
        // The state itself, with the transition as it is.
        let r = x;
        solved.plan.insert(r, (t, children.to_vec()));
        let graph = &self.graph;
        solved.lookup().add(graph, r, dist);
        Target::Node(r)
    }

    /// Adds to `p` what `xs` knew of the fluents the `missing` knowledge derives from: each
    /// missing fluent, the fluents of the clauses and rules that mention it ([`support_index`])
    /// and the conditions of the step's effects on it. When that adds nothing, the search goes on
    /// along the supports of what was learned, one clause further at a time, until something is
    /// learned: a literal the successor function derives through a chain of clauses (a stench
    /// observed next to two cells, one of which an earlier observation cleared) needs the
    /// knowledge at the chain's far end. `depth` is how many clauses far the last call went:
    /// the next one goes at least as far. Returns whether `p` changed.
    fn learn_support(
        &self,
        p: &mut KnowledgeState,
        xs: &KnowledgeState,
        missing: &[FluentId],
        step: &[epicycle_task::ActionId],
        support: &[Vec<FluentId>],
        depth: &mut usize,
    ) -> bool {
        let before = p.clone();
        let keep = |p: &mut KnowledgeState, f: FluentId| keep_known(p, xs, f);
        // Breadth first from the missing fluents along the supports, `depth` clauses far,
        // further while nothing is learned.
        let mut reached: FxHashSet<FluentId> = FxHashSet::default();
        let mut layer: Vec<FluentId> = Vec::new();
        for &f in missing {
            keep(p, f);
            if reached.insert(f) {
                layer.push(f);
            }
            for &a in step {
                for eff in &self.task.action(a).outcomes[0].effects {
                    if eff.literals.iter().any(|l| l.fluent == f) {
                        for c in &eff.condition {
                            keep(p, c.fluent);
                        }
                    }
                }
            }
        }
        let mut level = 0;
        while (level < *depth || *p == before) && !layer.is_empty() && level < SUPPORT_DEPTH {
            let mut next = Vec::new();
            for f in layer {
                for &g in &support[f.index()] {
                    if reached.insert(g) {
                        keep(p, g);
                        next.push(g);
                    }
                }
            }
            layer = next;
            level += 1;
        }
        *depth = (*depth).max(level);
        *p != before
    }

    /// Builds the plan of the solved nodes reachable from `root`.
    fn extract_and_or(&self, root: Target, solved: &Solved) -> Plan {
        let mut nodes: Vec<PlanNode> = Vec::new();
        let mut ids: FxHashMap<StateIndex, NodeId> = FxHashMap::default();
        let mut goal_ids: FxHashMap<KnowledgeState, NodeId> = FxHashMap::default();
        let mut order: Vec<StateIndex> = Vec::new();
        let mut stack = vec![root];
        while let Some(target) = stack.pop() {
            let (state, goal) = match target {
                Target::Goal(c) => {
                    let state = self.goal_literals(c);
                    if goal_ids.contains_key(&state) {
                        continue;
                    }
                    goal_ids.insert(state.clone(), NodeId(nodes.len() as u32));
                    (state, true)
                }
                Target::Node(r) => {
                    if ids.contains_key(&r) {
                        continue;
                    }
                    ids.insert(r, NodeId(nodes.len() as u32));
                    order.push(r);
                    stack.extend(solved.plan[&r].1.iter().copied());
                    (self.graph.state(r).to_state(), false)
                }
            };
            nodes.push(PlanNode {
                state,
                step: Vec::new(),
                goal,
                edges: Vec::new(),
            });
        }
        let id = |target: Target| match target {
            Target::Goal(c) => goal_ids[&self.goal_literals(c)],
            Target::Node(r) => ids[&r],
        };
        for &r in &order {
            let (t, children) = &solved.plan[&r];
            let tr = &self.graph.info[r as usize].transitions[*t as usize];
            let mut edges: Vec<PlanEdge> = children
                .iter()
                .zip(tr.outcomes.iter())
                .map(|(&c, outcome)| PlanEdge {
                    to: id(c),
                    outcome: outcome.clone(),
                })
                .collect();
            super::sort_edges(&mut edges);
            let node = &mut nodes[ids[&r].index()];
            node.step = tr.step.to_vec();
            node.edges = edges;
        }
        Plan {
            guarantee: Guarantee::Strong,
            initial: id(root),
            nodes,
            reasoning: Reasoning::Knowledge,
        }
    }
}
