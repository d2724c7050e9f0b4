//! The PDDL front end of epicycle: source files, diagnostics, the lexer, the error-resilient
//! parser (→ [`Ast`]), lowering (→ lifted [`Model`]) and grounding (→ [`Task`]).
//!
//! Stages 1–3 of **parse → lower → ground** → solve → verify → execute. It reads classical PDDL
//! (STRIPS, typing, ADL conditions, conditional effects), FOND (`oneof` effects), contingent
//! planning (`:observe`, `(unknown …)`, `oneof`/`or` in `:init`, `:hidden`, PO-PRP sensors,
//! multi-valued variables) and the paper's extensions (`:non-inertial`, `:rule`, `:event`,
//! `:resources`, `:partial-observability`). Problems with the input are [`Diagnostic`]s with
//! stable codes, rendered like rustc ([`render`]) or as JSON ([`render_json`]).
//!
//! ```
//! let domain = "(define (domain d) (:requirements :non-deterministic)
//!   (:predicates (at ?l) (road ?a ?b))
//!   (:action move :parameters (?a ?b)
//!     :precondition (and (at ?a) (road ?a ?b))
//!     :effect (oneof (and (not (at ?a)) (at ?b)) (and))))";
//! let problem = "(define (problem p) (:domain d) (:objects l1 l2)
//!   (:init (at l1) (road l1 l2)) (:goal (at l2)))";
//! let loaded = epicycle_lang::load_str(domain, "d.pddl", problem, "p.pddl").unwrap();
//! let task = &loaded.task;
//! assert_eq!(task.actions.len(), 1);
//! assert_eq!(task.actions[0].name, "(move l1 l2)");
//! assert_eq!(task.actions[0].outcomes.len(), 2);
//! assert!(task.fluent_by_name("(at l2)").is_some());
//! assert!(task.fluent_by_name("(road l1 l2)").is_none()); // static, compiled away
//! ```

pub mod ast;
pub mod diagnostic;
mod ground;
pub mod lexer;
mod lower;
pub mod model;
pub mod parser;
pub mod source;

pub use ast::Ast;
pub use diagnostic::{has_errors, render, render_json, to_json, Code, Diagnostic, Severity};
pub use ground::{ground, ground_with_budget, GroundStats, GroundStopped};
pub use lower::lower;
pub use model::Model;
pub use source::{FileId, SourceMap, Span};

use epicycle_task::{Budget, Exhausted, Task};
use std::path::Path;

/// Adds `bytes` as a source file, reporting binary content and invalid UTF-8. Returns `None`
/// for a binary file (nothing to parse).
pub fn add_source(
    sources: &mut SourceMap,
    name: &str,
    bytes: &[u8],
    diagnostics: &mut Vec<Diagnostic>,
) -> Option<FileId> {
    if bytes.contains(&0) {
        diagnostics.push(
            Diagnostic::file(
                Code::BinaryFile,
                name,
                "the file is binary (it contains NUL bytes)",
            )
            .help("pass a PDDL text file"),
        );
        return None;
    }
    let text = String::from_utf8_lossy(bytes).into_owned();
    let invalid = std::str::from_utf8(bytes).is_err();
    let id = sources.add(name, text);
    if invalid {
        let file = sources.get(id)?;
        let at = file.text.find('\u{FFFD}').unwrap_or(0);
        let count = file.text.matches('\u{FFFD}').count();
        diagnostics.push(
            Diagnostic::new(
                Code::InvalidUtf8,
                Span::new(id, at, at + '\u{FFFD}'.len_utf8()),
                format!("the file is not valid UTF-8 ({count} invalid sequence(s))"),
            )
            .label("first invalid byte")
            .help("save the file as UTF-8 (PDDL is ASCII)"),
        );
    }
    Some(id)
}

/// Parses source text. Returns its definitions (usually one) and every diagnostic.
pub fn parse_definitions(
    sources: &mut SourceMap,
    name: &str,
    bytes: &[u8],
) -> (Vec<Ast>, Vec<Diagnostic>) {
    let mut diagnostics = Vec::new();
    let asts = add_source(sources, name, bytes, &mut diagnostics)
        .map(|id| parser::parse_source(sources, id, &mut diagnostics))
        .unwrap_or_default();
    (asts, diagnostics)
}

/// Parses source text. Returns the (first) AST, if the text holds a definition, and every
/// diagnostic.
pub fn parse_str(
    sources: &mut SourceMap,
    name: &str,
    bytes: &[u8],
) -> (Option<Ast>, Vec<Diagnostic>) {
    let (asts, diagnostics) = parse_definitions(sources, name, bytes);
    (asts.into_iter().next(), diagnostics)
}

