//! The `epicycle` binary: parse, ground, solve, verify, run, team, robot, sim and demo.
//!
//! Exit codes (also in `docs/exit-codes.md`): 0 success; 1 plan rejected by `verify`; 10 no plan
//! of the requested guarantee exists; 11 search incomplete; 20 time limit; 21 memory limit;
//! 30 input error; 31 unsupported feature; 32 internal error; 130 interrupted; 141 a closed
//! pipe (stdout or stderr), quietly.

mod args;
mod completions;
mod demo;
mod exit;
mod hints;
mod lang;
mod output;
mod plan;
mod robot;
mod run;
mod sim;
mod summary;
mod team;
mod team_zenoh;

use clap::{Parser, Subcommand};
use epicycle_task::Budget;
use std::process::ExitCode;
use std::sync::atomic::{AtomicUsize, Ordering};
use std::time::{Duration, Instant};

/// Every heap allocation of the process goes through this counter, so `--memory-limit` caps
/// what the process holds, not an estimate of the search's structures. The limit stays
/// `usize::MAX`: an allocation refused here would abort; the stages stop cooperatively instead.
#[global_allocator]
static ALLOCATOR: cap::Cap<std::alloc::System> = cap::Cap::new(std::alloc::System, usize::MAX);

/// The resident size as the watchdog last read it: the heap count misses the allocator's own
/// overhead and fragmentation, which for millions of small vectors is a fifth of the heap.
static RESIDENT: AtomicUsize = AtomicUsize::new(0);

/// The bytes the process holds (the probe [`Budget`] reads): the larger of the heap count,
/// exact and current, and the resident size, complete but up to one watchdog tick old.
fn heap_bytes() -> usize {
    ALLOCATOR.allocated().max(RESIDENT.load(Ordering::Relaxed))
}

/// The resident set size from `/proc/self/status` (Linux; `None` elsewhere).
fn resident_bytes() -> Option<usize> {
    let status = std::fs::read_to_string("/proc/self/status").ok()?;
    let line = status.lines().find(|l| l.starts_with("VmRSS:"))?;
    let kb: usize = line.split_whitespace().nth(1)?.parse().ok()?;
    Some(kb * 1024)
}

/// Planning with sensing for robots in a changing world.
#[derive(Parser)]
#[command(name = "epicycle", version = env!("EPICYCLE_VERSION"), about, long_about = None)]
#[command(after_help = hints::EXAMPLES)]
struct Cli {
    #[command(subcommand)]
    command: Command,
}

#[derive(Subcommand)]
enum Command {
    /// Parse PDDL files and report every problem found (exit 0, or 30 with diagnostics).
    #[command(display_order = 7)]
    Parse(lang::ParseArgs),
    /// Parse and ground a domain and problem; print ground sizes.
    #[command(display_order = 8)]
    Ground(lang::GroundArgs),
    /// Search for a plan.
    #[command(display_order = 2)]
    Solve(plan::SolveArgs),
    /// Check a plan against a domain and problem (exit 0 valid, 1 not).
    #[command(display_order = 3)]
    Verify(plan::VerifyArgs),
    /// Execute a plan many times in a symbolic world with injected faults.
    #[command(display_order = 4)]
    Run(run::RunArgs),
    /// Run a team of robots assigning roles by utility functions.
    #[command(display_order = 6)]
    Team(team::TeamArgs),
    /// Run a soccer scenario of the paper's experiment (or serve its viewer).
    #[command(display_order = 5)]
    Sim(sim::SimArgs),
    /// Run the main job: the goalkeeper exchange, planned, verified, simulated, replayable.
    #[command(display_order = 1)]
    Demo,
    /// Print shell completions: `epicycle completions bash|zsh|fish > FILE`.
    #[command(display_order = 9)]
    Completions(completions::CompletionsArgs),
    /// Print the man page (roff): `epicycle man > epicycle.1`.
    #[command(display_order = 10)]
    Man,
    /// Run one robot of a team as its own process over Zenoh: `--id N --listen/--connect tcp/HOST:PORT`.
    #[command(display_order = 6)]
    Robot(robot::RobotArgs),
}

impl Command {
    /// The limits of the subcommands that take them.
    fn limits(&self) -> Option<&args::LimitArgs> {
        match self {
            Command::Ground(a) => Some(&a.limits),
            Command::Solve(a) => Some(&a.limits),
            Command::Verify(a) => Some(&a.limits),
            _ => None,
        }
    }

    /// Whether the summary is asked as JSON.
    fn json(&self) -> bool {
        match self {
            Command::Ground(a) => a.format == lang::TextOrJson::Json,
            Command::Solve(a) => a.json_summary,
            Command::Verify(a) => a.format == lang::TextOrJson::Json,
            _ => false,
        }
    }
}

/// How long past the limit the stages may take to stop (and free what they hold) before the
/// watchdog ends the process itself.
const GRACE: Duration = Duration::from_millis(400);
/// How often the watchdog looks at the clock and the heap.
const TICK: Duration = Duration::from_millis(20);

