//! The conformance corpus (`tests/conformance/<family>/<case>/`): small domains, each with the
//! outcome and guarantee its `expected.toml` derives by reasoning (its `why`). Every case is
//! solved by the CLI as a user would, and every plan it returns is checked by `epicycle
//! verify`, the oracle. `python/tests/test_conformance.py` runs the same corpus through Python.

use epicycle_plan::vocab::OutcomeKind;
use epicycle_plan::Guarantee;
use serde::Deserialize;
use std::path::{Path, PathBuf};

mod common;

/// One case's `expected.toml`.
#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct Expected {
    /// Why the expectations hold, derived from the domain (never from the planner's output).
    why: String,
    /// The diagnostic code the input must be rejected with (`E0213`): then `solve` is empty
    /// and the case is only loaded (s7-constraints).
    error: Option<String>,
    #[serde(default)]
    solve: Vec<Run>,
}

/// One `epicycle solve` of the case and what it must answer.
#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct Run {
    /// `--guarantee` (default `auto`).
    #[serde(default = "auto")]
    request: String,
    /// `--max-parallel` (default 1).
    #[serde(default = "one")]
    max_parallel: u32,
    outcome: OutcomeKind,
    /// The guarantee the plan must claim (one, or a list of those accepted), when solved.
    guarantee: Option<OneOrMany>,
    /// Whether the by-cases search must have answered (`worlds` in the summary).
    by_cases: Option<bool>,
}

#[derive(Debug, Deserialize)]
#[serde(untagged)]
enum OneOrMany {
    One(Guarantee),
    Many(Vec<Guarantee>),
}

impl OneOrMany {
    fn accepts(&self, g: Guarantee) -> bool {
        match self {
            OneOrMany::One(one) => *one == g,
            OneOrMany::Many(many) => many.contains(&g),
        }
    }
}

fn auto() -> String {
    "auto".into()
}

fn one() -> u32 {
    1
}

/// The case folders, sorted.
fn cases() -> Vec<PathBuf> {
    let corpus = common::root().join("tests/conformance");
    let mut found = Vec::new();
    for family in std::fs::read_dir(&corpus).expect("tests/conformance exists") {
        let family = family.expect("entry").path();
        if !family.is_dir() {
            continue;
        }
        for case in std::fs::read_dir(&family).expect("a family folder") {
            let case = case.expect("entry").path();
            if case.join("expected.toml").is_file() {
                found.push(case);
            }
        }
    }
    found.sort();
    found
}

/// Solves `case` as `run` says; returns what disagrees with the expectation, if anything.
fn check(case: &Path, run: &Run) -> Result<(), String> {
    let (domain, problem) = (case.join("domain.pddl"), case.join("problem.pddl"));
    let plan_file = std::env::temp_dir().join(format!(
        "epicycle-conformance-{}-{}.json",
        std::process::id(),
        case.file_name().unwrap().to_string_lossy()
    ));
    let _ = std::fs::remove_file(&plan_file);
    let parallel = run.max_parallel.to_string();
    let args = [
        "solve",
        domain.to_str().unwrap(),
        problem.to_str().unwrap(),
        "--guarantee",
        &run.request,
        "--max-parallel",
        &parallel,
        "--time-limit",
        "60",
        "--json-summary",
        "--format",
        "json",
        "--out",
        plan_file.to_str().unwrap(),
    ];
    let out = common::epicycle(&args);
    let stderr = String::from_utf8_lossy(&out.stderr);
    let summary: serde_json::Value = stderr
        .lines()
        .rev()
        .find_map(|l| serde_json::from_str(l).ok())
        .ok_or_else(|| format!("no JSON summary on stderr:\n{stderr}"))?;
    let outcome: OutcomeKind = summary["outcome"]
        .as_str()
        .and_then(|s| s.parse().ok())
        .ok_or_else(|| format!("no outcome in {summary}"))?;
    if outcome != run.outcome {
        return Err(format!("answered {outcome}, expected {}", run.outcome));
    }
    let code = out.status.code();
    if code != Some(i32::from(outcome.exit_code().code())) {
        return Err(format!("{outcome} with exit code {code:?}"));
    }
    if let Some(by_cases) = run.by_cases {
        if summary["worlds"].is_null() == by_cases {
            return Err(format!("by_cases should be {by_cases}: {summary}"));
        }
    }
    let claimed = summary["guarantee"]
        .as_str()
        .map(|g| g.parse::<Guarantee>());
    match (outcome, claimed, &run.guarantee) {
        (OutcomeKind::Solved, Some(Ok(g)), Some(expected)) if expected.accepts(g) => {}
        (OutcomeKind::Solved, _, _) => {
            return Err(format!(
                "solved with guarantee {}, expected {:?}",
                summary["guarantee"], run.guarantee
            ))
        }
        _ => return Ok(()),
    }
    // The verifier is the oracle: the plan must have the guarantee it claims.
    let verified = common::epicycle(&[
        "verify",
        domain.to_str().unwrap(),
        problem.to_str().unwrap(),
        plan_file.to_str().unwrap(),
    ]);
    let _ = std::fs::remove_file(&plan_file);
    if !verified.status.success() {
        return Err(format!(
            "the plan does not verify: {}",
            String::from_utf8_lossy(&verified.stdout)
        ));
    }
    Ok(())
}

