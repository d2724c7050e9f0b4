//! `SearchStats::runs`: every engine the portfolio ran, in run order, with how it ended; the
//! split of the search by engine that `solve --stats` prints.

use epicycle_plan::search::portfolio::solve_with;
use epicycle_plan::search::{RunEnd, Tuning};
use epicycle_plan::{SearchConfig, SolveOutcome};
use epicycle_task::{Budget, Task};
use std::path::PathBuf;
use std::time::Duration;

/// medpks with three illnesses and no cure for the third: no plan by cases either, and with
/// parallel steps the by-cases search cannot say so (it answers `incomplete`).
const NO_CURE_DOMAIN: &str = "
(define (domain nocure)
  (:constants i0 i1 i2 i3 s0 s1 s2 s3)
  (:predicates (ndead) (stain ?s) (ill ?i))
  (:action inspect-stain :parameters (?s) :precondition (ndead) :observe (stain ?s))
  (:action medicate1 :precondition (and (ndead) (ill i1)) :effect (when (ill i1) (ill i0)))
  (:action medicate2 :precondition (and (ndead) (ill i2)) :effect (when (ill i2) (ill i0)))
  (:action do-stain :precondition (ndead)
    :effect (and (when (ill i1) (stain s1)) (when (ill i2) (stain s2))
                 (when (ill i3) (stain s3)) (when (ill i0) (stain s0)))))";

const NO_CURE_PROBLEM: &str = "
(define (problem nocure) (:domain nocure)
  (:init (stain s0) (ndead) (oneof (ill i0) (ill i1) (ill i2) (ill i3)))
  (:goal (and (ill i0) (ndead))))";

#[test]
fn an_engine_that_gave_up_is_listed_after_the_one_before_it() {
    let task = epicycle_lang::load_str(NO_CURE_DOMAIN, "d.pddl", NO_CURE_PROBLEM, "p.pddl")
        .expect("loads")
        .task;
    let config = SearchConfig {
        max_parallel: 2,
        ..SearchConfig::default()
    };
    let result = solve_with(&task, &config, &Tuning::default());
    assert!(
        matches!(result.outcome, SolveOutcome::Incomplete),
        "{:?}",
        result.outcome
    );
    let runs = &result.stats.runs;
    assert_eq!(runs.len(), 2, "{runs:?}");
    assert_eq!(runs[1].engine, "by-cases", "{runs:?}");
    assert_eq!(runs[1].end, RunEnd::GaveUp, "{runs:?}");
    assert_eq!(runs[0].end, RunEnd::Answered, "{runs:?}");
    assert_eq!(result.stats.engine, "by-cases");
    let total: Duration = runs.iter().map(|r| r.elapsed).sum();
    assert!(
        total >= result.stats.elapsed / 2,
        "{runs:?} {:?}",
        result.stats.elapsed
    );
}

fn reference(domain: &str, domain_file: &str, problem: &str) -> Task {
    let dir = PathBuf::from(env!("CARGO_MANIFEST_DIR"))
        .join("../../benchmarks/suites/ref/fond")
        .join(domain);
    epicycle_lang::load(&dir.join(domain_file), &dir.join(problem))
        .unwrap_or_else(|e| panic!("{domain}/{problem}: {}", e.render()))
        .task
}

/// A FOND instance the partial-state policy search does not solve in 1 s: it keeps the whole
/// budget and is listed as out of it, alone (the depth-first search runs only after it gave
/// up).
#[test]
fn out_of_budget_is_listed() {
    let task = reference("blocksworld-new", "domain-fixed.pddl", "p38.pddl");
    let config = SearchConfig {
        budget: Budget::unlimited().share(Duration::from_secs(1)),
        ..SearchConfig::default()
    };
    let result = solve_with(&task, &config, &Tuning::default());
    let runs = &result.stats.runs;
    assert!(
        matches!(result.outcome, SolveOutcome::Timeout),
        "{:?}",
        result.outcome
    );
    assert_eq!(runs.len(), 1, "{runs:?}");
    assert_eq!(runs[0].engine, "partial-policy", "{runs:?}");
    assert_eq!(runs[0].end, RunEnd::OutOfBudget, "{runs:?}");
    assert_eq!(runs[0].expanded, result.stats.expanded);
}
