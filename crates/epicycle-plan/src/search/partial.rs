//! Partial-state policies: PRP's regression of weak plans, at the knowledge level.
//!
//! The policy search of `policy.rs` gives a step to every knowledge state its policy reaches. In
//! domains where irrelevant knowledge varies (which spare tyres are left behind, which doors were
//! sensed on the way), that is exponentially many states. Here each weak plan is regressed from
//! its end to partial states: a node knows only what the rest of its plan needs (the step's
//! precondition, the conditions of effects that matter, what no effect changes). A state that
//! knows all of a node is handled by it, so one node serves every state that agrees on what
//! matters.
//!
//! A partial state *is* a knowledge state, so a node's step has knowledge-level successors of its
//! own, and the plan is closed over those: every outcome of every node must reach the goal or
//! know all of another node. Then the plan is valid as it stands, and the verifier checks it like
//! any other. Each node keeps a *witness*, the full state of the weak plan it was regressed from.
//! When a node's own outcome is handled by nothing, the witness's outcome is planned for instead
//! (it knows more), and the node is strengthened with the regression of that plan: a node forgot
//! something only when a later branch needs it (in triangle-tireworld, whether a spare lies at the
//! next location). Strengthening never adds what the witness does not know, so in the worst case
//! a node becomes its witness and the search is the full-state search again.
//!
//! Dead ends and forbidden steps are learned at the witnesses, which are states the full-state
//! search would reach too; a node whose witness step leads to a dead end is retired, and the
//! nodes whose outcomes it handled plan again.

use super::engine::{Engine, Proves, UnsolvableIs};
use super::graph::StateIndex;
use super::label::fair_fixpoint;
use super::nodes::{NodeInfo, Nodes};
use super::policy::{PolicyEnd, PolicySearch};
use super::{Search, SearchConfig, SolveResult, Tuning};
use crate::plan::{Guarantee, NodeId, Plan, PlanEdge, PlanNode};
use epicycle_task::{Budget, KnowledgeState, Task};
use rustc_hash::{FxHashMap, FxHashSet};

/// The partial-state policy search: PRP's regression of weak plans, at the knowledge level.
pub struct PartialPolicy;

impl Engine for PartialPolicy {
    fn name(&self) -> &'static str {
        "partial-policy"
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
        Search::new(task, config, budget, tuning, false)
            .run(|search, init| search.policy_mode(init, Search::run_partial_policy))
    }
}

/// What a weak plan or an outcome ends at: a goal state or a node.
#[derive(Clone, Copy, Debug)]
pub(super) enum Target {
    Goal(StateIndex),
    Node(StateIndex),
}

