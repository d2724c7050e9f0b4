//! `epicycle sim`: the soccer scenarios of the paper's experiment, and `epicycle sim sweep`,
//! the experiment itself.

use crate::exit::{self, Exit};
use crate::lang::TextOrJson;
use clap::{Args, Subcommand};
use epicycle_sim::library::PlanLibrary;
use epicycle_sim::params::{Noise, Params};
use epicycle_sim::sweep::{self, SweepSpec};
use epicycle_sim::{ScenarioOptions, SimError};
use std::path::PathBuf;

#[derive(Args)]
#[command(args_conflicts_with_subcommands = true)]
pub struct SimArgs {
    #[command(subcommand)]
    command: Option<SimCommand>,
    // Boxed: the run's flags would make `SimArgs` the largest `Command` variant by far.
    #[command(flatten)]
    run: Box<RunArgs>,
}

#[derive(Subcommand)]
enum SimCommand {
    /// Run every scenario over message loss × noise × seeds: write a CSV, an SVG plot and a
    /// Markdown table (the experiment of docs/experiment.md).
    Sweep(Box<SweepArgs>),
}

/// The parameters every run shares: a config file, and flags that override it.
#[derive(Args)]
struct WorldArgs {
    /// A TOML file with every parameter (see examples/soccer/experiment.toml); flags override it.
    #[arg(long)]
    config: Option<PathBuf>,
    /// Message loss probability, per message and per receiver (overrides world.message_loss).
    #[arg(long, value_parser = crate::args::probability)]
    loss: Option<f64>,
    /// Noise level S: every sensor error S metres, the sense-free-area misread probability S,
    /// every actuation error S (overrides the whole [noise] table).
    #[arg(long, value_parser = crate::args::probability)]
    noise: Option<f64>,
    /// Generate the role plans from DIR/<role>/{domain,problem}.pddl (the layout of
    /// examples/soccer/) instead of the copies built into the binary.
    #[arg(long, value_name = "DIR")]
    domains: Option<PathBuf>,
}

impl WorldArgs {
    fn params(&self) -> Result<Params, SimError> {
        let mut params = match &self.config {
            Some(path) => Params::load(path)?,
            None => Params::default(),
        };
        if let Some(loss) = self.loss {
            params.world.message_loss = loss;
        }
        if let Some(noise) = self.noise {
            params.noise = Noise::level(noise);
        }
        params
            .check()
            .map_err(|m| SimError::Config(format!("error in the flags: {m}")))?;
        Ok(params)
    }

    fn options(&self) -> Result<ScenarioOptions, SimError> {
        let params = self.params()?;
        let library = match &self.domains {
            Some(dir) => Some(PlanLibrary::leak_from_dir(dir)?),
            None => None,
        };
        Ok(ScenarioOptions {
            library,
            ..ScenarioOptions::from_params(&params)
        })
    }
}

#[derive(Args)]
struct RunArgs {
    /// exchange, exchange-no-sensing, pass-back, stuck or removal.
    #[arg(long, default_value = "exchange")]
    scenario: String,
    /// Seed of the run (start positions, ball placement, losses, noise, pushes).
    #[arg(long, default_value_t = 1, value_parser = crate::args::seed)]
    seed: u64,
    #[command(flatten)]
    world: WorldArgs,
    /// Simulated seconds to run (default: the scenario's own duration).
    #[arg(long, value_parser = crate::args::sim_seconds)]
    duration: Option<f64>,
    /// Run without the viewer (the default; kept for scripts).
    #[arg(long)]
    headless: bool,
    /// Output format; with json the last line of stdout is one metrics object.
    #[arg(long, value_enum, default_value_t)]
    format: TextOrJson,
    /// Write the run as JSON lines (the viewer can open it).
    #[arg(long)]
    record: Option<PathBuf>,
    /// Write the run's standalone replay page (one HTML file, no server needed).
    #[arg(long)]
    html: Option<PathBuf>,
    /// Serve the viewer (on 127.0.0.1, unless --bind) instead of printing metrics: the run of
    /// these flags (--loss, --noise, --config, --domains, --duration).
    #[arg(long)]
    serve: bool,
    /// Port for --serve.
    #[arg(long, default_value_t = 8017, value_parser = crate::args::port)]
    port: u16,
    /// Address for --serve to listen on (0.0.0.0 to let other machines connect).
    #[arg(long, default_value = "127.0.0.1")]
    bind: std::net::IpAddr,
}

