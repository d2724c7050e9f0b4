//! Episodes in the symbolic world: strong plans always reach the goal without faults, and under
//! faults every episode ends, never continuing from a node the world contradicts.

use epicycle_exec::{
    run_episode_logged, run_episodes, summary_table, ExogenousMode, FaultMode, RunConfig, RunReport,
};
use epicycle_plan::examples::{goalkeeper, slippery, two_doors, TaskBuilder};
use epicycle_plan::{solve, verify, Guarantee, Plan, Request, SearchConfig, SolveOutcome};
use epicycle_task::Task;
use proptest::prelude::*;
use std::time::Duration;

fn plan_of(task: &Task) -> Plan {
    match solve(task, &SearchConfig::default()).outcome {
        SolveOutcome::Solved(plan) => plan,
        other => panic!("no plan: {other:?}"),
    }
}

fn faulty(episodes: u32) -> RunConfig {
    RunConfig {
        episodes,
        seed: 2026,
        fail_prob: 0.1,
        event_prob: 0.1,
        max_loops: 20,
        max_seconds: 60.0,
        max_ticks: 20_000,
        ..RunConfig::default()
    }
}

/// Every episode ended at the goal or with a failure report, never from a contradicted node.
fn assert_sound(report: &RunReport) {
    let s = &report.summary;
    assert_eq!(s.inconsistent_continuations, 0, "{s:?}");
    assert_eq!(s.unfinished, 0, "{s:?}");
    let failures: u32 = s.failure_reports.values().sum();
    assert_eq!(s.goal_reached + failures, s.episodes, "{s:?}");
}

#[test]
fn thousand_faulty_episodes_of_the_examples_end_without_inconsistent_continuations() {
    let mut reports = Vec::new();
    for task in [goalkeeper(), two_doors()] {
        let plan = plan_of(&task);
        let report = run_episodes(&task, &plan, &faulty(1000)).expect("initial worlds");
        assert_sound(&report);
        assert!(report.summary.goal_reached > 500, "{:?}", report.summary);
        assert!(report.summary.recoveries > 0, "faults were recovered from");
        reports.push(report);
    }
    println!("{}", summary_table(&reports.iter().collect::<Vec<_>>()));
}

#[test]
fn faults_that_only_monitoring_can_see_and_unmodelled_surprises_are_handled_soundly() {
    let mut reports = Vec::new();
    for task in [goalkeeper(), two_doors(), slippery()] {
        let plan = plan_of(&task);
        for (fault, exogenous) in [
            (FaultMode::SilentNoEffect, ExogenousMode::Model),
            (FaultMode::ReportFailure, ExogenousMode::AnyFluent),
        ] {
            let config = RunConfig {
                fault,
                exogenous,
                ..faulty(1000)
            };
            let report = run_episodes(&task, &plan, &config).expect("initial worlds");
            assert_sound(&report);
            reports.push(report);
        }
    }
    println!("{}", summary_table(&reports.iter().collect::<Vec<_>>()));
}

#[test]
fn equal_configs_give_equal_reports() {
    let task = goalkeeper();
    let plan = plan_of(&task);
    let a = run_episodes(&task, &plan, &faulty(50)).expect("initial worlds");
    let b = run_episodes(&task, &plan, &faulty(50)).expect("initial worlds");
    assert_eq!(a, b);
    let c = run_episodes(
        &task,
        &plan,
        &RunConfig {
            seed: 7,
            ..faulty(50)
        },
    )
    .expect("initial worlds");
    assert_ne!(a.episodes, c.episodes);
    // A logged episode is the same episode.
    let (logged, events) =
        run_episode_logged(&task, &plan, &faulty(50), 3).expect("initial worlds");
    assert_eq!(logged, a.episodes[3]);
    assert!(!events.is_empty());
    // The report is JSON for the CLI.
    let json = serde_json::to_value(&a).unwrap();
    assert_eq!(json["summary"]["episodes"], 50);
}

