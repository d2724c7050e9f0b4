//! Regression tests for answers that used to be wrong (issue #20): each builds a minimal domain
//! on which an earlier version said "unsolvable" or returned a plan that fails.

use epicycle_plan::{solve, verify, Guarantee, SearchConfig, SolveOutcome};

/// Rooms in a line; leaving a room needs its key, and picking up the key may fail (so the plan
/// is strong cyclic). h-add counts the way to room `i` twice when moving on (once for being
/// there, once for its key), so the relaxed cost doubles with each room: with 40 rooms it
/// passes `u32::MAX`, while the plan has 80 steps.
fn key_chain(rooms: usize) -> (String, String) {
    let domain = "
(define (domain key-chain)
  (:requirements :strips :non-deterministic)
  (:predicates (at ?r) (key ?r) (next ?a ?b))
  (:action pick-up
    :parameters (?r)
    :precondition (at ?r)
    :effect (oneof (key ?r) (and)))
  (:action move
    :parameters (?a ?b)
    :precondition (and (at ?a) (key ?a) (next ?a ?b))
    :effect (and (not (at ?a)) (at ?b))))"
        .to_string();
    let objects: String = (0..=rooms).map(|i| format!(" r{i}")).collect();
    let next: String = (0..rooms)
        .map(|i| format!(" (next r{i} r{})", i + 1))
        .collect();
    let problem = format!(
        "(define (problem chain) (:domain key-chain) (:objects{objects})
  (:init (at r0){next}) (:goal (at r{rooms})))"
    );
    (domain, problem)
}

#[test]
fn relaxed_costs_past_u32_max_are_not_dead_ends() {
    for rooms in [20, 40, 300] {
        let (d, p) = key_chain(rooms);
        let loaded = epicycle_lang::load_str(&d, "d.pddl", &p, "p.pddl").expect("loads");
        let task = &loaded.task;
        let outcome = solve(task, &SearchConfig::default()).outcome;
        let SolveOutcome::Solved(plan) = outcome else {
            panic!("{rooms} rooms: expected a plan, got {outcome:?}");
        };
        assert_eq!(plan.guarantee, Guarantee::StrongCyclic, "{rooms} rooms");
        let verdict = verify(task, &plan).expect("the plan verifies");
        assert_eq!(verdict.strongest, Guarantee::StrongCyclic);
    }
}

/// Solves a domain and problem given as text; `None` for "unsolvable", panics on anything else
/// but a verified plan.
fn solve_text(domain: &str, problem: &str) -> Option<Guarantee> {
    let loaded = epicycle_lang::load_str(domain, "d.pddl", problem, "p.pddl").expect("loads");
    match solve(&loaded.task, &SearchConfig::default()).outcome {
        SolveOutcome::Solved(plan) => {
            let verdict = verify(&loaded.task, &plan).expect("the plan verifies");
            Some(verdict.strongest)
        }
        SolveOutcome::Unsolvable => None,
        other => panic!("unexpected outcome {other:?}"),
    }
}

const CONDITIONAL_PROBLEM: &str = "(define (problem p) (:domain d) (:init (p)) (:goal (goal)))";

/// A domain whose `(r)` is reachable only through a `when` on `(q)`, with the actions in the
/// given order: `use` has the conditional effect, `make` makes `(q)`, `finish` needs `(r)`.
fn conditional_domain(order: &[&str]) -> String {
    let action = |name: &str| match name {
        "use" => "(:action use :precondition (p) :effect (when (q) (r)))",
        "make" => "(:action make :precondition (p) :effect (oneof (q) (and)))",
        "finish" => "(:action finish :precondition (r) :effect (goal))",
        _ => unreachable!(),
    };
    let actions: Vec<&str> = order.iter().map(|n| action(n)).collect();
    format!(
        "(define (domain d) (:requirements :non-deterministic :conditional-effects)
  (:predicates (p) (q) (r) (goal)) {})",
        actions.join("\n  ")
    )
}

