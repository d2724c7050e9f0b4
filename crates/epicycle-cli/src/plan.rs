//! `epicycle solve` and `epicycle verify`.

use crate::args::LimitArgs;
use crate::exit::{self, Exit};
use crate::lang::{load_within, TextOrJson};
use crate::output::{emit, enter, write_failed, Stage};
use crate::summary::{summarize, summarize_stopped};
use clap::{Args, ValueEnum};
use epicycle_plan::{Certificate, Guarantee, Plan, Request, SearchConfig, SolveOutcome};
use epicycle_task::Budget;
use std::io::IsTerminal;
use std::path::PathBuf;
use std::sync::Arc;
use std::time::Duration;

/// The guarantee asked of `solve`.
#[derive(Clone, Copy, Debug, PartialEq, Eq, ValueEnum, Default)]
pub enum GuaranteeArg {
    /// Strong when one exists, otherwise strong cyclic.
    #[default]
    Auto,
    /// Every outcome reaches the goal; no loops.
    Strong,
    /// Loops allowed; every run that terminates is at the goal.
    StrongCyclic,
    /// Some outcome sequence reaches the goal.
    Weak,
}

/// How `solve` prints the plan.
#[derive(Clone, Copy, Debug, PartialEq, Eq, ValueEnum, Default)]
pub enum PlanFormat {
    /// A readable program.
    #[default]
    Text,
    /// The JSON plan format (`docs/plan-format.md`).
    Json,
    /// Graphviz DOT.
    Dot,
    /// SVG, drawn by Graphviz `dot`.
    Svg,
}

#[derive(Args)]
pub struct SolveArgs {
    /// The domain file.
    pub domain: PathBuf,
    /// The problem file.
    pub problem: PathBuf,
    /// The guarantee to look for.
    #[arg(long, value_enum, default_value_t)]
    pub guarantee: GuaranteeArg,
    /// Explore the whole reachable graph for a plan with the fewest worst-case steps.
    #[arg(long)]
    pub optimal: bool,
    /// Plan over full knowledge states: no regression of weak plans (FOND) or of solved states
    /// (contingent) to partial states.
    #[arg(long)]
    pub full_states: bool,
    /// At most this many compatible actions per step.
    #[arg(long, default_value_t = 1, value_parser = clap::value_parser!(u32).range(1..=8))]
    pub max_parallel: u32,
    #[command(flatten)]
    pub limits: LimitArgs,
    /// How to print the plan.
    #[arg(long, value_enum, default_value_t)]
    pub format: PlanFormat,
    /// Write the plan here instead of stdout (atomically).
    #[arg(long)]
    pub out: Option<PathBuf>,
    /// Print the summary line as JSON on stderr.
    #[arg(long)]
    pub json_summary: bool,
    /// Re-prove an `unsolvable` answer by exhaustive search without heuristic pruning, however
    /// long it takes (within `--time-limit`). Without it the re-proof runs only for the time
    /// left (`docs/answers.md`).
    #[arg(long)]
    pub certify: bool,
    /// Print the search's counters on stderr after the summary, one per line (the engine that
    /// answered first), and at the end the time and memory of each stage (loading, search,
    /// re-proof, output).
    #[arg(long)]
    pub stats: bool,
}

#[derive(Args)]
pub struct VerifyArgs {
    /// The domain file.
    domain: PathBuf,
    /// The problem file.
    problem: PathBuf,
    /// The plan, in the JSON plan format.
    plan: PathBuf,
    /// Output format.
    #[arg(long, value_enum, default_value_t)]
    pub format: TextOrJson,
    #[command(flatten)]
    pub limits: LimitArgs,
    /// Check with the second semantics instead: run the plan in every initial world
    /// (`docs/answers.md`); exit 31 when the checker cannot interpret the problem.
    #[arg(long)]
    worlds: bool,
    /// With `--worlds`: check every initial world up to this many, else a seeded sample.
    #[arg(long, default_value_t = 4096, requires = "worlds")]
    max_worlds: usize,
}

