//! The by-cases search (see [`super::cases`] for what it does and which tasks it takes): a
//! depth-first AND-OR search over belief states with memoised beliefs.

use super::cases::{holds, qualify_within, satisfies, set, CasesStats, World};
use super::engine::{Engine, Proves, UnsolvableIs};
use super::meter::Meter;
use super::{Progress, SearchConfig, SearchStats, SolveOutcome, SolveResult, Tuning};
use crate::heuristics::{add_costs, Heuristic, INFINITE, MAX_FINITE};
use crate::plan::{Guarantee, NodeId, Plan, PlanEdge, PlanNode, Reasoning};
use epicycle_task::{
    words_for, ActionId, Budget, FluentId, KnowledgeState, Literal, StepOutcome, Task,
};
use rustc_hash::FxHashMap;

/// Strong plans by cases, over sets of possible worlds.
pub struct ByCases;

impl Engine for ByCases {
    fn name(&self) -> &'static str {
        "by-cases"
    }

    fn proves(&self) -> Proves {
        Proves {
            guarantees: &[Guarantee::Strong],
            unsolvable: UnsolvableIs::Proof,
        }
    }

    fn run(
        &self,
        task: &Task,
        config: &SearchConfig,
        budget: &Budget,
        tuning: &Tuning,
    ) -> SolveResult {
        // The portfolio runs it only when the task qualifies: otherwise nothing was proved.
        let Ok(worlds) = qualify_within(task, tuning.max_worlds) else {
            return SolveResult {
                outcome: SolveOutcome::Incomplete,
                stats: SearchStats::default(),
            };
        };
        let (outcome, cases) = solve_within(task, config, budget, tuning, worlds);
        let stats = SearchStats {
            expanded: cases.expanded,
            states: cases.beliefs,
            dead_ends: cases.dead_ends,
            evaluations: cases.evaluations,
            elapsed: cases.elapsed,
            strong_impossible: matches!(outcome, SolveOutcome::Unsolvable),
            cases: Some(cases),
            ..SearchStats::default()
        };
        SolveResult { outcome, stats }
    }
}

/// Index of an interned world.
type WorldId = u32;
/// Index of an interned belief.
type BeliefId = u32;
/// The children of a step: one belief per observed outcome.
type Children = Vec<(StepOutcome, BeliefId)>;

/// Where a belief stands in the search.
#[derive(Clone, Debug)]
enum Status {
    /// Not on the current path, not known to be solved or failed.
    Open,
    /// On the current path, at this depth.
    OnPath(u32),
    /// The goal holds in every world.
    Goal,
    /// Solved by this step; one child per observed outcome.
    Solved(ActionId, Box<[(StepOutcome, BeliefId)]>),
    /// No strong plan exists from it.
    Failed,
}

enum Answer {
    Solved,
    /// Failed; `low` is the smallest path depth of a belief the failure depended on
    /// (`u32::MAX` when it depended on none).
    Failed {
        low: u32,
    },
    /// A time or memory limit was reached.
    Stopped,
}

struct Cases<'a> {
    task: &'a Task,
    config: &'a SearchConfig,
    tuning: &'a Tuning,
    meter: Meter,
    heuristic: Box<dyn Heuristic>,
    worlds: Vec<World>,
    world_index: FxHashMap<World, WorldId>,
    world_h: Vec<u32>,
    /// The successor of a world under an action (`NONE`: the precondition fails).
    next: FxHashMap<(WorldId, u32), WorldId>,
    beliefs: Vec<Box<[WorldId]>>,
    belief_index: FxHashMap<Box<[WorldId]>, BeliefId>,
    status: Vec<Status>,
    belief_h: Vec<u32>,
    stats: CasesStats,
    /// Set when a path was cut at [`Tuning::max_depth`]: a failure at the root is then no
    /// proof.
    cut: bool,
    bytes: usize,
    helpful: Vec<ActionId>,
}

const NONE: WorldId = u32::MAX;

