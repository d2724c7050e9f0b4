//! `epicycle parse` and `epicycle ground`.

use crate::args::LimitArgs;
use crate::exit::{self, Exit};
use crate::output::report_stop;
use clap::{Args, ValueEnum};
use epicycle_lang::{Diagnostic, SourceMap};
use epicycle_task::Budget;
use std::path::PathBuf;

/// How diagnostics and results are printed.
#[derive(Clone, Copy, Debug, PartialEq, Eq, ValueEnum, Default)]
pub enum TextOrJson {
    /// For people.
    #[default]
    Text,
    /// For programs.
    Json,
}

#[derive(Args)]
pub struct ParseArgs {
    /// PDDL files (domains or problems).
    #[arg(required = true)]
    files: Vec<PathBuf>,
    /// Output format of the diagnostics.
    #[arg(long, value_enum, default_value_t)]
    format: TextOrJson,
}

#[derive(Args)]
pub struct GroundArgs {
    /// The domain file.
    domain: PathBuf,
    /// The problem file.
    problem: PathBuf,
    /// Also print per-kind counts of the ground task.
    #[arg(long)]
    stats: bool,
    /// Output format.
    #[arg(long, value_enum, default_value_t)]
    pub format: TextOrJson,
    #[command(flatten)]
    pub limits: LimitArgs,
}

/// Errors printed in text form; the rest are counted.
const MAX_PRINTED_ERRORS: usize = 50;

/// Prints diagnostics to stderr (text, at most [`MAX_PRINTED_ERRORS`] errors), or as one JSON
/// array on stdout.
pub fn report(diagnostics: &[Diagnostic], sources: &SourceMap, format: TextOrJson) {
    match format {
        TextOrJson::Text => {
            // A file with thousands of mistakes: the first 50 errors say enough.
            let mut errors = 0usize;
            for d in diagnostics {
                if d.is_error() {
                    errors += 1;
                    if errors > MAX_PRINTED_ERRORS {
                        continue;
                    }
                }
                eprint!("{}", epicycle_lang::render(d, sources));
            }
            if errors > MAX_PRINTED_ERRORS {
                eprintln!(
                    "error: {} more error(s) not shown ({errors} in all)",
                    errors - MAX_PRINTED_ERRORS
                );
            }
        }
        TextOrJson::Json => {
            if !diagnostics.is_empty() {
                println!("{}", epicycle_lang::render_json(diagnostics, sources));
            }
        }
    }
}

pub fn parse(args: ParseArgs) -> Exit {
    let mut sources = SourceMap::new();
    let mut all = Vec::new();
    for f in &args.files {
        let (ast, mut diagnostics) = epicycle_lang::parse_file(&mut sources, f);
        // A domain is also checked as `ground` would check it (symbols, arities, scopes…).
        if let Some(ast) = &ast {
            epicycle_lang::check_domain(ast, &mut diagnostics);
        }
        all.extend(diagnostics);
    }
    report(&all, &sources, args.format);
    if epicycle_lang::has_errors(&all) {
        exit::INPUT_ERROR
    } else {
        if args.format == TextOrJson::Text {
            eprintln!(
                "parsed {} file(s): no errors, {} warning(s)",
                args.files.len(),
                all.len()
            );
        }
        exit::OK
    }
}

/// Loads a domain and problem, printing diagnostics; `None` means an input error was reported.
pub fn load(
    domain: &std::path::Path,
    problem: &std::path::Path,
    format: TextOrJson,
) -> Option<epicycle_lang::Loaded> {
    load_within(domain, problem, format, &Budget::unlimited(), false).ok()
}

/// Loads a domain and problem within `budget`, printing diagnostics; the error is the exit
/// code, after the diagnostics or the report of the stage the budget stopped (as JSON with
/// `json`).
pub fn load_within(
    domain: &std::path::Path,
    problem: &std::path::Path,
    format: TextOrJson,
    budget: &Budget,
    json: bool,
) -> Result<epicycle_lang::Loaded, Exit> {
    let mut enter = |stage: epicycle_lang::Stage| crate::output::enter(stage.into());
    match epicycle_lang::load_observed(domain, problem, budget, &mut enter) {
        Ok(loaded) => {
            report(&loaded.diagnostics, &loaded.sources, format);
            Ok(loaded)
        }
        Err(e) => {
            report(&e.diagnostics, &e.sources, format);
            match e.stopped {
                // An input error found before the budget ran out is still an input error.
                Some(s) if !epicycle_lang::has_errors(&e.diagnostics) => {
                    let progress = match s.stage {
                        epicycle_lang::Stage::Ground => format!(
                            "{} fluents, {} ground operators, {} bindings examined so far",
                            s.fluents, s.bindings, s.steps
                        ),
                        _ => "no ground task yet".to_string(),
                    };
                    Err(report_stop(s.reason, s.stage.name(), &progress, json))
                }
                _ => Err(exit::INPUT_ERROR),
            }
        }
    }
}

pub fn ground(args: GroundArgs, budget: &Budget) -> Exit {
    let json = args.format == TextOrJson::Json;
    let loaded = match load_within(&args.domain, &args.problem, args.format, budget, json) {
        Ok(loaded) => loaded,
        Err(code) => return code,
    };
    let task = &loaded.task;
    let s = &loaded.stats;
    let outcomes: usize = task.actions.iter().map(|a| a.outcomes.len()).sum();
    let sensing = task.actions.iter().filter(|a| a.is_sensing()).count();
    let nondeterministic = task
        .actions
        .iter()
        .filter(|a| a.is_nondeterministic())
        .count();
    let unknown = task
        .fluents
        .iter()
        .enumerate()
        .filter(|(i, f)| !f.hidden && task.initial.is_unknown(epicycle_task::FluentId(*i as u32)))
        .count();
    let fluents = task.fluents.iter().filter(|f| !f.hidden).count();
    let value = serde_json::json!({
        "task": task.name,
        "fluents": fluents,
        "actions": task.actions.len(),
        "outcomes": outcomes,
        "nondeterministic_actions": nondeterministic,
        "sensing_actions": sensing,
        "rules": task.rules.len(),
        "events": task.events.len(),
        "clauses": task.clauses.len(),
        "non_inertial": task.non_inertial.len(),
        "initially_unknown": unknown,
        "ground_seconds": s.ground_time.as_secs_f64(),
    });
    match args.format {
        TextOrJson::Json => println!("{value}"),
        TextOrJson::Text => {
            println!(
                "{}: {} fluents, {} actions ({} outcomes), {} sensing, {} rules, {} events; grounded in {:.3} s",
                task.name, fluents, task.actions.len(), outcomes, sensing, task.rules.len(), task.events.len(),
                s.ground_time.as_secs_f64()
            );
            if args.stats {
                println!("  nondeterministic actions: {nondeterministic}");
                println!("  :init constraints:        {}", task.clauses.len());
                println!("  non-inertial fluents:     {}", task.non_inertial.len());
                println!("  initially unknown:        {unknown}");
            }
        }
    }
    exit::OK
}
