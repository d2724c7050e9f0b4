//! The portfolio table is what runs: the engine named in the result is the first slot of
//! `PORTFOLIO` whose condition holds (the by-cases fallback after a knowledge-level failure),
//! and the engines evaluate states through the `Heuristic` seam of `Tuning`.

use epicycle_plan::examples::{goalkeeper, locked_door, slippery, tireworld, two_doors};
use epicycle_plan::heuristics::{Heuristic, MutexGroups};
use epicycle_plan::search::portfolio::{solve_with, Runs, Share, PORTFOLIO, REPROOF};
use epicycle_plan::search::{Tuning, UnsolvableIs};
use epicycle_plan::{solve, verify, Guarantee, Request, SearchConfig, SolveOutcome};
use epicycle_task::{KnowledgeState, Task};
use std::sync::atomic::{AtomicUsize, Ordering};
use std::time::Duration;

const MEDPKS3_DOMAIN: &str = "
(define (domain medpks3)
  (:constants i0 i1 i2 i3 s0 s1 s2 s3)
  (:predicates (ndead) (stain ?s) (ill ?i))
  (:action inspect-stain :parameters (?s) :precondition (ndead) :observe (stain ?s))
  (:action medicate1 :precondition (and (ndead) (ill i1)) :effect (when (ill i1) (ill i0)))
  (:action medicate2 :precondition (and (ndead) (ill i2)) :effect (when (ill i2) (ill i0)))
  (:action medicate3 :precondition (and (ndead) (ill i3)) :effect (when (ill i3) (ill i0)))
  (:action do-stain :precondition (ndead)
    :effect (and (when (ill i1) (stain s1)) (when (ill i2) (stain s2))
                 (when (ill i3) (stain s3)) (when (ill i0) (stain s0)))))";

const MEDPKS3_PROBLEM: &str = "
(define (problem medpks3) (:domain medpks3)
  (:init (stain s0) (ndead) (oneof (ill i0) (ill i1) (ill i2) (ill i3)))
  (:goal (and (ill i0) (ndead))))";

fn medpks3() -> Task {
    epicycle_lang::load_str(MEDPKS3_DOMAIN, "d.pddl", MEDPKS3_PROBLEM, "p.pddl")
        .expect("loads")
        .task
}

fn config(request: Request, partial_states: bool) -> SearchConfig {
    SearchConfig {
        request,
        partial_states,
        ..SearchConfig::default()
    }
}

/// The knowledge-level engine the table picks: the first `Instead` slot whose condition holds.
fn first_applicable(task: &Task, config: &SearchConfig) -> &'static str {
    let tuning = Tuning::default();
    PORTFOLIO
        .iter()
        .find(|s| s.runs == Runs::Instead && (s.when)(task, config, &tuning))
        .map(|s| s.engine.name())
        .expect("the last alternative always applies")
}

#[test]
fn the_engine_named_is_the_tables_choice() {
    let cases: Vec<(&str, Task, SearchConfig, &str)> = vec![
        (
            "tireworld auto",
            tireworld(true),
            config(Request::Auto, true),
            "partial-policy",
        ),
        (
            "tireworld full states",
            tireworld(true),
            config(Request::Auto, false),
            "policy",
        ),
        (
            "tireworld strong",
            tireworld(true),
            config(Request::Exactly(Guarantee::Strong), true),
            "explicit",
        ),
        (
            "slippery auto",
            slippery(),
            config(Request::Auto, true),
            "partial-policy",
        ),
        (
            "two doors auto",
            two_doors(),
            config(Request::Auto, true),
            "and-or",
        ),
        (
            "two doors full states",
            two_doors(),
            config(Request::Auto, false),
            "policy",
        ),
        // Non-inertial fluents: neither partial-state engine applies.
        (
            "goalkeeper auto",
            goalkeeper(),
            config(Request::Auto, true),
            "policy",
        ),
    ];
    for (what, task, config, engine) in cases {
        assert_eq!(
            first_applicable(&task, &config),
            engine,
            "{what}: the table"
        );
        let result = solve(&task, &config);
        assert_eq!(result.stats.engine, engine, "{what}: the run");
        let SolveOutcome::Solved(plan) = &result.outcome else {
            panic!("{what}: no plan: {:?}", result.outcome);
        };
        verify(&task, plan).unwrap_or_else(|v| panic!("{what}: {v}"));
        let slot = PORTFOLIO
            .iter()
            .find(|s| s.engine.name() == engine)
            .unwrap();
        assert!(
            slot.engine.proves().guarantees.contains(&plan.guarantee),
            "{what}: {} plan from {engine}",
            plan.guarantee
        );
    }
}

