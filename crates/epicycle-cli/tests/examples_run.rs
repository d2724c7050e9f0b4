//! Every example under `examples/` runs on its own defaults (`run.toml` beside it) and reaches
//! the goal in at least 95 % of the episodes; a failure report says why and which flag to change.

use std::process::Output;
mod common;
use common::{epicycle, root};

/// The folders under `examples/` (one level of nesting, as in `examples/soccer/<role>`) that
/// hold a `domain.pddl` and a `problem.pddl`.
fn examples() -> Vec<String> {
    let mut out = Vec::new();
    let mut dirs = vec![root().join("examples")];
    while let Some(dir) = dirs.pop() {
        for entry in std::fs::read_dir(&dir).unwrap() {
            let path = entry.unwrap().path();
            if !path.is_dir() {
                continue;
            }
            if path.join("domain.pddl").is_file() && path.join("problem.pddl").is_file() {
                let rel = path.strip_prefix(root()).unwrap();
                out.push(rel.to_string_lossy().into_owned());
            } else {
                dirs.push(path);
            }
        }
    }
    out.sort();
    out
}

fn summary(o: &Output) -> serde_json::Value {
    let stdout = String::from_utf8_lossy(&o.stdout);
    let last = stdout.lines().last().unwrap_or("");
    serde_json::from_str(last).unwrap_or_else(|e| panic!("{e}: {last}"))
}

#[test]
fn every_example_reaches_the_goal_on_its_defaults() {
    let all = examples();
    assert!(all.len() >= 7, "{all:?}");
    for ex in &all {
        assert!(
            root().join(ex).join("run.toml").is_file(),
            "{ex} has no run.toml"
        );
        let o = epicycle(&[
            "run",
            &format!("{ex}/domain.pddl"),
            &format!("{ex}/problem.pddl"),
            "--format",
            "json",
        ]);
        assert_eq!(
            o.status.code(),
            Some(0),
            "{ex}: {}",
            String::from_utf8_lossy(&o.stderr)
        );
        let s = summary(&o);
        let episodes = s["episodes"].as_u64().unwrap();
        let goal = s["goal_reached"].as_u64().unwrap();
        // run.toml says 200; the built-in default is 100.
        assert_eq!(episodes, 200, "{ex}: run.toml was not read");
        assert!(
            goal * 100 >= episodes * 95,
            "{ex}: goal in {goal} of {episodes} episodes: {}",
            s["failure_reports"]
        );
    }
}

#[test]
fn flags_override_run_toml_and_a_loop_bound_says_which_flag_to_raise() {
    let (d, p) = (
        "examples/goalkeeper/domain.pddl",
        "examples/goalkeeper/problem.pddl",
    );
    // Without events the area never frees: every episode that senses it occupied loops.
    let o = epicycle(&["run", d, p, "--event-prob", "0", "--episodes", "40"]);
    assert_eq!(o.status.code(), Some(0));
    let text = String::from_utf8_lossy(&o.stdout);
    assert!(
        text.contains("settings from examples/goalkeeper/run.toml"),
        "{text}"
    );
    assert!(text.contains("40 episodes, event-prob 0,"), "{text}");
    assert!(text.contains("× loop-bound"), "{text}");
    assert!(
        text.contains("never exited") && text.contains("the world never changed"),
        "{text}"
    );
    assert!(
        text.contains("raise --event-prob (now 0) or --max-loops"),
        "{text}"
    );
    // --no-defaults: the built-in defaults (100 episodes).
    let o = epicycle(&["run", d, p, "--no-defaults", "--format", "json"]);
    assert_eq!(summary(&o)["episodes"], 100);
}

#[test]
fn a_bad_run_toml_is_an_input_error_with_its_location() {
    let dir = std::env::temp_dir().join(format!("epicycle-run-toml-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    for f in ["domain.pddl", "problem.pddl"] {
        std::fs::copy(root().join("examples/goalkeeper").join(f), dir.join(f)).unwrap();
    }
    std::fs::write(dir.join("run.toml"), "episodes = 10\nevent-prob = 2\n").unwrap();
    let d = dir.join("domain.pddl");
    let p = dir.join("problem.pddl");
    let o = epicycle(&["run", d.to_str().unwrap(), p.to_str().unwrap()]);
    assert_eq!(o.status.code(), Some(30));
    let err = String::from_utf8_lossy(&o.stderr);
    assert!(
        err.contains("`event-prob` must be a number between 0 and 1"),
        "{err}"
    );
    assert!(err.contains("run.toml:2:14"), "{err}");
    assert!(o.stdout.is_empty());
    std::fs::remove_dir_all(&dir).unwrap();
}
