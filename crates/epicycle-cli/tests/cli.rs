//! End-to-end tests of the `epicycle` binary: exit codes, plan files, the verifier.

use std::path::PathBuf;
use std::process::{Command, Output};
mod common;
use common::{epicycle, skip};

fn example(name: &str) -> (String, String) {
    (
        format!("examples/{name}/domain.pddl"),
        format!("examples/{name}/problem.pddl"),
    )
}

fn solve_json(name: &str, extra: &[&str]) -> (Output, serde_json::Value) {
    let (d, p) = example(name);
    let dir = tempdir();
    let out = dir.join("plan.json");
    let mut args = vec![
        "solve",
        &d,
        &p,
        "--format",
        "json",
        "--out",
        out.to_str().unwrap(),
    ];
    args.extend_from_slice(extra);
    let o = epicycle(&args);
    let plan = std::fs::read_to_string(&out)
        .map(|t| serde_json::from_str(&t).unwrap())
        .unwrap_or_default();
    (o, plan)
}

fn tempdir() -> PathBuf {
    let dir = std::env::temp_dir().join(format!(
        "epicycle-cli-test-{}-{:?}",
        std::process::id(),
        std::thread::current().id()
    ));
    std::fs::create_dir_all(&dir).unwrap();
    dir
}

#[test]
fn examples_have_their_expected_guarantees() {
    for (name, guarantee) in [
        ("goalkeeper", "strong-cyclic"),
        ("office", "strong-cyclic"),
        ("diagnosis", "strong"),
    ] {
        let (o, plan) = solve_json(name, &[]);
        assert_eq!(
            o.status.code(),
            Some(0),
            "{name}: {}",
            String::from_utf8_lossy(&o.stderr)
        );
        assert_eq!(plan["guarantee"], guarantee, "{name}");
    }
}

#[test]
fn solved_plans_pass_the_verifier_and_a_broken_one_does_not() {
    let (d, p) = example("goalkeeper");
    let (_, mut plan) = solve_json("goalkeeper", &[]);
    let dir = tempdir();
    let file = dir.join("good.json");
    std::fs::write(&file, plan.to_string()).unwrap();
    let o = epicycle(&["verify", &d, &p, file.to_str().unwrap()]);
    assert_eq!(
        o.status.code(),
        Some(0),
        "{}",
        String::from_utf8_lossy(&o.stdout)
    );
    assert!(String::from_utf8_lossy(&o.stdout).contains("valid: strong-cyclic"));
    // Claim it is strong: it has a loop, so the verifier must say no (exit 1).
    plan["guarantee"] = "strong".into();
    let bad = dir.join("bad.json");
    std::fs::write(&bad, plan.to_string()).unwrap();
    let o = epicycle(&["verify", &d, &p, bad.to_str().unwrap()]);
    assert_eq!(o.status.code(), Some(1));
    assert!(
        String::from_utf8_lossy(&o.stdout).contains("cycle"),
        "{}",
        String::from_utf8_lossy(&o.stdout)
    );
}

#[test]
fn asking_for_a_strong_plan_where_none_exists_exits_10() {
    let (o, _) = solve_json("goalkeeper", &["--guarantee", "strong"]);
    assert_eq!(
        o.status.code(),
        Some(10),
        "{}",
        String::from_utf8_lossy(&o.stderr)
    );
}

#[test]
fn bad_input_exits_30_with_a_located_error_and_writes_no_plan() {
    let dir = tempdir();
    let bad = dir.join("bad-domain.pddl");
    std::fs::write(
        &bad,
        "(define (domain d)\n  (:predicates (p))\n  (:action a :parameters () :effect (q)))\n",
    )
    .unwrap();
    let (_, p) = example("goalkeeper");
    let out = dir.join("never.json");
    let o = epicycle(&[
        "solve",
        bad.to_str().unwrap(),
        &p,
        "--format",
        "json",
        "--out",
        out.to_str().unwrap(),
    ]);
    assert_eq!(o.status.code(), Some(30));
    let err = String::from_utf8_lossy(&o.stderr);
    assert!(err.contains("bad-domain.pddl:3:"), "{err}");
    assert!(!out.exists());
}

#[test]
fn text_output_reads_as_a_program_with_the_sensing_loop() {
    let (d, p) = example("goalkeeper");
    let o = epicycle(&["solve", &d, &p]);
    let text = String::from_utf8_lossy(&o.stdout);
    assert!(text.contains("1: (sense-free-area r2)"), "{text}");
    assert!(text.contains("if (area-free) goto 2"), "{text}");
    assert!(text.contains("else goto 1"), "{text}");
}

