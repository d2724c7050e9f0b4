//! Planning by cases: an AND-OR search over belief states, sets of possible worlds.
//!
//! The knowledge-level search keeps one 3-valued state, which forgets correlations: after
//! `(when (at p1) (at p2))` with the position unknown it cannot know "at p2 if I was at p1".
//! Here a belief is the set of full assignments (worlds) the robot cannot tell apart. A step is
//! applicable when its precondition holds in every world; it maps each world to exactly one
//! world (the task must be deterministic), and the worlds after it are split by the values of
//! the fluents the step observes, one child belief per part. A belief is a goal when the goal
//! holds in all its worlds.
//!
//! The search is a depth-first AND-OR search with memoised beliefs: a belief is solved by the
//! first step, in heuristic order, all of whose children are solved; a belief on the current
//! path counts as failed (strong plans are acyclic). A failure is memoised only when it did not
//! depend on a belief above it on the path (the lowest path depth it hit, as in Tarjan's
//! algorithm); otherwise the belief may be tried again from another path. Solved beliefs are
//! solved before their parents, so the policy is acyclic. A belief with a world from which the
//! relaxation cannot reach the goal is a dead end.
//!
//! The heuristic is the largest h-FF of the belief's worlds (each evaluated once, as a fully
//! known state) plus a bonus per extra world, so that steps that tell worlds apart come first.
//!
//! It runs only when the knowledge-level search found no plan ([`super::solve`]).

use super::{Progress, SearchConfig, SolveOutcome};
use crate::heuristics::{add_costs, AdditiveHeuristic, INFINITE, MAX_FINITE};
use crate::plan::{Guarantee, NodeId, Plan, PlanEdge, PlanNode, Reasoning};
use epicycle_task::{
    words_for, ActionId, ClauseKind, Condition, Exhausted, FluentId, KnowledgeState, Literal,
    StepOutcome, Task,
};
use rustc_hash::FxHashMap;
use std::time::{Duration, Instant};

/// The by-cases search gives up on tasks with more initial worlds than this.
pub const MAX_WORLDS: usize = 4096;

/// Counters of the by-cases search.
#[derive(Clone, Debug, Default)]
pub struct CasesStats {
    /// Initial worlds.
    pub worlds: usize,
    /// Distinct worlds reached.
    pub reached_worlds: usize,
    /// Distinct beliefs generated.
    pub beliefs: usize,
    /// Beliefs expanded.
    pub expanded: usize,
    /// Beliefs proved dead ends (memoised failures and relaxation dead ends).
    pub dead_ends: usize,
    /// Heuristic evaluations (one per world reached by a belief that was scored).
    pub evaluations: usize,
    /// Wall-clock time.
    pub elapsed: Duration,
}

/// Why a task is not given to the by-cases search.
#[derive(Clone, Debug, PartialEq, Eq)]
pub enum Unfit {
    /// The initial state is fully known: there is one world and nothing to reason about.
    NoUncertainty,
    /// An action has several outcomes, or there are events, causal rules or non-inertial
    /// fluents: a world would have more than one successor.
    NotDeterministic,
    /// More than [`MAX_WORLDS`] initial worlds.
    TooManyWorlds,
}

/// A world: one bit per fluent, set when the fluent is true.
///
/// A plain bitset rather than a fully known [`KnowledgeState`]: half the memory, and applying
/// a step is a few word operations with no unknown value to care about. Worlds are interned and
/// a belief is the sorted list of its world ids, so the per-world heuristic and successors are
/// computed once however many beliefs share a world.
type World = Box<[u64]>;

#[inline]
fn holds(world: &[u64], l: Literal) -> bool {
    let i = l.fluent.index();
    (world[i / 64] >> (i % 64) & 1 == 1) == l.positive
}

#[inline]
fn set(world: &mut [u64], l: Literal) {
    let i = l.fluent.index();
    if l.positive {
        world[i / 64] |= 1 << (i % 64);
    } else {
        world[i / 64] &= !(1 << (i % 64));
    }
}

fn satisfies(world: &[u64], c: &Condition) -> bool {
    c.disjuncts
        .iter()
        .any(|d| d.literals.iter().all(|&l| holds(world, l)))
}

/// Returns whether every world has exactly one successor under every applicable action.
pub fn deterministic(task: &Task) -> bool {
    task.actions.iter().all(|a| a.outcomes.len() == 1)
        && task.events.is_empty()
        && task.rules.is_empty()
        && task.non_inertial.is_empty()
}

/// Returns whether the initial state leaves some fluent unknown.
pub fn has_unknowns(task: &Task) -> bool {
    (0..task.fluent_count()).any(|f| task.initial.is_unknown(FluentId(f as u32)))
}