#[test]
fn reachability_through_a_later_action_does_not_depend_on_declaration_order() {
    let orders: [&[&str]; 3] = [
        &["make", "use", "finish"],
        &["use", "make", "finish"],
        &["finish", "use", "make"],
    ];
    for order in orders {
        let answer = solve_text(&conditional_domain(order), CONDITIONAL_PROBLEM);
        assert_eq!(answer, Some(Guarantee::StrongCyclic), "order {order:?}");
    }
}

#[test]
fn reachability_through_a_later_outcome_of_the_same_action() {
    // The `when` in the first outcome needs `(q)`, which only the second outcome makes true.
    let domain = "(define (domain d) (:requirements :non-deterministic :conditional-effects)
  (:predicates (p) (q) (r) (goal))
  (:action toss :precondition (p) :effect (oneof (when (q) (r)) (q)))
  (:action finish :precondition (r) :effect (goal)))";
    assert_eq!(
        solve_text(domain, CONDITIONAL_PROBLEM),
        Some(Guarantee::StrongCyclic)
    );
}

/// Two actions named `move`, with two and with one parameter (as some published FOND domains
/// write them): both are planned with, and plan files keep them apart.
const OVERLOADED: &str = "
(define (domain portals)
  (:requirements :strips :non-deterministic)
  (:predicates (at ?l) (road ?a ?b) (pad ?l) (on-pad) (target ?l))
  (:action move
    :parameters (?a ?b)
    :precondition (and (at ?a) (road ?a ?b))
    :effect (oneof (and (not (at ?a)) (at ?b)) (and)))
  (:action board
    :parameters (?a)
    :precondition (and (at ?a) (pad ?a))
    :effect (and (on-pad) (not (at ?a))))
  (:action move
    :parameters (?b)
    :precondition (and (on-pad) (target ?b))
    :effect (and (not (on-pad)) (at ?b))))";

#[test]
fn actions_overloaded_by_arity_are_planned_with_and_kept_apart_in_plan_files() {
    let problem = "(define (problem p) (:domain portals) (:objects l1 l2 l3)
  (:init (at l1) (road l1 l2) (pad l2) (target l3)) (:goal (at l3)))";
    let loaded = epicycle_lang::load_str(OVERLOADED, "d.pddl", problem, "p.pddl")
        .unwrap_or_else(|e| panic!("{}", e.render()));
    let task = &loaded.task;
    let two = task
        .action_by_name("(move l1 l2)")
        .expect("the two-parameter move");
    let one = task
        .action_by_name("(move l3)")
        .expect("the one-parameter move");
    assert_ne!(two, one);
    let SolveOutcome::Solved(plan) = solve(task, &SearchConfig::default()).outcome else {
        panic!("expected a plan");
    };
    let used: Vec<_> = plan.nodes.iter().flat_map(|n| n.step.clone()).collect();
    assert!(used.contains(&two) && used.contains(&one), "{used:?}");
    verify(task, &plan).expect("verifies");
    // JSON names each action by its ground name; read back, it is the same plan.
    let json = plan.to_json(task).to_string();
    let back = epicycle_plan::Plan::from_json(task, &json).expect("reads back");
    assert_eq!(back, plan);
    verify(task, &back).expect("the plan read back verifies");
    let text = plan.to_text(task);
    assert!(
        text.contains("(move l1 l2)") && text.contains("(move l3)"),
        "{text}"
    );
}

