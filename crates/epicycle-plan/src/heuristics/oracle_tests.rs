//! The record layout of [`super::explore`] against the layout it replaced (one array per
//! field, every counter reset at the start), kept here as the oracle: the same costs and the
//! same supporters for every fact on states along random walks, so h-add, h-FF, the helpful
//! actions and the dead-end generalisation are unchanged.

use super::hadd::{add_costs, AdditiveHeuristic, INFINITE};
use super::queue::BucketQueue;
use super::relaxation::{self, fact};
use super::Requirement;
use crate::examples::{goalkeeper, tireworld};
use epicycle_task::{ActionId, KnowledgeState, Literal, Task};
use std::path::PathBuf;

/// The exploration as it was before the records (commit b3e6d55).
struct Oracle {
    pre_count: Vec<u32>,
    base_cost: Vec<u32>,
    eff_start: Vec<u32>,
    eff: Vec<u32>,
    pre_of_start: Vec<u32>,
    pre_of: Vec<u32>,
    free_ops: Vec<u32>,
    goal: Vec<Vec<u32>>,
    cost: Vec<u32>,
    supporter: Vec<u32>,
    unsat: Vec<u32>,
    op_cost: Vec<u32>,
    queue: BucketQueue,
}

impl Oracle {
    fn new(task: &Task, required: &[Requirement]) -> Self {
        let (mut ops, facts) = relaxation::operators(task, required);
        let mut o = Oracle {
            pre_count: vec![],
            base_cost: vec![],
            eff_start: vec![0],
            eff: vec![],
            pre_of_start: vec![],
            pre_of: vec![],
            free_ops: vec![],
            goal: task
                .goal
                .disjuncts
                .iter()
                .map(|c| c.literals.iter().map(|&l| fact(l)).collect())
                .collect(),
            cost: vec![INFINITE; facts],
            supporter: vec![u32::MAX; facts],
            unsat: vec![0; ops.len()],
            op_cost: vec![0; ops.len()],
            queue: BucketQueue::default(),
        };
        let mut of: Vec<Vec<u32>> = vec![Vec::new(); facts];
        for (i, op) in ops.iter_mut().enumerate() {
            op.pre.sort_unstable();
            op.pre.dedup();
            o.pre_count.push(op.pre.len() as u32);
            o.base_cost.push(op.cost);
            o.eff.extend(&op.eff);
            o.eff_start.push(o.eff.len() as u32);
            if op.pre.is_empty() {
                o.free_ops.push(i as u32);
            }
            for &p in &op.pre {
                of[p as usize].push(i as u32);
            }
        }
        o.pre_of_start.push(0);
        for list in of {
            o.pre_of.extend(list);
            o.pre_of_start.push(o.pre_of.len() as u32);
        }
        o
    }

    fn fire(&mut self, op: usize, c: u32) {
        for k in self.eff_start[op] as usize..self.eff_start[op + 1] as usize {
            let e = self.eff[k] as usize;
            if c < self.cost[e] {
                self.cost[e] = c;
                self.supporter[e] = op as u32;
                self.queue.push(c, e as u32);
            }
        }
    }

    fn explore(&mut self, state: &KnowledgeState) {
        self.cost.fill(INFINITE);
        self.queue.clear();
        self.unsat.copy_from_slice(&self.pre_count);
        self.op_cost.copy_from_slice(&self.base_cost);
        for l in state.literals() {
            let f = fact(l) as usize;
            if f < self.cost.len() {
                self.cost[f] = 0;
                self.supporter[f] = u32::MAX;
                self.queue.push(0, f as u32);
            }
        }
        for k in 0..self.free_ops.len() {
            let op = self.free_ops[k] as usize;
            self.fire(op, self.base_cost[op]);
        }
        let mut left: Vec<u32> = if self.goal.len() == 1 {
            let mut g = self.goal[0].clone();
            g.sort_unstable();
            g.dedup();
            g
        } else {
            Vec::new()
        };
        let stop_at_goal = self.goal.len() == 1;
        while let Some((c, f)) = self.queue.pop() {
            if c > self.cost[f as usize] {
                continue;
            }
            if stop_at_goal {
                if let Some(i) = left.iter().position(|&g| g == f) {
                    left.swap_remove(i);
                    if left.is_empty() {
                        break;
                    }
                }
            }
            let f = f as usize;
            for k in self.pre_of_start[f] as usize..self.pre_of_start[f + 1] as usize {
                let op = self.pre_of[k] as usize;
                self.op_cost[op] = add_costs(self.op_cost[op], c);
                self.unsat[op] -= 1;
                if self.unsat[op] == 0 {
                    self.fire(op, self.op_cost[op]);
                }
            }
        }
    }
}

