//! Loading within a budget: a budget that ran out stops the stage it is in, says which, and
//! leaves an unlimited load unchanged.

use epicycle_lang::{load_with_budget, Stage};
use epicycle_task::{Budget, Exhausted};
use std::path::Path;
use std::time::{Duration, Instant};

fn write(dir: &Path, name: &str, text: &str) -> std::path::PathBuf {
    let p = dir.join(name);
    std::fs::write(&p, text).unwrap();
    p
}

fn dir(name: &str) -> std::path::PathBuf {
    let d = std::env::temp_dir().join(format!(
        "epicycle-lang-budget-{}-{name}",
        std::process::id()
    ));
    std::fs::create_dir_all(&d).unwrap();
    d
}

/// Grounding that never ends: five free parameters over 40 objects, all reachable.
fn slow(d: &Path) -> (std::path::PathBuf, std::path::PathBuf) {
    let domain = write(
        d,
        "d.pddl",
        "(define (domain slow) (:predicates (done ?a ?b ?c ?d ?e))
          (:action mark :parameters (?a ?b ?c ?d ?e) :precondition (and) :effect (done ?a ?b ?c ?d ?e)))",
    );
    let objects: Vec<String> = (0..40).map(|i| format!("o{i}")).collect();
    let problem = write(
        d,
        "p.pddl",
        &format!(
            "(define (problem p) (:domain slow) (:objects {}) (:init) (:goal (done o1 o2 o3 o4 o5)))",
            objects.join(" ")
        ),
    );
    (domain, problem)
}

#[test]
fn a_spent_budget_stops_before_lowering() {
    let d = dir("spent");
    let (domain, problem) = slow(&d);
    let budget = Budget::unlimited().with_time_limit(Duration::ZERO);
    let e = load_with_budget(&domain, &problem, &budget).unwrap_err();
    let s = e.stopped.expect("stopped");
    assert_eq!((s.reason, s.stage), (Exhausted::Time, Stage::Parse));
}

#[test]
fn grounding_stops_within_its_deadline_and_says_how_far_it_got() {
    let d = dir("deadline");
    let (domain, problem) = slow(&d);
    let start = Instant::now();
    let budget = Budget::unlimited().with_time_limit(Duration::from_millis(300));
    let e = load_with_budget(&domain, &problem, &budget).unwrap_err();
    let s = e.stopped.expect("stopped");
    assert_eq!((s.reason, s.stage), (Exhausted::Time, Stage::Ground));
    assert!(s.steps > 0, "{s:?}");
    // 102 million bindings unlimited; the stop is prompt (freeing what was built included).
    assert!(
        start.elapsed() < Duration::from_secs(3),
        "{:?}",
        start.elapsed()
    );
    assert!(!epicycle_lang::has_errors(&e.diagnostics));
}

#[test]
fn a_cancelled_budget_stops_grounding() {
    let d = dir("cancel");
    let (domain, problem) = slow(&d);
    let budget = Budget::unlimited();
    let canceller = budget.clone();
    let t = std::thread::spawn(move || {
        std::thread::sleep(Duration::from_millis(200));
        canceller.cancel();
    });
    let e = load_with_budget(&domain, &problem, &budget).unwrap_err();
    t.join().unwrap();
    assert_eq!(e.stopped.map(|s| s.reason), Some(Exhausted::Cancelled));
}

#[test]
fn an_unlimited_budget_loads_as_before() {
    let root = Path::new(env!("CARGO_MANIFEST_DIR")).join("../../examples/goalkeeper");
    let a = epicycle_lang::load(&root.join("domain.pddl"), &root.join("problem.pddl")).unwrap();
    let b = load_with_budget(
        &root.join("domain.pddl"),
        &root.join("problem.pddl"),
        &Budget::unlimited().with_time_limit(Duration::from_secs(600)),
    )
    .unwrap();
    assert_eq!(a.task.actions.len(), b.task.actions.len());
    assert_eq!(a.task.fluents.len(), b.task.fluents.len());
}
