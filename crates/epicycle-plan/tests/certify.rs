//! `certify`: unsolvable tiny problems are re-proved without the heuristic; a solvable task
//! (as if the search had wrongly said `unsolvable`) is a disagreement.

use epicycle_plan::{certify, solve, Certificate, Guarantee, Request, SearchConfig, SolveOutcome};

fn load(domain: &str, problem: &str) -> epicycle_task::Task {
    epicycle_lang::load_str(domain, "d.pddl", problem, "p.pddl")
        .expect("loads")
        .task
}

/// A one-way road: from l2 nothing leads back, and the move may take the robot to l2.
const ONE_WAY: &str = "(define (domain d) (:requirements :non-deterministic)
  (:predicates (at ?l) (road ?a ?b))
  (:action move :parameters (?a ?b) :precondition (and (at ?a) (road ?a ?b))
    :effect (and (not (at ?a)) (oneof (at ?b) (at l2)))))";
const ONE_WAY_P: &str = "(define (problem p) (:domain d) (:objects l1 l2 l3)
  (:init (at l1) (road l1 l3)) (:goal (at l3)))";

#[test]
fn unsolvable_tiny_problems_are_reproved() {
    let task = load(ONE_WAY, ONE_WAY_P);
    let config = SearchConfig::default();
    assert!(matches!(
        solve(&task, &config).outcome,
        SolveOutcome::Unsolvable
    ));
    match certify(&task, &config, None) {
        Certificate::Reproved { states } => assert!(states >= 2, "{states}"),
        other => panic!("not re-proved: {other:?}"),
    }
    // Strong is impossible too; weak exists (the move may reach l3).
    let strong = SearchConfig {
        request: Request::Exactly(Guarantee::Strong),
        ..SearchConfig::default()
    };
    assert!(matches!(
        certify(&task, &strong, None),
        Certificate::Reproved { .. }
    ));
    let weak = SearchConfig {
        request: Request::Exactly(Guarantee::Weak),
        ..SearchConfig::default()
    };
    assert!(matches!(
        certify(&task, &weak, None),
        Certificate::Disagreement { .. }
    ));
}

#[test]
fn a_solvable_task_is_a_disagreement() {
    let p = ONE_WAY_P.replace("(road l1 l3)", "(road l1 l3) (road l2 l3)");
    let task = load(ONE_WAY, &p);
    match certify(&task, &SearchConfig::default(), None) {
        Certificate::Disagreement { plan } => {
            assert_eq!(plan.guarantee, Guarantee::StrongCyclic);
            assert!(epicycle_plan::verify(&task, &plan).is_ok());
        }
        other => panic!("expected a disagreement, got {other:?}"),
    }
}

#[test]
fn no_time_is_not_a_proof() {
    let task = load(ONE_WAY, ONE_WAY_P);
    let c = certify(
        &task,
        &SearchConfig::default(),
        Some(std::time::Duration::ZERO),
    );
    assert!(matches!(c, Certificate::NotReproved { .. }), "{c:?}");
}

#[test]
fn a_task_the_knowledge_level_is_not_exact_for_is_not_reproved() {
    // The door is at a or b (a clause): exhausting knowledge states proves nothing by cases.
    let d = "(define (domain s) (:predicates (door ?x) (out))
      (:action go :parameters (?x) :precondition (door ?x) :effect (out)))";
    let p = "(define (problem q) (:domain s) (:objects a b)
      (:init (oneof (door a) (door b))) (:goal (out)))";
    let task = load(d, p);
    let c = certify(&task, &SearchConfig::default(), None);
    match c {
        Certificate::NotReproved { reason } => assert!(reason.contains("not exact"), "{reason}"),
        other => panic!("{other:?}"),
    }
}
