//! The depth-first AND-OR search (`search/contingent.rs`) and the regions its weak searches
//! prove dead. A weak search from a frame that runs out of steps has visited every state
//! reachable from it, none of which reaches the goal; the search marks them all dead at once.
//! Before, those failures came from cut loops, were not remembered, and the search went round
//! such a region along every path into it (unknown-blocksworld p6-4: 208 000 frames over 340
//! states, each with its own failing weak search).
//!
//! The task here: a robot on an `n`×`n` grid (every move reversible, so loops everywhere) must
//! do three jobs at three corners with two tokens, one spent per job. The delete relaxation (and
//! any pairwise mutex) sees no dead end, so only search shows that no state has a plan. One
//! unknown fluent the robot may sense makes it a contingent task.

use epicycle_plan::search::{AndOr, Engine, Tuning};
use epicycle_plan::{SearchConfig, SolveOutcome};
use epicycle_task::{Budget, Task};
use std::time::Duration;

const DOMAIN: &str = "
(define (domain jobs)
  (:requirements :strips :typing)
  (:types cell job level)
  (:predicates (at ?c - cell) (adj ?a ?b - cell) (site ?j - job ?c - cell) (done ?j - job)
               (tokens ?l - level) (less ?l ?m - level) (light))
  (:action move
    :parameters (?from ?to - cell)
    :precondition (and (at ?from) (adj ?from ?to))
    :effect (and (not (at ?from)) (at ?to)))
  (:action work
    :parameters (?j - job ?c - cell ?l ?m - level)
    :precondition (and (at ?c) (site ?j ?c) (tokens ?l) (less ?m ?l))
    :effect (and (done ?j) (not (tokens ?l)) (tokens ?m)))
  (:action look
    :parameters (?c - cell)
    :precondition (at ?c)
    :observe (light)))";

/// The grid of side `n`, the robot in the middle of the first row, the jobs at the other
/// corners.
fn jobs(n: usize) -> Task {
    let cell = |r: usize, c: usize| format!("c{r}-{c}");
    let mut objects = String::new();
    let mut init = format!(
        "(at {}) (tokens l2) (less l1 l2) (less l0 l1)",
        cell(1, n / 2 + 1)
    );
    for r in 1..=n {
        for c in 1..=n {
            objects += &format!(" {}", cell(r, c));
            if r < n {
                init += &format!(
                    " (adj {a} {b}) (adj {b} {a})",
                    a = cell(r, c),
                    b = cell(r + 1, c)
                );
            }
            if c < n {
                init += &format!(
                    " (adj {a} {b}) (adj {b} {a})",
                    a = cell(r, c),
                    b = cell(r, c + 1)
                );
            }
        }
    }
    init += &format!(
        " (site ja {}) (site jb {}) (site jc {}) (unknown (light))",
        cell(n, 1),
        cell(n, n),
        cell(1, n)
    );
    let problem = format!(
        "(define (problem jobs-{n}) (:domain jobs)
           (:objects {objects} - cell ja jb jc - job l0 l1 l2 - level)
           (:init (and {init})) (:goal (and (done ja) (done jb) (done jc))))"
    );
    epicycle_lang::load_str(DOMAIN, "d.pddl", &problem, "p.pddl")
        .expect("jobs loads")
        .task
}

#[test]
fn a_region_the_weak_search_exhausts_is_dead_at_once() {
    let task = jobs(5);
    // Before, the search went round the grid along every simple path and had not finished
    // after 20 s (measured: a timeout); now one weak search visits the region.
    let budget = Budget::unlimited().with_time_limit(Duration::from_secs(20));
    let result = AndOr.run(&task, &SearchConfig::default(), &budget, &Tuning::default());
    let stats = &result.stats;
    assert!(
        matches!(result.outcome, SolveOutcome::Unsolvable),
        "{:?} after {} successors",
        result.outcome,
        stats.successors
    );
    // 25 cells, 3 token levels with the jobs done, 3 states of knowledge of the light.
    assert!(stats.dead_ends > 0, "no state was marked dead");
    assert!(
        stats.successors < 50_000,
        "{} successors: the dead region was searched again",
        stats.successors
    );
}
