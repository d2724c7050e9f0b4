//! Iterative depth-first policy search over the AND/OR graph (Paladinus's idea): a second
//! strategy for FOND tasks, run when the partial-state policy search gave up (see
//! `docs/engines.md` for why it gets no share of the time).
//!
//! The policy searches of `policy.rs` and `partial.rs` grow a policy from weak plans found
//! greedily on the determinisation, so a misleading heuristic sends every weak plan the same
//! way. This search instead commits to a step at a state only when every outcome of it can be
//! closed, trying the steps in order of their worst outcome's h-FF value and backtracking over
//! them, within a depth bound (on steps from the initial state plus the heuristic estimate)
//! that grows from one iteration to the next.
//!
//! An outcome that leads back to a state on the search stack closes a loop. Loops are handled
//! as Tarjan's strongly connected components: a state whose outcomes reach back above it stays
//! tentative, and when the root of its component is done the whole component is checked with
//! the strong cyclic fixpoint under fairness ([`fair_fixpoint`]), its exits being goal states
//! and states solved before. A component that passes is solved for good (its policy is closed
//! and checked), across iterations; one that fails makes its root try its next step.
//!
//! What fails in an iteration is remembered with the depth it had left (and fails again with
//! as little), which ignores how the stack around it differed: a pruning, so this engine never
//! proves anything. When an iteration fails without the bound having cut anything it gives up
//! (`incomplete`); otherwise the budget ends it. Its plans are policies over full knowledge
//! states, checked again as a whole before they are returned.

use super::engine::{Engine, Proves, UnsolvableIs};
use super::graph::StateIndex;
use super::label::{fair_fixpoint, Labels};
use super::policy::{PolicyEnd, PolicySearch};
use super::{Search, SearchConfig, SolveResult, Tuning};
use crate::heuristics::INFINITE;
use crate::plan::{Guarantee, Plan};
use epicycle_task::{Budget, Task};
use rustc_hash::{FxHashMap, FxHashSet};

/// The iterative depth-first policy search over the AND/OR graph of full knowledge states.
pub struct DepthFirst;

impl Engine for DepthFirst {
    fn name(&self) -> &'static str {
        "depth-first"
    }

    fn proves(&self) -> Proves {
        Proves {
            guarantees: &[Guarantee::Strong, Guarantee::StrongCyclic],
            // It answers `unsolvable` only when the initial state is a dead end of the
            // relaxation (a proof over knowledge states); otherwise it gives up.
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
            .run(|search, init| search.policy_mode(init, Search::run_depth_first))
    }
}

/// How a visit of a state ended.
enum Visit {
    /// No step closes it within the bound.
    Fail,
    /// Closed, relying on the states on the stack from this index on (`u32::MAX`: on none).
    Closed(u32),
}

/// The search's bookkeeping. `solved` and `policy` at solved states last across iterations;
/// the rest is one iteration's.
#[derive(Default)]
struct Dfs {
    /// States whose policy is closed and checked.
    solved: FxHashSet<StateIndex>,
    /// The step (transition) chosen at each solved or tentative state.
    policy: FxHashMap<StateIndex, u32>,
    /// The visiting index of each state on the component stack.
    index: FxHashMap<StateIndex, u32>,
    /// Tentative states, in visiting order (Tarjan's stack).
    stack: Vec<StateIndex>,
    next_index: u32,
    /// The depth left when a state failed.
    failed: FxHashMap<StateIndex, u32>,
    /// The bound on depth plus heuristic value.
    bound: u32,
    /// The least depth plus heuristic value cut by the bound.
    next_bound: u32,
    /// Whether the bound cut anything in this iteration.
    cut: bool,
}

