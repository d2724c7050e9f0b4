//! Plans by cases run in the executor like any plan: it follows node labels and observed
//! values, and a plan by cases's labels hold in the real world all along.

use epicycle_exec::{run_episodes, RunConfig};
use epicycle_plan::examples::diagnosis;
use epicycle_plan::{solve, verify, Reasoning, SearchConfig, SolveOutcome};

#[test]
fn a_plan_by_cases_reaches_the_goal_in_every_sampled_world() {
    let task = diagnosis(3);
    let SolveOutcome::Solved(plan) = solve(&task, &SearchConfig::default()).outcome else {
        panic!("no plan");
    };
    assert_eq!(plan.reasoning, Reasoning::Cases);
    verify(&task, &plan).expect("valid");
    let report = run_episodes(
        &task,
        &plan,
        &RunConfig {
            episodes: 200,
            seed: 11,
            ..RunConfig::default()
        },
    )
    .expect("initial worlds");
    let s = &report.summary;
    assert_eq!(s.goal_reached, 200, "{s:?}");
    assert_eq!(s.recoveries, 0, "{s:?}");
    assert_eq!(s.inconsistent_continuations, 0, "{s:?}");
    // The sampled worlds take different branches: the runs have different lengths.
    let lengths = report
        .episodes
        .iter()
        .map(|e| e.counters.steps_succeeded)
        .collect::<std::collections::BTreeSet<_>>();
    assert!(lengths.len() >= 3, "{lengths:?}");
}