/// Runs `work` on a thread and waits for its exit code; past the budget's deadline (or over
/// its memory cap) by more than [`GRACE`], reports the stage and ends the process: no stage,
/// however long one of its steps, makes a run overstay its limit.
fn with_watchdog(
    budget: &Budget,
    json: bool,
    work: impl FnOnce() -> exit::Exit + Send + 'static,
) -> exit::Exit {
    let (tx, rx) = std::sync::mpsc::channel();
    // Parsing and the search recurse: give the worker a large stack (reserved, not used).
    let spawned = std::thread::Builder::new()
        .name("epicycle".into())
        .stack_size(512 << 20)
        .spawn(move || {
            let code = std::panic::catch_unwind(std::panic::AssertUnwindSafe(work))
                .unwrap_or(exit::INTERNAL_ERROR);
            let _ = tx.send(code);
        });
    if spawned.is_err() {
        return exit::INTERNAL_ERROR;
    }
    if !budget.has_time_limit() && budget.memory_limit().is_none() {
        return rx.recv().unwrap_or(exit::INTERNAL_ERROR);
    }
    let mut over_memory_since: Option<Instant> = None;
    loop {
        match rx.recv_timeout(TICK) {
            Ok(code) => return code,
            Err(std::sync::mpsc::RecvTimeoutError::Disconnected) => return exit::INTERNAL_ERROR,
            Err(std::sync::mpsc::RecvTimeoutError::Timeout) => {}
        }
        if budget.memory_limit().is_some() {
            if let Some(rss) = resident_bytes() {
                RESIDENT.store(rss, Ordering::Relaxed);
            }
        }
        let now = Instant::now();
        let late = budget.deadline().is_some_and(|d| now >= d + GRACE)
            || budget.cpu_deadline().is_some_and(|d| {
                epicycle_task::process_cpu_time().is_some_and(|used| used >= d + GRACE)
            });
        let reason = if late {
            Some(epicycle_task::Exhausted::Time)
        } else if budget.over_memory(0) {
            let since = *over_memory_since.get_or_insert(now);
            (now >= since + GRACE).then_some(epicycle_task::Exhausted::Memory)
        } else {
            over_memory_since = None;
            None
        };
        if let Some(reason) = reason {
            let code = output::report_stop(
                reason,
                output::stage(),
                "ended by the watchdog (the stage had not stopped yet)",
                json,
            );
            // `--stats` records where the checks were far apart; say it here too.
            eprint!("{}", output::check_gaps_text());
            std::process::exit(code.0.into());
        }
    }
}

/// Whether a panic is std's report of a write to a closed stdout or stderr.
fn is_broken_pipe(info: &std::panic::PanicHookInfo<'_>) -> bool {
    info.payload_as_str()
        .is_some_and(|m| m.starts_with("failed printing to std") && m.contains("Broken pipe"))
}

fn main() -> ExitCode {
    // The time limit counts from here: parsing the arguments and reading the files included.
    let start = Instant::now();
    output::set_start(start);
    epicycle_task::set_memory_probe(heap_bytes);
    // Usage errors are input errors (exit 30), like every other bad input.
    let cli = match Cli::try_parse() {
        Ok(cli) => cli,
        Err(e) => {
            let code = if e.use_stderr() {
                exit::INPUT_ERROR
            } else {
                exit::OK
            };
            let _ = e.print();
            return code.into();
        }
    };
    let args: Vec<String> = std::env::args().collect();
    // Bugs are panics: report them as internal errors with the version and arguments.
    std::panic::set_hook(Box::new(move |info| {
        // A reader that went away (`| head -1`) ends the run quietly, as SIGPIPE would.
        if is_broken_pipe(info) {
            std::process::exit(exit::BROKEN_PIPE.0.into());
        }
        eprintln!(
            "error: internal error — please report it with this message\n  epicycle {}\n  arguments: {}\n  {info}",
            env!("EPICYCLE_VERSION"),
            args.join(" ")
        );
    }));
    let budget = match cli.command.limits().map(|l| l.budget(start)) {
        None => Budget::unlimited(),
        Some(Ok(budget)) => budget,
        Some(Err(message)) => {
            eprintln!("error: {message}");
            return ExitCode::from(exit::INPUT_ERROR.0);
        }
    };
    let json = cli.command.json();
    let watched = budget.clone();
    let code = with_watchdog(&watched, json, move || match cli.command {
        Command::Parse(a) => lang::parse(a),
        Command::Ground(a) => lang::ground(a, &budget),
        Command::Solve(a) => plan::solve(a, &budget),
        Command::Verify(a) => plan::verify(a, &budget),
        Command::Run(a) => run::run(a),
        Command::Team(a) => team::team(a),
        Command::Sim(a) => sim::sim(a),
        Command::Demo => demo::demo(),
        Command::Completions(a) => completions::completions(a),
        Command::Man => completions::man(),
        Command::Robot(a) => robot::robot(a),
    });
    code.into()
}
