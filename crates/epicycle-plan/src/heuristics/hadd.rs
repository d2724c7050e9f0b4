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

/// h-add bound to one task.
pub struct AdditiveHeuristic {
    ops: Vec<Operator>,
    /// For each fact, the operators that have it as a precondition.
    pre_of: Vec<Vec<u32>>,
    /// Operators without preconditions.
    free_ops: Vec<u32>,
    goal: Vec<Vec<u32>>,
    facts: usize,
    // Scratch space, reused between calls.
    cost: Vec<u32>,
    unsat: Vec<u32>,
    op_cost: Vec<u32>,
    heap: BinaryHeap<Reverse<(u32, u32)>>,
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
                for o in &a.outcomes {
                    for e in &o.effects {
                        let mut p = pre.clone();
                        p.extend(e.condition.iter().map(|&l| fact(l)));
                        p.sort_unstable();
                        p.dedup();
                        ops.push(Operator {
                            pre: p,
                            eff: e.literals.iter().map(|&l| fact(l)).collect(),
                            cost: 1,
                        });
                    }
                }
                if !a.observes.is_empty() {
                    let eff = a
                        .observes
                        .iter()
                        .flat_map(|&f| [fact(Literal::pos(f)), fact(Literal::neg(f))])
                        .collect();
                    ops.push(Operator {
                        pre: pre.clone(),
                        eff,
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
            for (i, &li) in c.literals.iter().enumerate() {
                let mut pre: Vec<u32> = c
                    .literals
                    .iter()
                    .enumerate()
                    .filter(|&(j, _)| j != i)
                    .map(|(_, &l)| fact(l.negated()))
                    .collect();
                pre.extend(&validity);
                ops.push(Operator {
                    pre,
                    eff: vec![fact(li)],
                    cost: 0,
                });
                if c.kind == ClauseKind::ExactlyOne {
                    let mut pre = vec![fact(li)];
                    pre.extend(&validity);
                    let eff = c
                        .literals
                        .iter()
                        .enumerate()
                        .filter(|&(j, _)| j != i)
                        .map(|(_, &l)| fact(l.negated()))
                        .collect();
                    ops.push(Operator { pre, eff, cost: 0 });
                }
            }
        }
        for op in &mut ops {
            op.pre.sort_unstable();
            op.pre.dedup();
        }
        let facts = task.fluent_count() * 2;
        let mut pre_of = vec![Vec::new(); facts];
        let mut free_ops = Vec::new();
        for (i, op) in ops.iter().enumerate() {
            if op.pre.is_empty() {
                free_ops.push(i as u32);
            }
            for &p in &op.pre {
                pre_of[p as usize].push(i as u32);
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
            ops,
            pre_of,
            free_ops,
            goal,
            facts,
            cost: vec![INFINITE; facts],
            unsat: vec![0; n_ops],
            op_cost: vec![0; n_ops],
            heap: BinaryHeap::new(),
        }
    }

    /// Returns the h-add estimate of `state`, or [`INFINITE`] for a dead end.
    pub fn evaluate(&mut self, state: &KnowledgeState) -> u32 {
        self.cost.fill(INFINITE);
        self.heap.clear();
        for l in state.literals() {
            let f = fact(l) as usize;
            if f < self.facts {
                self.cost[f] = 0;
                self.heap.push(Reverse((0, f as u32)));
            }
        }
        for (i, op) in self.ops.iter().enumerate() {
            self.unsat[i] = op.pre.len() as u32;
            self.op_cost[i] = op.cost;
        }
        for k in 0..self.free_ops.len() {
            let i = self.free_ops[k] as usize;
            let c = self.ops[i].cost;
            for &e in &self.ops[i].eff {
                if c < self.cost[e as usize] {
                    self.cost[e as usize] = c;
                    self.heap.push(Reverse((c, e)));
                }
            }
        }
        while let Some(Reverse((c, f))) = self.heap.pop() {
            if c > self.cost[f as usize] {
                continue;
            }
            for &oi in &self.pre_of[f as usize] {
                let oi = oi as usize;
                self.op_cost[oi] = self.op_cost[oi].saturating_add(c);
                self.unsat[oi] -= 1;
                if self.unsat[oi] == 0 {
                    let oc = self.op_cost[oi];
                    for &e in &self.ops[oi].eff {
                        if oc < self.cost[e as usize] {
                            self.cost[e as usize] = oc;
                            self.heap.push(Reverse((oc, e)));
                        }
                    }
                }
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
