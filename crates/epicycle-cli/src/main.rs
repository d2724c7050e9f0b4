//! The `epicycle` binary: parse, ground, solve, verify, run, team, sim and demo.
//!
//! Exit codes (also in `docs/exit-codes.md`): 0 success; 1 plan rejected by `verify`; 10 no plan
//! of the requested guarantee exists; 11 search incomplete; 20 time limit; 21 memory limit;
//! 30 input error; 31 unsupported feature; 32 internal error.

mod completions;
mod demo;
mod exit;
mod hints;
mod lang;
mod output;
mod plan;
mod run;
mod sim;
mod team;
mod team_zenoh;

use clap::{Parser, Subcommand};
use std::process::ExitCode;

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
    /// One robot process of `epicycle team --transport zenoh` (started by it, not by hand).
    #[cfg(feature = "zenoh")]
    #[command(hide = true)]
    TeamRobot(team_zenoh::RobotArgs),
}

fn main() -> ExitCode {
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
        eprintln!(
            "error: internal error — please report it with this message\n  epicycle {}\n  arguments: {}\n  {info}",
            env!("EPICYCLE_VERSION"),
            args.join(" ")
        );
    }));
    let result = std::panic::catch_unwind(|| match cli.command {
        Command::Parse(a) => lang::parse(a),
        Command::Ground(a) => lang::ground(a),
        Command::Solve(a) => plan::solve(a),
        Command::Verify(a) => plan::verify(a),
        Command::Run(a) => run::run(a),
        Command::Team(a) => team::team(a),
        Command::Sim(a) => sim::sim(a),
        Command::Demo => demo::demo(),
        Command::Completions(a) => completions::completions(a),
        Command::Man => completions::man(),
        #[cfg(feature = "zenoh")]
        Command::TeamRobot(a) => team_zenoh::robot(a),
    });
    match result {
        Ok(code) => code.into(),
        Err(_) => exit::INTERNAL_ERROR.into(),
    }
}