/// Returns whether the knowledge-level search is exact for `task`: whether a knowledge state is
/// always the projection of a belief that holds every world consistent with it, so that "no
/// plan over knowledge states" also means "no plan by cases".
///
/// True when nothing is unknown initially, or when nothing correlates fluents: no `:init`
/// constraints (of any form) or causal rules, no conditional effects, conjunctive preconditions and goal, no
/// merged (unobserved) `oneof` outcomes, and events only as free flips of single fluents (see
/// `events_are_free`). Unknown fluents then stay independent:
/// a belief is a product of per-fluent values, and a conjunction holds in all its worlds iff it
/// is known.
pub fn knowledge_is_exact(task: &Task) -> bool {
    if !has_unknowns(task) {
        return true;
    }
    let conjunctive = |c: &Condition| c.disjuncts.len() <= 1;
    // `initial_constraints` also holds what `clauses` leaves out: `oneof`s of conjunctions and
    // constraints over non-inertial fluents.
    task.clauses.is_empty()
        && task.initial_constraints.is_empty()
        && task.rules.is_empty()
        && events_are_free(task)
        && conjunctive(&task.goal)
        && !(task.partial_observability && task.actions.iter().any(|a| a.outcomes.len() > 1))
        && task.actions.iter().all(|a| {
            conjunctive(&a.precondition)
                && a.outcomes
                    .iter()
                    .all(|o| o.effects.iter().all(|e| e.condition.is_empty()))
        })
}

/// Returns whether every event mentions a single fluent, and events can make each such fluent
/// both true and false: after any step it may then have either value in every world, which is
/// what the knowledge level's forgetting of non-inertial fluents assumes.
fn events_are_free(task: &Task) -> bool {
    let mut can_set: FxHashMap<FluentId, [bool; 2]> = FxHashMap::default();
    for e in &task.events {
        let mut fluents =
            e.precondition
                .literals()
                .map(|l| l.fluent)
                .chain(e.outcomes.iter().flat_map(|o| {
                    o.effects
                        .iter()
                        .flat_map(|x| x.condition.iter().chain(&x.literals).map(|l| l.fluent))
                }));
        let Some(f) = fluents.next() else {
            continue;
        };
        if fluents.any(|g| g != f) {
            return false;
        }
        for o in &e.outcomes {
            for x in &o.effects {
                for l in &x.literals {
                    can_set.entry(f).or_default()[usize::from(l.positive)] = true;
                }
            }
        }
    }
    can_set.values().all(|&[off, on]| off && on)
}

/// Enumerates the initial worlds of `task`: the full assignments that keep what the initial
/// state knows and satisfy every `:init` constraint, at most `limit` of them.
pub fn initial_worlds(task: &Task, limit: usize) -> Result<Vec<World>, Unfit> {
    let n = task.fluent_count();
    let unknown: Vec<FluentId> = (0..n)
        .map(|f| FluentId(f as u32))
        .filter(|&f| task.initial.is_unknown(f))
        .collect();
    if unknown.is_empty() {
        return Err(Unfit::NoUncertainty);
    }
    let mut base: World = vec![0; words_for(n)].into_boxed_slice();
    for l in task.initial.literals().filter(|l| l.positive) {
        set(&mut base, l);
    }
    // A clause is checked on a partial assignment: `assigned[f]` says whether f has a value.
    let mut assigned = vec![true; n];
    for &f in &unknown {
        assigned[f.index()] = false;
    }
    let clauses: Vec<(&[Literal], ClauseKind)> = task
        .clauses
        .iter()
        .filter(|c| {
            c.validity
                .is_none_or(|v| task.initial.knows(Literal::pos(v)))
        })
        .map(|c| (c.literals.as_slice(), c.kind))
        .collect();
    let viable = |world: &[u64], assigned: &[bool]| -> bool {
        clauses.iter().all(|&(lits, kind)| {
            let (mut yes, mut open) = (0, 0);
            for &l in lits {
                if !assigned[l.fluent.index()] {
                    open += 1;
                } else if holds(world, l) {
                    yes += 1;
                }
            }
            match kind {
                ClauseKind::ExactlyOne => yes <= 1 && yes + open >= 1,
                ClauseKind::AtLeastOne => yes + open >= 1,
            }
        })
    };
    let mut out = Vec::new();
    // Depth-first over the unknown fluents, pruning partial assignments that break a clause.
    fn go(
        k: usize,
        unknown: &[FluentId],
        world: &mut World,
        assigned: &mut [bool],
        viable: &dyn Fn(&[u64], &[bool]) -> bool,
        out: &mut Vec<World>,
        limit: usize,
    ) -> bool {
        if k == unknown.len() {
            out.push(world.clone());
            return out.len() <= limit;
        }
        let f = unknown[k];
        assigned[f.index()] = true;
        for value in [true, false] {
            set(
                world,
                Literal {
                    fluent: f,
                    positive: value,
                },
            );
            if viable(world, assigned) && !go(k + 1, unknown, world, assigned, viable, out, limit) {
                return false;
            }
        }
        set(world, Literal::neg(f));
        assigned[f.index()] = false;
        true
    }
    if !go(
        0,
        &unknown,
        &mut base,
        &mut assigned,
        &viable,
        &mut out,
        limit,
    ) {
        return Err(Unfit::TooManyWorlds);
    }
    // `oneof`s of conjunctions are not clauses: they still say which worlds exist.
    out.retain(|w| {
        task.initial_constraints
            .iter()
            .all(|c| c.holds_in(|l| holds(w, l)))
    });
    Ok(out)
}

