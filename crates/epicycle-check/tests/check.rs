//! The checker on small problems: plans it must accept, and plans it must reject (a dropped
//! branch, a wrong action, a wrong sensing branch, a false goal, a loop in a strong plan).

use epicycle_check::{check, model_from_str, CheckError, Options};
use serde_json::{json, Value};

/// A robot moves l1 → l2; the move may fail (stays). Strong cyclic only.
const FOND_D: &str = "(define (domain d) (:requirements :non-deterministic)
  (:predicates (at ?l) (road ?a ?b))
  (:action move :parameters (?a ?b) :precondition (and (at ?a) (road ?a ?b))
    :effect (oneof (and (not (at ?a)) (at ?b)) (and))))";
const FOND_P: &str = "(define (problem p) (:domain d) (:objects l1 l2)
  (:init (at l1) (road l1 l2)) (:goal (at l2)))";

/// The door is at one of two places; sense it, then go through the right one.
const SENSE_D: &str = "(define (domain s)
  (:predicates (door ?x) (out))
  (:action sense :parameters (?x) :observe (door ?x))
  (:action go :parameters (?x) :precondition (door ?x) :effect (out)))";
const SENSE_P: &str = "(define (problem q) (:domain s) (:objects a b)
  (:init (oneof (door a) (door b))) (:goal (out)))";

fn plan_of(domain: &str, problem: &str) -> Value {
    let loaded = epicycle_lang::load_str(domain, "d.pddl", problem, "p.pddl").expect("loads");
    let r = epicycle_plan::solve(&loaded.task, &epicycle_plan::SearchConfig::default());
    let epicycle_plan::SolveOutcome::Solved(plan) = r.outcome else {
        panic!("no plan: {:?}", r.outcome)
    };
    plan.to_json(&loaded.task)
}

fn run(domain: &str, problem: &str, plan: &Value) -> epicycle_check::Report {
    let model = model_from_str(domain, problem).expect("lowers");
    check(&model, &plan.to_string(), &Options::default()).expect("a verdict")
}

#[test]
fn planner_plans_pass() {
    for (d, p, worlds) in [(FOND_D, FOND_P, 1), (SENSE_D, SENSE_P, 2)] {
        let r = run(d, p, &plan_of(d, p));
        assert!(r.valid(), "{}", epicycle_check::render(&r));
        assert_eq!(r.worlds_checked, worlds);
        assert!(r.exhaustive);
    }
}

fn fond_plan(edges: Value, guarantee: &str) -> Value {
    json!({"format": "epicycle-plan/1", "guarantee": guarantee, "initial": 0, "nodes": [
        {"id": 0, "known": ["(at l1)"], "actions": ["(move l1 l2)"], "goal": false, "edges": edges},
        {"id": 1, "known": ["(at l2)"], "actions": [], "goal": true, "edges": []}]})
}

#[test]
fn a_dropped_branch_is_rejected() {
    // Only the success edge: the failed move (the robot stays at l1) has no edge.
    let plan = fond_plan(json!([{"to": 1, "observed": []}]), "strong-cyclic");
    let r = run(FOND_D, FOND_P, &plan);
    assert!(!r.valid());
    let f = r.first_failure.expect("a failure");
    assert_eq!(f.node, 0);
    assert!(f.reason.contains("no edge fits"), "{}", f.reason);
    // As a weak plan the same graph is fine: one run reaches the goal.
    assert!(run(
        FOND_D,
        FOND_P,
        &fond_plan(json!([{"to": 1, "observed": []}]), "weak")
    )
    .valid());
}

#[test]
fn a_cycle_is_not_strong() {
    let edges = json!([{"to": 0, "observed": []}, {"to": 1, "observed": []}]);
    assert!(run(FOND_D, FOND_P, &fond_plan(edges.clone(), "strong-cyclic")).valid());
    let r = run(FOND_D, FOND_P, &fond_plan(edges, "strong"));
    assert!(!r.valid());
    assert!(r.first_failure.unwrap().reason.contains("loop"));
}

#[test]
fn a_wrong_action_is_rejected() {
    for (action, why) in [
        ("(move l2 l1)", "not applicable"),
        ("(fly l1 l2)", "not an action"),
        ("(move l1 l3)", "unknown object"),
    ] {
        let mut plan = fond_plan(
            json!([{"to": 0, "observed": []}, {"to": 1, "observed": []}]),
            "strong-cyclic",
        );
        plan["nodes"][0]["actions"] = json!([action]);
        let r = run(FOND_D, FOND_P, &plan);
        let f = r.first_failure.expect("a failure");
        assert!(f.reason.contains(why), "{action}: {}", f.reason);
    }
}