#[test]
fn a_task_that_needs_cases_is_answered_by_the_fallback() {
    let task = medpks3();
    let config = SearchConfig::default();
    // The knowledge level alone finds no plan (it forgets the correlations)...
    let first = first_applicable(&task, &config);
    let knowledge = PORTFOLIO.iter().find(|s| s.engine.name() == first).unwrap();
    let alone = knowledge
        .engine
        .run(&task, &config, &config.budget, &Tuning::default());
    assert!(
        matches!(
            alone.outcome,
            SolveOutcome::Unsolvable | SolveOutcome::Incomplete
        ),
        "{:?}",
        alone.outcome
    );
    // ...so the by-cases slot runs after it and answers.
    let result = solve(&task, &config);
    assert_eq!(result.stats.engine, "by-cases");
    assert!(result.stats.cases.is_some());
    let SolveOutcome::Solved(plan) = &result.outcome else {
        panic!("no plan: {:?}", result.outcome);
    };
    assert_eq!(plan.guarantee, Guarantee::Strong);
    verify(&task, plan).expect("verifies by cases");
    // Its counters add to the knowledge level's.
    assert!(result.stats.expanded > alone.stats.expanded);
}

#[test]
fn a_task_that_needs_no_cases_is_answered_by_the_knowledge_level() {
    // Unknown fluents but a plan over knowledge states: the fallback does not run.
    let task = two_doors();
    let result = solve(&task, &SearchConfig::default());
    assert!(matches!(result.outcome, SolveOutcome::Solved(_)));
    assert_eq!(result.stats.engine, "and-or");
    assert!(result.stats.cases.is_none());
}

#[test]
fn an_unsolvable_answer_names_its_engine_and_what_it_proves() {
    // One door sensed, nothing changes it: no strong cyclic plan.
    let task = locked_door();
    let result = solve(&task, &SearchConfig::default());
    let engine = result.stats.engine;
    let slot = PORTFOLIO
        .iter()
        .find(|s| s.engine.name() == engine)
        .unwrap();
    match result.outcome {
        SolveOutcome::Unsolvable => {
            // A knowledge-level proof is given only where that level is exact.
            if slot.engine.proves().unsolvable == UnsolvableIs::KnowledgeLevel {
                assert!(epicycle_plan::search::cases::knowledge_is_exact(&task));
            }
        }
        SolveOutcome::Incomplete => {}
        other => panic!("{engine}: {other:?}"),
    }
}

/// Counts its evaluations and otherwise knows nothing: 0 everywhere, no dead ends.
struct Blind;

static BLIND_EVALUATIONS: AtomicUsize = AtomicUsize::new(0);

impl Heuristic for Blind {
    fn evaluate(&mut self, _: &KnowledgeState) -> u32 {
        BLIND_EVALUATIONS.fetch_add(1, Ordering::Relaxed);
        0
    }

    fn generalize_dead_end(
        &mut self,
        _: &KnowledgeState,
        _: Option<&MutexGroups>,
    ) -> Option<KnowledgeState> {
        None
    }
}

fn blind(_: &Task) -> Box<dyn Heuristic> {
    Box::new(Blind)
}

#[test]
fn the_engines_evaluate_through_the_heuristic_seam() {
    let tuning = Tuning {
        heuristic: blind,
        ..Tuning::default()
    };
    for (task, config) in [
        (tireworld(true), config(Request::Auto, true)),
        (
            tireworld(true),
            config(Request::Exactly(Guarantee::Strong), true),
        ),
        (goalkeeper(), config(Request::Auto, true)),
        (two_doors(), config(Request::Auto, true)),
    ] {
        let before = BLIND_EVALUATIONS.load(Ordering::Relaxed);
        let result = solve_with(&task, &config, &tuning);
        let SolveOutcome::Solved(plan) = &result.outcome else {
            panic!("{}: no plan: {:?}", result.stats.engine, result.outcome);
        };
        verify(&task, plan).expect("a blind search's plan verifies too");
        assert!(
            BLIND_EVALUATIONS.load(Ordering::Relaxed) > before,
            "{} evaluated without the heuristic it was given",
            result.stats.engine
        );
    }
}

#[test]
fn the_reproof_gets_twice_the_search_between_one_and_sixty_seconds() {
    let share = REPROOF.share;
    let s = Duration::from_secs;
    assert_eq!(share.duration(Duration::from_millis(100)), Some(s(1)));
    assert_eq!(share.duration(s(5)), Some(s(10)));
    assert_eq!(share.duration(s(300)), Some(s(60)));
    assert_eq!(Share::Rest.duration(s(5)), None);
}

/// An `(always ψ)` the initial state breaks is answered before any engine runs, and the answer
/// names that check (it printed an empty engine name before).
#[test]
fn a_broken_initial_constraint_is_answered_by_the_initial_check() {
    let domain = "(define (domain d) (:requirements :strips :negative-preconditions)
      (:predicates (p) (q)) (:constraints (always (not (q))))
      (:action a :effect (p)))";
    let problem = "(define (problem x) (:domain d) (:init (q)) (:goal (p)))";
    let task = epicycle_lang::load_str(domain, "d.pddl", problem, "p.pddl")
        .expect("loads")
        .task;
    let result = solve(&task, &config(Request::Auto, true));
    assert!(matches!(result.outcome, SolveOutcome::Unsolvable));
    assert_eq!(result.stats.engine, "initial-check");
}
