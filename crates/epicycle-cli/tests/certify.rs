//! `solve` re-proves `unsolvable` answers; `verify --worlds` runs the independent checker.

use std::path::PathBuf;
use std::process::{Command, Output};

const ONE_WAY: &str = "(define (domain d) (:requirements :non-deterministic)
  (:predicates (at ?l) (road ?a ?b))
  (:action move :parameters (?a ?b) :precondition (and (at ?a) (road ?a ?b))
    :effect (and (not (at ?a)) (oneof (at ?b) (at l2)))))";
const ONE_WAY_P: &str = "(define (problem p) (:domain d) (:objects l1 l2 l3)
  (:init (at l1) (road l1 l3)) (:goal (at l3)))";

fn files(tag: &str, problem: &str) -> (PathBuf, PathBuf) {
    let dir = std::env::temp_dir().join(format!("epicycle-certify-{}-{tag}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let (d, p) = (dir.join("d.pddl"), dir.join("p.pddl"));
    std::fs::write(&d, ONE_WAY).unwrap();
    std::fs::write(&p, problem).unwrap();
    (d, p)
}

fn epicycle(args: &[&str], env: Option<&str>) -> Output {
    let mut c = Command::new(env!("CARGO_BIN_EXE_epicycle"));
    c.args(args);
    if let Some(k) = env {
        c.env(k, "1");
    }
    c.output().expect("runs")
}

fn summary(o: &Output) -> serde_json::Value {
    let err = String::from_utf8_lossy(&o.stderr);
    let line = err
        .lines()
        .rev()
        .find(|l| l.starts_with('{'))
        .expect("a JSON summary");
    serde_json::from_str(line).unwrap()
}

#[test]
fn unsolvable_is_reproved() {
    let (d, p) = files("reproved", ONE_WAY_P);
    let (d, p) = (d.to_str().unwrap(), p.to_str().unwrap());
    let o = epicycle(&["solve", d, p], None);
    assert_eq!(o.status.code(), Some(10));
    let err = String::from_utf8_lossy(&o.stderr);
    assert!(err.contains("unsolvable (re-proved, "), "{err}");
    let o = epicycle(&["solve", d, p, "--certify", "--json-summary"], None);
    assert_eq!(o.status.code(), Some(10));
    let s = summary(&o);
    assert_eq!(s["outcome"], "unsolvable");
    assert_eq!(s["certificate"]["reproved"], true);
    assert!(s["certificate"]["states"].as_u64().unwrap() >= 2);
}

#[test]
fn a_disagreement_is_an_internal_error() {
    // Solvable (strong cyclic); the test hook makes the search claim `unsolvable`.
    let (d, p) = files(
        "disagree",
        &ONE_WAY_P.replace("(road l1 l3)", "(road l1 l3) (road l2 l3)"),
    );
    let (d, p) = (d.to_str().unwrap(), p.to_str().unwrap());
    assert_eq!(epicycle(&["solve", d, p], None).status.code(), Some(0));
    let o = epicycle(&["solve", d, p], Some("EPICYCLE_TEST_CLAIM_UNSOLVABLE"));
    if !cfg!(debug_assertions) {
        return; // the hook exists only in builds with debug assertions
    }
    assert_eq!(o.status.code(), Some(32));
    let err = String::from_utf8_lossy(&o.stderr);
    assert!(err.contains("internal error"), "{err}");
    assert!(err.contains("found a strong-cyclic plan"), "{err}");
    assert!(o.stdout.is_empty(), "no answer is given");
}

#[test]
fn verify_worlds_checks_plans() {
    let (d, p) = files(
        "worlds",
        &ONE_WAY_P.replace("(road l1 l3)", "(road l1 l3) (road l2 l3)"),
    );
    let dir = d.parent().unwrap().to_path_buf();
    let plan = dir.join("plan.json");
    let (d, p, plan_s) = (
        d.to_str().unwrap(),
        p.to_str().unwrap(),
        plan.to_str().unwrap(),
    );
    let o = epicycle(&["solve", d, p, "--format", "json", "--out", plan_s], None);
    assert_eq!(o.status.code(), Some(0));
    let o = epicycle(&["verify", d, p, plan_s, "--worlds"], None);
    let out = String::from_utf8_lossy(&o.stdout);
    assert_eq!(o.status.code(), Some(0), "{out}");
    assert!(out.contains("valid in every world"), "{out}");
    // Drop every edge back to the sensing-free loop node: the failed move has no edge.
    let mut v: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(&plan).unwrap()).unwrap();
    for n in v["nodes"].as_array_mut().unwrap() {
        let id = n["id"].clone();
        n["edges"].as_array_mut().unwrap().retain(|e| e["to"] != id);
    }
    std::fs::write(&plan, v.to_string()).unwrap();
    let o = epicycle(
        &["verify", d, p, plan_s, "--worlds", "--format", "json"],
        None,
    );
    assert_eq!(o.status.code(), Some(1));
    let r: serde_json::Value = serde_json::from_slice(&o.stdout).unwrap();
    assert_eq!(r["valid"], false);
    assert_eq!(r["worlds_failing"], 1);
    assert!(r["first_failure"]["reason"]
        .as_str()
        .unwrap()
        .contains("no edge"));
}

#[test]
fn verify_worlds_says_unsupported() {
    let dir = std::env::temp_dir().join(format!("epicycle-certify-{}-unsup", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let (d, p, plan) = (
        dir.join("d.pddl"),
        dir.join("p.pddl"),
        dir.join("plan.json"),
    );
    std::fs::write(
        &d,
        "(define (domain u) (:predicates (p) (obs) (done))
      (:action look :parameters () :sensing-model (when (p) (obs)))
      (:action finish :parameters () :effect (done)))",
    )
    .unwrap();
    std::fs::write(
        &p,
        "(define (problem u1) (:domain u) (:init (unknown (p))) (:goal (done)))",
    )
    .unwrap();
    std::fs::write(&plan, r#"{"format": "epicycle-plan/1", "guarantee": "strong", "initial": 0, "nodes": [
        {"id": 0, "known": [], "actions": ["(finish)"], "goal": false, "edges": [{"to": 1, "observed": []}]},
        {"id": 1, "known": ["(done)"], "actions": [], "goal": true, "edges": []}]}"#).unwrap();
    let o = epicycle(
        &[
            "verify",
            d.to_str().unwrap(),
            p.to_str().unwrap(),
            plan.to_str().unwrap(),
            "--worlds",
        ],
        None,
    );
    assert_eq!(o.status.code(), Some(31));
    assert!(String::from_utf8_lossy(&o.stdout).starts_with("unsupported: "));
}

/// `--stats` ends with where the time and memory went, one line per stage in run order; an
/// `unsolvable` answer has a re-proof stage, and the stages add up to no more than the run.
#[test]
fn stats_split_the_run_by_stage() {
    let (d, p) = files("stages", ONE_WAY_P);
    let started = std::time::Instant::now();
    let o = epicycle(
        &["solve", d.to_str().unwrap(), p.to_str().unwrap(), "--stats"],
        None,
    );
    let wall = started.elapsed().as_secs_f64();
    assert_eq!(o.status.code(), Some(10));
    let err = String::from_utf8_lossy(&o.stderr);
    let stages: Vec<(&str, f64)> = err
        .lines()
        .filter_map(|l| l.strip_prefix("stage "))
        .map(|l| {
            let (name, rest) = l.split_once(": ").expect("stage NAME: …");
            let seconds = rest.split(' ').next().unwrap().parse().expect("seconds");
            assert!(rest.contains("peak resident"), "{l}");
            (name, seconds)
        })
        .collect();
    let names: Vec<&str> = stages.iter().map(|s| s.0).collect();
    assert_eq!(
        names,
        ["parse", "lower", "ground", "search", "re-proof", "output"],
        "{err}"
    );
    let total: f64 = stages.iter().map(|s| s.1).sum();
    assert!(total <= wall, "stages {total} s, run {wall} s");
}
