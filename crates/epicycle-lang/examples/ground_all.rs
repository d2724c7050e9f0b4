//! Parses every benchmark file and grounds every domain/problem pair; prints totals, the
//! slowest grounding and the ground sizes of each family's largest instance.
//!
//! `cargo run -p epicycle-lang --example ground_all --profile ci [-- FILTER]`

#[path = "../tests/common/bench.rs"]
mod bench;

use epicycle_lang::{has_errors, load, parse_file, SourceMap};
use std::collections::BTreeMap;
use std::time::Duration;

fn main() {
    let filter = std::env::args().nth(1).unwrap_or_default();
    let root = bench::benchmarks_dir();
    let files = bench::all_files(&root);
    let mut parse_failures = 0;
    for f in &files {
        let mut sources = SourceMap::new();
        let (ast, d) = parse_file(&mut sources, f);
        if ast.is_none() || has_errors(&d) {
            parse_failures += 1;
            for x in d.iter().filter(|x| x.is_error()).take(3) {
                print!("{}", epicycle_lang::render(x, &sources));
            }
        }
    }
    println!(
        "parsed {} files, {} with errors",
        files.len(),
        parse_failures
    );
    let mut pairs = bench::fond_pairs(&root);
    pairs.extend(bench::contingent_pairs(&root));
    pairs.retain(|p| p.problem.to_string_lossy().contains(&filter));
    let (mut ok, mut failed, mut total) = (0, 0, Duration::ZERO);
    let mut slowest = (Duration::ZERO, String::new());
    let mut largest: BTreeMap<String, (usize, String, epicycle_lang::GroundStats)> =
        BTreeMap::new();
    for p in &pairs {
        match load(&p.domain, &p.problem) {
            Ok(l) => {
                ok += 1;
                total += l.stats.ground_time;
                let name = p
                    .problem
                    .strip_prefix(&root)
                    .unwrap_or(&p.problem)
                    .display()
                    .to_string();
                if l.stats.ground_time > slowest.0 {
                    slowest = (l.stats.ground_time, name.clone());
                }
                let size = l.stats.fluents + l.stats.actions;
                let e =
                    largest
                        .entry(p.family.clone())
                        .or_insert((0, String::new(), l.stats.clone()));
                if size >= e.0 {
                    *e = (size, name, l.stats.clone());
                }
            }
            Err(e) => {
                failed += 1;
                println!("FAILED {} + {}", p.domain.display(), p.problem.display());
                print!(
                    "{}",
                    e.diagnostics
                        .iter()
                        .filter(|d| d.is_error())
                        .take(3)
                        .map(|d| epicycle_lang::render(d, &e.sources))
                        .collect::<String>()
                );
            }
        }
    }
    println!(
        "grounded {ok} pairs, {failed} failed; total {:.2?}, slowest {:.2?} ({})",
        total, slowest.0, slowest.1
    );
    println!(
        "{:<44} {:>8} {:>8} {:>9} {:>7} {:>10}  largest instance",
        "family", "fluents", "actions", "outcomes", "sensing", "time"
    );
    for (fam, (_, name, s)) in &largest {
        println!(
            "{:<44} {:>8} {:>8} {:>9} {:>7} {:>10.2?}  {}",
            fam, s.fluents, s.actions, s.outcomes, s.sensing_actions, s.ground_time, name
        );
    }
}