/// Searches for a strong plan by cases from `worlds`, the initial worlds of `task` (see
/// [`super::cases::qualify`]), within the configured budget and the default [`Tuning`].
pub fn solve(task: &Task, config: &SearchConfig, worlds: Vec<World>) -> (SolveOutcome, CasesStats) {
    solve_within(task, config, &config.budget, &Tuning::default(), worlds)
}

/// [`solve`] within `budget`, with `tuning`.
fn solve_within(
    task: &Task,
    config: &SearchConfig,
    budget: &Budget,
    tuning: &Tuning,
    worlds: Vec<World>,
) -> (SolveOutcome, CasesStats) {
    // The search recurses once per step of the plan's longest branch: give it a large stack.
    let slot = std::sync::Mutex::new(Some(worlds));
    let run = || {
        let worlds = slot
            .lock()
            .unwrap_or_else(|e| e.into_inner())
            .take()
            .unwrap_or_default();
        let mut search = Cases::new(task, config, budget, tuning);
        let outcome = search.run(worlds);
        search.stats.elapsed = search.meter.elapsed();
        search.stats.reached_worlds = search.worlds.len();
        search.stats.beliefs = search.beliefs.len();
        (outcome, search.stats)
    };
    std::thread::scope(|s| {
        match std::thread::Builder::new()
            .name("by-cases".into())
            .stack_size(tuning.stack_bytes)
            .spawn_scoped(s, run)
        {
            Ok(thread) => thread
                .join()
                .unwrap_or_else(|panic| std::panic::resume_unwind(panic)),
            // No thread to be had: search on this one's stack (a very deep path may overflow).
            Err(_) => run(),
        }
    })
}

impl<'a> Cases<'a> {
    fn new(task: &'a Task, config: &'a SearchConfig, budget: &Budget, tuning: &'a Tuning) -> Self {
        Cases {
            task,
            config,
            tuning,
            meter: Meter::new(
                budget.clone(),
                config.progress.clone(),
                tuning.progress_interval,
            ),
            heuristic: (tuning.heuristic)(task),
            worlds: Vec::new(),
            world_index: FxHashMap::default(),
            world_h: Vec::new(),
            next: FxHashMap::default(),
            beliefs: Vec::new(),
            belief_index: FxHashMap::default(),
            status: Vec::new(),
            belief_h: Vec::new(),
            stats: CasesStats::default(),
            cut: false,
            bytes: 0,
            helpful: Vec::new(),
        }
    }

    fn run(&mut self, initial: Vec<World>) -> SolveOutcome {
        self.stats.worlds = initial.len();
        let mut ids: Vec<WorldId> = initial.into_iter().map(|w| self.intern_world(w)).collect();
        ids.sort_unstable();
        ids.dedup();
        let root = self.intern_belief(ids);
        match self.search(root, 0) {
            Answer::Solved => SolveOutcome::Solved(self.extract(root)),
            Answer::Stopped => self.meter.outcome(),
            // Every world's run is deterministic, so a loop never helps: no strong plan means no
            // strong cyclic plan either. A weak plan was not looked for, nor were parallel steps
            // (whose effects' conditions all see the state before the step).
            Answer::Failed { .. }
                if self.cut
                    || self.config.request == super::Request::Exactly(Guarantee::Weak)
                    || self.config.max_parallel > 1 =>
            {
                SolveOutcome::Incomplete
            }
            Answer::Failed { .. } => SolveOutcome::Unsolvable,
        }
    }

    fn intern_world(&mut self, world: World) -> WorldId {
        if let Some(&i) = self.world_index.get(&world) {
            return i;
        }
        let i = self.worlds.len() as WorldId;
        self.bytes += 2 * 8 * world.len() + 64;
        self.world_index.insert(world.clone(), i);
        self.worlds.push(world);
        self.world_h.push(NOT_EVALUATED);
        i
    }

