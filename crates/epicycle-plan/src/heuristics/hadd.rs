//! The additive heuristic (h-add) on the all-outcomes determinisation, at the knowledge level.
//!
//! Facts are literals (`2f` for "known true", `2f+1` for "known false"). Every outcome of every
//! action is a relaxed operator; a sensing action may make either value of its fluent known;
//! causal rules and `:init` constraints are free operators. A state whose goal is unreachable in
//! this relaxation is a dead end: no plan of any guarantee passes through it.

use epicycle_task::{ClauseKind, KnowledgeState, Literal, Task};
use std::cmp::Reverse;
use std::collections::BinaryHeap;

struct Operator {
    pre: Vec<u32>,
    eff: Vec<u32>,
    cost: u32,
}

/// h-add bound to one task. Operators are stored flat (compressed rows) for cache locality.
pub struct AdditiveHeuristic {
    /// Number of preconditions of each operator.
    pre_count: Vec<u32>,
    /// Cost of each operator.
    base_cost: Vec<u32>,
    /// Effects of operator `i`: `eff[eff_start[i]..eff_start[i + 1]]`.
    eff_start: Vec<u32>,
    eff: Vec<u32>,
    /// Operators with fact `f` as a precondition: `pre_of[pre_of_start[f]..pre_of_start[f + 1]]`.
    pre_of_start: Vec<u32>,
    pre_of: Vec<u32>,
    /// Operators without preconditions.
    free_ops: Vec<u32>,
    goal: Vec<Vec<u32>>,
    facts: usize,
    // Scratch space, reused between calls.
    cost: Vec<u32>,
    unsat: Vec<u32>,
    op_cost: Vec<u32>,
    goal_left: Vec<bool>,
    heap: BinaryHeap<Reverse<u64>>,
}

/// Value of an unreachable fact.
pub const INFINITE: u32 = u32::MAX;

fn fact(l: Literal) -> u32 {
    l.fluent.0 * 2 + u32::from(!l.positive)
}

impl AdditiveHeuristic {
    /// Builds the relaxed operators of `task`.
    pub fn new(task: &Task) -> Self {
        let mut ops = Vec::new();
        for a in &task.actions {
            for conj in &a.precondition.disjuncts {
                let pre: Vec<u32> = conj.literals.iter().map(|&l| fact(l)).collect();
                // One operator for everything the action may make known unconditionally (every
                // outcome's plain effects, either value of a sensed fluent), one per conditional
                // effect.
                let mut plain: Vec<u32> = Vec::new();
                for o in &a.outcomes {
                    for e in &o.effects {
                        if e.condition.is_empty() {
                            plain.extend(e.literals.iter().map(|&l| fact(l)));
                        } else {
                            let mut p = pre.clone();
                            p.extend(e.condition.iter().map(|&l| fact(l)));
                            ops.push(Operator {
                                pre: p,
                                eff: e.literals.iter().map(|&l| fact(l)).collect(),
                                cost: 1,
                            });
                        }
                    }
                }
                plain.extend(
                    a.observes
                        .iter()
                        .flat_map(|&f| [fact(Literal::pos(f)), fact(Literal::neg(f))]),
                );
                plain.sort_unstable();
                plain.dedup();
                if !plain.is_empty() {
                    ops.push(Operator {
                        pre: pre.clone(),
                        eff: plain,
                        cost: 1,
                    });
                }
            }
        }
        for r in &task.rules {
            ops.push(Operator {
                pre: r.condition.iter().map(|&l| fact(l)).collect(),
                eff: r.literals.iter().map(|&l| fact(l)).collect(),
                cost: 0,
            });
        }
        for c in &task.clauses {
            let validity: Vec<u32> = c
                .validity
                .map(|v| fact(Literal::pos(v)))
                .into_iter()
                .collect();
            // The complements of every literal of the clause but the `i`th.
            let others_false = |i: usize| -> Vec<u32> {
                c.literals
                    .iter()
                    .enumerate()
                    .filter(|&(j, _)| j != i)
                    .map(|(_, &l)| fact(l.negated()))
                    .collect()
            };
            for (i, &li) in c.literals.iter().enumerate() {
                let mut pre = others_false(i);
                pre.extend(&validity);
                ops.push(Operator {
                    pre,
                    eff: vec![fact(li)],
                    cost: 0,
                });
                if c.kind == ClauseKind::ExactlyOne {
                    let mut pre = vec![fact(li)];
                    pre.extend(&validity);
                    ops.push(Operator {
                        pre,
                        eff: others_false(i),
                        cost: 0,
                    });
                }
            }
        }
        for op in &mut ops {
            op.pre.sort_unstable();
            op.pre.dedup();
        }
        let facts = task.fluent_count() * 2;
        let mut pre_count = Vec::with_capacity(ops.len());
        let mut base_cost = Vec::with_capacity(ops.len());
        let mut eff_start = vec![0u32];
        let mut eff = Vec::new();
        let mut counts = vec![0u32; facts + 1];
        let mut free_ops = Vec::new();
        for (i, op) in ops.iter().enumerate() {
            pre_count.push(op.pre.len() as u32);
            base_cost.push(op.cost);
            eff.extend(&op.eff);
            eff_start.push(eff.len() as u32);
            if op.pre.is_empty() {
                free_ops.push(i as u32);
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
        for (i, op) in ops.iter().enumerate() {
            for &p in &op.pre {
                pre_of[fill[p as usize] as usize] = i as u32;
                fill[p as usize] += 1;
            }
        }
        let goal = task
            .goal
            .disjuncts
            .iter()
            .map(|c| c.literals.iter().map(|&l| fact(l)).collect())
            .collect();
        let n_ops = ops.len();
        AdditiveHeuristic {
            pre_count,
            base_cost,
            eff_start,
            eff,
            pre_of_start,
            pre_of,
            free_ops,
            goal,
            facts,
            cost: vec![INFINITE; facts],
            unsat: vec![0; n_ops],
            op_cost: vec![0; n_ops],
            goal_left: vec![false; facts],
            heap: BinaryHeap::new(),
        }
    }

    fn fire(&mut self, op: usize, c: u32) {
        let (a, b) = (self.eff_start[op] as usize, self.eff_start[op + 1] as usize);
        for k in a..b {
            let e = self.eff[k] as usize;
            if c < self.cost[e] {
                self.cost[e] = c;
                self.heap.push(Reverse((u64::from(c) << 32) | e as u64));
            }
        }
    }

    /// Returns the h-add estimate of `state`, or [`INFINITE`] for a dead end.
    pub fn evaluate(&mut self, state: &KnowledgeState) -> u32 {
        self.cost.fill(INFINITE);
        self.heap.clear();
        self.unsat.copy_from_slice(&self.pre_count);
        self.op_cost.copy_from_slice(&self.base_cost);
        for l in state.literals() {
            let f = fact(l) as usize;
            if f < self.facts {
                self.cost[f] = 0;
                self.heap.push(Reverse(f as u64));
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
        while let Some(Reverse(key)) = self.heap.pop() {
            let (c, f) = ((key >> 32) as u32, (key & 0xffff_ffff) as usize);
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
                let op = self.pre_of[k] as usize;
                self.op_cost[op] = self.op_cost[op].saturating_add(c);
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
        self.goal
            .iter()
            .filter_map(|conj: &Vec<u32>| {
                conj.iter().try_fold(0u32, |acc, &g| {
                    let c = self.cost[g as usize];
                    (c != INFINITE).then(|| acc.saturating_add(c))
                })
            })
            .min()
            .unwrap_or(INFINITE)
    }
}
