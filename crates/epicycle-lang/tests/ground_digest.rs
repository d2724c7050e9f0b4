//! Grounding is deterministic and its output does not drift: every example and every pair of
//! the reference subsets (`benchmarks/suites/ref/`) grounds to the task whose digest is in
//! `snapshots/ground_digest__digests.snap`. A refactoring of `ground` must leave that file
//! unchanged; a change of what grounding produces shows up as a reviewed snapshot diff. The
//! same pairs check the task's signature against the names.

use epicycle_lang::{load, Loaded};
use std::fmt::Write as _;
use std::path::{Path, PathBuf};

fn root() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("../..")
}

/// The examples' domain/problem pairs and the reference subsets' pairs, in a fixed order,
/// relative to the repository.
fn pairs() -> Vec<(String, String)> {
    let root = root();
    let mut out = Vec::new();
    for dir in [
        "examples/diagnosis",
        "examples/goalkeeper",
        "examples/office",
        "examples/soccer/attacker",
        "examples/soccer/attacker-pass",
        "examples/soccer/defender",
        "examples/soccer/goalkeeper",
        "examples/soccer/goalkeeper-no-sensing",
    ] {
        out.push((format!("{dir}/domain.pddl"), format!("{dir}/problem.pddl")));
    }
    let manifest = std::fs::read_to_string(root.join("benchmarks/suites/ref/fond/manifest.tsv"))
        .expect("the FOND reference manifest");
    for line in manifest.lines().skip(1) {
        let cols: Vec<&str> = line.split('\t').collect();
        let fond = "benchmarks/suites/ref/fond";
        out.push((format!("{fond}/{}", cols[2]), format!("{fond}/{}", cols[3])));
    }
    let mut dirs = Vec::new();
    walk_dirs(&root.join("benchmarks/suites/ref/contingent"), &mut dirs);
    dirs.sort();
    for dir in dirs {
        let mut files: Vec<String> = std::fs::read_dir(&dir)
            .expect("a folder")
            .filter_map(|e| e.ok())
            .filter(|e| e.path().is_file())
            .map(|e| e.file_name().to_string_lossy().into_owned())
            .collect();
        files.sort();
        let is_domain = |f: &str| f.starts_with("domain") || f == "d.pddl" || f == "d2.pddl";
        let domains: Vec<&String> = files.iter().filter(|f| is_domain(f)).collect();
        let rel = dir
            .strip_prefix(&root)
            .expect("inside")
            .display()
            .to_string();
        for p in files.iter().filter(|f| !is_domain(f)) {
            // `p2.pddl` goes with `d2.pddl`; everything else with the folder's first domain.
            let d = if p == "p2.pddl" {
                "d2.pddl"
            } else {
                domains[0]
            };
            out.push((format!("{rel}/{d}"), format!("{rel}/{p}")));
        }
    }
    out
}

fn walk_dirs(dir: &Path, out: &mut Vec<PathBuf>) {
    let mut has_files = false;
    for e in std::fs::read_dir(dir).expect("a folder").flatten() {
        if e.path().is_dir() {
            walk_dirs(&e.path(), out);
        } else {
            has_files = true;
        }
    }
    if has_files {
        out.push(dir.to_path_buf());
    }
}

/// FNV-1a 64: stable across platforms and toolchains, unlike `DefaultHasher`.
fn fnv(text: &str) -> u64 {
    let mut h: u64 = 0xcbf2_9ce4_8422_2325;
    for &b in text.as_bytes() {
        h = (h ^ u64::from(b)).wrapping_mul(0x0100_0000_01b3);
    }
    h
}

/// Everything grounding decides, printed: names, conditions, outcomes, observations,
/// resources, rules, constraints, events, initial state and goal.
fn dump(l: &Loaded) -> String {
    let t = &l.task;
    // Declared state constraints only where there are some: the other digests stay as they were.
    let constraints = if t.constraints.is_empty() {
        String::new()
    } else {
        format!("|{:?}", t.constraints)
    };
    format!(
        "{:?}|{:?}|{:?}|{:?}|{:?}|{:?}|{:?}|{:?}|{:?}|{:?}|{:?}|{:?}{constraints}",
        t.name,
        t.fluents,
        t.actions,
        t.rules,
        t.clauses,
        t.initial_constraints,
        t.events,
        t.non_inertial,
        (t.partial_observability, t.approximate),
        t.initial,
        t.goal,
        l.diagnostics
            .iter()
            .map(|d| (d.code, d.message.clone()))
            .collect::<Vec<_>>(),
    )
}

/// The signature covers every fluent, action and event and prints their names back; exactly
/// the hidden fluents are internal.
fn check_signature(problem: &str, l: &Loaded) {
    let t = &l.task;
    let sig = &t.signature;
    assert_eq!(sig.fluents.len(), t.fluents.len(), "{problem}: fluents");
    assert_eq!(sig.actions.len(), t.actions.len(), "{problem}: actions");
    assert_eq!(sig.events.len(), t.events.len(), "{problem}: events");
    for (i, f) in t.fluents.iter().enumerate() {
        let id = epicycle_task::FluentId(i as u32);
        match sig.atom(id) {
            Some(a) => assert_eq!(sig.atom_name(a), f.name, "{problem}"),
            None => assert!(sig.is_internal(id) && f.hidden, "{problem}: {}", f.name),
        }
        assert_eq!(sig.is_internal(id), f.hidden, "{problem}: {}", f.name);
    }
    for (a, o) in t.actions.iter().zip(&sig.actions) {
        assert_eq!(sig.operator_name(o), a.name, "{problem}");
    }
    for (e, o) in t.events.iter().zip(&sig.events) {
        assert_eq!(sig.operator_name(o), e.name, "{problem}");
    }
}

/// The four largest pairs (100 000 to 320 000 actions) take most of the time.
const HEAVY: &[&str] = &[
    "benchmarks/suites/ref/fond/blocksworld-new/p38.pddl",
    "benchmarks/suites/ref/fond/blocksworld-new/p50.pddl",
    "benchmarks/suites/ref/fond/first-responders-new/p_40_37.pddl",
    "benchmarks/suites/ref/fond/first-responders-new/p_50_45.pddl",
];

/// One line per pair: sizes and the digest of [`dump`], or the error codes.
fn table(heavy: bool) -> String {
    let root = root();
    let mut table = String::new();
    for (domain, problem) in pairs() {
        if HEAVY.contains(&problem.as_str()) != heavy {
            continue;
        }
        let line = match load(&root.join(&domain), &root.join(&problem)) {
            Ok(l) => {
                check_signature(&problem, &l);
                format!(
                    "{} fluents, {} actions, {} rules, {} events, {:016x}",
                    l.task.fluents.len(),
                    l.task.actions.len(),
                    l.task.rules.len(),
                    l.task.events.len(),
                    fnv(&dump(&l))
                )
            }
            Err(e) => format!(
                "error {:?}",
                e.diagnostics.iter().map(|d| d.code).collect::<Vec<_>>()
            ),
        };
        let _ = writeln!(table, "{problem}: {line}");
    }
    table
}

#[test]
fn digests() {
    insta::assert_snapshot!(table(false));
}

#[test]
#[ignore = "heavy (the four largest reference pairs, about 20 s): run with --ignored"]
fn heavy_digests() {
    insta::assert_snapshot!(table(true));
}
