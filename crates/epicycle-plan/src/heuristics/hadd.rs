//! The additive heuristic (h-add) on the all-outcomes determinisation, at the knowledge level.
//!
//! Facts are literals (`2f` for "known true", `2f+1` for "known false"). Every outcome of every
//! action is a relaxed operator; a sensing action may make either value of its fluent known;
//! causal rules and `:init` constraints are free operators. A state whose goal is unreachable in
//! this relaxation is a dead end: no plan of any guarantee passes through it.
//!
//! [`AdditiveHeuristic::evaluate_helpful`] also extracts a relaxed plan from the best supporters
//! (as h-FF does) and returns its *helpful actions*: the actions of the relaxed plan applicable
//! in the state, which the weak searches try first (FF's helpful actions, Fast Downward's
//! preferred operators).

use super::effect_groups::EffectGroups;
use super::groups::{self, Groups, GROUP_ENTRY};
use super::mutex::MutexGroups;
use super::queue::BucketQueue;
use super::relaxation::{self, fact, NO_ACTION};
use epicycle_task::{ActionId, Budget, FluentId, KnowledgeState, Literal, Task};

/// The supporter of a fact true in the evaluated state.
const IN_STATE: u32 = u32::MAX;

/// h-add bound to one task. Operators are stored flat (compressed rows) for cache locality.
pub struct AdditiveHeuristic {
    /// Number of preconditions of each operator.
    pre_count: Vec<u32>,
    /// Cost of each operator.
    base_cost: Vec<u32>,
    /// Effects of operator `i`: `eff[eff_start[i]..eff_start[i + 1]]`.
    pub(super) eff_start: Vec<u32>,
    pub(super) eff: Vec<u32>,
    /// Operators with fact `f` as a precondition: `pre_of[pre_of_start[f]..pre_of_start[f + 1]]`,
    /// where a run of an all-but-one group's operators is one [`GROUP_ENTRY`] (`groups.rs`).
    pre_of_start: Vec<u32>,
    pre_of: Vec<u32>,
    /// Number of operators with each fact as a precondition.
    fanout: Vec<u32>,
    pub(super) groups: Groups,
    pub(super) effect_groups: EffectGroups,
    /// Preconditions of operator `i`: `pre[pre_start[i]..pre_start[i + 1]]`.
    pre_start: Vec<u32>,
    pre: Vec<u32>,
    /// The action of each operator ([`NO_ACTION`] for rules and clauses).
    op_action: Vec<u32>,
    /// Operators without preconditions.
    free_ops: Vec<u32>,
    goal: Vec<Vec<u32>>,
    /// Whether each fact is a precondition of some operator or part of the goal: a fact that is
    /// neither enables nothing in the relaxation.
    relevant: Vec<bool>,
    /// Number of facts: two per fluent, then the auxiliary ones.
    facts: usize,
    fluents: usize,
    /// The sensed fluents whose values sensing gives only where possible (`sensing.rs`).
    possible: super::sensing::Possible,
    // Scratch space, reused between calls.
    pub(super) cost: Vec<u32>,
    pub(super) unsat: Vec<u32>,
    pub(super) op_cost: Vec<u32>,
    goal_left: Vec<bool>,
    pub(super) queue: BucketQueue,
    /// The operator that gave each fact its cost ([`IN_STATE`] for the state's facts).
    pub(super) supporter: Vec<u32>,
    /// Relaxed-plan extraction marks (equal to `mark_round` when marked).
    fact_mark: Vec<u32>,
    op_mark: Vec<u32>,
    mark_round: u32,
    stack: Vec<u32>,
    pub(super) work: Work,
}

/// What the explorations of one [`AdditiveHeuristic`] did so far (for tests and profiling).
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct Work {
    /// Relaxed explorations run.
    pub explorations: u64,
    /// Precondition counter updates (one per settled fact and operator needing it).
    pub counter_updates: u64,
    /// Effects checked for a cheaper cost (one per fired operator and effect it may improve).
    pub effect_checks: u64,
}

/// The values of one evaluation with [`AdditiveHeuristic::evaluate_helpful`].
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Estimate {
    /// h-add, or [`INFINITE`] for a dead end.
    pub add: u32,
    /// The cost of the extracted relaxed plan (h-FF), or [`INFINITE`] for a dead end.
    pub ff: u32,
}

/// Value of an unreachable fact.
pub const INFINITE: u32 = u32::MAX;

