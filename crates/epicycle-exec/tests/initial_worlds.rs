//! `epicycle run` draws initial worlds from the initial belief only (issue #20): every world
//! satisfies the problem's `oneof` and `or` constraints, so a verified plan reaches the goal in
//! every episode.

use epicycle_exec::{run_episodes, RunConfig, Sampling, SymbolicWorld};
use epicycle_plan::{solve, verify, Plan, SearchConfig, SolveOutcome};
use epicycle_task::{FluentId, Task};

const DOMAIN: &str = "
(define (domain escape)
  (:requirements :strips :typing)
  (:types door key)
  (:predicates (open ?d - door) (key ?k - key) (has-key) (outside))
  (:action look :parameters (?d - door) :observe (open ?d))
  (:action leave :parameters (?d - door) :precondition (and (open ?d) (has-key))
    :effect (outside))
  (:action feel :parameters (?k - key) :observe (key ?k))
  (:action grab :parameters (?k - key) :precondition (key ?k) :effect (has-key)))";

/// Exactly one of `doors` doors is open; at least one of two keys is there.
fn problem(doors: usize) -> String {
    let names: Vec<String> = (0..doors).map(|i| format!("d{i}")).collect();
    let open: String = names.iter().map(|d| format!(" (open {d})")).collect();
    format!(
        "(define (problem escape-{doors}) (:domain escape)
  (:objects {} - door k1 k2 - key)
  (:init (oneof{open}) (or (key k1) (key k2)))
  (:goal (outside)))",
        names.join(" ")
    )
}

fn load(doors: usize) -> (Task, Plan) {
    let loaded =
        epicycle_lang::load_str(DOMAIN, "d.pddl", &problem(doors), "p.pddl").expect("loads");
    let task = loaded.task;
    let SolveOutcome::Solved(plan) = solve(&task, &SearchConfig::default()).outcome else {
        panic!("expected a plan");
    };
    verify(&task, &plan).expect("verifies");
    (task, plan)
}

fn fluents(task: &Task, names: &[String]) -> Vec<FluentId> {
    names
        .iter()
        .map(|n| task.fluent_by_name(n).expect("fluent"))
        .collect()
}

fn check(doors: usize) -> Sampling {
    let (task, plan) = load(doors);
    let open = fluents(
        &task,
        &(0..doors)
            .map(|i| format!("(open d{i})"))
            .collect::<Vec<_>>(),
    );
    let keys = fluents(&task, &["(key k1)".into(), "(key k2)".into()]);
    for seed in 0..300 {
        let world = SymbolicWorld::new(&task, &plan, Default::default(), seed);
        let open_count = open.iter().filter(|&&f| world.value(f)).count();
        assert_eq!(open_count, 1, "seed {seed}: {open_count} doors open");
        assert!(keys.iter().any(|&f| world.value(f)), "seed {seed}: no key");
        assert!(world.counters().sample_consistent);
    }
    let report = run_episodes(
        &task,
        &plan,
        &RunConfig {
            episodes: 200,
            ..RunConfig::default()
        },
    )
    .expect("samples");
    assert_eq!(report.summary.goal_reached, 200, "{:?}", report.summary);
    report.sampling
}

#[test]
fn small_beliefs_are_enumerated_and_every_episode_reaches_the_goal() {
    // 4 doors × 3 key placements.
    assert_eq!(check(4), Sampling::Exact { worlds: 12 });
}

#[test]
fn tight_beliefs_are_sampled_by_rejection_inside_the_belief() {
    // 16 doors and 2 keys: 18 unknown fluents, one world in 2^16 of the door assignments.
    assert!(matches!(check(16), Sampling::Rejection { unknown: 18, .. }));
}