/// `epicycle solve` rejects the case's input with `code`, at a file, line and column, with
/// the input-error exit code.
fn check_error(case: &Path, code: &str) -> Result<(), String> {
    let (domain, problem) = (case.join("domain.pddl"), case.join("problem.pddl"));
    let out = common::epicycle(&["solve", domain.to_str().unwrap(), problem.to_str().unwrap()]);
    let stderr = String::from_utf8_lossy(&out.stderr);
    if out.status.code() != Some(30) {
        return Err(format!(
            "exit code {:?}, expected 30:\n{stderr}",
            out.status.code()
        ));
    }
    let located = stderr
        .lines()
        .any(|l| l.trim_start().starts_with("--> ") && l.matches(':').count() >= 2);
    if !stderr.contains(&format!("error[{code}]")) || !located {
        return Err(format!("no located error[{code}]:\n{stderr}"));
    }
    Ok(())
}

#[test]
fn every_case_of_the_corpus_gets_its_expected_answer() {
    let cases = cases();
    assert!(cases.len() >= 15, "only {} conformance cases", cases.len());
    let mut failures = Vec::new();
    let mut runs = 0;
    for case in &cases {
        let text = std::fs::read_to_string(case.join("expected.toml")).expect("readable");
        let expected: Expected = toml::from_str(&text)
            .unwrap_or_else(|e| panic!("{}/expected.toml: {e}", case.display()));
        assert!(
            !expected.why.trim().is_empty(),
            "{}: say why",
            case.display()
        );
        if let Some(code) = &expected.error {
            runs += 1;
            if let Err(e) = check_error(case, code) {
                failures.push(format!("{}: {e}", case.display()));
            }
        }
        for run in &expected.solve {
            runs += 1;
            if let Err(e) = check(case, run) {
                let name = case.strip_prefix(common::root().join("tests/conformance"));
                failures.push(format!(
                    "{} (--guarantee {} --max-parallel {}): {e}",
                    name.unwrap_or(case).display(),
                    run.request,
                    run.max_parallel
                ));
            }
        }
    }
    assert!(
        failures.is_empty(),
        "{} of {runs} conformance runs disagree:\n  {}",
        failures.len(),
        failures.join("\n  ")
    );
}

/// `epicycle run` without `--plan` plans first; when there is no plan it exits with the
/// outcome's own code. It used to exit 10 (`unsolvable`, a proof) for every outcome, so an
/// `incomplete` search was reported as proven impossible.
#[test]
fn run_without_a_plan_exits_with_its_outcome_code() {
    let case = common::root().join("tests/conformance/paper/rule-with-uncertainty");
    let out = common::epicycle(&[
        "run",
        case.join("domain.pddl").to_str().unwrap(),
        case.join("problem.pddl").to_str().unwrap(),
        "--episodes",
        "1",
    ]);
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert_eq!(
        out.status.code(),
        Some(i32::from(OutcomeKind::Incomplete.exit_code().code())),
        "{stderr}"
    );
    assert!(stderr.contains("no plan to run (incomplete)"), "{stderr}");
}