fn read(sources: &mut SourceMap, path: &Path) -> (Vec<Ast>, Vec<Diagnostic>) {
    let name = path.display().to_string();
    match std::fs::read(path) {
        Ok(bytes) => parse_definitions(sources, &name, &bytes),
        Err(e) => (
            Vec::new(),
            vec![Diagnostic::file(
                Code::UnreadableFile,
                name,
                format!("cannot read the file: {e}"),
            )],
        ),
    }
}

/// Reads and parses a file. Returns the (first) AST, if the file holds a definition, and
/// every diagnostic.
pub fn parse_file(sources: &mut SourceMap, path: &Path) -> (Option<Ast>, Vec<Diagnostic>) {
    let (asts, diagnostics) = read(sources, path);
    (asts.into_iter().next(), diagnostics)
}

/// Checks a domain on its own, as far as a domain alone can show: declared symbols, arities,
/// types, variable scopes, duplicate actions (overloading by arity aside), rules, events and
/// sensing sections. Appends the diagnostics `lower` gives for them, with the same codes and
/// locations as [`load`] reports when a problem is given too; does nothing for a problem.
///
/// Objects a domain names without declaring them as constants are left to [`load`]: a problem
/// may declare them.
pub fn check_domain(domain: &Ast, diagnostics: &mut Vec<Diagnostic>) {
    let Ast::Domain(d) = domain else {
        return;
    };
    // An empty problem in no file: whatever lowering says about it is filtered out below.
    let nowhere = Span {
        file: u32::MAX,
        start: 0,
        end: 0,
    };
    let problem = Ast::Problem(ast::Problem {
        domain: d.name.clone(),
        span: nowhere,
        ..ast::Problem::default()
    });
    let mut all = Vec::new();
    let _ = lower(domain, &problem, &mut all);
    diagnostics.extend(all.into_iter().filter(|x| {
        x.code != Code::UnknownObject
            && x.primary
                .as_ref()
                .is_some_and(|l| l.span.file == d.span.file)
    }));
}

/// A grounded domain and problem.
#[derive(Debug)]
pub struct Loaded {
    /// The ground task, finalized.
    pub task: Task,
    /// The lifted model (names, types, objects, hidden states).
    pub model: Model,
    /// Warnings (no errors: those make [`load`] fail).
    pub diagnostics: Vec<Diagnostic>,
    /// The source files, for rendering the diagnostics.
    pub sources: SourceMap,
    /// Ground sizes and time.
    pub stats: GroundStats,
}

/// A stage of loading: where a budget ran out.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Stage {
    /// Reading and parsing the files.
    Parse,
    /// Lowering the syntax to the lifted model.
    Lower,
    /// Grounding the model.
    Ground,
}

impl Stage {
    /// The stage's name as the CLI prints it.
    pub fn name(self) -> &'static str {
        match self {
            Stage::Parse => "parsing",
            Stage::Lower => "lowering",
            Stage::Ground => "grounding",
        }
    }
}

/// The budget ran out while loading: why, in which stage, and how far grounding got.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Stopped {
    /// Why the budget ran out.
    pub reason: Exhausted,
    /// The stage that was running.
    pub stage: Stage,
    /// Fluents found so far (grounding only).
    pub fluents: usize,
    /// Ground operators found so far (grounding only).
    pub bindings: usize,
    /// Candidate bindings enumerated and facts matched so far (grounding only).
    pub steps: u64,
}

/// Why a load failed: every diagnostic (errors and warnings) with the sources to render them.
#[derive(Debug)]
pub struct LoadError {
    /// The diagnostics, errors first in file order.
    pub diagnostics: Vec<Diagnostic>,
    /// The source files, for rendering.
    pub sources: SourceMap,
    /// Set when the load stopped because its budget ran out (then there may be no error
    /// among the diagnostics).
    pub stopped: Option<Stopped>,
}

impl LoadError {
    /// Renders every diagnostic, rustc-style.
    pub fn render(&self) -> String {
        self.diagnostics
            .iter()
            .map(|d| render(d, &self.sources))
            .collect()
    }
}

/// Parses, lowers and grounds a domain and a problem file.
pub fn load(domain: &Path, problem: &Path) -> Result<Loaded, LoadError> {
    load_with_budget(domain, problem, &Budget::unlimited())
}

/// Like [`load`], stopping when `budget` runs out (checked between the stages and inside
/// grounding's loops); the error's `stopped` then says where.
pub fn load_with_budget(
    domain: &Path,
    problem: &Path,
    budget: &Budget,
) -> Result<Loaded, LoadError> {
    load_observed(domain, problem, budget, &mut |_| {})
}

