//! The depth-first AND-OR search tries the weak plan's step of a state alone first, and
//! expands, evaluates and orders the state's other steps only if it fails
//! (`search/contingent.rs`, `frame`). On a grid with hidden hazards (the `hazards` family of
//! `benchmarks/families/hazards.py`) the weak plan's step nearly always works, and evaluating
//! every other step's outcomes was most of the search.

mod common;

use common::solve_verified;
use epicycle_plan::{Guarantee, SearchConfig};
use epicycle_task::Task;

const DOMAIN: &str = "
(define (domain hazards)
  (:requirements :strips :typing :negative-preconditions)
  (:types cell)
  (:predicates (at ?c - cell) (adj ?a ?b - cell) (hazard ?c - cell))
  (:action sense
    :parameters (?from ?c - cell)
    :precondition (and (at ?from) (adj ?from ?c))
    :observe (hazard ?c))
  (:action move
    :parameters (?from ?to - cell)
    :precondition (and (at ?from) (adj ?from ?to) (not (hazard ?to)))
    :effect (and (not (at ?from)) (at ?to))))";

/// The generator's instance of side `n` (odd): every even row's cells may hide hazards, at
/// least one of them is safe.
fn hazards(n: usize) -> Task {
    let cell = |r: usize, c: usize| format!("c{r}-{c}");
    let mut init = format!("(at {})", cell(1, 1));
    let mut objects = String::new();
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
        if r % 2 == 0 && r < n {
            init += " (or";
            for c in 1..=n {
                init += &format!(" (not (hazard {}))", cell(r, c));
            }
            init += ")";
            for c in 1..=n {
                init += &format!(" (unknown (hazard {}))", cell(r, c));
            }
        }
    }
    let problem = format!(
        "(define (problem hazards-{n}) (:domain hazards) (:objects {objects} - cell)
           (:init (and {init})) (:goal (at {})))",
        cell(n, n)
    );
    common::task(DOMAIN, &problem)
}

#[test]
fn other_steps_are_evaluated_only_when_the_weak_plans_step_fails() {
    let task = hazards(9);
    let solved = solve_verified(&task, &SearchConfig::default());
    assert_eq!(solved.strongest, Guarantee::Strong);
    let stats = &solved.stats;
    // Measured on this task: 424 states expanded either way; 673 evaluations when every
    // frame evaluated all its steps' outcomes, 255 now.
    assert_eq!(stats.engine, "and-or");
    assert!(
        stats.evaluations < stats.expanded,
        "{} evaluations for {} states expanded: every step of a frame is evaluated again",
        stats.evaluations,
        stats.expanded
    );
}
