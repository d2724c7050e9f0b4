//! Partial-state policies, at-most-one groups and learned forbidden steps in the relaxation, on
//! triangle-tireworld (Little and Thiébaux's FOND domain, as in the IPC and PRP's experiments):
//! a flat tyre on the way is a dead end unless a spare lies where it happens.

use epicycle_plan::heuristics::{AdditiveHeuristic, MutexGroups, INFINITE};
use epicycle_plan::{solve, verify, Guarantee, Plan, SearchConfig, SolveOutcome};
use epicycle_task::{KnowledgeState, Literal, Task};

const DOMAIN: &str = "
(define (domain triangle-tire)
  (:requirements :typing :strips :non-deterministic)
  (:types location)
  (:predicates (vehicle-at ?loc - location) (spare-in ?loc - location)
               (road ?from - location ?to - location) (not-flattire))
  (:action move-car
    :parameters (?from - location ?to - location)
    :precondition (and (vehicle-at ?from) (road ?from ?to) (not-flattire))
    :effect (and (vehicle-at ?to) (not (vehicle-at ?from))
                 (oneof (and) (not (not-flattire)))))
  (:action changetire
    :parameters (?loc - location)
    :precondition (and (spare-in ?loc) (vehicle-at ?loc))
    :effect (and (not (spare-in ?loc)) (not-flattire))))";

/// The IPC's triangle of side 5 (its problem 2): the short way along the top has no spares.
const PROBLEM: &str = "
(define (problem triangle-tire-2)
  (:domain triangle-tire)
  (:objects l-1-1 l-1-2 l-1-3 l-1-4 l-1-5 l-2-1 l-2-2 l-2-3 l-2-4 l-2-5
            l-3-1 l-3-2 l-3-3 l-3-4 l-3-5 l-4-1 l-4-2 l-4-3 l-4-4 l-4-5
            l-5-1 l-5-2 l-5-3 l-5-4 l-5-5 - location)
  (:init (vehicle-at l-1-1)
    (road l-1-1 l-1-2) (road l-1-2 l-1-3) (road l-1-3 l-1-4) (road l-1-4 l-1-5)
    (road l-1-1 l-2-1) (road l-1-2 l-2-2) (road l-1-3 l-2-3) (road l-1-4 l-2-4)
    (road l-2-1 l-1-2) (road l-2-2 l-1-3) (road l-2-3 l-1-4) (road l-2-4 l-1-5)
    (spare-in l-2-1) (spare-in l-2-2) (spare-in l-2-3) (spare-in l-2-4)
    (road l-3-1 l-3-2) (road l-3-2 l-3-3) (road l-2-1 l-3-1) (road l-2-3 l-3-3)
    (road l-3-1 l-2-2) (road l-3-3 l-2-4) (spare-in l-3-1) (spare-in l-3-3)
    (road l-3-1 l-4-1) (road l-3-2 l-4-2) (road l-4-1 l-3-2) (road l-4-2 l-3-3)
    (spare-in l-4-1) (spare-in l-4-2) (road l-4-1 l-5-1) (road l-5-1 l-4-2)
    (spare-in l-5-1) (not-flattire))
  (:goal (vehicle-at l-1-5)))";

fn triangle() -> Task {
    epicycle_lang::load_str(DOMAIN, "domain.pddl", PROBLEM, "p2.pddl")
        .expect("the triangle loads")
        .task
}

fn plan(task: &Task, partial_states: bool) -> Plan {
    let config = SearchConfig {
        partial_states,
        ..Default::default()
    };
    match solve(task, &config).outcome {
        SolveOutcome::Solved(plan) => plan,
        other => panic!("no plan: {other:?}"),
    }
}

fn literal(task: &Task, name: &str) -> Literal {
    let (positive, name) = match name.strip_prefix('-') {
        Some(rest) => (false, rest),
        None => (true, name),
    };
    let fluent = task.fluent_by_name(name).expect("a fluent");
    Literal { fluent, positive }
}

#[test]
fn partial_states_keep_the_triangle_plan_small() {
    let task = triangle();
    let partial = plan(&task, true);
    let full = plan(&task, false);
    for p in [&partial, &full] {
        assert_eq!(p.guarantee, Guarantee::Strong);
        assert_eq!(
            verify(&task, p).expect("verifies").strongest,
            Guarantee::Strong
        );
    }
    // Over full states every set of spares used so far is a node of its own; a partial node
    // forgets the spares behind the car.
    assert!(
        partial.nodes.len() * 10 < full.nodes.len(),
        "partial {} vs full {} nodes",
        partial.nodes.len(),
        full.nodes.len()
    );
    let fluents = task.fluent_count();
    assert!(partial
        .nodes
        .iter()
        .filter(|n| !n.goal)
        .all(|n| n.state.known_count() < fluents));
}