/// The search's settings from the CLI's, within `budget` (the run's, from process start).
pub fn search_config(args: &SolveArgs, budget: &Budget) -> SearchConfig {
    let request = match args.guarantee {
        GuaranteeArg::Auto => Request::Auto,
        GuaranteeArg::Strong => Request::Exactly(Guarantee::Strong),
        GuaranteeArg::StrongCyclic => Request::Exactly(Guarantee::StrongCyclic),
        GuaranteeArg::Weak => Request::Exactly(Guarantee::Weak),
    };
    let tty = std::io::stderr().is_terminal();
    let progress: Arc<dyn Fn(epicycle_plan::Progress) + Send + Sync> = Arc::new(move |p| {
        // Once a second on a terminal, every ten seconds in a log.
        if tty {
            eprint!(
                "\rsearching: {} expanded, {} states, {} open, {:.0} s   ",
                p.expanded,
                p.states,
                p.frontier,
                p.elapsed.as_secs_f64()
            );
        } else if p.elapsed.as_secs().is_multiple_of(10) {
            eprintln!(
                "searching: {} expanded, {} states, {} open, {:.0} s",
                p.expanded,
                p.states,
                p.frontier,
                p.elapsed.as_secs_f64()
            );
        }
    });
    SearchConfig {
        request,
        optimal: args.optimal,
        max_parallel: args.max_parallel as usize,
        budget: budget.clone(),
        progress: Some(progress),
        partial_states: !args.full_states,
    }
}

pub fn solve(args: SolveArgs, budget: &Budget) -> Exit {
    let stats = args.stats;
    if stats {
        epicycle_task::record_check_gaps();
    }
    let mut runs = Vec::new();
    let code = solve_and_write(args, budget, &mut runs);
    if stats {
        eprint!("{}", crate::output::stage_split(&runs));
        eprint!("{}", crate::output::check_gaps_text());
    }
    code
}

/// Solves and writes the plan; `runs` gets the engines the portfolio ran, for the stage split.
fn solve_and_write(
    args: SolveArgs,
    budget: &Budget,
    runs: &mut Vec<epicycle_plan::search::EngineRun>,
) -> Exit {
    let json = args.json_summary;
    let loaded = match load_within(&args.domain, &args.problem, TextOrJson::Text, budget, json) {
        Ok(loaded) => loaded,
        Err(code) => return code,
    };
    // A large task takes a while to free; the process exit frees it at once.
    let loaded = std::mem::ManuallyDrop::new(loaded);
    let task = &loaded.task;
    let config = search_config(&args, budget);
    enter(Stage::Search);
    #[allow(unused_mut)] // the test hook below
    let mut result = epicycle_plan::solve(task, &config);
    runs.clone_from(&result.stats.runs);
    if std::io::stderr().is_terminal() && result.stats.elapsed >= Duration::from_secs(1) {
        eprintln!();
    }
    // Test-only hook (builds with debug assertions): pretend the search said `unsolvable`, so
    // that tests can see a disagreement with the re-proof reported.
    #[cfg(debug_assertions)]
    if std::env::var_os("EPICYCLE_TEST_CLAIM_UNSOLVABLE").is_some() {
        result.outcome = SolveOutcome::Unsolvable;
    }
    let certificate = match result.outcome {
        SolveOutcome::Unsolvable => {
            enter(Stage::Reproof);
            Some(certify(task, &config, &args, result.stats.elapsed))
        }
        _ => None,
    };
    enter(Stage::Output);
    if let Some(Certificate::Disagreement { plan }) = &certificate {
        eprintln!(
            "error: internal error — please report it with this message\n  epicycle {}\n  \
             the search answered `unsolvable`, but the exhaustive re-proof found a {} plan \
             ({} nodes); no answer is given\n  domain: {}\n  problem: {}\n  the plan found:",
            env!("CARGO_PKG_VERSION"),
            plan.guarantee,
            plan.nodes.len(),
            args.domain.display(),
            args.problem.display()
        );
        eprintln!("{}", plan.to_json(task));
        if args.json_summary {
            eprintln!(
                "{}",
                serde_json::json!({"outcome": "internal-error", "certificate": {"reproved": false, "disagreement": true, "guarantee": plan.guarantee.name()}})
            );
        }
        return exit::INTERNAL_ERROR;
    }
    let SolveOutcome::Solved(plan) = &result.outcome else {
        return summarize(&args, &result, certificate.as_ref());
    };
    // The plan is rendered and written before the summary, so that the summary (and its JSON
    // `stages`) covers the output stage, and a plan found but not written gets one summary, the
    // timeout's, rather than `solved` followed by `timeout`.
    let text = match render_plan(plan, task, args.format) {
        Ok(text) => text,
        Err(message) => {
            summarize(&args, &result, certificate.as_ref());
            eprintln!("{message}");
            return exit::UNSUPPORTED;
        }
    };
    // Past the limit, no plan is written: the harness counts the run as a timeout.
    let over = budget.exhausted();
    // Test-only hook (builds with debug assertions): pretend the limit passed just after the
    // search, so that tests see a plan found but not written.
    #[cfg(debug_assertions)]
    let over = over.or_else(|| {
        std::env::var_os("EPICYCLE_TEST_LIMIT_AFTER_SEARCH").map(|_| epicycle_task::Exhausted::Time)
    });
    if let Some(reason) = over {
        return summarize_stopped(&args, &result, reason);
    }
    if let Err(e) = emit(&text, args.out.as_deref()) {
        return write_failed(&e, "the plan", args.out.as_deref());
    }
    let code = summarize(&args, &result, certificate.as_ref());
    if !args.json_summary {
        eprint!("{}", crate::hints::after_solve(&args, plan));
    }
    code
}

