//! Sensing what a state already knows is computed once per state, not once per step
//! (`search/weak.rs`, `idle_sensing`): on colorballs (the CLG benchmark: find balls on a grid
//! by sensing each cell, sense their colour, trash them in the bin of their colour) most of a
//! state's steps sense a ball or a colour already known, and each cost a closure under the
//! constraints. The search is the same: same states expanded, same plan size.

mod common;

use common::solve_verified;
use epicycle_plan::{Guarantee, SearchConfig};
use epicycle_task::Task;

const DOMAIN: &str = include_str!("data/colorballs-domain.pddl");

/// A `side`×`side` grid, two balls at unknown cells with unknown colours (red or blue), the
/// red bin in one corner and the blue one in the opposite corner.
fn colorballs(side: usize) -> Task {
    let pos: Vec<String> = (1..=side)
        .flat_map(|r| (1..=side).map(move |c| format!("p{r}-{c}")))
        .collect();
    let mut init = format!(
        "(at p{m}-{m}) (garbage-at t1 p1-1) (garbage-at t2 p{side}-{side}) \
         (garbage-color t1 red) (garbage-color t2 blue)",
        m = side.div_ceil(2)
    );
    for r in 1..=side {
        for c in 1..=side {
            if r < side {
                init += &format!(
                    " (adj p{r}-{c} p{}-{c}) (adj p{}-{c} p{r}-{c})",
                    r + 1,
                    r + 1
                );
            }
            if c < side {
                init += &format!(
                    " (adj p{r}-{c} p{r}-{}) (adj p{r}-{} p{r}-{c})",
                    c + 1,
                    c + 1
                );
            }
        }
    }
    for b in ["o1", "o2"] {
        let cells: Vec<String> = pos.iter().map(|p| format!("(obj-at {b} {p})")).collect();
        init += &format!(
            " (oneof {}) (oneof (color {b} red) (color {b} blue))",
            cells.join(" ")
        );
    }
    let problem = format!(
        "(define (problem cb) (:domain colorballs)
           (:objects o1 o2 - obj {} - pos red blue - col t1 t2 - gar)
           (:init (and {init})) (:goal (and (trashed o1) (trashed o2))))",
        pos.join(" ")
    );
    common::task(DOMAIN, &problem)
}

#[test]
fn sensing_known_fluents_is_not_recomputed_per_step() {
    let task = colorballs(3);
    let solved = solve_verified(&task, &SearchConfig::default());
    assert_eq!(solved.strongest, Guarantee::Strong);
    let stats = &solved.stats;
    // Measured on this task: 797 states expanded either way; 7 495 successors computed before
    // (every idle sensing step closed the state again), 4 687 after.
    assert_eq!(stats.engine, "and-or");
    assert!(
        stats.successors * 10 < stats.expanded * 75,
        "{} successors for {} states expanded: idle sensing is computed per step again",
        stats.successors,
        stats.expanded
    );
}