#[test]
fn vehicle_positions_are_an_at_most_one_group() {
    let task = triangle();
    let groups = MutexGroups::new(&task);
    let at = |l: &str| groups.group(literal(&task, &format!("(vehicle-at {l})")).fluent);
    assert!(at("l-1-1").is_some());
    assert_eq!(at("l-1-1"), at("l-3-2"));
    // Several spares lie around at first: no group.
    let spare = literal(&task, "(spare-in l-2-1)").fluent;
    assert_eq!(groups.group(spare), None);
}

#[test]
fn dead_ends_generalise_through_the_vehicles_position() {
    let task = triangle();
    // A flat tyre at l-2-2 after its spare was used.
    let mut dead = task.initial.clone();
    for name in [
        "-(vehicle-at l-1-1)",
        "(vehicle-at l-2-2)",
        "-(spare-in l-2-2)",
        "-(not-flattire)",
    ] {
        dead.set(literal(&task, name));
    }
    let mut h = AdditiveHeuristic::new(&task);
    assert_eq!(h.evaluate(&dead), INFINITE);
    let at_somewhere_else = |s: &KnowledgeState| {
        s.literals().any(|l| {
            !l.positive
                && task.fluents[l.fluent.index()]
                    .name
                    .starts_with("(vehicle-at")
        })
    };
    // Without the group, every place the car is not stays in the dead end (else the relaxation
    // would put the car at a spare); with it, where the car is says all that.
    let plain = h.generalize_dead_end(&dead, None).expect("a dead end");
    assert!(at_somewhere_else(&plain), "{plain:?}");
    let groups = MutexGroups::new(&task);
    let general = h
        .generalize_dead_end(&dead, Some(&groups))
        .expect("a dead end");
    assert!(!at_somewhere_else(&general), "{general:?}");
    assert!(general.knows(literal(&task, "(vehicle-at l-2-2)")));
    assert!(general.knows(literal(&task, "-(spare-in l-2-2)")));
    assert!(general.is_entailed_by(&dead));
    assert!(general.known_count() < plain.known_count());
}

#[test]
fn the_relaxation_respects_learned_forbidden_steps() {
    let task = triangle();
    let mut h = AdditiveHeuristic::new(&task);
    let direct = h.evaluate(&task.initial);
    // Forbid the first step along the top, then every step into the top row's second place.
    let into_l12: Vec<_> = task
        .actions
        .iter()
        .enumerate()
        .filter(|(_, a)| a.name.starts_with("(move-car") && a.name.ends_with(" l-1-2)"))
        .map(|(i, _)| (epicycle_task::ActionId(i as u32), Vec::new()))
        .collect();
    assert!(!into_l12.is_empty());
    let mut around = AdditiveHeuristic::restricted(&task, &into_l12);
    let detour = around.evaluate(&task.initial);
    assert!(
        detour > direct && detour != INFINITE,
        "{direct} then {detour}"
    );
    // A required literal that holds all along changes nothing.
    let needs_spare: Vec<_> = into_l12
        .iter()
        .map(|(a, _)| (*a, vec![literal(&task, "(spare-in l-2-1)")]))
        .collect();
    let mut also = AdditiveHeuristic::restricted(&task, &needs_spare);
    assert_eq!(also.evaluate(&task.initial), direct);
}

#[test]
fn sensing_in_a_fully_known_task_keeps_partial_states() {
    // With every state fully known, a sensing action observes nothing (as in myND's
    // blocksworld-nd-sense): the task is FOND all the same, and gets partial states.
    let sensing = DOMAIN.replace(
        "  (:action changetire",
        "  (:action look :parameters (?loc - location) :observe (spare-in ?loc))\n  (:action changetire",
    );
    let task = epicycle_lang::load_str(&sensing, "domain.pddl", PROBLEM, "p2.pddl")
        .expect("loads")
        .task;
    assert!(task.actions.iter().any(|a| a.is_sensing()));
    // The relaxation does not let the sensing action make the goal known.
    let h = |t: &Task| AdditiveHeuristic::new(t).evaluate(&t.initial);
    assert_eq!(h(&task), h(&triangle()));
    assert!(h(&task) > 0);
    let with_sensing = plan(&task, true);
    let without = plan(&triangle(), true);
    assert!(verify(&task, &with_sensing).is_ok());
    assert_eq!(with_sensing.nodes.len(), without.nodes.len());
}