/// The largest finite value: sums of costs saturate here, so that a reachable fact can never
/// look unreachable (a finite cost equal to, or wrapped past, [`INFINITE`] would be a false dead
/// end) nor collide with the searches' "not evaluated" marker (`u32::MAX - 1`).
pub const MAX_FINITE: u32 = u32::MAX - 2;

/// Adds two heuristic values: [`INFINITE`] if either is, else the sum capped at
/// [`MAX_FINITE`]. Only relaxed unreachability makes a value infinite, never a large sum.
pub fn add_costs(a: u32, b: u32) -> u32 {
    if a == INFINITE || b == INFINITE {
        INFINITE
    } else {
        a.saturating_add(b).min(MAX_FINITE)
    }
}

impl AdditiveHeuristic {
    /// Builds the relaxed operators of `task`.
    pub fn new(task: &Task) -> Self {
        Self::restricted(task, &[])
    }

    /// Builds the relaxed operators of `task` with extra preconditions: for each `(a, ls)`
    /// action `a` needs one of the literals `ls`, and leaves `a` out when `ls` is empty. The
    /// planner uses this for steps it has learned to avoid (generalised forbidden state–action
    /// pairs), so that the relaxation routes around them. A choice of several literals is an
    /// auxiliary fact, made true for free by each of them.
    pub fn restricted(task: &Task, required: &[super::Requirement]) -> Self {
        Self::build(task, required, true)
    }

    /// [`AdditiveHeuristic::restricted`], with all-but-one groups (`groups.rs`) or, as the
    /// tests' oracle, every precondition counted one by one.
    pub(super) fn build(task: &Task, required: &[super::Requirement], grouped: bool) -> Self {
        let (mut ops, facts, mut groups, possible) = relaxation::operators(task, required);
        if !grouped {
            groups.clear();
        }
        for op in &mut ops {
            op.pre.sort_unstable();
            op.pre.dedup();
        }
        let index = groups::index(&ops, facts, &groups);
        let effect_groups = EffectGroups::new(&ops, &groups);
        let mut base_cost = Vec::with_capacity(ops.len());
        let mut eff_start = vec![0u32];
        let mut eff = Vec::new();
        let mut pre_start = vec![0u32];
        let mut pre = Vec::new();
        let mut op_action = Vec::with_capacity(ops.len());
        let mut free_ops = Vec::new();
        for (i, op) in ops.iter().enumerate() {
            base_cost.push(op.cost);
            eff.extend(&op.eff);
            eff_start.push(eff.len() as u32);
            pre.extend(&op.pre);
            pre_start.push(pre.len() as u32);
            op_action.push(op.action);
            if op.pre.is_empty() {
                free_ops.push(i as u32);
            }
        }
        let goal = task
            .goal
            .disjuncts
            .iter()
            .map(|c| c.literals.iter().map(|&l| fact(l)).collect())
            .collect();
        let mut relevant: Vec<bool> = index.fanout.iter().map(|&n| n > 0).collect();
        for conj in &goal {
            for &g in conj {
                relevant[g as usize] = true;
            }
        }
        let n_ops = ops.len();
        AdditiveHeuristic {
            pre_count: index.pre_count,
            base_cost,
            eff_start,
            eff,
            pre_of_start: index.pre_of_start,
            pre_of: index.pre_of,
            fanout: index.fanout,
            groups: index.groups,
            effect_groups,
            pre_start,
            pre,
            op_action,
            free_ops,
            goal,
            relevant,
            facts,
            fluents: task.fluent_count(),
            possible,
            cost: vec![INFINITE; facts],
            unsat: vec![0; n_ops],
            op_cost: vec![0; n_ops],
            goal_left: vec![false; facts],
            queue: BucketQueue::default(),
            supporter: vec![IN_STATE; facts],
            fact_mark: vec![0; facts],
            op_mark: vec![0; n_ops],
            mark_round: 0,
            stack: Vec::new(),
            work: Work::default(),
        }
    }

    /// The last exploration's costs and supporters.
    #[cfg(test)]
    pub(super) fn explored(&self) -> (&[u32], &[u32]) {
        (&self.cost, &self.supporter)
    }

    /// What the explorations did so far.
    pub fn work(&self) -> Work {
        self.work
    }

    /// Number of relaxed operators, of their precondition entries, and of all-but-one groups.
    pub fn size(&self) -> (usize, usize, usize) {
        (self.pre_count.len(), self.pre.len(), self.groups.count())
    }

