//! The symbolic world's exogenous events respect the declared state constraints: a change the
//! robot does not cause is assumed to keep `(always ψ)` (docs/language.md, "State
//! constraints"). In the goalkeeper example a teammate may come back into the area only while
//! this robot is out of it.

use epicycle_exec::{SymbolicWorld, WorldConfig};
use epicycle_plan::{solve, SearchConfig, SolveOutcome};

#[test]
fn no_event_breaks_the_two_defender_rule() {
    let task = epicycle_lang::load_str(
        include_str!("../../../examples/soccer/goalkeeper/domain.pddl"),
        "domain.pddl",
        include_str!("../../../examples/soccer/goalkeeper/problem.pddl"),
        "problem.pddl",
    )
    .unwrap_or_else(|e| panic!("{}", e.render()))
    .task;
    let SolveOutcome::Solved(plan) = solve(&task, &SearchConfig::default()).outcome else {
        panic!("the example has a plan");
    };
    let lit = |name: &str| {
        let fluent = task.fluent_by_name(name).expect("fluent");
        epicycle_task::Literal::pos(fluent)
    };
    let (inside, free) = (lit("(in-area me)"), lit("(area-free)"));
    let config = WorldConfig {
        event_prob: 1.0,
        ..WorldConfig::default()
    };
    for robot_inside in [false, true] {
        let mut world = SymbolicWorld::new(&task, &plan, config, 7);
        world.set(if robot_inside {
            inside
        } else {
            inside.negated()
        });
        world.set(free);
        let mut returned = 0;
        for _ in 0..200 {
            if world.exogenous().is_some() && !world.holds(free) {
                returned += 1;
            }
            assert!(
                !world.holds(inside) || world.holds(free),
                "an event broke the rule"
            );
        }
        // Outside, the teammate does come back (the events still happen).
        assert_eq!(returned > 0, !robot_inside, "teammate returns: {returned}");
    }
}
