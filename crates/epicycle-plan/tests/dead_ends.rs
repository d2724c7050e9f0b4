//! Learned dead ends generalise across actions: the `shortcut` family
//! (`benchmarks/families/shortcut.py`), where every swim may drown the robot (a dead end) and the
//! safe route walks a corridor and pushes crates aside.

use epicycle_plan::{solve, verify, Guarantee, SearchConfig, SolveOutcome};

const DOMAIN: &str = include_str!("data/shortcut/domain.pddl");
const PROBLEM: &str = include_str!("data/shortcut/p24.pddl");

#[test]
fn one_drowning_forbids_every_swim() {
    let loaded = epicycle_lang::load_str(DOMAIN, "domain.pddl", PROBLEM, "p24.pddl")
        .unwrap_or_else(|e| panic!("{}", e.render()));
    let task = &loaded.task;
    let result = solve(task, &SearchConfig::default());
    let SolveOutcome::Solved(plan) = &result.outcome else {
        panic!("expected a plan, got {:?}", result.outcome);
    };
    assert_eq!(plan.guarantee, Guarantee::StrongCyclic);
    assert_eq!(
        verify(task, plan).expect("verifies").strongest,
        Guarantee::StrongCyclic
    );
    // The dead end (the robot is not alive) regresses to the empty partial state through the
    // drowning outcome of *every* swim, so learning it once forbids all of them. Before the
    // generalisation, each swim was forbidden only after the search had tried it: 184 of the
    // 253 here.
    let swims = task
        .actions
        .iter()
        .filter(|a| a.name.starts_with("(swim "))
        .count();
    assert_eq!(swims, 253);
    assert!(
        result.stats.forbidden_pairs >= swims,
        "{} forbidden pairs for {swims} swims",
        result.stats.forbidden_pairs
    );
    for node in &plan.nodes {
        for &a in &node.step {
            assert!(!task.action(a).name.starts_with("(swim "), "the plan swims");
        }
    }
}
