//! Interchangeable objects in the weak searches, on tireworld-truck p20 (Muise et al.'s FOND
//! benchmark): on a line of five places the car crosses one spiky road; a flat tyre there is a
//! dead end unless the truck, which cannot pass the car, brought one of its twelve identical
//! spares ahead. Proving the dead end means exhausting where the tyres can be: 4^12 placements
//! over full states, 455 multisets up to permutations of the tyres.

use epicycle_plan::{solve, verify, Guarantee, SearchConfig, SolveOutcome};
use std::time::Duration;

#[test]
fn the_flat_tyre_dead_end_is_proved_over_tyre_multisets() {
    let task = epicycle_lang::load_str(
        include_str!("data/tireworld-truck-domain.pddl"),
        "domain.pddl",
        include_str!("data/tireworld-truck-p20.pddl"),
        "p20.pddl",
    )
    .expect("p20 loads")
    .task;
    let config = SearchConfig {
        budget: epicycle_task::Budget::unlimited().with_time_limit(Duration::from_secs(120)),
        ..Default::default()
    };
    let result = solve(&task, &config);
    let SolveOutcome::Solved(plan) = result.outcome else {
        panic!("no plan: {:?}", result.outcome);
    };
    assert_eq!(
        verify(&task, &plan).expect("verifies").strongest,
        Guarantee::Strong
    );
    // Without the symmetry the first dead-end proof alone expands more than a million states.
    assert!(
        result.stats.expanded < 200_000,
        "{} states expanded",
        result.stats.expanded
    );
}