/// Re-proves an `unsolvable` answer: for twice the search's time (1 s to 60 s), or with
/// `--certify` as long as the limit allows; either way within the time left less a reserve, and
/// under three quarters of the memory cap, so that a re-proof that runs out ends itself and
/// the answer (`not re-proved`) is still written inside the run's limits.
fn certify(
    task: &epicycle_task::Task,
    config: &SearchConfig,
    args: &SolveArgs,
    spent: Duration,
) -> Certificate {
    // A labelling of a large graph is not interruptible: keep a tenth (at least half a second)
    // of the time left for it to overshoot into and for the output.
    let left = config
        .budget
        .remaining()
        .map(|d| d.saturating_sub((d / 10).max(Duration::from_millis(500))));
    if left.is_some_and(|d| d.is_zero()) {
        return Certificate::NotReproved {
            reason: "no time left".into(),
        };
    }
    let own = if args.certify {
        None
    } else {
        epicycle_plan::search::portfolio::REPROOF
            .share
            .duration(spent)
    };
    let share = match (own, left) {
        (Some(a), Some(b)) => Some(a.min(b)),
        (a, b) => a.or(b),
    };
    let mut reproof = config.clone();
    if let Some(cap) = config.budget.memory_limit() {
        reproof.budget = config.budget.clone().with_memory_limit(cap / 4 * 3);
    }
    epicycle_plan::certify(task, &reproof, share)
}

/// Renders a plan in `format`; SVG needs Graphviz.
pub fn render_plan(
    plan: &Plan,
    task: &epicycle_task::Task,
    format: PlanFormat,
) -> Result<String, String> {
    Ok(match format {
        PlanFormat::Text => plan.to_text(task),
        PlanFormat::Json => {
            let mut s = plan.to_json_string(task);
            s.push('\n');
            s
        }
        PlanFormat::Dot => plan.to_dot(task),
        PlanFormat::Svg => dot_to_svg(&plan.to_dot(task))?,
    })
}

/// Runs Graphviz `dot -Tsvg`, with the CLI's messages.
pub fn dot_to_svg(dot: &str) -> Result<String, String> {
    epicycle_plan::dot_to_svg(dot).map_err(|e| match e {
        epicycle_plan::SvgError::DotMissing => "error: --format svg needs Graphviz `dot`, which is not installed\n  = help: install Graphviz (Debian: apt-get install graphviz), or use --format dot".to_string(),
        epicycle_plan::SvgError::DotFailed(message) => format!("error: dot failed: {message}"),
    })
}

