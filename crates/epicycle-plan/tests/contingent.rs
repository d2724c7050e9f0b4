//! The depth-first AND-OR search with regressed solved states, on contingent doors (the CLG
//! benchmark): a grid whose even rows have one open door each, at a place the robot learns only
//! by sensing the doors next to it.

use epicycle_plan::{solve, verify, Guarantee, Plan, SearchConfig, SolveOutcome};
use epicycle_task::Task;

const DOMAIN: &str = "
(define (domain doors)
  (:requirements :strips :typing)
  (:types pos)
  (:predicates (adj ?i ?j) (at ?i) (opened ?i))
  (:action sense-door
    :parameters (?i - pos ?j - pos)
    :precondition (and (at ?i) (adj ?i ?j))
    :observe (opened ?j))
  (:action move
    :parameters (?i - pos ?j - pos)
    :precondition (and (adj ?i ?j) (at ?i) (opened ?j))
    :effect (and (not (at ?i)) (at ?j))))";

/// The CLG generator's problem of side `n` (odd): start in the middle of the first row, goal in
/// the middle of the last.
fn problem(n: usize) -> String {
    let p = |r: usize, c: usize| format!("p{r}-{c}");
    let mut objects = String::new();
    let mut init = format!("(at {})", p(1, n.div_ceil(2)));
    for r in 1..=n {
        for c in 1..=n {
            objects += &format!(" {}", p(r, c));
            if r < n {
                init += &format!(
                    " (adj {} {}) (adj {} {})",
                    p(r, c),
                    p(r + 1, c),
                    p(r + 1, c),
                    p(r, c)
                );
            }
            if c < n {
                init += &format!(
                    " (adj {} {}) (adj {} {})",
                    p(r, c),
                    p(r, c + 1),
                    p(r, c + 1),
                    p(r, c)
                );
            }
        }
        if r % 2 == 1 {
            for c in 1..=n {
                init += &format!(" (opened {})", p(r, c));
            }
        } else {
            init += " (oneof";
            for c in 1..=n {
                init += &format!(" (opened {})", p(r, c));
            }
            init += ")";
        }
    }
    format!(
        "(define (problem doors-{n}) (:domain doors) (:objects {objects} - pos)
           (:init (and {init})) (:goal (at {})))",
        p(n, n.div_ceil(2))
    )
}

fn doors(n: usize) -> Task {
    epicycle_lang::load_str(DOMAIN, "d.pddl", &problem(n), "p.pddl")
        .expect("doors loads")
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

#[test]
fn solved_states_are_reused_across_what_was_sensed_before() {
    let task = doors(7);
    let partial = plan(&task, true);
    let full = plan(&task, false);
    for p in [&partial, &full] {
        assert_eq!(p.guarantee, Guarantee::Strong);
        assert_eq!(
            verify(&task, p).expect("verifies").strongest,
            Guarantee::Strong
        );
    }
    // The full-state plan has a branch per combination of open doors (7^3 of them); the
    // regressed one has a few nodes per place and row.
    assert!(
        partial.nodes.len() * 10 < full.nodes.len(),
        "{} partial nodes, {} full",
        partial.nodes.len(),
        full.nodes.len()
    );
}

#[test]
fn nodes_past_a_row_forget_its_doors() {
    let task = doors(7);
    let plan = plan(&task, true);
    let name = |l: epicycle_task::Literal| task.fluents[l.fluent.index()].name.clone();
    let mut past_row_two = 0;
    for node in &plan.nodes {
        let names: Vec<String> = node.state.literals().map(name).collect();
        let row_of = |prefix: &str| {
            names.iter().find_map(|n| {
                n.strip_prefix(prefix)
                    .and_then(|rest| rest.split('-').next())
                    .and_then(|r| r.parse::<usize>().ok())
            })
        };
        let Some(row) = row_of("(at p") else {
            continue;
        };
        if row >= 3 {
            past_row_two += 1;
            assert!(
                !names.iter().any(|n| n.starts_with("(opened p2-")),
                "a node in row {row} knows row 2's doors: {names:?}"
            );
        }
    }
    assert!(past_row_two > 0);
}

#[test]
fn the_door_left_unsensed_is_known_open_by_the_constraint() {
    // When all but two doors of a row are known closed, sensing one more tells where the open
    // door is either way: the node that senses it must keep the closed doors it knows (the
    // regression alone drops them, as no step needs them), or its closed outcome would not know
    // that the last door is open.
    let task = doors(5);
    let plan = plan(&task, true);
    verify(&task, &plan).expect("verifies");
    let row_two = |l: &epicycle_task::Literal| {
        task.fluents[l.fluent.index()]
            .name
            .starts_with("(opened p2-")
    };
    let last_sense = plan.nodes.iter().any(|node| {
        let senses_row_two = node.step.iter().any(|&a| {
            let action = task.action(a);
            action.name.starts_with("(sense-door") && action.name.contains(" p2-")
        });
        let closed = node
            .state
            .literals()
            .filter(|l| !l.positive && row_two(l))
            .count();
        senses_row_two && closed == 3
    });
    assert!(
        last_sense,
        "no node senses a door of row 2 knowing three closed"
    );
}

#[test]
fn no_plan_for_an_approximated_sensing_model_is_no_proof() {
    // The observation `(free)` holds where `(at a)` does; the approximation observes `(at a)`
    // instead, and never learns `(free)`.
    let domain = "
    (define (domain mv) (:requirements :strips :typing)
      (:types pos) (:constants a b - pos)
      (:predicates (at ?p - pos) (free) (done))
      (:variable position (forall (?p - pos) (at ?p)))
      (:obs-variable s (free))
      (:default-sensing-model (when (at a) (free)))
      (:action look :effect (and))
      (:action go :precondition (free) :effect (done)))";
    let problem = "(define (problem p) (:domain mv) (:init) (:goal (done)))";
    let loaded = epicycle_lang::load_str(domain, "d.pddl", problem, "p.pddl").expect("loads");
    assert!(loaded.diagnostics.iter().any(|d| d.code.id() == "W0004"));
    assert!(loaded.task.approximate);
    let outcome = solve(&loaded.task, &SearchConfig::default()).outcome;
    assert!(matches!(outcome, SolveOutcome::Incomplete), "{outcome:?}");
}