    fn intern_belief(&mut self, worlds: Vec<WorldId>) -> BeliefId {
        let worlds = worlds.into_boxed_slice();
        if let Some(&b) = self.belief_index.get(&worlds) {
            return b;
        }
        let b = self.beliefs.len() as BeliefId;
        self.bytes += 2 * 4 * worlds.len() + 96;
        let goal = worlds
            .iter()
            .all(|&w| satisfies(&self.worlds[w as usize], &self.task.goal));
        self.belief_index.insert(worlds.clone(), b);
        self.beliefs.push(worlds);
        self.status
            .push(if goal { Status::Goal } else { Status::Open });
        self.belief_h.push(NOT_EVALUATED);
        b
    }

    /// Returns h-FF of world `w` as a fully known state.
    fn world_h(&mut self, w: WorldId) -> u32 {
        let h = self.world_h[w as usize];
        if h != NOT_EVALUATED {
            return h;
        }
        let n = self.task.fluent_count();
        let world = &self.worlds[w as usize];
        let mut state = KnowledgeState::unknown(n);
        for f in 0..n {
            let fluent = FluentId(f as u32);
            state.set(Literal {
                fluent,
                positive: holds(world, Literal::pos(fluent)),
            });
        }
        let h = self
            .heuristic
            .evaluate_helpful(&state, &mut self.helpful)
            .ff;
        self.world_h[w as usize] = h;
        h
    }

    /// Returns the heuristic value of belief `b`: [`INFINITE`] when a world is a dead end.
    fn belief_h(&mut self, b: BeliefId) -> u32 {
        let h = self.belief_h[b as usize];
        if h != NOT_EVALUATED {
            return h;
        }
        if matches!(self.status[b as usize], Status::Goal) {
            self.belief_h[b as usize] = 0;
            return 0;
        }
        let mut h = 0u32;
        for k in 0..self.beliefs[b as usize].len() {
            let w = self.beliefs[b as usize][k];
            let hw = self.world_h(w);
            if hw == INFINITE {
                h = INFINITE;
                break;
            }
            h = h.max(hw);
        }
        if h != INFINITE {
            let extra = self.beliefs[b as usize].len() as u32 - 1;
            // Capped below INFINITE: many worlds make a belief costly, never a dead end.
            h = add_costs(
                h,
                self.tuning
                    .world_bonus
                    .saturating_mul(extra)
                    .min(MAX_FINITE),
            );
        }
        self.belief_h[b as usize] = h;
        h
    }

    /// Returns the world after `action` in world `w`, or [`NONE`] when its precondition fails.
    fn step(&mut self, w: WorldId, action: usize) -> WorldId {
        if let Some(&s) = self.next.get(&(w, action as u32)) {
            return s;
        }
        let a = &self.task.actions[action];
        let world = &self.worlds[w as usize];
        let s = if satisfies(world, &a.precondition) {
            let mut next = world.clone();
            // Effects whose condition held before the step fire: deletes, then adds.
            for positive in [false, true] {
                for e in &a.outcomes[0].effects {
                    if e.condition.iter().all(|&l| holds(world, l)) {
                        for &l in e.literals.iter().filter(|l| l.positive == positive) {
                            set(&mut next, l);
                        }
                    }
                }
            }
            self.intern_world(next)
        } else {
            NONE
        };
        self.bytes += 24;
        self.next.insert((w, action as u32), s);
        s
    }

    /// Returns the literals that hold in every world of `b`.
    fn projection(&self, b: BeliefId) -> KnowledgeState {
        let n = self.task.fluent_count();
        let worlds = &self.beliefs[b as usize];
        let words = words_for(n);
        let mut all = vec![u64::MAX; words];
        let mut any = vec![0u64; words];
        for &w in worlds.iter() {
            for (k, &x) in self.worlds[w as usize].iter().enumerate() {
                all[k] &= x;
                any[k] |= x;
            }
        }
        let mut state = KnowledgeState::unknown(n);
        for f in 0..n {
            let (k, bit) = (f / 64, 1u64 << (f % 64));
            let fluent = FluentId(f as u32);
            if all[k] & bit != 0 {
                state.set(Literal::pos(fluent));
            } else if any[k] & bit == 0 {
                state.set(Literal::neg(fluent));
            }
        }
        state
    }

