//! A solved state of the contingent AND-OR search is regressed to what its sub-plan needs, and
//! when the regressed state misses knowledge the successor function derives through clauses,
//! it learns what the original state knew of the fluents that knowledge derives from
//! (`search/contingent.rs`, `learn_support`). On CLG's Wumpus world
//! (`benchmarks/families/wumpus.py`) a stench or a breeze is linked by `or` clauses to the
//! hazards of the cells around, and those to their pair's `oneof` and to other observations: what
//! one observation tells can lie several clauses away from the fluents it mentions. Learning
//! only one clause away left the check failing, and the node fell back to the whole state
//! (every cell the agent is not at, every smell on the way): 433 of the 494 nodes on 6×6.

mod common;

use common::{solve_verified, task};
use epicycle_plan::{Guarantee, SearchConfig};

#[test]
fn wumpus_solved_states_keep_only_what_their_sub_plans_need() {
    let domain = include_str!("data/wumpus/d6.pddl");
    let problem = include_str!("data/wumpus/p6.pddl");
    let task = &task(domain, problem);
    let solved = solve_verified(task, &SearchConfig::default());
    assert_eq!(solved.strongest, Guarantee::Strong);
    let plan = &solved.plan;
    // No step of this domain reads where the agent is not, so a node that knows it is a whole
    // state the regression gave up on.
    let whole = plan
        .nodes
        .iter()
        .filter(|n| {
            n.state
                .literals()
                .any(|l| !l.positive && task.literal_name(l.negated()).starts_with("(at "))
        })
        .count();
    assert_eq!(
        whole,
        0,
        "{whole} of {} plan nodes are whole states",
        plan.nodes.len()
    );
    assert!(plan.nodes.len() < 400, "{} plan nodes", plan.nodes.len());
}