impl Search<'_> {
    /// Runs the policy search with partial-state nodes; on success returns the plan.
    pub(super) fn run_partial_policy(
        &mut self,
        init: StateIndex,
        ps: &mut PolicySearch,
    ) -> Result<Plan, PolicyEnd> {
        ps.regressable = self.task.rules.is_empty() && self.task.clauses.is_empty();
        ps.nodes = Some(Nodes::default());
        let mut work: Vec<(StateIndex, usize)> = Vec::new();
        loop {
            let root = match self.target_of(init, ps) {
                Some(Target::Node(r)) => r,
                Some(Target::Goal(_)) => {
                    return Ok(self.extract_partial(init, &[init], &FxHashMap::default(), ps));
                }
                None => match self.weak_plan(init, ps) {
                    Some(path) => self.adopt(init, &path, ps, &mut work),
                    None if self.stopped() => return Err(PolicyEnd::Limit),
                    None => return Err(PolicyEnd::Dead),
                },
            };
            while let Some((n, k)) = work.pop() {
                if self.out_of_budget() {
                    return Err(PolicyEnd::Limit);
                }
                self.close_outcome(n, k, ps, &mut work);
                ps.bound = None;
                if self.stopped() {
                    return Err(PolicyEnd::Limit);
                }
            }
            if !ps.policy.contains_key(&root) {
                continue; // the root was retired: plan for the initial state again
            }
            let (order, succ) = self.node_graph(root, ps, &mut work);
            if !work.is_empty() {
                continue;
            }
            let (solved, _) = fair_fixpoint(
                self.graph.len(),
                &order,
                |s| self.graph.info[s as usize].goal,
                |s| succ.get(&s).map(|(c, fair)| (c.as_slice(), *fair)),
            );
            if solved[root as usize] {
                return Ok(self.extract_partial(root, &order, &succ, ps));
            }
            // Nodes on loops with no fair way out: forbid their steps, there and at their
            // witnesses, and plan again (heuristic: this proves nothing).
            let rejected: Vec<StateIndex> = order
                .iter()
                .copied()
                .filter(|&s| !solved[s as usize] && !self.graph.info[s as usize].goal)
                .collect();
            if rejected.is_empty() {
                return Err(PolicyEnd::Dead);
            }
            if ps.dirty || !ps.bounded {
                // Dead ends found in this round removed steps the rest of the policy was built
                // on: build it again from scratch, keeping what was learned (PRP's restart).
                // Loops without a way out come from nodes whose plans lead back: from now on
                // only nodes nearer the goal handle an outcome.
                ps.bounded |= !ps.dirty;
                ps.dirty = false;
                ps.policy.clear();
                ps.nodes = Some(Nodes::default());
                self.stats.restarts += 1;
                continue;
            }
            ps.heuristic_forbids = true;
            for r in rejected {
                let info = ps.nodes.as_ref().expect("partial mode").info[&r];
                if let Some(t) = ps.policy.get(&r) {
                    ps.forbidden.insert((r, *t));
                }
                ps.forbidden.insert((info.witness, info.witness_t));
                self.retire(r, ps);
            }
        }
    }

    /// What handles `c` under the current bound: the goal, or a node (see [`Nodes::handler`]).
    fn target_of(&self, c: StateIndex, ps: &PolicySearch) -> Option<Target> {
        if self.graph.info[c as usize].goal {
            return Some(Target::Goal(c));
        }
        ps.nodes
            .as_ref()
            .expect("partial mode")
            .find(&self.graph, self.graph.state(c), ps.bound)
            .map(Target::Node)
    }

    /// Whether outcome `k` of node `n` (successor `c`) is handled: `c` is a goal, or knows all
    /// of the live node its edge points at.
    fn edge_ok(
        &self,
        ps: &PolicySearch,
        n: StateIndex,
        k: usize,
        c: StateIndex,
    ) -> Option<StateIndex> {
        if self.graph.info[c as usize].goal {
            return Some(c);
        }
        let nodes = ps.nodes.as_ref().expect("partial mode");
        let &m = nodes.edges.get(&(n, k as u32))?;
        (ps.policy.contains_key(&m) && self.graph.state(m).is_entailed_by(self.graph.state(c)))
            .then_some(m)
    }

    /// Makes nodes of the weak plan `path` from `start`, regressing from its end; returns the
    /// node at `start`.
    fn adopt(
        &mut self,
        start: StateIndex,
        path: &[(StateIndex, u32)],
        ps: &mut PolicySearch,
        work: &mut Vec<(StateIndex, usize)>,
    ) -> StateIndex {
        let &(last, t) = path.last().expect("a weak plan has a step");
        let end = self.graph.info[last as usize].transitions[t as usize]
            .succ
            .iter()
            .find_map(|&c| self.target_of(c, ps))
            .expect("a weak plan ends at the goal or a node");
        let mut dist = match end {
            Target::Goal(_) => 0,
            Target::Node(r) => ps.nodes.as_ref().expect("partial mode").info[&r].dist,
        };
        let mut end = end;
        let mut target = self.target_state(end);
        let mut node = start;
        for (i, &(x, t)) in path.iter().enumerate().rev() {
            let next = path.get(i + 1).map(|&(y, _)| y);
            let tr = &self.graph.info[x as usize].transitions[t as usize];
            let j = match next {
                Some(y) => tr.succ.iter().position(|&c| c == y),
                None => tr
                    .succ
                    .iter()
                    .position(|&c| target.is_entailed_by(self.graph.state(c))),
            }
            .expect("the weak plan follows its transitions");
            let regressed = self.regress(&target, x, t, j);
            dist += 1;
            node = self.make_node(regressed, x, t, dist, Some(end), ps, work);
            end = Target::Node(node);
            target = self.graph.state(node).to_state();
        }
        node
    }

    /// Makes (or finds) the node with partial state `state` and the step of transition `wt` of
    /// its witness `w`. With `target`, the node's own step must have an outcome that knows all of
    /// it; otherwise (or when the step does nothing in `state`) the witness itself is the node.
    #[allow(clippy::too_many_arguments)]
    fn make_node(
        &mut self,
        state: KnowledgeState,
        w: StateIndex,
        wt: u32,
        dist: u32,
        target: Option<Target>,
        ps: &mut PolicySearch,
        work: &mut Vec<(StateIndex, usize)>,
    ) -> StateIndex {
        let target_state = target.map(|t| self.target_state(t));
        let target = target.zip(target_state.as_ref());
        let g = self.graph.info[w as usize].g;
        let h = self.graph.info[w as usize].h;
        let mut r = self.add_state(state, g, h);
        // A retired node is not made again: its replacement is used when the witness knows all
        // of it, else the witness.
        while let Some(&next) = ps.nodes.as_ref().expect("partial mode").replaced.get(&r) {
            r = next;
        }
        if r != w && !self.graph.state(r).is_entailed_by(self.graph.state(w)) {
            r = w;
        }
        let step: super::graph::Step = self.graph.info[w as usize].transitions[wt as usize]
            .step
            .clone();
        if let Some(&t) = ps.policy.get(&r) {
            // A node that knows the same but takes another step would take it here too, and
            // its plan need not fit what follows (a sensing node would sense again): keep to
            // the witness then.
            if r == w || *self.graph.info[r as usize].transitions[t as usize].step == *step {
                return r;
            }
            r = w;
            if ps.policy.contains_key(&w) {
                return w;
            }
        }
        let mut t = if r == w {
            Some(wt)
        } else {
            self.transition_for(r, &step)
        };
        // The outcome that leads to the target.
        let mut towards = None;
        if let (Some(tr), Some((_, target))) = (t, target) {
            let tr = &self.graph.info[r as usize].transitions[tr as usize];
            towards = tr
                .succ
                .iter()
                .position(|&c| target.is_entailed_by(self.graph.state(c)));
            if towards.is_none() {
                t = None;
            }
        }
        if t.is_none() || ps.forbidden.contains(&(r, t.unwrap_or(0))) {
            if r == w || ps.policy.contains_key(&w) {
                return w;
            }
            r = w;
            t = Some(wt);
            towards = target.and_then(|(_, target)| {
                self.graph.info[w as usize].transitions[wt as usize]
                    .succ
                    .iter()
                    .position(|&c| target.is_entailed_by(self.graph.state(c)))
            });
        }
        let t = t.expect("a transition");
        ps.policy.insert(r, t);
        let state = self.graph.state(r).to_state();
        ps.nodes.as_mut().expect("partial mode").insert(
            &self.graph,
            &state,
            r,
            NodeInfo {
                key: None,
                dist,
                witness: w,
                witness_t: wt,
            },
        );
        if let (Some(k), Some((Target::Node(m), _))) = (towards, target) {
            ps.nodes
                .as_mut()
                .expect("partial mode")
                .edges
                .insert((r, k as u32), m);
        }
        let outcomes = self.graph.info[r as usize].transitions[t as usize]
            .succ
            .len();
        work.extend((0..outcomes).map(|k| (r, k)));
        r
    }

    /// Makes outcome `k` of node `n` handled: by planning for the witness's outcome and
    /// strengthening `n` with what that plan needs, or by retiring `n` when the witness's outcome
    /// is a dead end.
    fn close_outcome(
        &mut self,
        n: StateIndex,
        k: usize,
        ps: &mut PolicySearch,
        work: &mut Vec<(StateIndex, usize)>,
    ) {
        let Some(&t) = ps.policy.get(&n) else {
            return; // retired
        };
        let c = self.graph.info[n as usize].transitions[t as usize].succ[k];
        if self.edge_ok(ps, n, k, c).is_some() {
            return;
        }
        let info = ps.nodes.as_ref().expect("partial mode").info[&n];
        let (w, wt) = (info.witness, info.witness_t);
        let outcome = self.graph.info[n as usize].transitions[t as usize].outcomes[k].clone();
        let wtr = &self.graph.info[w as usize].transitions[wt as usize];
        let j = (0..wtr.succ.len()).find(|&j| {
            wtr.outcomes[j].choices == outcome.choices
                && outcome
                    .observed
                    .iter()
                    .all(|&l| self.graph.state(wtr.succ[j]).knows(l))
        });
        let Some(j) = j else {
            // The outcome cannot happen at the witness: the node must know why.
            let mut stronger = self.graph.state(n).to_state();
            let ws = &self.graph.state(w);
            for l in &outcome.observed {
                for v in [*l, l.negated()] {
                    if ws.knows(v) {
                        stronger.set(v);
                    }
                }
            }
            self.strengthen(n, stronger, None, ps, work);
            return;
        };
        let cf = wtr.succ[j];
        let known_dead = self.graph.info[cf as usize].dead;
        // Only nodes nearer the goal than `n` handle the witness's outcome: a node farther away
        // may be one whose plan leads back to `n`, a loop the witness does not make. (Loops the
        // witness does make close where a regressed state is a node already.) An outcome that
        // leaves the witness as it was is handled by `n` itself.
        ps.bound = ps.bounded.then_some(info.dist);
        let here = (cf == w).then_some(Target::Node(n));
        let target = match here.or_else(|| self.target_of(cf, ps)) {
            Some(target) => target,
            None => match (!known_dead).then(|| self.weak_plan(cf, ps)).flatten() {
                Some(path) => Target::Node(self.adopt(cf, &path, ps, work)),
                None => {
                    if self.stopped() {
                        return;
                    }
                    // A dead end even knowing what the witness knows: its step is no good.
                    if !self.graph.info[cf as usize].dead {
                        self.graph.info[cf as usize].dead = true;
                        self.stats.dead_ends += 1;
                    }
                    self.learn_forbidden(w, wt, j, ps);
                    ps.forbidden.insert((w, wt));
                    ps.dirty = true;
                    self.retire(n, ps);
                    return;
                }
            },
        };
        ps.bound = None;
        if !ps.policy.contains_key(&n) {
            return;
        }
        let target_state = self.target_state(target);
        if target_state.is_entailed_by(self.graph.state(c)) {
            if let Target::Node(m) = target {
                ps.nodes
                    .as_mut()
                    .expect("partial mode")
                    .edges
                    .insert((n, k as u32), m);
            }
            return;
        }
        let mut stronger = self.regress(&target_state, w, wt, j);
        for l in self.graph.state(n).literals() {
            stronger.set(l);
        }
        self.strengthen(n, stronger, Some(target), ps, work);
    }

    /// Replaces node `n` by one that knows `stronger` (or by its witness when that adds
    /// nothing), with the same step.
    fn strengthen(
        &mut self,
        n: StateIndex,
        stronger: KnowledgeState,
        target: Option<Target>,
        ps: &mut PolicySearch,
        work: &mut Vec<(StateIndex, usize)>,
    ) {
        let info = ps.nodes.as_ref().expect("partial mode").info[&n];
        let stronger = if stronger == self.graph.state(n) {
            self.graph.state(info.witness).to_state()
        } else {
            stronger
        };
        self.retire(n, ps);
        let m = self.make_node(
            stronger,
            info.witness,
            info.witness_t,
            info.dist,
            target,
            ps,
            work,
        );
        if m != n {
            ps.nodes
                .as_mut()
                .expect("partial mode")
                .replaced
                .insert(n, m);
        }
    }

    fn retire(&mut self, n: StateIndex, ps: &mut PolicySearch) {
        ps.policy.remove(&n);
        ps.nodes.as_mut().expect("partial mode").remove(n);
    }

    /// The node graph reachable from `root`: nodes (and goal states) in visiting order, and each
    /// node's targets per outcome with its fairness. Outcomes nothing handles go to `work`.
    #[allow(clippy::type_complexity)]
    fn node_graph(
        &self,
        root: StateIndex,
        ps: &PolicySearch,
        work: &mut Vec<(StateIndex, usize)>,
    ) -> (
        Vec<StateIndex>,
        FxHashMap<StateIndex, (Vec<StateIndex>, bool)>,
    ) {
        let mut order = Vec::new();
        let mut succ = FxHashMap::default();
        let mut seen = FxHashSet::default();
        let mut stack = vec![root];
        while let Some(s) = stack.pop() {
            if !seen.insert(s) {
                continue;
            }
            order.push(s);
            if self.graph.info[s as usize].goal {
                continue;
            }
            let t = ps.policy[&s];
            let tr = &self.graph.info[s as usize].transitions[t as usize];
            let mut targets = Vec::with_capacity(tr.succ.len());
            for (k, &c) in tr.succ.iter().enumerate() {
                match self.edge_ok(ps, s, k, c) {
                    Some(m) => {
                        targets.push(m);
                        stack.push(m);
                    }
                    None => work.push((s, k)),
                }
            }
            succ.insert(s, (targets, tr.fair));
        }
        (order, succ)
    }

    /// Builds the plan graph of the partial-state policy.
    fn extract_partial(
        &self,
        root: StateIndex,
        order: &[StateIndex],
        succ: &FxHashMap<StateIndex, (Vec<StateIndex>, bool)>,
        ps: &PolicySearch,
    ) -> Plan {
        let mut id_of: FxHashMap<StateIndex, NodeId> = FxHashMap::default();
        let mut goal_ids: FxHashMap<KnowledgeState, NodeId> = FxHashMap::default();
        let mut nodes: Vec<PlanNode> = Vec::new();
        for &s in order {
            let id = if self.graph.info[s as usize].goal {
                let state = self.goal_literals(s);
                *goal_ids.entry(state.clone()).or_insert_with(|| {
                    nodes.push(PlanNode {
                        state,
                        step: Vec::new(),
                        goal: true,
                        edges: Vec::new(),
                    });
                    NodeId(nodes.len() as u32 - 1)
                })
            } else {
                nodes.push(PlanNode {
                    state: self.graph.state(s).to_state(),
                    step: Vec::new(),
                    goal: false,
                    edges: Vec::new(),
                });
                NodeId(nodes.len() as u32 - 1)
            };
            id_of.insert(s, id);
        }
        for &s in order {
            let Some((targets, _)) = succ.get(&s) else {
                continue;
            };
            let tr = &self.graph.info[s as usize].transitions[ps.policy[&s] as usize];
            let mut edges: Vec<PlanEdge> = targets
                .iter()
                .zip(tr.outcomes.iter())
                .map(|(c, outcome)| PlanEdge {
                    to: id_of[c],
                    outcome: outcome.clone(),
                })
                .collect();
            super::sort_edges(&mut edges);
            let node = &mut nodes[id_of[&s].index()];
            node.step = tr.step.to_vec();
            node.edges = edges;
        }
        let mut plan = Plan {
            guarantee: Guarantee::StrongCyclic,
            initial: id_of[&root],
            nodes,
            reasoning: crate::plan::Reasoning::Knowledge,
        };
        if plan.is_acyclic() {
            plan.guarantee = Guarantee::Strong;
        }
        plan
    }
}
