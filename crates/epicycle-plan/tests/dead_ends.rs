//! Learned dead ends generalise across actions: the `shortcut` family
//! (`benchmarks/families/shortcut.py`), where every swim may drown the robot (a dead end) and the
//! safe route walks a corridor and pushes crates aside.

mod common;

use common::{solve_verified, task};
use epicycle_plan::{Guarantee, SearchConfig};

const DOMAIN: &str = include_str!("data/shortcut/domain.pddl");
const PROBLEM: &str = include_str!("data/shortcut/p24.pddl");

#[test]
fn one_drowning_forbids_every_swim() {
    let task = &task(DOMAIN, PROBLEM);
    let solved = solve_verified(task, &SearchConfig::default());
    let (plan, stats) = (&solved.plan, &solved.stats);
    assert_eq!(plan.guarantee, Guarantee::StrongCyclic);
    assert_eq!(solved.strongest, Guarantee::StrongCyclic);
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
        stats.forbidden_pairs >= swims,
        "{} forbidden pairs for {swims} swims",
        stats.forbidden_pairs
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
    let task = &task(domain, problem);
    let solved = solve_verified(task, &SearchConfig::default());
    let (plan, stats) = (&solved.plan, &solved.stats);
    assert_eq!(solved.strongest, Guarantee::Strong);
    let swims = task
        .actions
        .iter()
        .filter(|a| a.name.starts_with("(swim "))
        .count();
    assert_eq!(swims, 105);
    assert_eq!(stats.dead_ends, 1, "one learning forbids every swim");
    assert!(stats.forbidden_pairs >= swims);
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
