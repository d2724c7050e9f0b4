//! Runs one engine of the portfolio alone on a PDDL pair, on the CPU clock, and prints how it
//! ended, its CPU and wall time and the states (beliefs) it expanded. For measuring what an
//! engine would do where the portfolio never runs it (docs/engines.md: the by-cases search
//! after an `and-or` timeout):
//!
//! ```text
//! cargo run --release -p epicycle-plan --example engine_alone -- by-cases DOMAIN PROBLEM 60
//! ```

use epicycle_plan::search::{AndOr, ByCases, Engine, Tuning};
use epicycle_plan::{SearchConfig, SolveOutcome};
use epicycle_task::Budget;
use std::process::ExitCode;
use std::time::{Duration, Instant};

fn main() -> ExitCode {
    let args: Vec<String> = std::env::args().skip(1).collect();
    let [engine, domain, problem, seconds] = args.as_slice() else {
        eprintln!("usage: engine_alone and-or|by-cases DOMAIN PROBLEM CPU-SECONDS");
        return ExitCode::from(2);
    };
    let engine: &dyn Engine = match engine.as_str() {
        "by-cases" => &ByCases,
        "and-or" => &AndOr,
        other => {
            eprintln!("unknown engine {other}: and-or or by-cases");
            return ExitCode::from(2);
        }
    };
    let Ok(seconds) = seconds.parse::<u64>() else {
        eprintln!("CPU-SECONDS must be a whole number, not {seconds}");
        return ExitCode::from(2);
    };
    let start = Instant::now();
    let task = match epicycle_lang::load(domain.as_ref(), problem.as_ref()) {
        Ok(loaded) => loaded.task,
        Err(e) => {
            eprint!("{}", e.render());
            return ExitCode::from(30);
        }
    };
    let budget = Budget::unlimited().with_cpu_time_limit(Duration::from_secs(seconds));
    let config = SearchConfig {
        budget: budget.clone(),
        ..SearchConfig::default()
    };
    let result = engine.run(&task, &config, &budget, &Tuning::default());
    let outcome = match &result.outcome {
        SolveOutcome::Solved(plan) => format!("solved ({} steps)", plan.step_count()),
        SolveOutcome::Unsolvable => "unsolvable".into(),
        SolveOutcome::Incomplete => "incomplete".into(),
        SolveOutcome::Timeout => "timeout".into(),
        SolveOutcome::OutOfMemory => "out-of-memory".into(),
        SolveOutcome::Cancelled => "cancelled".into(),
    };
    let cpu = epicycle_task::process_cpu_time().map_or(f64::NAN, |d| d.as_secs_f64());
    println!(
        "{}: {outcome}, cpu {cpu:.2} s, wall {:.2} s, {} expanded",
        engine.name(),
        start.elapsed().as_secs_f64(),
        result.stats.expanded
    );
    ExitCode::SUCCESS
}
