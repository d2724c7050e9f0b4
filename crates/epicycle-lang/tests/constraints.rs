//! `(:constraints …)`: `always` is read into the task's state constraints, a preference is a
//! warning, every other modal operator is an error with its file, line and column; and the
//! sections that would change what a plan must satisfy are errors, not ignored.

use epicycle_lang::{load_str, Code, Severity};

const PROBLEM: &str = "(define (problem x) (:domain d) (:objects a b) (:init) (:goal (p)))";

fn domain(constraints: &str) -> String {
    format!(
        "(define (domain d) (:predicates (p) (q ?x))\n{constraints}\n\
         (:action a :parameters (?x) :effect (and (p) (q ?x))))"
    )
}

/// The rendered errors, or panics if the files load.
fn errors(domain: &str, problem: &str) -> (Vec<Code>, String) {
    let e = load_str(domain, "d.pddl", problem, "p.pddl").expect_err("must not load");
    let codes = e
        .diagnostics
        .iter()
        .filter(|d| d.severity == Severity::Error)
        .map(|d| d.code)
        .collect();
    (codes, e.render())
}

#[test]
fn always_under_forall_and_and_becomes_one_constraint_per_instance() {
    let d = domain("(:constraints (and (forall (?x) (always (not (q ?x)))) (always (p))))");
    let loaded = load_str(&d, "d.pddl", PROBLEM, "p.pddl").expect("loads");
    let names: Vec<&str> = loaded
        .task
        .constraints
        .iter()
        .map(|c| c.name.as_str())
        .collect();
    assert_eq!(names, ["(not (q a))", "(not (q b))", "(p)"]);
}

#[test]
fn a_problem_may_declare_constraints_too() {
    let d = domain("");
    let p = "(define (problem x) (:domain d) (:objects a b) (:init)
      (:goal (p)) (:constraints (always (imply (p) (not (q a))))))";
    let loaded = load_str(&d, "d.pddl", p, "p.pddl").expect("loads");
    assert_eq!(loaded.task.constraints.len(), 1);
    assert_eq!(
        loaded.task.constraints[0].name,
        "(or (not (p)) (not (q a)))"
    );
}

#[test]
fn a_preference_is_soft_and_ignored_with_a_warning() {
    let d = domain("(:constraints (and (preference p1 (always (p))) (always (not (q a)))))");
    let loaded = load_str(&d, "d.pddl", PROBLEM, "p.pddl").expect("loads");
    assert_eq!(loaded.task.constraints.len(), 1);
    assert!(loaded
        .diagnostics
        .iter()
        .any(|w| w.code == Code::IgnoredConstruct && w.message.contains("preference")));
}

#[test]
fn other_modal_operators_are_errors_with_their_location() {
    for (op, text) in [
        ("sometime", "(sometime (p))"),
        ("at-most-once", "(at-most-once (p))"),
        ("sometime-before", "(sometime-before (p) (q a))"),
        ("sometime-after", "(sometime-after (p) (q a))"),
        ("within", "(within 3 (p))"),
        ("at", "(at end (p))"),
    ] {
        let d = domain(&format!("(:constraints (and (always (p)) {text}))"));
        let (codes, rendered) = errors(&d, PROBLEM);
        assert_eq!(codes, [Code::UnsupportedConstruct], "{rendered}");
        // Line 2, the column of the operator's name.
        let column = "(:constraints (and (always (p)) (".len() + 1;
        assert!(
            rendered.contains(&format!("d.pddl:2:{column}")),
            "{op}: {rendered}"
        );
        assert!(
            rendered.contains(&format!("`{op}` is not supported")),
            "{rendered}"
        );
    }
}

#[test]
fn sections_that_change_the_plans_are_errors() {
    for (section, text) in [
        (":derived", "(:derived (p) (q a))"),
        (
            ":durative-action",
            "(:durative-action m :parameters () :duration (= ?duration 1))",
        ),
        (":timeless", "(:timeless (p))"),
    ] {
        let d = domain(text);
        let (codes, rendered) = errors(&d, PROBLEM);
        assert_eq!(codes, [Code::UnsupportedConstruct], "{section}: {rendered}");
        assert!(rendered.contains("d.pddl:2:1"), "{section}: {rendered}");
    }
    let p = "(define (problem x) (:domain d) (:objects a b) (:init) (:goal (p)) (:situation s))";
    let (codes, rendered) = errors(&domain(""), p);
    assert_eq!(codes, [Code::UnsupportedConstruct], "{rendered}");
}

#[test]
fn a_numeric_comparison_in_a_precondition_is_an_error() {
    let d = "(define (domain d) (:predicates (p)) (:functions (fuel))
      (:action a :precondition (>= (fuel) 1) :effect (p)))";
    let (codes, rendered) = errors(d, "(define (problem x) (:domain d) (:init) (:goal (p)))");
    assert_eq!(codes, [Code::UnsupportedConstruct], "{rendered}");
    assert!(rendered.contains("d.pddl:2:32"), "{rendered}");
}

#[test]
fn costs_functions_and_metrics_stay_warnings() {
    let d = "(define (domain d) (:requirements :action-costs) (:predicates (p))
      (:functions (total-cost)) (:action a :effect (and (p) (increase (total-cost) 1))))";
    let p = "(define (problem x) (:domain d) (:init (= (total-cost) 0)) (:goal (p))
      (:metric minimize (total-cost)))";
    let loaded = load_str(d, "d.pddl", p, "p.pddl").expect("loads");
    let ignored = loaded
        .diagnostics
        .iter()
        .filter(|w| w.code == Code::IgnoredConstruct)
        .count();
    assert!(ignored >= 2, "{:?}", loaded.diagnostics);
}

/// The K-replanner grammar's problem-level `:constants` declare objects. They used to be read
/// and ignored with a warning, which left their type empty: medpks' multi-valued problems
/// grounded to 2 fluents instead of 12 and were answered `incomplete`.
#[test]
fn problem_constants_are_objects() {
    let d = "(define (domain m) (:types illness) (:predicates (ill ?i - illness) (done))
      (:action cure :parameters (?i - illness) :precondition (ill ?i) :effect (done)))";
    let p = "(define (problem x) (:domain m) (:constants i1 i2 - illness)
      (:init (oneof (ill i1) (ill i2))) (:goal (done)))";
    let loaded = load_str(d, "d.pddl", p, "p.pddl").unwrap_or_else(|e| panic!("{}", e.render()));
    assert_eq!(loaded.task.actions.len(), 2);
    assert!(loaded.diagnostics.is_empty(), "{:?}", loaded.diagnostics);
}