impl Search<'_> {
    /// Iterates the depth-first search with a growing bound until the initial state is solved,
    /// an iteration fails without the bound cutting anything, or the budget runs out.
    pub(super) fn run_depth_first(
        &mut self,
        init: StateIndex,
        ps: &mut PolicySearch,
    ) -> Result<Plan, PolicyEnd> {
        // Nothing here is a proof: a failure is `incomplete` (see `policy_mode`).
        ps.heuristic_forbids = true;
        let mut dfs = Dfs {
            bound: self.evaluate(init),
            ..Dfs::default()
        };
        let max_depth = self.tuning.depth_first_max_depth;
        loop {
            dfs.next_bound = u32::MAX;
            dfs.cut = false;
            dfs.failed.clear();
            match self.df_visit(init, 0, &mut dfs) {
                None => return Err(PolicyEnd::Limit),
                Some(Visit::Closed(_)) => break,
                Some(Visit::Fail) if !dfs.cut || dfs.bound >= max_depth => {
                    return Err(PolicyEnd::Dead)
                }
                Some(Visit::Fail) => {
                    self.stats.restarts += 1;
                    let grown = dfs.bound + (dfs.bound / 8).max(1);
                    dfs.bound = dfs.next_bound.max(grown).min(max_depth);
                }
            }
        }
        let labels = self.depth_first_labels(init, &dfs.policy);
        if !labels.solved[init as usize] {
            // Every component was checked when it closed, so this is a bug; no plan is better
            // than a wrong one.
            debug_assert!(false, "the depth-first policy does not check as a whole");
            return Err(PolicyEnd::Dead);
        }
        Ok(self.extract(init, Guarantee::StrongCyclic, &labels))
    }

    /// Visits `s` at `depth` steps from the initial state; `None` when the budget ran out.
    fn df_visit(&mut self, s: StateIndex, depth: u32, dfs: &mut Dfs) -> Option<Visit> {
        if self.graph.info[s as usize].goal || dfs.solved.contains(&s) {
            return Some(Visit::Closed(u32::MAX));
        }
        if let Some(&i) = dfs.index.get(&s) {
            return Some(Visit::Closed(i)); // a loop back to the stack
        }
        let left = dfs.bound.saturating_sub(depth);
        if dfs.failed.get(&s).is_some_and(|&l| l >= left) {
            return Some(Visit::Fail);
        }
        let h = self.evaluate(s);
        if h == INFINITE {
            dfs.failed.insert(s, u32::MAX);
            return Some(Visit::Fail);
        }
        if depth.saturating_add(h) > dfs.bound {
            dfs.cut = true;
            dfs.next_bound = dfs.next_bound.min(depth.saturating_add(h));
            return Some(Visit::Fail);
        }
        if self.out_of_budget() {
            return None;
        }
        self.expand(s);
        let me = dfs.next_index;
        dfs.next_index += 1;
        dfs.index.insert(s, me);
        let bottom = dfs.stack.len();
        dfs.stack.push(s);
        for (t, outcomes) in self.df_ordered_steps(s, dfs) {
            dfs.policy.insert(s, t);
            let mut low = me;
            let mut closed = true;
            for c in outcomes {
                match self.df_visit(c, depth + 1, dfs)? {
                    Visit::Fail => {
                        closed = false;
                        break;
                    }
                    Visit::Closed(l) => low = low.min(l),
                }
            }
            if closed && low < me {
                return Some(Visit::Closed(low)); // tentative: its component's root decides
            }
            if closed && self.df_component_checks(bottom, dfs) {
                for m in dfs.stack.drain(bottom..) {
                    dfs.index.remove(&m);
                    dfs.solved.insert(m);
                }
                return Some(Visit::Closed(u32::MAX));
            }
            // Undo what this step made tentative above `s`, and try the next.
            for m in dfs.stack.drain(bottom + 1..) {
                dfs.index.remove(&m);
                dfs.policy.remove(&m);
            }
        }
        dfs.stack.truncate(bottom);
        dfs.index.remove(&s);
        dfs.policy.remove(&s);
        dfs.failed.insert(s, left);
        Some(Visit::Fail)
    }

    /// The steps of expanded state `s`, each with its outcomes, in the order they are tried.
    /// Steps that can make progress come first (a step whose every outcome is on the stack
    /// only loops back, and would be chosen for its low estimate: climbing down the ladder in
    /// acrobatics); then the helpful ones (h-FF's helpful actions), whose outcomes are
    /// evaluated here: by their worst outcome's value, hardest outcome first, and none with a
    /// dead-end outcome. The others follow unevaluated, in their order (an evaluation costs
    /// far more than an expansion in the large FOND domains).
    fn df_ordered_steps(&mut self, s: StateIndex, dfs: &Dfs) -> Vec<(u32, Vec<StateIndex>)> {
        let count = self.graph.info[s as usize].transitions.len();
        let helpful = self.helpful.get(&s).cloned().unwrap_or_default();
        let mut steps = Vec::with_capacity(count);
        'steps: for t in 0..count {
            let tr = &self.graph.info[s as usize].transitions[t];
            if tr.is_forget() || (tr.succ.len() == 1 && tr.succ[0] == s) {
                continue;
            }
            let step_helpful = tr.step.iter().all(|a| helpful.binary_search(a).is_ok());
            let loops_back = tr.succ.iter().all(|c| dfs.index.contains_key(c));
            let succ = tr.succ.to_vec();
            if !step_helpful {
                steps.push(((loops_back, true, 0), t as u32, succ));
                continue;
            }
            let mut outcomes = Vec::with_capacity(succ.len());
            for c in succ {
                let h = self.evaluate(c);
                if h == INFINITE {
                    continue 'steps;
                }
                outcomes.push((h, c));
            }
            outcomes.sort_unstable_by(|a, b| b.cmp(a));
            let worst = outcomes.first().map_or(0, |o| o.0);
            let outcomes = outcomes.into_iter().map(|(_, c)| c).collect();
            steps.push(((loops_back, false, worst), t as u32, outcomes));
        }
        steps.sort_by_key(|&(key, t, _)| (key, t));
        steps.into_iter().map(|(_, t, o)| (t, o)).collect()
    }

    /// Whether the component on the stack from `bottom` (its root there) reaches the goal under
    /// fairness with the chosen steps, leaving only to goal states and solved states.
    fn df_component_checks(&self, bottom: usize, dfs: &Dfs) -> bool {
        let members = &dfs.stack[bottom..];
        let inside: FxHashSet<StateIndex> = members.iter().copied().collect();
        let mut nodes = members.to_vec();
        for &m in members {
            let tr = &self.graph.info[m as usize].transitions[dfs.policy[&m] as usize];
            nodes.extend(tr.succ.iter().filter(|c| !inside.contains(c)));
        }
        nodes.sort_unstable();
        nodes.dedup();
        let (solved, _) = fair_fixpoint(
            self.graph.len(),
            &nodes,
            |x| {
                !inside.contains(&x)
                    && (self.graph.info[x as usize].goal || dfs.solved.contains(&x))
            },
            |x| {
                inside.contains(&x).then(|| {
                    let tr = &self.graph.info[x as usize].transitions[dfs.policy[&x] as usize];
                    (&*tr.succ, tr.fair)
                })
            },
        );
        members.iter().all(|&m| solved[m as usize])
    }

    /// Labels the policy graph reachable from `init` with the fair strong cyclic fixpoint, as a
    /// whole: the check of the plan before it is extracted.
    fn depth_first_labels(&self, init: StateIndex, policy: &FxHashMap<StateIndex, u32>) -> Labels {
        let mut seen = FxHashSet::default();
        let mut stack = vec![init];
        let mut nodes = Vec::new();
        while let Some(s) = stack.pop() {
            if !seen.insert(s) {
                continue;
            }
            nodes.push(s);
            if self.graph.info[s as usize].goal {
                continue;
            }
            if let Some(&t) = policy.get(&s) {
                let tr = &self.graph.info[s as usize].transitions[t as usize];
                stack.extend(tr.succ.iter().copied());
            }
        }
        let (solved, rank) = fair_fixpoint(
            self.graph.len(),
            &nodes,
            |s| self.graph.info[s as usize].goal,
            |s| {
                policy.get(&s).map(|&t| {
                    let tr = &self.graph.info[s as usize].transitions[t as usize];
                    (&*tr.succ, tr.fair)
                })
            },
        );
        let policy = (0..self.graph.len())
            .map(|s| {
                let s = s as StateIndex;
                let goal = self.graph.info[s as usize].goal;
                (solved[s as usize] && !goal)
                    .then(|| policy.get(&s).copied())
                    .flatten()
            })
            .collect();
        Labels {
            solved,
            policy,
            rank,
        }
    }
}
