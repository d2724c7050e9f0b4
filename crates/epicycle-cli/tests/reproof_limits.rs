//! An `unsolvable` answer whose re-proof cannot finish stays `unsolvable (not re-proved)`: the
//! re-proof ends itself before the run's limit, so the watchdog never turns a proved answer
//! into `timeout`. (Before: `--certify --time-limit 4` on this task exited 20.)

use std::path::PathBuf;
use std::process::Output;
mod common;
use common::epicycle;

/// No action adds the goal (the relaxation proves it at once), but 22 toggles make 4 million
/// reachable states for the re-proof, which prunes nothing.
fn toggles() -> (PathBuf, PathBuf) {
    let dir = std::env::temp_dir().join(format!("epicycle-reproof-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let n = 22;
    let preds: String = (0..n).map(|i| format!("(t{i}) ")).collect();
    let actions: String = (0..n)
        .map(|i| {
            format!(
                "(:action flip{i} :precondition (not (t{i})) :effect (t{i}))\n\
                 (:action flop{i} :precondition (t{i}) :effect (not (t{i})))\n"
            )
        })
        .collect();
    let (d, p) = (dir.join("domain.pddl"), dir.join("problem.pddl"));
    std::fs::write(
        &d,
        format!(
            "(define (domain toggles) (:requirements :strips :negative-preconditions)\n\
             (:predicates {preds}(g))\n{actions})"
        ),
    )
    .unwrap();
    std::fs::write(
        &p,
        "(define (problem p) (:domain toggles) (:init) (:goal (g)))",
    )
    .unwrap();
    (d, p)
}

fn summary(o: &Output) -> serde_json::Value {
    let err = String::from_utf8_lossy(&o.stderr);
    let line = err.lines().rev().find(|l| l.starts_with('{'));
    serde_json::from_str(line.unwrap_or_else(|| panic!("no JSON summary:\n{err}"))).unwrap()
}

#[test]
fn a_reproof_that_runs_out_leaves_the_answer_unsolvable() {
    let (d, p) = toggles();
    let (d, p) = (d.to_str().unwrap(), p.to_str().unwrap());
    for extra in [&["--certify"][..], &[]] {
        let mut args = vec!["solve", d, p, "--time-limit", "4", "--json-summary"];
        args.extend_from_slice(extra);
        let o = epicycle(&args);
        let s = summary(&o);
        assert_eq!(o.status.code(), Some(10), "{extra:?}: {s}");
        assert_eq!(s["outcome"], "unsolvable", "{s}");
        assert_eq!(s["certificate"]["reproved"], false, "{s}");
    }
}
