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

/// The islands variant (`shortcut.py --vanish --gulls 3 --water-all`): a drowned robot is at no
/// cell and the goal omits `alive`, so "at no cell" explains the dead end as well as "not
/// alive" does, and gulls fly about with no bearing on the goal. The dead end must be
/// generalised to "not alive and not at the goal" (what blocks the most actions, kept last), and
/// "not at the goal" regresses through any swim to nothing, since a swim requires being at
/// another cell: one learning forbids all 105 swims. Before, each swim was forbidden only where
/// the robot was at no other cell, the relaxation still swam, and the search learned 9 dead
/// ends over 105 expansions on this plateau (and timed out on the published islands problems).
#[test]
fn a_robot_that_vanishes_is_a_dead_end_because_it_is_not_alive() {
    let domain = include_str!("data/shortcut-vanish/domain.pddl");
    let problem = include_str!("data/shortcut-vanish/p16.pddl");
    let loaded = epicycle_lang::load_str(domain, "domain.pddl", problem, "p16.pddl")
        .unwrap_or_else(|e| panic!("{}", e.render()));
    let task = &loaded.task;
    let result = solve(task, &SearchConfig::default());
    let SolveOutcome::Solved(plan) = &result.outcome else {
        panic!("expected a plan, got {:?}", result.outcome);
    };
    assert_eq!(
        verify(task, plan).expect("verifies").strongest,
        Guarantee::Strong
    );
    let swims = task
        .actions
        .iter()
        .filter(|a| a.name.starts_with("(swim "))
        .count();
    assert_eq!(swims, 105);
    assert_eq!(result.stats.dead_ends, 1, "one learning forbids every swim");
    assert!(result.stats.forbidden_pairs >= swims);
    // The walk: 15 steps and the goal, with no gull flying and no swim. (The search's plan
    // starts with a needless flight, which `Plan::skip_needless_steps` takes out: 17 nodes
    // before it.)
    assert_eq!(plan.nodes.len(), 16, "a plan of the walk alone");
    for node in &plan.nodes {
        for &a in &node.step {
            assert!(!task.action(a).name.starts_with("(fly "), "a gull flies");
        }
    }
}
