//! Interchangeable objects in the weak searches, on tireworld-truck p20 (Muise et al.'s FOND
//! benchmark): on a line of five places the car crosses one spiky road; a flat tyre there is a
//! dead end unless the truck, which cannot pass the car, brought one of its twelve identical
//! spares ahead. Proving the dead end means exhausting where the tyres can be: 4^12 placements
//! over full states, 455 multisets up to permutations of the tyres.

mod common;

use common::{config_within, solve_verified, task};
use epicycle_plan::Guarantee;

#[test]
fn the_flat_tyre_dead_end_is_proved_over_tyre_multisets() {
    let task = task(
        include_str!("data/tireworld-truck-domain.pddl"),
        include_str!("data/tireworld-truck-p20.pddl"),
    );
    let solved = solve_verified(&task, &config_within(120));
    assert_eq!(solved.strongest, Guarantee::Strong);
    // Without the symmetry the first dead-end proof alone expands more than a million states.
    assert!(
        solved.stats.expanded < 200_000,
        "{} states expanded",
        solved.stats.expanded
    );
}

/// The at-most-one groups found on the pairs of `data/signature/files.txt`, by member names:
/// must equal `mutex.txt` beside it, recorded when the groups were still found by splitting
/// name strings. `EPICYCLE_BLESS=1` rewrites the file.
#[test]
fn the_mutex_groups_of_the_recorded_examples_are_unchanged() {
    let root = std::path::Path::new(env!("CARGO_MANIFEST_DIR"));
    let data = root.join("tests/data/signature");
    let files = std::fs::read_to_string(data.join("files.txt")).expect("the list");
    let mut out = String::new();
    for line in files.lines().filter(|l| !l.starts_with('#')) {
        let (d, p) = line.split_once('\t').expect("two paths");
        let top = root.join("../..");
        let t = epicycle_lang::load(&top.join(d), &top.join(p))
            .expect("loads")
            .task;
        let groups = epicycle_plan::heuristics::MutexGroups::new(&t);
        let mut members: Vec<Vec<&str>> = vec![Vec::new(); groups.len()];
        for (i, f) in t.fluents.iter().enumerate() {
            if let Some(g) = groups.group(epicycle_task::FluentId(i as u32)) {
                members[g as usize].push(f.name.as_str());
            }
        }
        out.push_str(&format!("{p}: {} groups\n", groups.len()));
        for m in members {
            out.push_str(&format!("  {}\n", m.join(" ")));
        }
    }
    let path = data.join("mutex.txt");
    if std::env::var_os("EPICYCLE_BLESS").is_some() {
        std::fs::write(&path, &out).expect("write");
    }
    let want = std::fs::read_to_string(&path).expect("the recorded groups");
    assert!(out == want, "the groups changed:\n{out}");
}

/// The planner reads structure from the task's signature, never from name strings (issue
/// #15): no source file of `epicycle-plan` uses the string operations that take a ground name
/// `(head a b)` apart. Names are for display and for reading plans back by whole name.
#[test]
fn no_planner_source_takes_names_apart() {
    const PARSING: &[&str] = &[
        "split_whitespace",
        "trim_start_matches('(')",
        "trim_end_matches(')')",
        "trim_matches('(')",
        "trim_matches(|c| c == '('",
        "strip_prefix('(')",
        "strip_prefix(\"(\")",
        "strip_prefix(\"(not",
        "strip_suffix(')')",
        "split(' ')",
        "split_once(' ')",
        "find(' ')",
    ];
    fn walk(dir: &std::path::Path, out: &mut Vec<std::path::PathBuf>) {
        for e in std::fs::read_dir(dir).expect("a folder").flatten() {
            let p = e.path();
            if p.is_dir() {
                walk(&p, out);
            } else if p.extension().is_some_and(|x| x == "rs") {
                out.push(p);
            }
        }
    }
    let src = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("src");
    let mut files = Vec::new();
    walk(&src, &mut files);
    assert!(files.len() > 10, "only {} sources found", files.len());
    let mut found = Vec::new();
    for f in files {
        let text = std::fs::read_to_string(&f).expect("readable");
        for (i, line) in text.lines().enumerate() {
            for p in PARSING.iter().filter(|p| line.contains(*p)) {
                found.push(format!("{}:{}: {p}", f.display(), i + 1));
            }
        }
    }
    assert!(
        found.is_empty(),
        "name parsing in the planner:\n{}",
        found.join("\n")
    );
}