// (strategy, issue #16 item 4: the CLI's `--stats` times each stage of loading.)
/// Like [`load_with_budget`], calling `on_stage` as each stage begins.
pub fn load_observed(
    domain: &Path,
    problem: &Path,
    budget: &Budget,
    on_stage: &mut dyn FnMut(Stage),
) -> Result<Loaded, LoadError> {
    on_stage(Stage::Parse);
    let mut sources = SourceMap::new();
    let (d, mut diagnostics) = read(&mut sources, domain);
    let (p, more) = read(&mut sources, problem);
    diagnostics.extend(more);
    finish(d, p, sources, diagnostics, budget, on_stage)
}

/// Like [`load`], from strings (for tests and embedding).
pub fn load_str(
    domain_src: &str,
    domain_name: &str,
    problem_src: &str,
    problem_name: &str,
) -> Result<Loaded, LoadError> {
    load_bytes(
        domain_src.as_bytes(),
        domain_name,
        problem_src.as_bytes(),
        problem_name,
    )
}

/// Like [`load`], from bytes that may be anything (binary, not UTF-8): never panics.
pub fn load_bytes(
    domain_src: &[u8],
    domain_name: &str,
    problem_src: &[u8],
    problem_name: &str,
) -> Result<Loaded, LoadError> {
    load_bytes_with_budget(
        domain_src,
        domain_name,
        problem_src,
        problem_name,
        &Budget::unlimited(),
    )
}

/// Like [`load_bytes`], stopping when `budget` runs out or is cancelled (checked between the
/// stages and inside grounding's loops); the error's `stopped` then says where.
pub fn load_bytes_with_budget(
    domain_src: &[u8],
    domain_name: &str,
    problem_src: &[u8],
    problem_name: &str,
    budget: &Budget,
) -> Result<Loaded, LoadError> {
    let mut sources = SourceMap::new();
    let (d, mut diagnostics) = parse_definitions(&mut sources, domain_name, domain_src);
    let (p, more) = parse_definitions(&mut sources, problem_name, problem_src);
    diagnostics.extend(more);
    finish(d, p, sources, diagnostics, budget, &mut |_| {})
}

/// Picks the definition of the wanted kind (a file may hold a domain and a problem).
fn pick(asts: Vec<Ast>, domain: bool) -> Option<Ast> {
    let wanted = |a: &Ast| matches!(a, Ast::Domain(_)) == domain;
    let i = asts.iter().position(wanted).unwrap_or(0);
    asts.into_iter().nth(i)
}

fn finish(
    domain: Vec<Ast>,
    problem: Vec<Ast>,
    sources: SourceMap,
    mut diagnostics: Vec<Diagnostic>,
    budget: &Budget,
    on_stage: &mut dyn FnMut(Stage),
) -> Result<Loaded, LoadError> {
    let fail = |diagnostics, sources| {
        Err(LoadError {
            diagnostics,
            sources,
            stopped: None,
        })
    };
    let stop = |diagnostics, sources, reason, stage| {
        Err(LoadError {
            diagnostics,
            sources,
            stopped: Some(Stopped {
                reason,
                stage,
                fluents: 0,
                bindings: 0,
                steps: 0,
            }),
        })
    };
    if let Some(reason) = budget.exhausted() {
        return stop(diagnostics, sources, reason, Stage::Parse);
    }
    let (Some(domain), Some(problem)) = (pick(domain, true), pick(problem, false)) else {
        return fail(diagnostics, sources);
    };
    on_stage(Stage::Lower);
    let model = lower(&domain, &problem, &mut diagnostics);
    if let Some(reason) = budget.exhausted() {
        return stop(diagnostics, sources, reason, Stage::Lower);
    }
    let Some(model) = model.filter(|_| !has_errors(&diagnostics)) else {
        return fail(diagnostics, sources);
    };
    on_stage(Stage::Ground);
    let grounded = match ground_with_budget(&model, &mut diagnostics, budget) {
        Ok(grounded) => grounded,
        Err(s) => {
            return Err(LoadError {
                diagnostics,
                sources,
                stopped: Some(Stopped {
                    reason: s.reason,
                    stage: Stage::Ground,
                    fluents: s.fluents,
                    bindings: s.bindings,
                    steps: s.steps,
                }),
            })
        }
    };
    match grounded {
        Some((task, stats)) if !has_errors(&diagnostics) => Ok(Loaded {
            task,
            model,
            diagnostics,
            sources,
            stats,
        }),
        _ => fail(diagnostics, sources),
    }
}