#[test]
fn plan_files_speak_only_the_inputs_vocabulary() {
    // `grab` changes a fluent of the `or`, so the task tracks whether the clause still holds
    // with an internal fluent.
    let domain = "(define (domain keys) (:requirements :strips)
  (:predicates (key ?k) (has-key))
  (:action feel :parameters (?k) :observe (key ?k))
  (:action grab :parameters (?k) :precondition (key ?k)
    :effect (and (has-key) (not (key ?k)))))";
    let problem = "(define (problem p) (:domain keys) (:objects k1 k2)
  (:init (or (key k1) (key k2))) (:goal (has-key)))";
    let loaded = epicycle_lang::load_str(domain, "d.pddl", problem, "p.pddl").expect("loads");
    let task = &loaded.task;
    assert!(
        task.fluents.iter().any(|f| f.hidden),
        "the test needs an internal fluent"
    );
    let SolveOutcome::Solved(plan) = solve(task, &SearchConfig::default()).outcome else {
        panic!("expected a plan");
    };
    verify(task, &plan).expect("verifies");
    let json = plan.to_json(task);
    let declared = |name: &str| {
        let atom = name
            .strip_prefix("(not ")
            .and_then(|r| r.strip_suffix(')'))
            .unwrap_or(name);
        task.fluent_by_name(atom)
            .is_some_and(|f| !task.fluents[f.index()].hidden)
    };
    for node in json["nodes"].as_array().expect("nodes") {
        for k in node["known"].as_array().expect("known") {
            let k = k.as_str().expect("a string");
            assert!(declared(k), "`{k}` is not an atom of the input");
        }
    }
    for text in [plan.to_text(task), plan.to_dot(task)] {
        assert!(!text.contains("clause-holds"), "{text}");
    }
    // Read back, it is the same plan, and it verifies.
    let back = epicycle_plan::Plan::from_json(task, &json.to_string()).expect("reads back");
    assert_eq!(back, plan);
    verify(task, &back).expect("the plan read back verifies");
    // A file of the earlier form, with the bookkeeping literals among `known`, still reads.
    let mut old = json.clone();
    for node in old["nodes"].as_array_mut().expect("nodes") {
        if let Some(internal) = node.as_object_mut().and_then(|o| o.remove("internal")) {
            let known = node["known"].as_array_mut().expect("known");
            known.extend(internal.as_array().expect("a list").iter().cloned());
        }
    }
    assert!(
        old.to_string().contains("clause-holds"),
        "the old form had them in `known`"
    );
    let back = epicycle_plan::Plan::from_json(task, &old.to_string()).expect("reads back");
    assert_eq!(back, plan);
}

#[test]
fn a_oneof_of_conjunctions_is_part_of_the_initial_belief() {
    // Exactly one of `a ∧ ¬c` and `c ∧ ¬a`: sensing `a` tells which way to win. A world with
    // neither (which the constraint excludes) would make the problem unsolvable.
    let domain = "(define (domain d) (:requirements :strips)
  (:predicates (a) (c) (done))
  (:action sense-a :observe (a))
  (:action win-a :precondition (a) :effect (done))
  (:action win-c :precondition (c) :effect (done)))";
    let problem = "(define (problem p) (:domain d)
  (:init (oneof (and (a) (not (c))) (and (c) (not (a))))) (:goal (done)))";
    assert_eq!(solve_text(domain, problem), Some(Guarantee::Strong));
}

#[test]
fn no_plan_over_knowledge_states_proves_nothing_when_init_correlates_fluents() {
    // As above, with a nondeterministic action so that reasoning by cases does not apply: the
    // knowledge level cannot use the `oneof` of conjunctions, so its "no plan" is no proof.
    let domain = "(define (domain d) (:requirements :strips :non-deterministic)
  (:predicates (a) (c) (x) (done))
  (:action sense-a :observe (a))
  (:action toss :effect (oneof (x) (not (x))))
  (:action win-a :precondition (a) :effect (done))
  (:action win-c :precondition (c) :effect (done)))";
    let problem = "(define (problem p) (:domain d)
  (:init (oneof (and (a) (not (c))) (and (c) (not (a))))) (:goal (done)))";
    let loaded = epicycle_lang::load_str(domain, "d.pddl", problem, "p.pddl").expect("loads");
    let outcome = solve(&loaded.task, &SearchConfig::default()).outcome;
    assert!(
        !matches!(outcome, SolveOutcome::Unsolvable),
        "a plan exists (sense a, then win-a or win-c): {outcome:?}"
    );
}