#[test]
fn svg_needs_graphviz_and_says_so_when_missing() {
    let (d, p) = example("goalkeeper");
    let o = epicycle(&["solve", &d, &p, "--format", "svg"]);
    let has_dot = Command::new("dot").arg("-V").output().is_ok();
    if has_dot {
        assert_eq!(o.status.code(), Some(0));
        assert!(String::from_utf8_lossy(&o.stdout).contains("<svg"));
    } else {
        assert_eq!(o.status.code(), Some(31));
        assert!(String::from_utf8_lossy(&o.stderr).contains("Graphviz"));
        skip(
            "graphviz",
            "Graphviz `dot` not found: the SVG itself was not checked (apt-get install -y graphviz)",
        );
    }
}

#[test]
fn ground_prints_counts_as_json() {
    let (d, p) = example("goalkeeper");
    let o = epicycle(&["ground", &d, &p, "--format", "json"]);
    assert_eq!(o.status.code(), Some(0));
    let v: serde_json::Value = serde_json::from_slice(&o.stdout).unwrap();
    assert_eq!(v["sensing_actions"], 1);
    assert_eq!(v["events"], 2);
}

#[test]
fn demo_runs() {
    let o = epicycle(&["demo"]);
    assert_eq!(
        o.status.code(),
        Some(0),
        "{}",
        String::from_utf8_lossy(&o.stderr)
    );
    assert!(String::from_utf8_lossy(&o.stdout).contains("verified: strong-cyclic"));
}

#[test]
fn a_plan_by_cases_is_solved_written_and_verified_in_every_world() {
    let dir = tempdir();
    let (d, p) = (dir.join("d.pddl"), dir.join("p.pddl"));
    std::fs::write(
        &d,
        "(define (domain medpks3)
           (:constants i0 i1 i2 i3 s1 s2 s3)
           (:predicates (stain ?s) (ill ?i))
           (:action inspect-stain :parameters (?s) :observe (stain ?s))
           (:action medicate1 :precondition (ill i1) :effect (ill i0))
           (:action medicate2 :precondition (ill i2) :effect (ill i0))
           (:action medicate3 :precondition (ill i3) :effect (ill i0))
           (:action do-stain :effect (and (when (ill i1) (stain s1)) (when (ill i2) (stain s2))
                                          (when (ill i3) (stain s3)))))",
    )
    .unwrap();
    std::fs::write(
        &p,
        "(define (problem p) (:domain medpks3)
           (:init (oneof (ill i0) (ill i1) (ill i2) (ill i3))) (:goal (ill i0)))",
    )
    .unwrap();
    let (d, p) = (d.to_str().unwrap(), p.to_str().unwrap());
    let out = dir.join("plan.json");
    let o = epicycle(&[
        "solve",
        d,
        p,
        "--format",
        "json",
        "--out",
        out.to_str().unwrap(),
        "--json-summary",
    ]);
    let stderr = String::from_utf8_lossy(&o.stderr);
    assert_eq!(o.status.code(), Some(0), "{stderr}");
    let summary: serde_json::Value = stderr
        .lines()
        .find(|l| l.starts_with('{'))
        .map(|l| serde_json::from_str(l).unwrap())
        .expect("a JSON summary");
    assert_eq!(summary["worlds"], 4, "{summary}");
    let mut plan: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(&out).unwrap()).unwrap();
    assert_eq!(plan["reasoning"], "cases");
    let o = epicycle(&["verify", d, p, out.to_str().unwrap()]);
    let stdout = String::from_utf8_lossy(&o.stdout);
    assert_eq!(o.status.code(), Some(0), "{stdout}");
    assert!(
        stdout.contains("by cases") && stdout.contains("4 initial worlds"),
        "{stdout}"
    );
    // Drop one branch of a sensing node: the worlds that take it have no edge.
    let nodes = plan["nodes"].as_array_mut().unwrap();
    let branch = nodes
        .iter_mut()
        .find(|n| n["edges"].as_array().unwrap().len() == 2)
        .expect("a sensing node");
    branch["edges"].as_array_mut().unwrap().pop();
    let bad = dir.join("bad.json");
    std::fs::write(&bad, plan.to_string()).unwrap();
    let o = epicycle(&["verify", d, p, bad.to_str().unwrap()]);
    let stdout = String::from_utf8_lossy(&o.stdout);
    assert_eq!(o.status.code(), Some(1), "{stdout}");
    assert!(stdout.contains("in the initial world"), "{stdout}");
}
