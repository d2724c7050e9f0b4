//! The run's budget and its outputs, end to end: the time limit counts from the process start
//! and holds in grounding, the memory limit counts what the process holds, a stopped run
//! writes no plan, `--out` treats files, FIFOs and directories as a Unix tool does, and a
//! closed pipe ends the process quietly.

use std::io::{BufRead, BufReader};
use std::path::{Path, PathBuf};
use std::process::{Command, Output, Stdio};
use std::time::{Duration, Instant};
mod common;
use common::{epicycle, root};

fn tempdir(name: &str) -> PathBuf {
    let dir = std::env::temp_dir().join(format!("epicycle-limits-{}-{name}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).unwrap();
    dir
}

const GOALKEEPER: [&str; 2] = [
    "examples/goalkeeper/domain.pddl",
    "examples/goalkeeper/problem.pddl",
];

/// A problem whose grounding alone never ends: an action with six free parameters over 30
/// objects has 729 million bindings, every one reachable.
fn slow_grounding(dir: &Path) -> (String, String) {
    let domain = dir.join("domain.pddl");
    let problem = dir.join("problem.pddl");
    std::fs::write(
        &domain,
        "(define (domain slow) (:requirements :strips)
  (:predicates (done ?a ?b ?c ?d ?e ?f))
  (:action mark :parameters (?a ?b ?c ?d ?e ?f) :precondition (and)
    :effect (done ?a ?b ?c ?d ?e ?f)))",
    )
    .unwrap();
    let objects: Vec<String> = (1..=30).map(|i| format!("o{i}")).collect();
    std::fs::write(
        &problem,
        format!(
            "(define (problem p) (:domain slow) (:objects {}) (:init) (:goal (done o1 o2 o3 o4 o5 o6)))",
            objects.join(" ")
        ),
    )
    .unwrap();
    (
        domain.to_string_lossy().into_owned(),
        problem.to_string_lossy().into_owned(),
    )
}

fn stderr(o: &Output) -> String {
    String::from_utf8_lossy(&o.stderr).into_owned()
}

#[test]
fn the_time_limit_holds_while_grounding_and_no_plan_is_written() {
    let dir = tempdir("time");
    let (d, p) = slow_grounding(&dir);
    let plan = dir.join("plan.txt");
    let start = Instant::now();
    let o = epicycle(&[
        "solve",
        &d,
        &p,
        "--time-limit",
        "1",
        "--out",
        plan.to_str().unwrap(),
    ]);
    let wall = start.elapsed();
    assert_eq!(o.status.code(), Some(20), "{}", stderr(&o));
    // Within 1 s of the limit (and a margin for a loaded machine).
    assert!(wall < Duration::from_millis(2500), "took {wall:?}");
    let err = stderr(&o);
    assert!(err.contains("timeout during "), "{err}");
    assert!(
        err.contains("grounding") || err.contains("loading"),
        "{err}"
    );
    assert!(!plan.exists(), "a stopped run wrote a plan");
    let left: Vec<_> = std::fs::read_dir(&dir).unwrap().flatten().collect();
    assert_eq!(left.len(), 2, "temporary files left: {left:?}");
}

#[test]
fn a_cpu_time_limit_counts_the_cpu_the_run_spent() {
    if !Path::new("/proc/self/stat").exists() {
        return; // `--clock cpu` is refused there (tested by the flag's own error)
    }
    let dir = tempdir("cpu");
    let (d, p) = slow_grounding(&dir);
    let o = epicycle(&[
        "solve",
        &d,
        &p,
        "--time-limit",
        "0.5",
        "--clock",
        "cpu",
        "--json-summary",
    ]);
    let err = stderr(&o);
    assert_eq!(o.status.code(), Some(20), "{err}");
    // Half a second of CPU takes at least half a second of wall time (the budget's own tests
    // check that sleeping does not count).
    let summary: serde_json::Value = serde_json::from_str(
        err.lines()
            .rev()
            .find(|l| l.starts_with('{'))
            .expect("a JSON summary"),
    )
    .unwrap();
    assert_eq!(summary["outcome"], "timeout", "{summary}");
    assert_eq!(summary["stage"], "grounding", "{summary}");
    assert!(summary["seconds"].as_f64().unwrap() >= 0.45, "{summary}");
}

#[test]
fn the_clock_is_checked_like_any_other_flag() {
    let (d, p) = (root().join(GOALKEEPER[0]), root().join(GOALKEEPER[1]));
    let o = epicycle(&[
        "solve",
        d.to_str().unwrap(),
        p.to_str().unwrap(),
        "--clock",
        "sundial",
    ]);
    assert_eq!(o.status.code(), Some(30));
    assert!(stderr(&o).contains("--clock"), "{}", stderr(&o));
}

#[test]
fn ground_and_verify_take_the_same_limits() {
    let dir = tempdir("ground");
    let (d, p) = slow_grounding(&dir);
    let o = epicycle(&["ground", &d, &p, "--time-limit", "0.5", "--format", "json"]);
    assert_eq!(o.status.code(), Some(20), "{}", stderr(&o));
    let line = stderr(&o);
    let v: serde_json::Value = serde_json::from_str(line.lines().last().unwrap()).unwrap();
    assert_eq!(v["outcome"], "timeout");
    assert!(v["stage"] == "grounding" || v["stage"] == "loading", "{v}");
    let plan = dir.join("plan.json");
    std::fs::write(&plan, "{}").unwrap();
    let o = epicycle(&[
        "verify",
        &d,
        &p,
        plan.to_str().unwrap(),
        "--time-limit",
        "0.5",
    ]);
    assert_eq!(o.status.code(), Some(20), "{}", stderr(&o));
}

#[test]
fn the_memory_limit_counts_what_the_process_holds() {
    let dir = tempdir("memory");
    let (d, p) = slow_grounding(&dir);
    let o = epicycle(&[
        "solve",
        &d,
        &p,
        "--memory-limit",
        "64",
        "--time-limit",
        "60",
        "--json-summary",
    ]);
    assert_eq!(o.status.code(), Some(21), "{}", stderr(&o));
    let err = stderr(&o);
    let v: serde_json::Value = serde_json::from_str(err.lines().last().unwrap()).unwrap();
    assert_eq!(v["outcome"], "out-of-memory");
    let peak = v["peak_memory_bytes"].as_f64().unwrap() / (1024.0 * 1024.0);
    // 10 % over the cap at most, plus the binary's own few MiB.
    assert!(peak <= 64.0 * 1.1 + 8.0, "peak RSS {peak:.1} MiB");
}

#[test]
fn the_limit_leaves_a_fast_run_alone() {
    let o = epicycle(&[
        "solve",
        GOALKEEPER[0],
        GOALKEEPER[1],
        "--time-limit",
        "30",
        "--memory-limit",
        "512",
    ]);
    assert_eq!(o.status.code(), Some(0), "{}", stderr(&o));
    assert!(String::from_utf8_lossy(&o.stdout).contains("enter"));
}

#[test]
fn out_replaces_a_file_atomically_and_keeps_a_link() {
    let dir = tempdir("atomic");
    let target = dir.join("plan.json");
    std::fs::write(&target, "old").unwrap();
    let link = dir.join("link.json");
    std::os::unix::fs::symlink(&target, &link).unwrap();
    let o = epicycle(&[
        "solve",
        GOALKEEPER[0],
        GOALKEEPER[1],
        "--format",
        "json",
        "--out",
        link.to_str().unwrap(),
    ]);
    assert_eq!(o.status.code(), Some(0), "{}", stderr(&o));
    assert!(std::fs::symlink_metadata(&link)
        .unwrap()
        .file_type()
        .is_symlink());
    let text = std::fs::read_to_string(&target).unwrap();
    assert!(text.contains("epicycle-plan/1"), "{text}");
    let names: Vec<String> = std::fs::read_dir(&dir)
        .unwrap()
        .flatten()
        .map(|e| e.file_name().to_string_lossy().into_owned())
        .collect();
    assert_eq!(names.len(), 2, "temporary file left: {names:?}");
}

#[test]
fn out_refuses_a_directory() {
    let dir = tempdir("dir");
    let o = epicycle(&[
        "solve",
        GOALKEEPER[0],
        GOALKEEPER[1],
        "--out",
        dir.to_str().unwrap(),
    ]);
    assert_eq!(o.status.code(), Some(30));
    assert!(stderr(&o).contains("is a directory"), "{}", stderr(&o));
    assert!(dir.is_dir());
}

#[test]
fn out_streams_into_a_fifo_and_it_stays_a_fifo() {
    let dir = tempdir("fifo");
    let fifo = dir.join("plan.fifo");
    assert!(Command::new("mkfifo")
        .arg(&fifo)
        .status()
        .unwrap()
        .success());
    let reader = {
        let fifo = fifo.clone();
        std::thread::spawn(move || std::fs::read_to_string(fifo).unwrap())
    };
    let o = epicycle(&[
        "solve",
        GOALKEEPER[0],
        GOALKEEPER[1],
        "--out",
        fifo.to_str().unwrap(),
    ]);
    assert_eq!(o.status.code(), Some(0), "{}", stderr(&o));
    assert!(reader.join().unwrap().contains("enter"));
    use std::os::unix::fs::FileTypeExt;
    assert!(std::fs::metadata(&fifo).unwrap().file_type().is_fifo());
}

#[test]
fn out_streams_into_dev_stdout() {
    let o = epicycle(&[
        "solve",
        GOALKEEPER[0],
        GOALKEEPER[1],
        "--out",
        "/dev/stdout",
    ]);
    assert_eq!(o.status.code(), Some(0), "{}", stderr(&o));
    assert!(String::from_utf8_lossy(&o.stdout).contains("enter"));
}

#[test]
fn a_closed_stdout_ends_quietly() {
    let mut child = Command::new(env!("CARGO_BIN_EXE_epicycle"))
        .args(["run", GOALKEEPER[0], GOALKEEPER[1], "--episodes", "100000"])
        .current_dir(root())
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
        .unwrap();
    // The run.toml settings line comes first; read up to the first episode's line.
    let mut out = BufReader::new(child.stdout.take().unwrap());
    let mut first = String::new();
    for _ in 0..4 {
        first.clear();
        out.read_line(&mut first).unwrap();
        if first.starts_with("episode") {
            break;
        }
    }
    assert!(first.starts_with("episode"), "{first}");
    drop(out);
    // The reader goes away, as `| head -1` does.
    let o = child.wait_with_output().unwrap();
    let err = stderr(&o);
    assert!(!err.contains("internal error"), "{err}");
    assert_eq!(o.status.code(), Some(141), "{err}");
}

#[test]
fn a_closed_stderr_ends_quietly() {
    // The reader is gone before the child starts: closing it after `spawn` raced the child,
    // which could finish writing into the pipe's buffer first (and exit 0) on a loaded machine.
    let (reader, writer) = std::io::pipe().unwrap();
    drop(reader);
    let mut child = Command::new(env!("CARGO_BIN_EXE_epicycle"))
        .args(["solve", GOALKEEPER[0], GOALKEEPER[1]])
        .current_dir(root())
        .stdout(Stdio::null())
        .stderr(writer)
        .spawn()
        .unwrap();
    let status = child.wait().unwrap();
    assert_eq!(status.code(), Some(141));
}

/// A plan found as the limit passes is not written, and the run says so once: one summary, the
/// timeout's, in stage `output`, with the search's counters and every stage in its split (it
/// used to print `solved`, then a second JSON line `timeout`, and a split cut before the output).
#[test]
fn a_plan_found_at_the_limit_gets_one_summary_the_timeouts() {
    let dir = tempdir("found-at-limit");
    let out = dir.join("plan.json");
    let o = Command::new(env!("CARGO_BIN_EXE_epicycle"))
        .current_dir(root())
        .env("EPICYCLE_TEST_LIMIT_AFTER_SEARCH", "1")
        .args([
            "solve",
            GOALKEEPER[0],
            GOALKEEPER[1],
            "--json-summary",
            "--out",
        ])
        .arg(&out)
        .output()
        .unwrap();
    assert_eq!(o.status.code(), Some(20), "{o:?}");
    assert!(!out.exists(), "no plan is written past the limit");
    let err = String::from_utf8_lossy(&o.stderr);
    let lines: Vec<&str> = err.lines().filter(|l| l.starts_with('{')).collect();
    assert_eq!(lines.len(), 1, "one summary line:\n{err}");
    let v: serde_json::Value = serde_json::from_str(lines[0]).unwrap();
    assert_eq!(v["outcome"], "timeout", "{v}");
    assert_eq!(v["stage"], "output", "{v}");
    assert_eq!(v["progress"], "a plan was found but not written", "{v}");
    assert!(v["expanded"].as_u64().unwrap() > 0, "{v}");
    let stages: Vec<&str> = v["stages"]
        .as_array()
        .expect("a list")
        .iter()
        .map(|s| s["stage"].as_str().unwrap())
        .collect();
    assert_eq!(stages.last(), Some(&"output"), "{v}");

    let o = Command::new(env!("CARGO_BIN_EXE_epicycle"))
        .current_dir(root())
        .env("EPICYCLE_TEST_LIMIT_AFTER_SEARCH", "1")
        .args(["solve", GOALKEEPER[0], GOALKEEPER[1]])
        .output()
        .unwrap();
    assert_eq!(o.status.code(), Some(20), "{o:?}");
    assert!(o.stdout.is_empty(), "no plan on stdout past the limit");
    let err = String::from_utf8_lossy(&o.stderr);
    assert!(
        err.starts_with("timeout during output (a plan was found but not written): "),
        "{err}"
    );
    assert!(!err.contains("solved"), "{err}");
}
