//! Sensing in the relaxation gives a fluent only a value it may have (`heuristics/sensing.rs`).
//!
//! In CLG's logistics with sensing (clog), a truck can sense whether a package is where it
//! stands. The all-outcomes relaxation used to let it "sense" a package at the truck's place
//! although the state knew it was not there, so a truck standing at a package's goal made
//! that goal cost one step; the weak searches of the `and-or` engine then crossed plateaus of
//! hundreds of thousands of states (cloghuge timed out at 60 s with no solved node). The
//! instances are `tests/data/clog/generate.py`'s: each truck starts at the goal of the previous
//! city's package.

use epicycle_plan::heuristics::AdditiveHeuristic;
use epicycle_plan::{solve, verify, Guarantee, SearchConfig, SolveOutcome};
use epicycle_task::{Budget, Task};
use std::time::Duration;

const DOMAIN: &str = include_str!("data/clog/domain.pddl");

fn load(problem: &str) -> Task {
    epicycle_lang::load_str(DOMAIN, "domain.pddl", problem, "p.pddl")
        .expect("clog loads")
        .task
}

/// One city: the truck at location 1, the package at the airport or location 2, the goal
/// the package at location 1. Sensing it at location 1 can only answer "no".
const ONE_CITY: &str = "(define (problem one) (:domain logistics_cont)
  (:objects c0 - CITY t0 - TRUCK l01 l02 - LOCATION l00 - AIRPORT p0 - OBJ)
  (:init (in_city_a l00 c0) (in_city_l l01 c0) (in_city_l l02 c0) (in_city_t t0 c0)
         (at_tl t0 l01)
         (unknown (at_oa p0 l00)) (unknown (at_ol p0 l02))
         (oneof (at_oa p0 l00) (at_ol p0 l02)))
  (:goal (at_ol p0 l01)))";

#[test]
fn sensing_a_fluent_known_false_does_not_make_it_true() {
    let task = load(ONE_CITY);
    let mut h = AdditiveHeuristic::new(&task);
    let mut helpful = Vec::new();
    let e = h.evaluate_helpful(&task.initial, &mut helpful);
    // The cheapest relaxed plan: drive to the airport, sense the package there, load it and
    // unload it (the truck never left location 1 in the relaxation): 4 steps. With sensing
    // ungated it was 1: sense it at location 1.
    assert!(e.ff >= 4, "h-FF {} (h-add {})", e.ff, e.add);
    assert!(e.add >= 4, "h-add {}", e.add);
    let sense_here = helpful
        .iter()
        .any(|&a| task.action(a).name.contains("sense_package_loc_t p0 l01"));
    assert!(
        !sense_here,
        "sensing p0 where it is known not to be is helpful"
    );
}

#[test]
fn the_relaxation_still_senses_what_may_be_true() {
    // At the airport the package may be there: sensing it is part of the relaxed plan.
    let task = load(&ONE_CITY.replace("(at_tl t0 l01)", "(at_ta t0 l00)"));
    let mut h = AdditiveHeuristic::new(&task);
    let mut helpful = Vec::new();
    let e = h.evaluate_helpful(&task.initial, &mut helpful);
    assert_eq!(e.ff, 4, "sense, load, drive, unload");
    let names: Vec<&str> = helpful
        .iter()
        .map(|&a| task.action(a).name.as_str())
        .collect();
    assert!(
        names
            .iter()
            .any(|n| n.contains("sense_package_ap_t p0 l00")),
        "{names:?}"
    );
}

/// Solves `problem`, verifies the plan and returns (expanded states, plan nodes).
fn solve_verified(problem: &str) -> (usize, usize) {
    let task = load(problem);
    // Ungated, 4x4 ran out of time with no solved node: bounded, so that it fails, not hangs.
    let config = SearchConfig {
        budget: Budget::unlimited().with_time_limit(Duration::from_secs(60)),
        ..SearchConfig::default()
    };
    let result = solve(&task, &config);
    let SolveOutcome::Solved(plan) = &result.outcome else {
        panic!("no plan: {:?}", result.outcome);
    };
    assert_eq!(plan.guarantee, Guarantee::Strong);
    assert_eq!(
        verify(&task, plan).expect("verifies").strongest,
        Guarantee::Strong
    );
    (result.stats.expanded, plan.nodes.len())
}

#[test]
fn clog_3x3_needs_few_expansions() {
    // Measured: 17 923 expanded with sensing ungated, 947 with it gated (134 and 166 plan nodes).
    let (expanded, nodes) = solve_verified(include_str!("data/clog/clog-3x3.pddl"));
    assert!(expanded < 3_000, "{expanded} expanded, {nodes} plan nodes");
}

#[test]
fn clog_4x4_needs_few_expansions() {
    // Measured: a timeout at 40 s (644 035 expanded, no solved node) ungated; 5 244 gated.
    let (expanded, nodes) = solve_verified(include_str!("data/clog/clog-4x4.pddl"));
    assert!(expanded < 15_000, "{expanded} expanded, {nodes} plan nodes");
}