    /// Returns the h-add estimate of `state`, or [`INFINITE`] for a dead end.
    pub fn evaluate(&mut self, state: &KnowledgeState) -> u32 {
        self.explore(state);
        self.best_goal().map_or(INFINITE, |(_, c)| c)
    }

    /// Returns h-add and h-FF of `state`, and puts the helpful actions (the relaxed plan's
    /// actions applicable in `state`) in `helpful`, sorted.
    pub fn evaluate_helpful(
        &mut self,
        state: &KnowledgeState,
        helpful: &mut Vec<ActionId>,
    ) -> Estimate {
        helpful.clear();
        self.explore(state);
        let Some((g, add)) = self.best_goal() else {
            return Estimate {
                add: INFINITE,
                ff: INFINITE,
            };
        };
        self.mark_round = self.mark_round.wrapping_add(1);
        if self.mark_round == 0 {
            self.fact_mark.fill(0);
            self.op_mark.fill(0);
            self.mark_round = 1;
        }
        let round = self.mark_round;
        let mut ff = 0u32;
        self.stack.clear();
        self.stack.extend(self.goal[g].iter().copied());
        while let Some(f) = self.stack.pop() {
            let f = f as usize;
            if self.fact_mark[f] == round {
                continue;
            }
            self.fact_mark[f] = round;
            let op = self.supporter[f];
            if self.cost[f] == 0 && op == IN_STATE {
                continue;
            }
            let op = op as usize;
            if self.op_mark[op] == round {
                continue;
            }
            self.op_mark[op] = round;
            ff = add_costs(ff, self.base_cost[op]);
            let (a, b) = (self.pre_start[op] as usize, self.pre_start[op + 1] as usize);
            let mut applicable = true;
            for k in a..b {
                let p = self.pre[k];
                applicable &= self.cost[p as usize] == 0;
                self.stack.push(p);
            }
            if applicable && self.op_action[op] != NO_ACTION {
                helpful.push(ActionId(self.op_action[op]));
            }
        }
        helpful.sort_unstable();
        helpful.dedup();
        Estimate { add, ff }
    }

    /// Generalises a dead end (PRP's dead-end generalisation, by relaxed reachability): returns
    /// a part of `state` such that every state knowing it is a dead end, or `None` when `state`
    /// is not a dead end of the relaxation.
    ///
    /// A partial state stands for every state that agrees with it: its relaxed exploration
    /// starts from its literals and *both* values of every other fluent, which contain the facts
    /// of every such state, so a goal unreachable from there is unreachable from all of them.
    /// Literals are dropped greedily, one exploration each, keeping those whose complement would
    /// open a way to the goal; a literal whose complement is already reachable, or enables
    /// nothing (no precondition or goal mentions it), is dropped without one.
    ///
    /// With `mutex` (only sound where every reachable state is fully known), a member of an
    /// at-most-one group known false while another member is known true is never dropped on its
    /// own: the true member is kept instead, which implies it. Without this, forgetting where the
    /// vehicle is *not* would let the relaxation place it everywhere at once, and the dead end
    /// would keep every such literal. Out of `budget`, it stops and learns nothing (`None`).
    pub fn generalize_dead_end_within(
        &mut self,
        state: &KnowledgeState,
        mutex: Option<&MutexGroups>,
        budget: &Budget,
    ) -> Option<KnowledgeState> {
        let fluents = self.fluents;
        let mut start: Vec<u32> = Vec::new();
        for v in 0..fluents {
            let fluent = FluentId(v as u32);
            let (pos, neg) = (Literal::pos(fluent), Literal::neg(fluent));
            if !state.knows(neg) {
                start.push(fact(pos));
            }
            if !state.knows(pos) {
                start.push(fact(neg));
            }
        }
        self.explore_facts(start.iter().copied());
        if self.best_goal().is_some() {
            return None;
        }
        // Candidates: known literals whose complement is relevant and not yet reachable.
        let candidates: Vec<Literal> = state
            .literals()
            .filter(|&l| {
                let c = fact(l.negated()) as usize;
                self.relevant[c] && self.cost[c] == INFINITE
            })
            .collect();
        let mut kept = KnowledgeState::unknown(fluents);
        // The true member of each group the state knows one of.
        let mut true_member: rustc_hash::FxHashMap<u32, FluentId> = Default::default();
        if let Some(m) = mutex {
            for l in state.literals().filter(|l| l.positive) {
                if let Some(g) = m.group(l.fluent) {
                    true_member.insert(g, l.fluent);
                }
            }
        }
        // Literals a group's true member implies: forgotten together when the goal stays out of
        // reach, else kept through the member (one exploration per group).
        let mut by_group: Vec<(u32, Vec<Literal>)> = Vec::new();
        let mut rest = Vec::with_capacity(candidates.len());
        for l in candidates {
            let implied = mutex
                .filter(|_| !l.positive)
                .and_then(|m| m.group(l.fluent))
                .filter(|g| true_member.contains_key(g));
            match implied {
                Some(g) => match by_group.iter_mut().find(|(h, _)| *h == g) {
                    Some((_, ls)) => ls.push(l),
                    None => by_group.push((g, vec![l])),
                },
                None => rest.push(l),
            }
        }
        for (g, ls) in by_group {
            budget.out_of_time().map_or(Some(()), |_| None)?; // out of time: learn nothing (sound)
            let before = start.len();
            start.extend(ls.iter().map(|l| fact(l.negated())));
            self.explore_facts(start.iter().copied());
            if self.best_goal().is_some() {
                start.truncate(before);
                kept.set(Literal::pos(true_member[&g]));
            }
        }
        // Greedy forgetting keeps what it meets last: meet last the literals whose complement
        // many operators need (a drowned robot is dead for not being alive, not for being at no
        // place: benchmarks/results/islands.md).
        rest.sort_by_key(|l| {
            let c = fact(l.negated()) as usize;
            self.fanout[c]
        });
        for l in rest {
            budget.out_of_time().map_or(Some(()), |_| None)?; // out of time: learn nothing (sound)
            start.push(fact(l.negated()));
            self.explore_facts(start.iter().copied());
            if self.best_goal().is_some() {
                start.pop();
                kept.set(l);
            }
        }
        Some(kept)
    }