#[derive(Args)]
struct SweepArgs {
    #[command(flatten)]
    world: WorldArgs,
    /// Seeds per cell (1..=N).
    #[arg(long, default_value_t = 50)]
    seeds: u64,
    /// Message losses to sweep, comma-separated.
    #[arg(long, value_delimiter = ',', default_value = "0,0.1,0.2,0.3")]
    losses: Vec<f64>,
    /// Noise levels to sweep, comma-separated.
    #[arg(long, value_delimiter = ',', default_value = "0,0.02,0.05")]
    noises: Vec<f64>,
    /// Scenarios to run, comma-separated (default: all).
    #[arg(long, value_delimiter = ',')]
    scenarios: Vec<String>,
    /// Output prefix: writes PREFIX.csv (one row per run), PREFIX-summary.csv, PREFIX.svg
    /// and PREFIX.md.
    #[arg(long, default_value = "benchmarks/results/experiment")]
    out: PathBuf,
    /// Worker threads (default: the number of CPUs).
    #[arg(long)]
    jobs: Option<usize>,
}

fn report_error(e: &SimError) -> Exit {
    eprintln!("error: {e}");
    // Every simulator error is about its input: a scenario, a file, a parameter or a domain
    // (with --domains; the embedded domains are tested).
    match e {
        // With --domains, a domain that does not load or solve is the user's input.
        SimError::UnknownScenario(..)
        | SimError::Io(_)
        | SimError::Config(_)
        | SimError::Domain(..) => exit::INPUT_ERROR,
    }
}

pub fn sim(args: SimArgs) -> Exit {
    match args.command {
        Some(SimCommand::Sweep(a)) => sweep(*a),
        None => run(*args.run),
    }
}

fn run(args: RunArgs) -> Exit {
    let _ = args.headless;
    let base = match args.world.options() {
        Ok(o) => o,
        Err(e) => return report_error(&e),
    };
    let options = ScenarioOptions {
        record: args.record.clone(),
        duration: args.duration,
        ..base
    };
    if args.serve {
        let addr = std::net::SocketAddr::new(args.bind, args.port);
        eprintln!(
            "serving scenario `{}` on http://{addr}/ (Ctrl-C to stop)",
            args.scenario
        );
        let served = epicycle_sim::viewer::serve_on(&args.scenario, args.seed, &options, addr);
        return match served {
            Ok(()) => exit::OK,
            Err(e) => report_error(&e),
        };
    }
    let outcome = epicycle_sim::simulate(&args.scenario, args.seed, &options).and_then(
        |(report, recording)| {
            if let Some(path) = &args.record {
                recording
                    .write(path)
                    .map_err(|e| SimError::Io(format!("cannot write {}: {e}", path.display())))?;
            }
            if let Some(path) = &args.html {
                epicycle_sim::write_replay_html(&recording, path)?;
            }
            Ok(report)
        },
    );
    match outcome {
        Ok(report) => {
            match args.format {
                TextOrJson::Text => print!("{}", report.to_text()),
                TextOrJson::Json => println!("{}", serde_json::to_string(&report).expect("json")),
            }
            exit::OK
        }
        Err(e) => report_error(&e),
    }
}

fn sweep(args: SweepArgs) -> Exit {
    let base = match args.world.options() {
        Ok(o) => o,
        Err(e) => return report_error(&e),
    };
    let scenarios = if args.scenarios.is_empty() {
        epicycle_sim::SCENARIOS
            .iter()
            .map(|s| s.to_string())
            .collect()
    } else {
        args.scenarios.clone()
    };
    let spec = SweepSpec {
        scenarios,
        losses: args.losses.clone(),
        noises: args.noises.clone(),
        seeds: args.seeds,
        params: base.params(),
        library: base.library,
        jobs: args.jobs.unwrap_or_else(|| {
            std::thread::available_parallelism().map_or(1, std::num::NonZero::get)
        }),
    };
    let started = std::time::Instant::now();
    let result = sweep::run(&spec, |done, total| {
        if done % 100 == 0 || done == total {
            eprintln!("sweep: {done}/{total} runs");
        }
    })
    .and_then(|rows| sweep::write_outputs(&spec, &rows, &args.out));
    match result {
        Ok(summary) => {
            print!("{summary}");
            eprintln!(
                "sweep: {:.0} s wall; wrote {}.csv, {}-summary.csv, {}.svg, {}.md",
                started.elapsed().as_secs_f64(),
                args.out.display(),
                args.out.display(),
                args.out.display(),
                args.out.display()
            );
            exit::OK
        }
        Err(e) => report_error(&e),
    }
}