/// Returns the initial worlds when `task` can be planned for by cases.
pub fn qualify(task: &Task) -> Result<Vec<World>, Unfit> {
    if !has_unknowns(task) {
        return Err(Unfit::NoUncertainty);
    }
    if !deterministic(task) {
        return Err(Unfit::NotDeterministic);
    }
    initial_worlds(task, MAX_WORLDS)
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

/// Paths deeper than this are cut (and the search reports no proof of unsolvability).
const MAX_DEPTH: u32 = 100_000;
/// The search thread's stack: over 2 KiB per level of `MAX_DEPTH` (a level takes a few hundred
/// bytes; only the pages used are touched).
const STACK_BYTES: usize = 256 << 20;
/// The heuristic's extra cost per world beyond the first.
const WORLD_BONUS: u32 = 2;

struct Cases<'a> {
    task: &'a Task,
    config: &'a SearchConfig,
    start: Instant,
    heuristic: AdditiveHeuristic,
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
    /// Set when a path was cut at [`MAX_DEPTH`]: a failure at the root is then no proof.
    cut: bool,
    stopped: bool,
    checks: u32,
    last_progress: Instant,
    bytes: usize,
    helpful: Vec<ActionId>,
    /// Memory-limit hit (otherwise a stop is a timeout).
    out_of_memory: bool,
    /// Stopped because the budget was cancelled.
    cancelled: bool,
}

const NONE: WorldId = u32::MAX;

/// Searches for a strong plan by cases from `worlds`, the initial worlds of `task` (see
/// [`qualify`]), within the configured budget.
pub fn solve(task: &Task, config: &SearchConfig, worlds: Vec<World>) -> (SolveOutcome, CasesStats) {
    // The search recurses once per step of the plan's longest branch: give it a large stack.
    let slot = std::sync::Mutex::new(Some(worlds));
    let run = || {
        let worlds = slot
            .lock()
            .unwrap_or_else(|e| e.into_inner())
            .take()
            .unwrap_or_default();
        let mut search = Cases::new(task, config);
        let outcome = search.run(worlds);
        search.stats.elapsed = search.start.elapsed();
        search.stats.reached_worlds = search.worlds.len();
        search.stats.beliefs = search.beliefs.len();
        (outcome, search.stats)
    };
    std::thread::scope(|s| {
        match std::thread::Builder::new()
            .name("by-cases".into())
            .stack_size(STACK_BYTES)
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
    fn new(task: &'a Task, config: &'a SearchConfig) -> Self {
        let start = Instant::now();
        Cases {
            task,
            config,
            start,
            heuristic: AdditiveHeuristic::new(task),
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
            stopped: false,
            checks: 0,
            last_progress: start,
            bytes: 0,
            helpful: Vec::new(),
            out_of_memory: false,
            cancelled: false,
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
            Answer::Stopped if self.out_of_memory => SolveOutcome::OutOfMemory,
            Answer::Stopped if self.cancelled => SolveOutcome::Cancelled,
            Answer::Stopped => SolveOutcome::Timeout,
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
            h = add_costs(h, WORLD_BONUS.saturating_mul(extra).min(MAX_FINITE));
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
        if self.stopped {
            return true;
        }
        if let Some(why) = self.config.budget.out_of_time() {
            self.stopped = true;
            self.cancelled = why == Exhausted::Cancelled;
            return true;
        }
        if self.config.budget.over_memory(self.bytes) {
            self.stopped = true;
            self.out_of_memory = true;
            return true;
        }
        self.checks = self.checks.wrapping_add(1);
        if self.checks.is_multiple_of(64) {
            if let Some(cb) = &self.config.progress {
                if self.last_progress.elapsed() >= Duration::from_secs(1) {
                    self.last_progress = Instant::now();
                    // Beliefs for states; the depth-first search's path stands for the frontier.
                    cb(Progress {
                        expanded: self.stats.expanded,
                        states: self.beliefs.len(),
                        frontier: depth as usize,
                        elapsed: self.start.elapsed(),
                    });
                }
            }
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
        if depth >= MAX_DEPTH {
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
