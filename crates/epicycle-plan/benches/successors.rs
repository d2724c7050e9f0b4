//! Engine throughput: knowledge-state successor generations per second, and bytes per stored
//! state, on a mid-size benchmark task (`cargo bench -p epicycle-plan --bench successors`).

// criterion_group! and criterion_main! generate undocumented functions.
#![allow(missing_docs)]
use criterion::{criterion_group, criterion_main, Criterion, Throughput};
use epicycle_task::{ActionId, KnowledgeState, Task};
use std::collections::{HashSet, VecDeque};
use std::path::Path;

/// Blocksworld (IPC-2008 FOND, new encoding), 13th problem: 170 fluents, thousands of actions.
const DOMAIN: &str = "fond/blocksworld-new/domain.pddl";
const PROBLEM: &str = "fond/blocksworld-new/p13.pddl";

fn load() -> Option<Task> {
    // One of the reference instances, vendored as a plain file (benchmarks/suites/SOURCES.md).
    let bench = Path::new(env!("CARGO_MANIFEST_DIR")).join("../../benchmarks/suites/ref");
    let loaded = epicycle_lang::load(&bench.join(DOMAIN), &bench.join(PROBLEM)).ok()?;
    Some(loaded.task)
}

/// The first `n` states of a breadth-first exploration.
fn sample_states(task: &Task, n: usize) -> Vec<KnowledgeState> {
    let mut seen = HashSet::new();
    let mut queue = VecDeque::from([task.initial.clone()]);
    let mut out = Vec::new();
    let mut app = Vec::new();
    while let Some(s) = queue.pop_front() {
        if out.len() >= n {
            break;
        }
        if !seen.insert(s.clone()) {
            continue;
        }
        app.clear();
        task.applicable_actions(&s, &mut app);
        for &a in &app {
            if let Ok(succ) = task.successors(&s, &[a]) {
                queue.extend(succ.items.into_iter().map(|x| x.state));
            }
        }
        out.push(s);
    }
    out
}

fn successors(c: &mut Criterion) {
    let Some(task) = load() else {
        panic!("{DOMAIN} or {PROBLEM} not found or not loadable under benchmarks/suites/ref");
    };
    let states = sample_states(&task, 200);
    let mut app: Vec<ActionId> = Vec::new();
    let mut per_round = 0u64;
    for s in &states {
        app.clear();
        task.applicable_actions(s, &mut app);
        for &a in &app {
            per_round += task.successors(s, &[a]).map_or(0, |x| x.items.len() as u64);
        }
    }
    eprintln!(
        "task {}: {} fluents, {} actions; {} bytes per stored state (two bitsets; plus hash-table and \
         bookkeeping in the search graph); {} successors per round over {} states",
        task.name,
        task.fluent_count(),
        task.actions.len(),
        states[0].byte_size(),
        per_round,
        states.len()
    );
    let mut group = c.benchmark_group("successors");
    group.throughput(Throughput::Elements(per_round));
    group.bench_function("applicable+successors", |b| {
        b.iter(|| {
            let mut n = 0usize;
            for s in &states {
                app.clear();
                task.applicable_actions(s, &mut app);
                for &a in &app {
                    n += task.successors(s, &[a]).map_or(0, |x| x.items.len());
                }
            }
            n
        })
    });
    let mut h = epicycle_plan::heuristics::AdditiveHeuristic::new(&task);
    group.throughput(Throughput::Elements(states.len() as u64));
    group.bench_function("h-add", |b| {
        b.iter(|| states.iter().map(|s| h.evaluate(s) as u64).sum::<u64>())
    });
    group.finish();
}

criterion_group!(benches, successors);
criterion_main!(benches);