fn sense_plan(first: &str, second: &str) -> Value {
    json!({"format": "epicycle-plan/1", "guarantee": "strong", "initial": 0, "nodes": [
        {"id": 0, "known": [], "actions": ["(sense a)"], "goal": false, "edges": [
            {"to": 1, "observed": ["(door a)"]}, {"to": 2, "observed": ["(not (door a))"]}]},
        {"id": 1, "known": [], "actions": [first], "goal": false, "edges": [{"to": 3, "observed": []}]},
        {"id": 2, "known": [], "actions": [second], "goal": false, "edges": [{"to": 3, "observed": []}]},
        {"id": 3, "known": ["(out)"], "actions": [], "goal": true, "edges": []}]})
}

#[test]
fn a_wrong_sensing_branch_is_rejected() {
    assert!(run(SENSE_D, SENSE_P, &sense_plan("(go a)", "(go b)")).valid());
    // The branches swapped: each world fails; the first enumerated has the door at b.
    let r = run(SENSE_D, SENSE_P, &sense_plan("(go b)", "(go a)"));
    assert_eq!((r.worlds_checked, r.worlds_failing), (2, 2));
    let f = r.first_failure.unwrap();
    assert_eq!(f.world, ["(not (door a))", "(door b)"]);
    assert_eq!(f.node, 2);
    assert_eq!(f.run.len(), 2, "{f:?}");
    assert!(
        f.reason.contains("(go a) is not applicable"),
        "{}",
        f.reason
    );
    // One branch wrong: only the world that takes it fails.
    let r = run(SENSE_D, SENSE_P, &sense_plan("(go a)", "(go a)"));
    assert_eq!(r.worlds_failing, 1);
    assert!(r
        .first_failure
        .unwrap()
        .world
        .contains(&"(not (door a))".to_string()));
}

#[test]
fn knowledge_a_world_contradicts_is_rejected() {
    // Node 1 claims the door is at b after observing it at a.
    let mut plan = sense_plan("(go a)", "(go b)");
    plan["nodes"][1]["known"] = json!(["(door b)"]);
    let r = run(SENSE_D, SENSE_P, &plan);
    assert!(r.first_failure.unwrap().reason.contains("no edge fits"));
}

#[test]
fn an_edge_observing_what_the_step_does_not_sense_is_rejected() {
    let mut plan = sense_plan("(go a)", "(go b)");
    plan["nodes"][0]["edges"][0]["observed"] = json!(["(door b)"]);
    let r = run(SENSE_D, SENSE_P, &plan);
    assert!(r.first_failure.unwrap().reason.contains("does not sense"));
}

#[test]
fn a_false_goal_node_is_rejected() {
    let mut plan = sense_plan("(go a)", "(go b)");
    plan["nodes"][1]["actions"] = json!(["(sense b)"]);
    plan["nodes"][3]["known"] = json!([]);
    let r = run(SENSE_D, SENSE_P, &plan);
    assert!(r
        .first_failure
        .unwrap()
        .reason
        .contains("goal does not hold"));
}

#[test]
fn or_and_rules_shape_the_worlds() {
    // `or` admits three worlds; the rule makes (c) follow from (a).
    let d = "(define (domain r) (:predicates (a) (b) (c) (done))
      (:rule ra :parameters () :when (a) :then (c))
      (:action finish :parameters () :precondition (or (b) (c)) :effect (done)))";
    let p = "(define (problem r1) (:domain r) (:init (or (a) (b))) (:goal (done)))";
    let plan = json!({"format": "epicycle-plan/1", "guarantee": "strong", "initial": 0, "nodes": [
        {"id": 0, "known": [], "actions": ["(finish)"], "goal": false, "edges": [{"to": 1, "observed": []}]},
        {"id": 1, "known": ["(done)"], "actions": [], "goal": true, "edges": []}]});
    let r = run(d, p, &plan);
    assert!(r.valid(), "{}", epicycle_check::render(&r));
    assert_eq!(r.worlds_checked, 3);
    // Without the rule the world {a} cannot finish.
    let d2 = d.replace("(:rule ra :parameters () :when (a) :then (c))", "");
    let r = run(&d2, p, &plan);
    assert_eq!(r.worlds_failing, 1);
}

