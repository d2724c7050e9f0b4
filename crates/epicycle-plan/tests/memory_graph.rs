//! The search graph's bytes per node on a committed task stay below a bound the layout before
//! session 9 exceeded (issue #16 item 3): 303 bytes per node on tireworld-truck p20, of which
//! transitions with a vector and two boxed slices each were 145 and lazy steps with three
//! vectors per state 78.

mod common;

use common::{config_within, solve_verified, task};

/// The bound: the old layout's 303 less a margin the change must keep (it measures 214).
const BOUND: f64 = 230.0;

#[test]
fn tireworld_truck_p20_stays_under_the_bytes_per_node_bound() {
    let task = task(
        include_str!("data/tireworld-truck-domain.pddl"),
        include_str!("data/tireworld-truck-p20.pddl"),
    );
    let stats = &solve_verified(&task, &config_within(120)).stats;
    // The graph at its peak holds every state the answering engine generated: a real search,
    // not an early exit with an empty graph.
    assert!(stats.graph_nodes > 10_000, "{stats:?}");
    assert_eq!(stats.graph_memory.total(), stats.graph_bytes);
    let per_node = stats.graph_bytes as f64 / stats.graph_nodes as f64;
    assert!(
        per_node < BOUND,
        "{per_node:.1} bytes per node (bound {BOUND}): {:?}",
        stats.graph_memory
    );
}
