//! Declared state constraints `(always ψ)`: the planner respects them, the verifiers reject a
//! plan that breaks them, and an exhausted search answers `unsolvable` only with a complete
//! argument (docs/language.md, "State constraints").

use epicycle_plan::{solve, verify, SearchConfig, SolveOutcome, Violation};
use epicycle_task::Task;

/// `a` reaches the goal but makes `(q)` true; `b` is the detour that keeps `(not (q))`.
const DETOUR: &str = "(define (domain d) (:predicates (p) (q))
  (:constraints (always (not (q))))
  (:action a :effect (and (p) (q)))
  (:action b :effect (p)))";
/// The same without the constraint.
const DETOUR_FREE: &str = "(define (domain d) (:predicates (p) (q))
  (:action a :effect (and (p) (q)))
  (:action b :effect (p)))";
const ONLY_A: &str = "(define (domain d) (:predicates (p) (q))
  (:constraints (always (not (q))))
  (:action a :effect (and (p) (q))))";
const EMPTY_INIT: &str = "(define (problem x) (:domain d) (:init) (:goal (p)))";

fn task(domain: &str, problem: &str) -> Task {
    epicycle_lang::load_str(domain, "d.pddl", problem, "p.pddl")
        .unwrap_or_else(|e| panic!("{}", e.render()))
        .task
}

fn outcome(domain: &str, problem: &str) -> SolveOutcome {
    solve(&task(domain, problem), &SearchConfig::default()).outcome
}

/// The issue's reproduction: the constraint used to be ignored and the plan `(a)` returned.
#[test]
fn a_step_that_breaks_the_constraint_is_never_taken() {
    assert!(matches!(
        outcome(ONLY_A, EMPTY_INIT),
        SolveOutcome::Unsolvable
    ));
    let t = task(DETOUR, EMPTY_INIT);
    let SolveOutcome::Solved(plan) = solve(&t, &SearchConfig::default()).outcome else {
        panic!("the detour is a plan")
    };
    let steps: Vec<&str> = plan
        .nodes
        .iter()
        .flat_map(|n| n.step.iter().map(|&a| t.action(a).name.as_str()))
        .collect();
    assert_eq!(steps, ["(b)"]);
    verify(&t, &plan).expect("the detour verifies");
}

#[test]
fn the_worlds_verifier_rejects_a_plan_that_breaks_the_constraint() {
    let plan = r#"{"format": "epicycle-plan/1", "guarantee": "strong", "initial": 0,
      "nodes": [
        {"id": 0, "known": [], "actions": ["(a)"], "goal": false,
         "edges": [{"to": 1, "observed": []}]},
        {"id": 1, "known": ["(p)"], "actions": [], "goal": true, "edges": []}]}"#;
    let model = epicycle_check::model_from_str(DETOUR, EMPTY_INIT).expect("lowers");
    let r = epicycle_check::check(&model, plan, &Default::default()).expect("a verdict");
    assert!(!r.valid(), "{}", epicycle_check::render(&r));
    let f = r.first_failure.expect("a failure");
    assert!(
        f.reason.contains("breaks state constraint 1"),
        "{}",
        f.reason
    );
    // The same plan is rejected by the explicit verifier.
    let t = task(DETOUR, EMPTY_INIT);
    let p = epicycle_plan::Plan::from_json(&t, plan).expect("reads");
    assert!(matches!(
        verify(&t, &p),
        Err(Violation::BreaksConstraint { certain: true, .. })
    ));
    // Without the constraint both accept it.
    let model = epicycle_check::model_from_str(DETOUR_FREE, EMPTY_INIT).expect("lowers");
    let r = epicycle_check::check(&model, plan, &Default::default()).expect("a verdict");
    assert!(r.valid(), "{}", epicycle_check::render(&r));
}

#[test]
fn an_initial_state_that_breaks_the_constraint_is_unsolvable() {
    let p = "(define (problem x) (:domain d) (:init (q)) (:goal (p)))";
    assert!(matches!(outcome(DETOUR, p), SolveOutcome::Unsolvable));
    // Even a goal that already holds: the initial state is a state of the run.
    let p = "(define (problem x) (:domain d) (:init (q) (p)) (:goal (p)))";
    assert!(matches!(outcome(DETOUR, p), SolveOutcome::Unsolvable));
    // The re-proof agrees, and does not find the plan the search would find from there.
    let t = task(DETOUR, p);
    assert!(matches!(
        epicycle_plan::certify(&t, &SearchConfig::default(), None),
        epicycle_plan::Certificate::Reproved { .. }
    ));
}