#[test]
fn non_inertial_fluents_take_every_value() {
    // Waiting for (free) is strong cyclic only if the wait can be left: it can, (free) is
    // non-inertial; as a strong plan it loops.
    let d = "(define (domain n) (:predicates (free) (in))
      (:non-inertial (free))
      (:action look :parameters () :observe (free))
      (:action enter :parameters () :precondition (free) :effect (in)))";
    let p = "(define (problem n1) (:domain n) (:init) (:goal (in)))";
    let plan = |g: &str| {
        json!({"format": "epicycle-plan/1", "guarantee": g, "initial": 0, "nodes": [
        {"id": 0, "known": [], "actions": ["(look)"], "goal": false, "edges": [
            {"to": 0, "observed": ["(not (free))"]}, {"to": 1, "observed": ["(free)"]}]},
        {"id": 1, "known": ["(free)"], "actions": ["(enter)"], "goal": false, "edges": [{"to": 2, "observed": []}]},
        {"id": 2, "known": ["(in)"], "actions": [], "goal": true, "edges": []}]})
    };
    assert!(run(d, p, &plan("strong-cyclic")).valid());
    assert!(!run(d, p, &plan("strong")).valid());
    // A static fluent sensed in a loop: the world never changes, so the loop is not progress.
    let d2 = d.replace("(:non-inertial (free))", "");
    let p2 = "(define (problem n1) (:domain n) (:init (unknown (free))) (:goal (in)))";
    let r = run(&d2, p2, &plan("strong-cyclic"));
    assert_eq!((r.worlds_checked, r.worlds_failing), (2, 1));
}

#[test]
fn many_worlds_are_sampled() {
    let d = "(define (domain m) (:predicates (p ?x) (done))
      (:action finish :parameters () :effect (done)))";
    let objects: Vec<String> = (0..14).map(|i| format!("o{i}")).collect();
    let p = format!(
        "(define (problem m1) (:domain m) (:objects {}) (:init {}) (:goal (done)))",
        objects.join(" "),
        objects
            .iter()
            .map(|o| format!("(unknown (p {o}))"))
            .collect::<String>()
    );
    let plan = json!({"format": "epicycle-plan/1", "guarantee": "strong", "initial": 0, "nodes": [
        {"id": 0, "known": [], "actions": ["(finish)"], "goal": false, "edges": [{"to": 1, "observed": []}]},
        {"id": 1, "known": ["(done)"], "actions": [], "goal": true, "edges": []}]});
    let model = model_from_str(d, &p).unwrap();
    let options = Options {
        max_worlds: 100,
        ..Options::default()
    };
    let r = check(&model, &plan.to_string(), &options).unwrap();
    assert!(!r.exhaustive);
    assert!(r.valid());
    assert!(
        r.worlds_checked > 50 && r.worlds_checked <= 100,
        "{}",
        r.worlds_checked
    );
}

#[test]
fn what_the_checker_cannot_interpret_is_unsupported() {
    let d = "(define (domain u) (:predicates (p) (obs) (done))
      (:action look :parameters () :sensing-model (when (p) (obs)))
      (:action finish :parameters () :effect (done)))";
    let p = "(define (problem u1) (:domain u) (:init (unknown (p))) (:goal (done)))";
    let model = model_from_str(d, p).unwrap();
    let plan = fond_plan(json!([]), "strong").to_string();
    match check(&model, &plan, &Options::default()) {
        Err(CheckError::Unsupported(why)) => assert!(why.contains("sensing model"), "{why}"),
        other => panic!("expected unsupported, got {other:?}"),
    }
}

#[test]
fn malformed_plans_are_errors() {
    let model = model_from_str(FOND_D, FOND_P).unwrap();
    for bad in [
        "{}",
        r#"{"format": "epicycle-plan/1", "guarantee": "strong", "initial": 3, "nodes": []}"#,
        r#"{"format": "epicycle-plan/1", "guarantee": "sure", "initial": 0, "nodes": []}"#,
    ] {
        assert!(matches!(
            check(&model, bad, &Options::default()),
            Err(CheckError::Plan(_))
        ));
    }
}

#[test]
fn a_belief_without_worlds_is_no_pass() {
    let d = "(define (domain e) (:predicates (a) (b) (done))
      (:action finish :parameters () :effect (done)))";
    let p = "(define (problem e1) (:domain e) (:init (a) (b) (oneof (a) (b))) (:goal (done)))";
    let model = model_from_str(d, p).unwrap();
    let plan = fond_plan(json!([]), "strong").to_string();
    assert!(matches!(
        check(&model, &plan, &Options::default()),
        Err(CheckError::Unsupported(why)) if why.contains("no initial world")
    ));
}
