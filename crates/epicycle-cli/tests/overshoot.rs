//! A run ends on time by its own budget checks, not by the watchdog, where a step of the search
//! used to run for seconds between two checks (issue #16; `benchmarks/results/limits-overshoot.md`).

#[path = "../../epicycle-lang/tests/common/bench.rs"]
mod bench;
mod common;
use common::root;
use std::process::Command;

/// The CPU time (user and system, clock ticks of 10 ms) of this process's reaped children.
fn children_cpu_seconds() -> f64 {
    let stat = std::fs::read_to_string("/proc/self/stat").expect("Linux");
    let rest = &stat[stat.rfind(')').unwrap() + 1..];
    let fields: Vec<u64> = rest
        .split_whitespace()
        .skip(13)
        .take(2)
        .map(|f| f.parse().unwrap())
        .collect();
    (fields[0] + fields[1]) as f64 / 100.0
}

/// st_mapfdu p17: the dead-end generalisation runs one relaxed exploration per literal of a
/// wide state, seconds in all. It did not look at the budget, and the watchdog ended the run
/// 0.4 s past the limit with no statistics.
#[test]
fn a_long_dead_end_generalisation_stops_at_the_limit() {
    if epicycle_task::process_cpu_time().is_none() {
        return; // `--clock cpu` is Linux only
    }
    let fond = bench::benchmarks_dir().join("fond/st_mapfdu");
    let limit = 3.0;
    let before = children_cpu_seconds();
    let o = Command::new(env!("CARGO_BIN_EXE_epicycle"))
        .current_dir(root())
        .arg("solve")
        .arg(fond.join("domain_p17.pddl"))
        .arg(fond.join("p17.pddl"))
        .args(["--json-summary", "--clock", "cpu", "--time-limit", "3"])
        .output()
        .expect("runs");
    let cpu = children_cpu_seconds() - before;
    let stderr = String::from_utf8_lossy(&o.stderr);
    let summary: serde_json::Value = stderr
        .lines()
        .find(|l| l.starts_with('{'))
        .map(|l| serde_json::from_str(l).expect("JSON"))
        .unwrap_or_else(|| panic!("no summary: {stderr}"));
    assert_eq!(o.status.code(), Some(20), "{stderr}");
    assert_eq!(summary["outcome"], "timeout", "{summary}");
    assert_eq!(summary["stage"], "search", "{summary}");
    // The planner's own answer names the engine and its counts; the watchdog's has neither.
    assert!(summary.get("progress").is_none(), "{summary}");
    assert_eq!(summary["engine"], "partial-policy", "{summary}");
    assert_eq!(summary["engines"][0]["end"], "out-of-budget", "{summary}");
    assert!(summary["dead_ends"].as_u64().unwrap() >= 1, "{summary}");
    // A backstop only: the margin measured is 0.2 s (benchmarks/results/limits-overshoot.md).
    assert!(
        cpu < limit + 1.0,
        "{cpu} s of CPU time for a {limit} s limit"
    );
}
