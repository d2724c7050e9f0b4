//! `epicycle run`: plan (or load a plan), then execute it many times in the symbolic world with
//! injected faults.

use crate::exit::{self, Exit};
use crate::lang::{load, TextOrJson};
use clap::Args;
use epicycle_exec::{run_episodes, RunConfig};
use epicycle_plan::{Plan, SearchConfig, SolveOutcome};
use std::path::PathBuf;

#[derive(Args)]
pub struct RunArgs {
    /// The domain file.
    domain: PathBuf,
    /// The problem file.
    problem: PathBuf,
    /// Execute this plan (JSON plan format) instead of planning.
    #[arg(long)]
    plan: Option<PathBuf>,
    /// Episodes to run.
    #[arg(long, default_value_t = 100, value_parser = crate::args::episodes)]
    episodes: u32,
    /// Seed of the first episode's world.
    #[arg(long, default_value_t = 0, value_parser = crate::args::seed)]
    seed: u64,
    /// Probability that an action fails.
    #[arg(long, default_value_t = 0.0, value_parser = crate::args::probability)]
    fail_prob: f64,
    /// Probability of an exogenous event per tick.
    #[arg(long, default_value_t = 0.0, value_parser = crate::args::probability)]
    event_prob: f64,
    /// Report failure after this many loop iterations without progress.
    #[arg(long, default_value_t = 50, value_parser = crate::args::loop_bound)]
    max_loops: u32,
    /// Output format; with json the last line of stdout is one summary object.
    #[arg(long, value_enum, default_value_t)]
    format: TextOrJson,
}

pub fn run(args: RunArgs) -> Exit {
    let Some(loaded) = load(&args.domain, &args.problem, TextOrJson::Text) else {
        return exit::INPUT_ERROR;
    };
    let task = &loaded.task;
    let plan = match &args.plan {
        Some(path) => {
            let text = match std::fs::read_to_string(path) {
                Ok(t) => t,
                Err(e) => {
                    eprintln!("error: cannot read {}: {e}", path.display());
                    return exit::INPUT_ERROR;
                }
            };
            match Plan::from_json(task, &text) {
                Ok(p) => p,
                Err(e) => {
                    eprintln!("error: {}: {e}", path.display());
                    return exit::INPUT_ERROR;
                }
            }
        }
        None => match epicycle_plan::solve(task, &SearchConfig::default()).outcome {
            SolveOutcome::Solved(p) => p,
            other => {
                eprintln!("error: no plan to run ({other:?})");
                return exit::UNSOLVABLE;
            }
        },
    };
    if let Err(v) = epicycle_plan::verify(task, &plan) {
        eprintln!("error: the plan does not verify: {v}");
        return exit::INVALID_PLAN;
    }
    let config = RunConfig {
        episodes: args.episodes,
        seed: args.seed,
        fail_prob: args.fail_prob,
        event_prob: args.event_prob,
        max_loops: args.max_loops,
        ..RunConfig::default()
    };
    let report = run_episodes(task, &plan, &config);
    let s = &report.summary;
    let failures: serde_json::Map<String, serde_json::Value> = s
        .failure_reports
        .iter()
        .map(|(reason, n)| {
            (
                serde_json::to_value(reason)
                    .ok()
                    .and_then(|v| v.as_str().map(String::from))
                    .unwrap_or_else(|| format!("{reason:?}")),
                (*n).into(),
            )
        })
        .collect();
    match args.format {
        TextOrJson::Text => {
            for e in &report.episodes {
                let outcome = match e.outcome {
                    epicycle_exec::EpisodeOutcome::Goal => "goal reached".to_string(),
                    epicycle_exec::EpisodeOutcome::Failed(reason) => {
                        format!("failure report: {reason:?}")
                    }
                    epicycle_exec::EpisodeOutcome::Unfinished => "unfinished".to_string(),
                };
                println!(
                    "episode {:>4}: {outcome}, {} steps, {} recoveries, {} loop iterations",
                    e.episode,
                    e.counters.steps_started,
                    e.counters.recoveries,
                    e.counters.loop_iterations
                );
            }
            println!();
            println!("{}", epicycle_exec::summary_table(&[&report]));
        }
        TextOrJson::Json => {
            for e in &report.episodes {
                println!("{}", serde_json::to_string(e).expect("json"));
            }
            let summary = serde_json::json!({
                "task": report.task,
                "guarantee": report.guarantee.name(),
                "episodes": s.episodes,
                "goal_reached": s.goal_reached,
                "failure_reports": failures,
                "recoveries": s.recoveries,
                "loop_iterations": s.loop_iterations,
                "loop_bound_hits": s.loop_bound_hits,
                "mean_steps": s.mean_steps,
                "inconsistent_continuations": s.inconsistent_continuations,
                "unfinished": s.unfinished,
                "action_faults": s.action_faults,
                "exogenous_events": s.exogenous_events,
            });
            println!("{summary}");
        }
    }
    exit::OK
}