pub fn verify(args: VerifyArgs, budget: &Budget) -> Exit {
    if args.worlds {
        return verify_worlds(&args);
    }
    let json = args.format == TextOrJson::Json;
    let loaded = match load_within(&args.domain, &args.problem, args.format, budget, json) {
        Ok(loaded) => loaded,
        Err(code) => return code,
    };
    let loaded = std::mem::ManuallyDrop::new(loaded);
    let task = &loaded.task;
    let text = match std::fs::read_to_string(&args.plan) {
        Ok(t) => t,
        Err(e) => {
            eprintln!("error: cannot read {}: {e}", args.plan.display());
            return exit::INPUT_ERROR;
        }
    };
    let plan = match Plan::from_json(task, &text) {
        Ok(p) => p,
        Err(e) => {
            eprintln!("error: {}: {e}", args.plan.display());
            return exit::INPUT_ERROR;
        }
    };
    enter(Stage::Verification);
    let verdict = epicycle_plan::verify(task, &plan);
    enter(Stage::Output);
    match (args.format, &verdict) {
        (TextOrJson::Json, Ok(v)) => println!(
            "{}",
            serde_json::json!({"valid": true, "guarantee": v.guarantee.name(), "strongest": v.strongest.name(), "reasoning": plan.reasoning.name(), "reachable_nodes": v.reachable_nodes, "simulated_worlds": v.simulated_worlds})
        ),
        (TextOrJson::Json, Err(e)) => println!(
            "{}",
            serde_json::json!({"valid": false, "violation": e.to_string()})
        ),
        (TextOrJson::Text, Ok(v)) => {
            if plan.reasoning == epicycle_plan::Reasoning::Cases {
                println!(
                    "valid: {} plan by cases ({} reachable nodes, run in each of {} initial worlds)",
                    v.guarantee, v.reachable_nodes, v.simulated_worlds
                );
            } else {
                println!(
                    "valid: {} plan ({} reachable nodes)",
                    v.guarantee, v.reachable_nodes
                );
            }
            if v.strongest != v.guarantee {
                println!("note: the plan is also {}", v.strongest);
            }
        }
        (TextOrJson::Text, Err(e)) => println!("invalid: {e}"),
    }
    if verdict.is_ok() {
        exit::OK
    } else {
        exit::INVALID_PLAN
    }
}

/// `verify --worlds`: the independent checker (`epicycle-check`), on the lowered model only.
fn verify_worlds(args: &VerifyArgs) -> Exit {
    let model = match epicycle_check::model_from_files(&args.domain, &args.problem) {
        Ok(m) => m,
        Err(diagnostics) => {
            eprint!("{diagnostics}");
            return exit::INPUT_ERROR;
        }
    };
    let text = match std::fs::read_to_string(&args.plan) {
        Ok(t) => t,
        Err(e) => {
            eprintln!("error: cannot read {}: {e}", args.plan.display());
            return exit::INPUT_ERROR;
        }
    };
    let options = epicycle_check::Options {
        max_worlds: args.max_worlds.max(1),
        ..Default::default()
    };
    let report = match epicycle_check::check(&model, &text, &options) {
        Ok(r) => r,
        Err(e) => {
            let (code, kind) = match e {
                epicycle_check::CheckError::Plan(_) => (exit::INPUT_ERROR, "error"),
                epicycle_check::CheckError::Unsupported(_) => (exit::UNSUPPORTED, "unsupported"),
            };
            match args.format {
                TextOrJson::Json => {
                    println!(
                        "{}",
                        serde_json::json!({"valid": null, kind: e.to_string()})
                    )
                }
                TextOrJson::Text => println!("{e}"),
            }
            return code;
        }
    };
    match args.format {
        TextOrJson::Json => {
            let f = report.first_failure.as_ref().map(|f| {
                serde_json::json!({"index": f.index, "world": f.world, "node": f.node,
                    "reason": f.reason,
                    "run": f.run.iter().map(|s| serde_json::json!({"node": s.node, "actions": s.actions, "change": s.change})).collect::<Vec<_>>()})
            });
            println!(
                "{}",
                serde_json::json!({"valid": report.valid(), "guarantee": report.guarantee,
                    "worlds_checked": report.worlds_checked, "exhaustive": report.exhaustive,
                    "worlds_failing": report.worlds_failing,
                    "configurations": report.configurations, "first_failure": f})
            )
        }
        TextOrJson::Text => print!("{}", epicycle_check::render(&report)),
    }
    if report.valid() {
        exit::OK
    } else {
        exit::INVALID_PLAN
    }
}
