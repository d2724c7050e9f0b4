//! `solve --stats` splits the run by stage (parse, lower, ground, search, …) and the search by
//! engine, in run order, and `--json-summary` gives both as lists.

use std::path::PathBuf;
use std::process::{Command, Output};
use std::time::Instant;

fn reference(domain: &str, file: &str) -> String {
    PathBuf::from(env!("CARGO_MANIFEST_DIR"))
        .join("../../benchmarks/suites/ref/fond")
        .join(domain)
        .join(file)
        .to_string_lossy()
        .into_owned()
}

fn epicycle(args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_epicycle"))
        .args(args)
        .output()
        .expect("runs")
}

/// The `stage NAME: SECONDS s, …` lines, and the `  engine NAME: SECONDS s, END, …` lines with
/// the stage they follow.
#[allow(clippy::type_complexity)]
fn split(err: &str) -> (Vec<(String, f64)>, Vec<(String, String, f64, String)>) {
    let seconds = |rest: &str| -> f64 { rest.split(' ').next().unwrap().parse().unwrap() };
    let (mut stages, mut engines) = (Vec::new(), Vec::new());
    for line in err.lines() {
        if let Some(l) = line.strip_prefix("stage ") {
            let (name, rest) = l.split_once(": ").expect("stage NAME: …");
            assert!(rest.contains("peak resident"), "{line}");
            stages.push((name.to_string(), seconds(rest)));
        } else if let Some(l) = line.strip_prefix("  engine ") {
            let (name, rest) = l.split_once(": ").expect("engine NAME: …");
            let end = rest.split(", ").nth(1).expect("an end").to_string();
            let after = stages.last().map(|s: &(String, f64)| s.0.clone());
            engines.push((
                name.to_string(),
                end,
                seconds(rest),
                after.unwrap_or_default(),
            ));
        }
    }
    (stages, engines)
}

/// A FOND instance at the edge of a 4 s limit (solved or not depending on the machine): the
/// engine's line agrees with the outcome; the stages add up to no more than the run, the
/// engines to no more than the search.
#[test]
fn the_search_is_split_by_engine_in_run_order() {
    let (d, p) = (
        reference("first-responders-new", "domain-fixed.pddl"),
        reference("first-responders-new", "p_28_30.pddl"),
    );
    let started = Instant::now();
    let o = epicycle(&[
        "solve",
        &d,
        &p,
        "--time-limit",
        "4",
        "--stats",
        "--json-summary",
    ]);
    let wall = started.elapsed().as_secs_f64();
    let err = String::from_utf8_lossy(&o.stderr);
    let (stages, engines) = split(&err);
    let names: Vec<&str> = stages.iter().map(|s| s.0.as_str()).collect();
    assert_eq!(
        names,
        ["parse", "lower", "ground", "search", "output"],
        "{err}"
    );
    let total: f64 = stages.iter().map(|s| s.1).sum();
    assert!(total <= wall, "stages {total} s, run {wall} s\n{err}");
    let engine_names: Vec<&str> = engines.iter().map(|e| e.0.as_str()).collect();
    assert_eq!(engine_names, ["partial-policy"], "{err}");
    // Solved or not within the limit depends on the machine: the engine's end must agree
    // with the search's outcome either way. A plan found at the edge of the limit is still
    // the engine's answer, though the run then writes none and exits 20 (stage `output`).
    // Read as JSON: the summary's `stages` list names `output` on every run, so a substring
    // test for the stopping stage matched a timeout in search too.
    let summary: serde_json::Value =
        serde_json::from_str(err.lines().find(|l| l.starts_with('{')).expect("a summary"))
            .expect("the summary is JSON");
    let found = summary["outcome"] == "solved" || summary["stage"] == "output";
    let outcome = if o.status.code() == Some(0) || found {
        "answered"
    } else {
        "out-of-budget"
    };
    assert_eq!(engines[0].1, outcome, "{err}");
    assert!(engines.iter().all(|e| e.3 == "search"), "{err}");
    let searched: f64 = engines.iter().map(|e| e.2).sum();
    assert!(searched <= stages[3].1 + 0.002, "{err}");

    let line = err.lines().find(|l| l.starts_with('{')).expect("a summary");
    let v: serde_json::Value = serde_json::from_str(line).unwrap();
    let listed: Vec<&str> = v["engines"]
        .as_array()
        .expect("a list")
        .iter()
        .map(|e| e["engine"].as_str().unwrap())
        .collect();
    assert_eq!(listed, engine_names, "{v}");
    assert_eq!(v["engines"][0]["end"], outcome, "{v}");
    let stage_list: Vec<&str> = v["stages"]
        .as_array()
        .expect("a list")
        .iter()
        .map(|s| s["stage"].as_str().unwrap())
        .collect();
    assert_eq!(
        stage_list,
        ["parse", "lower", "ground", "search", "output"],
        "{v}"
    );
}

/// A quick FOND instance: one engine, which answered.
#[test]
fn one_engine_that_answered() {
    let (d, p) = (
        reference("triangle-tireworld", "domain.pddl"),
        reference("triangle-tireworld", "p1.pddl"),
    );
    let o = epicycle(&["solve", &d, &p, "--stats"]);
    assert_eq!(o.status.code(), Some(0));
    let err = String::from_utf8_lossy(&o.stderr);
    let (_, engines) = split(&err);
    assert_eq!(engines.len(), 1, "{err}");
    assert_eq!(
        (engines[0].0.as_str(), engines[0].1.as_str()),
        ("partial-policy", "answered"),
        "{err}"
    );
}
