//! Every numeric flag of every subcommand, fed bad and random values: the answer is a usage
//! error naming the flag (exit 30) or a run (exit 0), never a panic (exit 32).

use proptest::prelude::*;
use std::process::{Command, Stdio};
use std::time::{Duration, Instant};
mod common;
use common::root;

const D: &str = "examples/goalkeeper/domain.pddl";
const P: &str = "examples/goalkeeper/problem.pddl";

/// Each numeric flag with the cheapest command line that reaches it.
fn flags() -> Vec<(Vec<&'static str>, &'static str)> {
    let load = |cmd: &'static str| vec![cmd, D, P];
    let mut out = Vec::new();
    for flag in ["--time-limit", "--memory-limit"] {
        out.push((load("solve"), flag));
        out.push((load("ground"), flag));
    }
    out.push((load("solve"), "--max-parallel"));
    for flag in [
        "--episodes",
        "--seed",
        "--fail-prob",
        "--event-prob",
        "--max-loops",
    ] {
        out.push((vec!["run", D, P, "--episodes", "2"], flag));
    }
    for flag in ["--robots", "--loss", "--duration", "--seed", "--kill"] {
        out.push((vec!["team", "--duration", "2"], flag));
    }
    for flag in ["--seed", "--port"] {
        out.push((vec!["sim", "--scenario", "nope"], flag));
    }
    out
}

/// Runs `epicycle ARGS FLAG VALUE`; `None` when it was still running after 30 s (a valid value
/// that asked for a long run: accepted, not a crash).
fn code(args: &[&str], flag: &str, value: &str) -> Option<(i32, String)> {
    let mut child = Command::new(env!("CARGO_BIN_EXE_epicycle"))
        .args(args)
        .arg(format!("{flag}={value}"))
        .current_dir(root())
        .stdout(Stdio::null())
        .stderr(Stdio::piped())
        .spawn()
        .unwrap();
    let start = Instant::now();
    loop {
        if let Some(status) = child.try_wait().unwrap() {
            let mut err = String::new();
            use std::io::Read;
            let _ = child.stderr.take().unwrap().read_to_string(&mut err);
            return Some((status.code().unwrap_or(-1), err));
        }
        if start.elapsed() > Duration::from_secs(30) {
            let _ = child.kill();
            let _ = child.wait();
            return None;
        }
        std::thread::sleep(Duration::from_millis(5));
    }
}

#[test]
fn hostile_values_are_usage_errors_that_name_the_flag() {
    for (args, flag) in flags() {
        for value in [
            "-1",
            "NaN",
            "inf",
            "-inf",
            "1e300",
            "",
            "x",
            "99999999999999999999",
        ] {
            // `--kill` takes ROBOT@SECONDS; the value is the time.
            let value = if flag == "--kill" {
                format!("1@{value}")
            } else {
                value.to_string()
            };
            let (code, err) = code(&args, flag, &value).expect("a bad value ends at once");
            assert_eq!(code, 30, "{args:?} {flag}={value}: {err}");
            assert!(err.contains(flag), "{flag}={value}: {err}");
            assert!(!err.contains("internal error"), "{flag}={value}: {err}");
        }
    }
}

fn value() -> impl Strategy<Value = String> {
    prop_oneof![
        // Numbers of every shape: signs, fractions, exponents, huge and tiny.
        r"[-+]?[0-9]{0,25}(\.[0-9]{0,6})?([eE][-+]?[0-9]{1,4})?",
        Just("NaN".to_string()),
        Just("inf".to_string()),
        Just("-0".to_string()),
        Just("0x1f".to_string()),
        // Anything at all.
        any::<String>().prop_filter("no NUL in arguments", |s| !s.contains('\0')),
    ]
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 48, failure_persistence: None, ..ProptestConfig::default() })]

    #[test]
    fn no_value_of_any_numeric_flag_crashes(which in 0usize..64, v in value()) {
        let all = flags();
        let (args, flag) = &all[which % all.len()];
        let v = if *flag == "--kill" { format!("1@{v}") } else { v };
        if let Some((code, err)) = code(args, flag, &v) {
            // sim --scenario nope: a valid value reaches the unknown scenario, exit 30 too. A
            // valid limit may be a tiny one: then the run stops at it (20, 21).
            let limit = *flag == "--time-limit" || *flag == "--memory-limit";
            let ok = code == 0 || code == 30 || (limit && (code == 20 || code == 21));
            prop_assert!(ok, "{args:?} {flag}={v:?}: exit {code}: {err}");
            prop_assert!(!err.contains("internal error"), "{flag}={v:?}: {err}");
        }
    }
}