    /// Returns the useful applicable steps of `b` with their children, best first; steps with
    /// a dead-end child are left out.
    fn expand(&mut self, b: BeliefId) -> Vec<(ActionId, Children)> {
        self.stats.expanded += 1;
        let worlds = self.beliefs[b as usize].clone();
        let known = self.projection(b);
        let mut options: Vec<(u32, usize, ActionId, Children)> = Vec::new();
        let mut succ: Vec<WorldId> = Vec::with_capacity(worlds.len());
        for ai in 0..self.task.actions.len() {
            let a = &self.task.actions[ai];
            // A single conjunction holds in every world iff the projection knows it.
            match a.precondition.disjuncts.as_slice() {
                [] => continue,
                [only] if !only.literals.iter().all(|&l| known.knows(l)) => continue,
                _ => {}
            }
            succ.clear();
            let mut applicable = true;
            for &w in worlds.iter() {
                let s = self.step(w, ai);
                if s == NONE {
                    applicable = false;
                    break;
                }
                succ.push(s);
            }
            if !applicable {
                continue;
            }
            // The observed fluents whose value differs between the worlds after the step.
            let mut observed: Vec<FluentId> = Vec::new();
            for &f in &self.task.actions[ai].observes {
                let first = holds(&self.worlds[succ[0] as usize], Literal::pos(f));
                let varies = succ
                    .iter()
                    .any(|&w| holds(&self.worlds[w as usize], Literal::pos(f)) != first);
                if varies && !observed.contains(&f) {
                    observed.push(f);
                }
            }
            let mut parts: Vec<(Vec<bool>, Vec<WorldId>)> = Vec::new();
            for &w in &succ {
                let key: Vec<bool> = observed
                    .iter()
                    .map(|&f| holds(&self.worlds[w as usize], Literal::pos(f)))
                    .collect();
                match parts.iter_mut().find(|(k, _)| *k == key) {
                    Some((_, ws)) => ws.push(w),
                    None => parts.push((key, vec![w])),
                }
            }
            if parts.len() == 1 {
                let ws = &mut parts[0].1;
                ws.sort_unstable();
                ws.dedup();
                if ws[..] == worlds[..] {
                    continue; // changes nothing, learns nothing
                }
            }
            let mut children = Vec::with_capacity(parts.len());
            let mut worst = 0u32;
            for (key, mut ws) in parts {
                ws.sort_unstable();
                ws.dedup();
                let c = self.intern_belief(ws);
                let h = self.belief_h(c);
                worst = worst.max(h);
                let lits = observed
                    .iter()
                    .zip(&key)
                    .map(|(&fluent, &positive)| Literal { fluent, positive })
                    .collect();
                children.push((
                    StepOutcome {
                        choices: Vec::new(),
                        observed: lits,
                    },
                    c,
                ));
            }
            if worst == INFINITE {
                continue;
            }
            // The hardest child first: a failing step fails fast.
            children.sort_by_key(|&(_, c)| std::cmp::Reverse(self.belief_h[c as usize]));
            options.push((
                worst,
                usize::MAX - children.len(),
                ActionId(ai as u32),
                children,
            ));
        }
        options.sort_by_key(|o| (o.0, o.1));
        options.into_iter().map(|(_, _, a, c)| (a, c)).collect()
    }

    /// Returns true when a time or memory limit is reached; reports progress.
    fn out_of_budget(&mut self, depth: u32) -> bool {
        if self.meter.out_of_time() || self.meter.over_memory(self.bytes) {
            return true;
        }
        if self.meter.tick(self.tuning.cases_progress_every) {
            let (expanded, states) = (self.stats.expanded, self.beliefs.len());
            // Beliefs for states; the depth-first search's path stands for the frontier.
            self.meter.report(|elapsed| Progress {
                expanded,
                states,
                frontier: depth as usize,
                elapsed,
            });
        }
        false
    }