    /// The cheapest goal conjunction and its h-add cost, if any is reachable.
    fn best_goal(&self) -> Option<(usize, u32)> {
        self.goal
            .iter()
            .enumerate()
            .filter_map(|(i, conj)| {
                conj.iter()
                    .try_fold(0u32, |acc, &g| {
                        let c = self.cost[g as usize];
                        (c != INFINITE).then(|| add_costs(acc, c))
                    })
                    .map(|c| (i, c))
            })
            .min_by_key(|&(_, c)| c)
    }

    /// Relaxed exploration from `state`: sets `cost` and `supporter` (stopping early once a
    /// single goal conjunction is settled).
    fn explore(&mut self, state: &KnowledgeState) {
        // The state's facts and the values sensing may still give (`sensing.rs`).
        let possible = std::mem::take(&mut self.possible);
        self.explore_facts(state.literals().map(fact).chain(possible.seeds(state)));
        self.possible = possible;
    }

    /// Relaxed exploration from a set of facts.
    fn explore_facts(&mut self, facts: impl Iterator<Item = u32>) {
        self.work.explorations += 1;
        self.cost.fill(INFINITE);
        self.queue.clear();
        self.unsat.copy_from_slice(&self.pre_count);
        self.op_cost.copy_from_slice(&self.base_cost);
        self.groups.reset();
        self.effect_groups.reset();
        for f in facts {
            let f = f as usize;
            if f < self.facts {
                self.cost[f] = 0;
                self.supporter[f] = IN_STATE;
                self.queue.push(0, f as u32);
            }
        }
        for k in 0..self.free_ops.len() {
            let op = self.free_ops[k] as usize;
            self.fire(op, self.base_cost[op]);
        }
        // With one goal conjunction, stop once all its facts are settled.
        let mut left = 0usize;
        if self.goal.len() == 1 {
            for &g in &self.goal[0] {
                if !self.goal_left[g as usize] {
                    self.goal_left[g as usize] = true;
                    left += 1;
                }
            }
        } else {
            left = usize::MAX;
        }
        while let Some((c, f)) = self.queue.pop() {
            let f = f as usize;
            if c > self.cost[f] {
                continue;
            }
            if left != usize::MAX && self.goal_left[f] {
                self.goal_left[f] = false;
                left -= 1;
                if left == 0 {
                    break;
                }
            }
            let (a, b) = (
                self.pre_of_start[f] as usize,
                self.pre_of_start[f + 1] as usize,
            );
            self.work.counter_updates += (b - a) as u64;
            for k in a..b {
                let e = self.pre_of[k];
                if e & GROUP_ENTRY != 0 {
                    self.settle_group(e, c);
                    continue;
                }
                let op = e as usize;
                self.op_cost[op] = add_costs(self.op_cost[op], c);
                self.unsat[op] -= 1;
                if self.unsat[op] == 0 {
                    self.fire(op, self.op_cost[op]);
                }
            }
        }
        if left != usize::MAX {
            for &g in &self.goal[0] {
                self.goal_left[g as usize] = false;
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::examples::{goalkeeper, tireworld, TaskBuilder};

    fn action(task: &Task, name: &str) -> ActionId {
        ActionId(
            task.actions
                .iter()
                .position(|a| a.name == format!("({name})"))
                .expect("action exists") as u32,
        )
    }

    #[test]
    fn helpful_actions_are_the_relaxed_plans_applicable_actions() {
        let task = goalkeeper();
        let mut h = AdditiveHeuristic::new(&task);
        let mut helpful = Vec::new();
        let e = h.evaluate_helpful(&task.initial, &mut helpful);
        // The relaxed plan: go-near-area, sense-free-area, enter-area, go-to-goal-pos; h-add
        // counts go-near-area twice (for near-area and for area-free, sensed near the area).
        assert_eq!(e.ff, 4);
        assert_eq!(e.add, 5);
        assert_eq!(helpful, vec![action(&task, "go-near-area")]);
    }

    #[test]
    fn relaxed_plans_count_shared_actions_once() {
        // Both goals need `a`: h-add counts it twice, h-FF once.
        let task = TaskBuilder::new("shared", &["p", "q", "r"])
            .init(&["-p", "-q", "-r"])
            .action("a", &[], &[&["p"]], &[])
            .action("b", &["p"], &[&["q"]], &[])
            .action("c", &["p"], &[&["r"]], &[])
            .goal(&["q", "r"])
            .build();
        let mut h = AdditiveHeuristic::new(&task);
        let mut helpful = Vec::new();
        let e = h.evaluate_helpful(&task.initial, &mut helpful);
        assert_eq!((e.add, e.ff), (4, 3));
        assert_eq!(helpful, vec![action(&task, "a")]);
        assert_eq!(h.evaluate(&task.initial), 4);
    }

    #[test]
    fn dead_ends_have_no_relaxed_plan() {
        let task = TaskBuilder::new("dead", &["p", "q"])
            .init(&["-p", "-q"])
            .action("a", &["q"], &[&["p"]], &[])
            .goal(&["p"])
            .build();
        let mut h = AdditiveHeuristic::new(&task);
        let mut helpful = vec![ActionId(0)];
        let e = h.evaluate_helpful(&task.initial, &mut helpful);
        assert_eq!((e.add, e.ff), (INFINITE, INFINITE));
        assert!(helpful.is_empty());
    }

    fn state(task: &Task, known: &[&str]) -> KnowledgeState {
        let mut s = KnowledgeState::unknown(task.fluent_count());
        for n in known {
            let (positive, name) = match n.strip_prefix('-') {
                Some(rest) => (false, rest),
                None => (true, *n),
            };
            let fluent = task.fluent_by_name(&format!("({name})")).expect("fluent");
            s.set(Literal { fluent, positive });
        }
        s
    }

    #[test]
    fn dead_ends_generalise_to_what_keeps_the_goal_out_of_reach() {
        let task = tireworld(false);
        let mut h = AdditiveHeuristic::new(&task);
        // Flat at b with no spare there: stuck. Where the car is and the spare at c do not
        // matter; being away from c, the flat tyre and no spare at b do.
        let dead = state(
            &task,
            &["-at-a", "at-b", "-at-c", "-spare-b", "spare-c", "-ok"],
        );
        let general = h.generalize_dead_end(&dead, None).expect("a dead end");
        assert_eq!(general, state(&task, &["-at-c", "-spare-b", "-ok"]));
        // Every state knowing those literals is a dead end of the relaxation.
        let other = state(
            &task,
            &["at-a", "-at-b", "-at-c", "-spare-b", "-spare-c", "-ok"],
        );
        assert!(general.is_entailed_by(&other));
        assert_eq!(h.evaluate(&other), INFINITE);
        // A state that is not a dead end does not generalise.
        assert_eq!(h.generalize_dead_end(&task.initial, None), None);
    }

    #[test]
    fn sums_saturate_below_infinite() {
        assert_eq!(add_costs(MAX_FINITE, 1), MAX_FINITE);
        assert_eq!(add_costs(u32::MAX - 3, u32::MAX - 3), MAX_FINITE);
        assert_eq!(add_costs(3, INFINITE), INFINITE);
        assert_eq!(add_costs(2, 3), 5);
    }
}
