//! Input dialects read with their source meaning (issue #20). The worlds of the initial belief
//! are enumerated here by brute force, from the test's own reading of the file, and the plan is
//! run in each of them by a small loop over the ground actions (not the verifier).

use epicycle_plan::{solve, Plan, SearchConfig, SolveOutcome};
use epicycle_task::{Condition, FluentId, Literal, Task};

/// Rocksample in miniature: every rock must be dealt with, sampling a good one or skipping a bad
/// one, and each can be sensed. The K-replanner grammar's `(invariant …)` says at least one rock
/// is good; read as `oneof`, a plan may skip the other rocks once one is found good.
const DOMAIN: &str = "
(define (domain rocks)
  (:requirements :strips :typing)
  (:types rock)
  (:predicates (good ?r - rock) (done ?r - rock))
  (:action check :parameters (?r - rock) :observe (good ?r))
  (:action sample :parameters (?r - rock) :precondition (good ?r) :effect (done ?r))
  (:action skip :parameters (?r - rock) :precondition (not (good ?r)) :effect (done ?r)))";

const PROBLEM: &str = "
(define (problem rocks-3) (:domain rocks)
  (:objects r0 r1 r2 - rock)
  (:init (invariant (good r0) (good r1) (good r2)))
  (:goal (and (done r0) (done r1) (done r2))))";

fn holds(condition: &Condition, world: &[bool]) -> bool {
    condition.disjuncts.iter().any(|c| {
        c.literals
            .iter()
            .all(|l| world[l.fluent.index()] == l.positive)
    })
}

/// Runs `plan` in `world`; returns why it fails, if it does.
fn run(task: &Task, plan: &Plan, mut world: Vec<bool>) -> Result<(), String> {
    let mut node = plan.initial;
    for _ in 0..1000 {
        let n = plan.node(node);
        if n.goal {
            return if holds(&task.goal, &world) {
                Ok(())
            } else {
                Err("a goal node where the goal is false".into())
            };
        }
        let before = world.clone();
        for &a in &n.step {
            let action = &task.actions[a.index()];
            if !holds(&action.precondition, &before) {
                return Err(format!("{} is not applicable", action.name));
            }
            assert_eq!(action.outcomes.len(), 1, "deterministic actions only");
            for e in &action.outcomes[0].effects {
                if e.condition
                    .iter()
                    .all(|l| before[l.fluent.index()] == l.positive)
                {
                    for l in &e.literals {
                        world[l.fluent.index()] = l.positive;
                    }
                }
            }
        }
        let edge = n
            .edges
            .iter()
            .find(|e| {
                e.outcome
                    .observed
                    .iter()
                    .all(|l| world[l.fluent.index()] == l.positive)
            })
            .ok_or("no edge matches what the world shows")?;
        node = edge.to;
    }
    Err("no goal after 1000 steps".into())
}

/// Every assignment to `uncertain` that satisfies `admits`, the other fluents as known initially.
fn worlds(task: &Task, uncertain: &[FluentId], admits: impl Fn(&[bool]) -> bool) -> Vec<Vec<bool>> {
    let base: Vec<bool> = (0..task.fluent_count())
        .map(|f| {
            let fluent = FluentId(f as u32);
            uncertain.contains(&fluent) || task.initial.knows(Literal::pos(fluent))
        })
        .collect();
    (0..1u32 << uncertain.len())
        .filter_map(|bits| {
            let mut w = base.clone();
            for (i, f) in uncertain.iter().enumerate() {
                w[f.index()] = bits >> i & 1 == 1;
            }
            admits(&w).then_some(w)
        })
        .collect()
}

#[test]
fn k_replanner_invariant_is_a_clause_and_the_plan_works_in_every_world_it_admits() {
    let loaded = epicycle_lang::load_str(DOMAIN, "d.pddl", PROBLEM, "p.pddl").expect("loads");
    let task = &loaded.task;
    let good: Vec<FluentId> = (0..3)
        .map(|i| {
            task.fluent_by_name(&format!("(good r{i})"))
                .expect("fluent")
        })
        .collect();
    // The source's reading: at least one rock is good. 7 of the 8 assignments.
    let admitted = worlds(task, &good, |w| good.iter().any(|f| w[f.index()]));
    assert_eq!(admitted.len(), 7);
    let SolveOutcome::Solved(plan) = solve(task, &SearchConfig::default()).outcome else {
        panic!("expected a plan");
    };
    let failures: Vec<String> = admitted
        .iter()
        .filter_map(|w| {
            run(task, &plan, w.clone())
                .err()
                .map(|e| format!("{w:?}: {e}"))
        })
        .collect();
    assert!(
        failures.is_empty(),
        "fails in {} worlds: {failures:?}",
        failures.len()
    );
    // The reading taken is named.
    assert!(
        loaded
            .diagnostics
            .iter()
            .any(|d| d.message.contains("K-replanner") && d.message.contains("at least one")),
        "{:?}",
        loaded.diagnostics
    );
}