#[test]
fn fault_free_strong_cyclic_plans_reach_the_goal_unless_a_loop_runs_out() {
    // Without faults, the goalkeeper waits for the area only as long as it stays busy; with no
    // events it never frees up, so a busy start ends at the loop bound, a free one at the goal.
    let task = goalkeeper();
    let plan = plan_of(&task);
    let report = run_episodes(
        &task,
        &plan,
        &RunConfig {
            episodes: 200,
            ..RunConfig::default()
        },
    )
    .expect("initial worlds");
    let s = &report.summary;
    assert_eq!(s.goal_reached + s.loop_bound_hits, 200, "{s:?}");
    assert!(s.goal_reached > 50 && s.loop_bound_hits > 50, "{s:?}");
    assert_eq!(s.recoveries, 0);
}

fn strong_plan(task: &Task) -> Option<Plan> {
    let config = SearchConfig {
        request: Request::Exactly(Guarantee::Strong),
        budget: epicycle_task::Budget::unlimited().with_time_limit(Duration::from_secs(2)),
        ..SearchConfig::default()
    };
    match solve(task, &config).outcome {
        SolveOutcome::Solved(plan) => Some(plan),
        _ => None,
    }
}

/// A random small task: 4 fluents, initially false or unknown; 2 to 6 actions with conjunctive
/// preconditions, one or two `oneof` outcomes and sometimes a sensed fluent; a positive goal.
fn small_task() -> impl Strategy<Value = Task> {
    let literal = (0usize..4, prop::bool::weighted(0.7));
    let action = (
        prop::collection::vec(literal.clone(), 0..3),
        prop::collection::vec(prop::collection::vec(literal, 1..3), 1..3),
        prop::option::weighted(0.4, 0usize..4),
    );
    (
        prop::collection::vec(any::<bool>(), 4),
        prop::collection::vec(action, 2..7),
        prop::collection::btree_set(0usize..4, 1..3),
    )
        .prop_map(|(known, actions, goal)| {
            let names = ["f0", "f1", "f2", "f3"];
            let lit = |(i, positive): (usize, bool)| {
                if positive {
                    names[i].to_string()
                } else {
                    format!("-{}", names[i])
                }
            };
            let init: Vec<String> = (0..4)
                .filter(|&i| known[i])
                .map(|i| lit((i, false)))
                .collect();
            let mut b = TaskBuilder::new("random", &names)
                .init(&init.iter().map(String::as_str).collect::<Vec<_>>());
            for (k, (pre, outcomes, sensed)) in actions.into_iter().enumerate() {
                let pre: Vec<String> = pre.into_iter().map(lit).collect();
                let outcomes: Vec<Vec<String>> = outcomes
                    .into_iter()
                    .map(|o| o.into_iter().map(lit).collect())
                    .collect();
                let pre: Vec<&str> = pre.iter().map(String::as_str).collect();
                let outcomes: Vec<Vec<&str>> = outcomes
                    .iter()
                    .map(|o| o.iter().map(String::as_str).collect())
                    .collect();
                let outcomes: Vec<&[&str]> = outcomes.iter().map(Vec::as_slice).collect();
                let observes: Vec<&str> = sensed.map(|i| names[i]).into_iter().collect();
                b = b.action(&format!("a{k}"), &pre, &outcomes, &observes);
            }
            let goal: Vec<&str> = goal.into_iter().map(|i| names[i]).collect();
            b.goal(&goal).build()
        })
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 300, failure_persistence: None, ..ProptestConfig::default() })]

    #[test]
    fn fault_free_execution_of_a_strong_plan_always_reaches_the_goal(task in small_task()) {
        // Most random tasks have no strong plan (about one in five has); those prove nothing.
        let Some(plan) = strong_plan(&task) else {
            return Ok(());
        };
        prop_assert!(verify(&task, &plan).is_ok());
        let config = RunConfig { episodes: 20, seed: 1, ..RunConfig::default() };
        let report = run_episodes(&task, &plan, &config)
        .expect("initial worlds");
        prop_assert_eq!(report.summary.goal_reached, 20, "{}\n{:?}", plan.to_text(&task), report.summary);
        prop_assert_eq!(report.summary.recoveries, 0);
    }

    #[test]
    fn fault_free_two_doors_reaches_the_goal_for_every_seed(seed in any::<u64>()) {
        let task = two_doors();
        let plan = strong_plan(&task).expect("two doors has a strong plan");
        let report = run_episodes(&task, &plan, &RunConfig { episodes: 10, seed, ..RunConfig::default() })
        .expect("initial worlds");
        prop_assert_eq!(report.summary.goal_reached, 10);
        prop_assert_eq!(report.summary.inconsistent_continuations, 0);
    }
}
