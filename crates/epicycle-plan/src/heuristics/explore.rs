//! The relaxed exploration behind h-add: a Dijkstra-like fixpoint over the relaxed operators,
//! with the operators stored as one record each.
//!
//! On the large ground tasks (blocksworld-new p38: ~110 000 relaxed operators) an evaluation
//! reaches nearly every operator and the time went to cache misses: with one array per field,
//! an operator cost four (its counter, its accumulated cost, where its effects start, the
//! effects). A record holds all of them side by side, so one miss brings the operator in. A
//! record is also reset when an exploration first touches it (its round stamp is stale), not
//! every record at the start of every exploration, so an exploration that settles the goal
//! early pays only for the operators it reached. The order in which facts are settled and
//! operators fire is unchanged, so are the costs and the supporters.

use super::hadd::{add_costs, INFINITE};
use super::queue::BucketQueue;
use super::relaxation::Operator;

/// The supporter of a fact true in the explored state.
pub(super) const IN_STATE: u32 = u32::MAX;

// The fields of an operator's record; its effects follow.
/// The exploration that last initialised the record.
const ROUND: usize = 0;
/// Preconditions not yet settled in that exploration.
const UNSAT: usize = 1;
/// The operator's cost plus its settled preconditions' costs.
const COST: usize = 2;
const PRE_COUNT: usize = 3;
const BASE_COST: usize = 4;
/// The operator's index (what the supporters name).
const OP: usize = 5;
/// The number of effects.
const EFFECTS: usize = 6;
const HEADER: usize = 7;

/// The exploration's operators and its scratch space, reused between explorations.
pub(super) struct Exploration {
    records: Vec<u32>,
    /// Where each operator's record starts.
    at: Vec<u32>,
    /// The records of the operators with fact `f` as a precondition:
    /// `pre_of[pre_of_start[f]..pre_of_start[f + 1]]`.
    pub pre_of_start: Vec<u32>,
    pre_of: Vec<u32>,
    /// The records of the operators without preconditions.
    free: Vec<u32>,
    round: u32,
    /// Each fact's cost after the last exploration ([`INFINITE`]: not reached).
    pub cost: Vec<u32>,
    /// The operator that gave each reached fact its cost ([`IN_STATE`] for the start's facts).
    pub supporter: Vec<u32>,
    queue: BucketQueue,
    goal_left: Vec<bool>,
    /// Records initialised by the explorations so far.
    pub initialised: u64,
}

impl Exploration {
    /// Lays out `ops` (preconditions sorted and free of duplicates) over `facts` facts.
    pub fn new(ops: &[Operator], facts: usize) -> Self {
        let mut records = Vec::new();
        let mut at = Vec::with_capacity(ops.len());
        let mut free = Vec::new();
        let mut counts = vec![0u32; facts + 1];
        for (i, op) in ops.iter().enumerate() {
            let start = records.len() as u32;
            at.push(start);
            records.extend([
                0,
                0,
                0,
                op.pre.len() as u32,
                op.cost,
                i as u32,
                op.eff.len() as u32,
            ]);
            records.extend(&op.eff);
            if op.pre.is_empty() {
                free.push(start);
            }
            for &p in &op.pre {
                counts[p as usize + 1] += 1;
            }
        }
        for f in 0..facts {
            counts[f + 1] += counts[f];
        }
        let pre_of_start = counts.clone();
        let mut pre_of = vec![0u32; counts[facts] as usize];
        let mut fill = counts;
        for (op, &start) in ops.iter().zip(&at) {
            for &p in &op.pre {
                pre_of[fill[p as usize] as usize] = start;
                fill[p as usize] += 1;
            }
        }
        Exploration {
            records,
            at,
            pre_of_start,
            pre_of,
            free,
            round: 0,
            cost: vec![INFINITE; facts],
            supporter: vec![IN_STATE; facts],
            queue: BucketQueue::default(),
            goal_left: vec![false; facts],
            initialised: 0,
        }
    }

    /// Explores from `start`: sets `cost` and `supporter`, stopping early once the only goal
    /// conjunction (when `goal` has one) is settled. Facts out of range are ignored.
    pub fn run(&mut self, start: impl Iterator<Item = u32>, goal: &[Vec<u32>]) {
        self.next_round();
        self.cost.fill(INFINITE);
        self.queue.clear();
        let facts = self.cost.len();
        for f in start {
            let f = f as usize;
            if f < facts {
                self.cost[f] = 0;
                self.supporter[f] = IN_STATE;
                self.queue.push(0, f as u32);
            }
        }
        for k in 0..self.free.len() {
            let r = self.free[k] as usize;
            self.fire(r, self.records[r + BASE_COST]);
        }
        // With one goal conjunction, stop once all its facts are settled.
        let mut left = 0usize;
        if goal.len() == 1 {
            for &g in &goal[0] {
                if !self.goal_left[g as usize] {
                    self.goal_left[g as usize] = true;
                    left += 1;
                }
            }
        } else {
            left = usize::MAX;
        }
        let round = self.round;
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
            for k in a..b {
                let r = self.pre_of[k] as usize;
                let rec = &mut self.records[r..r + HEADER];
                if rec[ROUND] != round {
                    rec[ROUND] = round;
                    rec[UNSAT] = rec[PRE_COUNT];
                    rec[COST] = rec[BASE_COST];
                    self.initialised += 1;
                }
                rec[COST] = add_costs(rec[COST], c);
                rec[UNSAT] -= 1;
                if rec[UNSAT] == 0 {
                    let cost = rec[COST];
                    self.fire(r, cost);
                }
            }
        }
        if left != usize::MAX {
            for &g in &goal[0] {
                self.goal_left[g as usize] = false;
            }
        }
    }

    /// Starts an exploration: every record's stamp becomes stale.
    fn next_round(&mut self) {
        self.round = self.round.wrapping_add(1);
        if self.round == 0 {
            for &r in &self.at {
                self.records[r as usize + ROUND] = 0;
            }
            self.round = 1;
        }
    }

    /// Gives the effects of the operator at record `r` the cost `c` where that is lower.
    fn fire(&mut self, r: usize, c: u32) {
        let op = self.records[r + OP];
        let n = self.records[r + EFFECTS] as usize;
        for k in r + HEADER..r + HEADER + n {
            let e = self.records[k] as usize;
            if c < self.cost[e] {
                self.cost[e] = c;
                self.supporter[e] = op;
                self.queue.push(c, e as u32);
            }
        }
    }
}
