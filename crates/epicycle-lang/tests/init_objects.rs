//! A fact of `:init` that names an undeclared object (published FOND problems have them: miner's
//! roads to a column it never declares) is dropped with one warning W0008 at its place; the
//! same name anywhere that would change the worlds or the goal stays error E0202.

use epicycle_lang::{load_str, Code, Severity};

const DOMAIN: &str = "(define (domain d) (:types cell)
  (:predicates (at ?c - cell) (road ?a ?b - cell))
  (:action go :parameters (?a ?b - cell) :precondition (and (at ?a) (road ?a ?b))
    :effect (and (at ?b) (not (at ?a)))))";

fn problem(init: &str, goal: &str) -> String {
    format!("(define (problem p) (:domain d) (:objects c1 c2 - cell)\n(:init (at c1) {init})\n(:goal {goal}))")
}

#[test]
fn a_fact_naming_an_undeclared_object_is_dropped_with_one_warning() {
    let p = problem("(road c1 c2) (road c2 c3) (road c3 c4)", "(at c2)");
    let loaded = load_str(DOMAIN, "d.pddl", &p, "p.pddl").expect("loads");
    let warnings: Vec<_> = loaded
        .diagnostics
        .iter()
        .filter(|d| d.code == Code::UndeclaredInitObject)
        .collect();
    assert_eq!(
        warnings.len(),
        1,
        "one warning for the file, not one per fact"
    );
    assert_eq!(warnings[0].severity, Severity::Warning);
    let rendered = epicycle_lang::render(warnings[0], &loaded.sources);
    assert!(rendered.contains("p.pddl:2:38"), "{rendered}");
    assert!(rendered.contains("`c3` is not declared"), "{rendered}");
    // Only the declared road is an action: go c1 c2 (the dropped roads named c3, c4).
    let names: Vec<&str> = loaded
        .task
        .actions
        .iter()
        .map(|a| a.name.as_str())
        .collect();
    assert_eq!(names, ["(go c1 c2)"]);
}

#[test]
fn an_undeclared_object_in_the_goal_or_a_oneof_is_still_an_error() {
    for (init, goal) in [
        ("(road c1 c2)", "(at c3)"),
        ("(oneof (road c1 c2) (road c1 c3))", "(at c2)"),
        ("(unknown (road c1 c3))", "(at c2)"),
    ] {
        let p = problem(init, goal);
        let e = load_str(DOMAIN, "d.pddl", &p, "p.pddl").expect_err("must not load");
        assert!(
            e.diagnostics.iter().any(|d| d.code == Code::UnknownObject),
            "{init} / {goal}: {}",
            e.render()
        );
    }
}
