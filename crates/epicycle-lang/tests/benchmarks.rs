//! Every benchmark file vendored in `benchmarks/suites/` parses, and every domain's smallest and
//! largest instance grounds. The grounding tests are heavy and `#[ignore]`d in the fast path
//! (`EPICYCLE_HEAVY=1 scripts/test` and `.ci/run` run them); the full sweep is in
//! `examples/ground_all.rs` and `every_benchmark_pair_grounds`.

mod common;

use common::bench::{self, Pair};
use epicycle_lang::{has_errors, load, parse_file, Code, SourceMap};
use std::collections::BTreeMap;
use std::path::PathBuf;

/// Files in the collection that are not valid PDDL (not listed in `fond/manifest.tsv`).
const KNOWN_INVALID: &[&str] = &["fond/puffbot_dialog/dm1_fallback.pddl"];

fn root() -> PathBuf {
    bench::benchmarks_dir()
}

#[test]
fn every_benchmark_file_parses() {
    let root = root();
    let files = bench::all_files(&root);
    assert!(files.len() > 2000, "only {} files found", files.len());
    let mut failures = Vec::new();
    for f in &files {
        let rel = f.strip_prefix(&root).unwrap().display().to_string();
        let mut sources = SourceMap::new();
        let (ast, d) = parse_file(&mut sources, f);
        let bad = ast.is_none() || has_errors(&d);
        if bad != KNOWN_INVALID.contains(&rel.as_str()) {
            failures.push(rel);
        }
    }
    assert!(
        failures.is_empty(),
        "unexpected parse results: {failures:?}"
    );
}

fn ground(pairs: &[&Pair]) {
    let root = bench::benchmarks_dir();
    let mut failures = Vec::new();
    for p in pairs {
        match load(&p.domain, &p.problem) {
            Ok(l) => {
                assert!(
                    !l.task.actions.is_empty(),
                    "{}: no actions",
                    p.problem.display()
                );
                if p.problem.starts_with(root.join("contingent/clog")) {
                    assert!(l
                        .diagnostics
                        .iter()
                        .any(|d| d.code == Code::DomainNameMismatch));
                }
            }
            Err(e) => failures.push(format!(
                "{} + {}:\n{}",
                p.domain.display(),
                p.problem.display(),
                e.render()
            )),
        }
    }
    assert!(
        failures.is_empty(),
        "{} failed:\n{}",
        failures.len(),
        failures.join("\n")
    );
}

/// Families whose largest instance is too big for a unit test: their median is used instead.
/// rectangle-tireworld's `ghostTeleport` has four free parameters: p15 has 13 million ground
/// actions (correct, but 80 s of grounding).
const HUGE: &[&str] = &["fond/rectangle-tireworld"];

/// Each family's smallest and largest problem file.
fn extremes(pairs: &[Pair]) -> Vec<&Pair> {
    let mut by_family: BTreeMap<&str, Vec<&Pair>> = BTreeMap::new();
    for p in pairs {
        by_family.entry(&p.family).or_default().push(p);
    }
    let size = |p: &&Pair| std::fs::metadata(&p.problem).map(|m| m.len()).unwrap_or(0);
    let mut out = Vec::new();
    for (family, mut ps) in by_family {
        ps.sort_by_key(size);
        out.push(ps[0]);
        if ps.len() > 1 {
            let last = if HUGE.contains(&family) {
                ps.len() / 2
            } else {
                ps.len() - 1
            };
            out.push(ps[last]);
        }
    }
    out
}

#[test]
#[ignore = "heavy (the largest instance of every family, about a minute on 2 cores): EPICYCLE_HEAVY=1 scripts/test runs it, as .ci/run does"]
fn fond_extremes_ground() {
    let root = root();
    let pairs = bench::fond_pairs(&root);
    assert!(pairs.len() > 900);
    ground(&extremes(&pairs));
}

#[test]
#[ignore = "heavy (the largest instance of every family, about a minute on 2 cores): EPICYCLE_HEAVY=1 scripts/test runs it, as .ci/run does"]
fn contingent_extremes_ground() {
    let root = root();
    let pairs = bench::contingent_pairs(&root);
    assert!(pairs.len() > 300);
    ground(&extremes(&pairs));
}

#[test]
#[ignore = "the full sweep takes about a minute; run with --ignored"]
fn every_benchmark_pair_grounds() {
    let root = root();
    let mut pairs = bench::fond_pairs(&root);
    pairs.extend(bench::contingent_pairs(&root));
    ground(&pairs.iter().collect::<Vec<_>>());
}