    /// Solves belief `b` at path depth `depth`.
    fn search(&mut self, b: BeliefId, depth: u32) -> Answer {
        match self.status[b as usize] {
            Status::Goal | Status::Solved(..) => return Answer::Solved,
            Status::Failed => return Answer::Failed { low: u32::MAX },
            Status::OnPath(d) => return Answer::Failed { low: d },
            Status::Open => {}
        }
        if self.belief_h(b) == INFINITE {
            self.status[b as usize] = Status::Failed;
            self.stats.dead_ends += 1;
            return Answer::Failed { low: u32::MAX };
        }
        if depth >= self.tuning.max_depth {
            self.cut = true;
            return Answer::Failed { low: 0 };
        }
        if self.out_of_budget(depth) {
            return Answer::Stopped;
        }
        self.status[b as usize] = Status::OnPath(depth);
        let options = self.expand(b);
        let mut low = u32::MAX;
        for (action, children) in options {
            let mut all = true;
            for &(_, c) in &children {
                match self.search(c, depth + 1) {
                    Answer::Solved => {}
                    Answer::Failed { low: l } => {
                        low = low.min(l);
                        all = false;
                        break;
                    }
                    Answer::Stopped => return Answer::Stopped,
                }
            }
            if all {
                self.status[b as usize] = Status::Solved(action, children.into_boxed_slice());
                return Answer::Solved;
            }
        }
        if low >= depth {
            // The failure depended on nothing above `b` on the path: it holds from any path.
            self.status[b as usize] = Status::Failed;
            self.stats.dead_ends += 1;
            Answer::Failed { low: u32::MAX }
        } else {
            self.status[b as usize] = Status::Open;
            Answer::Failed { low }
        }
    }

    /// Builds the plan of the solved beliefs from `root`.
    fn extract(&self, root: BeliefId) -> Plan {
        let mut node_of: FxHashMap<BeliefId, NodeId> = FxHashMap::default();
        let mut nodes: Vec<PlanNode> = Vec::new();
        let mut pending: Vec<BeliefId> = Vec::new();
        let mut node_for = |b: BeliefId, nodes: &mut Vec<PlanNode>, pending: &mut Vec<BeliefId>| {
            *node_of.entry(b).or_insert_with(|| {
                nodes.push(PlanNode {
                    state: self.projection(b),
                    step: Vec::new(),
                    goal: matches!(self.status[b as usize], Status::Goal),
                    edges: Vec::new(),
                });
                pending.push(b);
                NodeId(nodes.len() as u32 - 1)
            })
        };
        let initial = node_for(root, &mut nodes, &mut pending);
        let mut k = 0;
        while k < pending.len() {
            let b = pending[k];
            let id = NodeId(k as u32);
            k += 1;
            let Status::Solved(action, children) = &self.status[b as usize] else {
                continue;
            };
            let mut edges: Vec<PlanEdge> = children
                .iter()
                .map(|(outcome, c)| PlanEdge {
                    to: node_for(*c, &mut nodes, &mut pending),
                    outcome: outcome.clone(),
                })
                .collect();
            // Positive observations first: `if (p) … else …` reads naturally.
            edges.sort_by_key(|e| {
                e.outcome
                    .observed
                    .iter()
                    .map(|l| !l.positive)
                    .collect::<Vec<_>>()
            });
            let node = &mut nodes[id.index()];
            node.step = vec![*action];
            node.edges = edges;
        }
        Plan {
            guarantee: Guarantee::Strong,
            reasoning: Reasoning::Cases,
            initial,
            nodes,
        }
    }
}

/// The heuristic value of a world or belief not evaluated yet.
const NOT_EVALUATED: u32 = u32::MAX - 1;