#[test]
fn an_initial_state_that_may_break_the_constraint_is_incomplete() {
    // Some initial worlds have (q): no plan can satisfy ψ there, but not every world does.
    let p = "(define (problem x) (:domain d) (:init (unknown (q))) (:goal (p)))";
    assert!(matches!(outcome(DETOUR, p), SolveOutcome::Incomplete));
    // An `:init` clause that excludes those worlds: ψ holds in every one.
    let d = "(define (domain d) (:predicates (p) (q) (r))
      (:constraints (always (imply (q) (r))))
      (:action b :effect (p)))";
    let p = "(define (problem x) (:domain d) (:init (unknown (q)) (unknown (r)) (or (not (q)) (r)))
      (:goal (p)))";
    assert!(matches!(outcome(d, p), SolveOutcome::Solved(_)));
}

/// The goalkeeper's rule: the robot may be in the area only while it is free; whether it is
/// free is non-inertial (a teammate comes and goes).
const KEEPER: &str = "(define (domain k) (:predicates (in) (free) (near))
  (:non-inertial (free))
  (:constraints (always (imply (in) (free))))
  (:action approach :precondition (not (in)) :effect (near))
  (:action sense :precondition (near) :observe (free))
  (:action enter :precondition (near) :effect (and (in) (not (near)))))";
const KEEPER_P: &str = "(define (problem x) (:domain k) (:init) (:goal (in)))";

#[test]
fn entering_waits_for_the_sensing_that_makes_the_constraint_known() {
    let t = task(KEEPER, KEEPER_P);
    let SolveOutcome::Solved(plan) = solve(&t, &SearchConfig::default()).outcome else {
        panic!("sense, then enter")
    };
    verify(&t, &plan).expect("verifies");
    for n in &plan.nodes {
        if n.step.iter().any(|&a| t.action(a).name == "(enter)") {
            let free = t.literal_by_name("(free)").expect("a fluent");
            assert!(n.state.knows(free), "enters where (free) is not known");
        }
    }
    let text = plan.to_json(&t).to_string();
    let model = epicycle_check::model_from_str(KEEPER, KEEPER_P).expect("lowers");
    let r = epicycle_check::check(&model, &text, &Default::default()).expect("a verdict");
    assert!(r.valid(), "{}", epicycle_check::render(&r));
}

#[test]
fn a_rejection_on_an_unknown_constraint_is_no_proof() {
    // Without sensing (free) is never known: entering is rejected because ψ is unknown, not
    // known false, so exhausting the search proves nothing.
    let d = KEEPER.replace("(:action sense :precondition (near) :observe (free))", "");
    assert!(matches!(outcome(&d, KEEPER_P), SolveOutcome::Incomplete));
}

#[test]
fn a_plan_entering_unsensed_is_rejected_by_both_verifiers() {
    let plan = r#"{"format": "epicycle-plan/1", "guarantee": "strong", "initial": 0,
      "nodes": [
        {"id": 0, "known": ["(not (in))", "(not (near))"], "actions": ["(approach)"],
         "goal": false, "edges": [{"to": 1, "observed": []}]},
        {"id": 1, "known": ["(near)"], "actions": ["(enter)"], "goal": false,
         "edges": [{"to": 2, "observed": []}]},
        {"id": 2, "known": ["(in)"], "actions": [], "goal": true, "edges": []}]}"#;
    let t = task(KEEPER, KEEPER_P);
    let p = epicycle_plan::Plan::from_json(&t, plan).expect("reads");
    assert!(matches!(
        verify(&t, &p),
        Err(Violation::BreaksConstraint { certain: false, .. })
    ));
    let model = epicycle_check::model_from_str(KEEPER, KEEPER_P).expect("lowers");
    let r = epicycle_check::check(&model, plan, &Default::default()).expect("a verdict");
    assert!(!r.valid(), "{}", epicycle_check::render(&r));
    assert!(r
        .first_failure
        .expect("fails")
        .reason
        .contains("breaks state constraint"));
}
