//! `check_domain` (what `epicycle parse DOMAIN` runs) finds every domain-level mistake that
//! loading with a problem finds, with the same code, line and column (issue #14).

use epicycle_lang::{check_domain, load_str, parse_str, to_json, SourceMap};

const PROBLEM: &str =
    "(define (problem p) (:domain d) (:objects a b - place) (:init (at a)) (:goal (at b)))";

/// One domain per mistake, each otherwise well-formed.
fn domains() -> Vec<(&'static str, String)> {
    let base = |body: &str| {
        format!(
            "(define (domain d) (:requirements :typing :non-deterministic)
  (:types place)
  (:constants home - place)
  (:predicates (at ?p - place) (seen ?p - place))
  (:action move :parameters (?x ?y - place) :precondition (at ?x)
    :effect (and (not (at ?x)) (at ?y)))
  {body})"
        )
    };
    vec![
        ("unknown predicate", base("(:action a :parameters (?x - place) :effect (holding ?x))")),
        ("wrong arity", base("(:action a :parameters (?x - place) :effect (at ?x ?x))")),
        ("unbound variable", base("(:action a :parameters (?x - place) :effect (at ?z))")),
        ("duplicate action", base("(:action move :parameters (?x ?y - place) :effect (at ?x))")),
        ("undefined type", base("(:action a :parameters (?x - room) :effect (at ?x))")),
        ("oneof in a precondition", base("(:action a :parameters (?x - place) :precondition (oneof (at ?x) (seen ?x)) :effect (seen ?x))")),
        ("empty observation", base("(:action look :parameters (?x - place) :precondition (at ?x) :observe ())")),
        ("two mistakes", base("(:action a :parameters (?x - place) :effect (and (at ?q) (gone ?x)))")),
    ]
}

type Located = Vec<(String, Option<usize>, Option<usize>)>;

fn located(ds: &[epicycle_lang::Diagnostic], sources: &SourceMap, file: &str) -> Located {
    let mut out: Located = ds
        .iter()
        .filter(|d| d.is_error())
        .map(|d| to_json(d, sources))
        .filter(|j| j.file.as_deref() == Some(file))
        .map(|j| (j.code.to_string(), j.line, j.column))
        .collect();
    out.sort();
    out
}

#[test]
fn parse_alone_reports_the_domain_errors_that_ground_reports() {
    for (what, domain) in domains() {
        let err = load_str(&domain, "domain.pddl", PROBLEM, "problem.pddl").expect_err(what);
        let ground = located(&err.diagnostics, &err.sources, "domain.pddl");
        assert!(!ground.is_empty(), "{what}: loading finds it");

        let mut sources = SourceMap::new();
        let (ast, mut diagnostics) = parse_str(&mut sources, "domain.pddl", domain.as_bytes());
        check_domain(&ast.expect("a definition"), &mut diagnostics);
        let parse = located(&diagnostics, &sources, "domain.pddl");
        assert_eq!(parse, ground, "{what}");
    }
}

#[test]
fn a_correct_domain_checks_clean_even_with_objects_left_to_the_problem() {
    let domain = "(define (domain d) (:predicates (at ?p))
  (:action go :parameters (?p) :precondition (at start) :effect (at ?p)))";
    let mut sources = SourceMap::new();
    let (ast, mut diagnostics) = parse_str(&mut sources, "domain.pddl", domain.as_bytes());
    check_domain(&ast.expect("a definition"), &mut diagnostics);
    assert!(diagnostics.iter().all(|d| !d.is_error()), "{diagnostics:?}");
}