/// Explores `states` with both and compares every reached fact's cost and supporter.
fn same_exploration(name: &str, task: &Task, required: &[Requirement], states: &[KnowledgeState]) {
    let mut h = AdditiveHeuristic::restricted(task, required);
    let mut oracle = Oracle::new(task, required);
    for (i, s) in states.iter().enumerate() {
        h.evaluate(s);
        oracle.explore(s);
        let ex = h.exploration();
        assert_eq!(ex.cost, oracle.cost, "{name}: costs of state {i}");
        for (f, &c) in oracle.cost.iter().enumerate() {
            if c != INFINITE {
                assert_eq!(
                    ex.supporter[f], oracle.supporter[f],
                    "{name}: supporter of fact {f} in state {i}"
                );
            }
        }
    }
}

/// The states of a random walk from the initial state (a fixed linear congruential sequence).
fn walk(task: &Task, steps: usize, seed: u64) -> Vec<KnowledgeState> {
    let mut x = seed;
    let mut state = task.initial.clone();
    let mut states = vec![state.clone()];
    let mut actions: Vec<ActionId> = Vec::new();
    for _ in 0..steps {
        actions.clear();
        task.applicable_actions(&state, &mut actions);
        if actions.is_empty() {
            break;
        }
        x = x
            .wrapping_mul(6364136223846793005)
            .wrapping_add(1442695040888963407);
        let a = actions[(x >> 33) as usize % actions.len()];
        let Ok(next) = task.successors(&state, &[a]) else {
            break;
        };
        let k = (x >> 17) as usize % next.items.len();
        state = next.items[k].state.clone();
        states.push(state.clone());
    }
    states
}

fn reference(domain: &str, domain_file: &str, problem: &str) -> Task {
    let dir = PathBuf::from(env!("CARGO_MANIFEST_DIR"))
        .join("../../benchmarks/suites/ref/fond")
        .join(domain);
    epicycle_lang::load(&dir.join(domain_file), &dir.join(problem))
        .unwrap_or_else(|e| panic!("{domain}/{problem}: {}", e.render()))
        .task
}

#[test]
fn records_explore_as_the_arrays_did_on_blocksworld_new() {
    for p in ["p1.pddl", "p13.pddl"] {
        let task = reference("blocksworld-new", "domain-fixed.pddl", p);
        for seed in 1..4 {
            same_exploration(p, &task, &[], &walk(&task, 40, seed));
        }
    }
}

#[test]
fn records_explore_as_the_arrays_did_on_small_tasks_and_with_forbidden_pairs() {
    let task = tireworld(false);
    let states = walk(&task, 30, 7);
    same_exploration("tireworld", &task, &[], &states);
    // A learned pair with a choice of two literals adds an auxiliary fact and free operators.
    let l = |name: &str, positive: bool| Literal {
        fluent: task.fluent_by_name(&format!("({name})")).expect("fluent"),
        positive,
    };
    let required = vec![
        (ActionId(0), vec![l("spare-b", true), l("ok", true)]),
        (ActionId(1), vec![l("at-c", false)]),
    ];
    same_exploration("tireworld, restricted", &task, &required, &states);
    let task = goalkeeper();
    same_exploration("goalkeeper", &task, &[], &walk(&task, 20, 3));
}

// Same-process timing of both layouts on the states of a random walk, alternating, medians:
// `cargo test -p epicycle-plan --profile ci --lib -- --ignored --nocapture layouts_timed`.
#[test]
#[ignore = "a measurement: seconds, prints its figures"]
fn layouts_timed_on_blocksworld_new() {
    use std::time::Instant;
    let problem = std::env::var("HF_PROBLEM").unwrap_or_else(|_| "p38.pddl".into());
    let task = reference("blocksworld-new", "domain-fixed.pddl", &problem);
    let states = walk(&task, 60, 5);
    let mut h = AdditiveHeuristic::new(&task);
    let mut oracle = Oracle::new(&task, &[]);
    let (mut old, mut new) = (Vec::new(), Vec::new());
    for _ in 0..7 {
        let t = Instant::now();
        for s in &states {
            oracle.explore(s);
        }
        old.push(t.elapsed().as_secs_f64() / states.len() as f64);
        let t = Instant::now();
        for s in &states {
            h.evaluate(s);
        }
        new.push(t.elapsed().as_secs_f64() / states.len() as f64);
    }
    old.sort_by(f64::total_cmp);
    new.sort_by(f64::total_cmp);
    println!(
        "{problem}: {} operators, {} states; per exploration: arrays {:.3} ms, records {:.3} ms (medians of 7), ratio {:.2}",
        h.operator_count(),
        states.len(),
        old[3] * 1e3,
        new[3] * 1e3,
        new[3] / old[3]
    );
}
