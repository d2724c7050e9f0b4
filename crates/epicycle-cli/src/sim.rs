//! `epicycle sim`: the soccer scenarios of the paper's experiment.

use crate::exit::{self, Exit};
use crate::lang::TextOrJson;
use clap::Args;
use epicycle_sim::{run_scenario, ScenarioOptions, SimError};
use std::path::PathBuf;

#[derive(Args)]
pub struct SimArgs {
    /// exchange, exchange-no-sensing, pass-back, stuck or removal.
    #[arg(long, default_value = "exchange")]
    scenario: String,
    /// Seed of the run.
    #[arg(long, default_value_t = 1, value_parser = crate::args::seed)]
    seed: u64,
    /// Run without the viewer (the default; kept for scripts).
    #[arg(long)]
    headless: bool,
    /// Output format; with json the last line of stdout is one metrics object.
    #[arg(long, value_enum, default_value_t)]
    format: TextOrJson,
    /// Write the run as JSON lines (the viewer can open it).
    #[arg(long)]
    record: Option<PathBuf>,
    /// Serve the viewer (on 127.0.0.1, unless --bind) instead of printing metrics.
    #[arg(long)]
    serve: bool,
    /// Port for --serve.
    #[arg(long, default_value_t = 8017, value_parser = crate::args::port)]
    port: u16,
    /// Address for --serve to listen on (0.0.0.0 to let other machines connect).
    #[arg(long, default_value = "127.0.0.1")]
    bind: std::net::IpAddr,
}

fn report_error(e: &SimError) -> Exit {
    eprintln!("error: {e}");
    match e {
        SimError::UnknownScenario(..) => exit::INPUT_ERROR,
        SimError::Io(_) => exit::INPUT_ERROR,
        _ => exit::INTERNAL_ERROR,
    }
}

pub fn sim(args: SimArgs) -> Exit {
    let _ = args.headless;
    if args.serve {
        let addr = std::net::SocketAddr::new(args.bind, args.port);
        eprintln!(
            "serving scenario `{}` on http://{addr}/ (Ctrl-C to stop)",
            args.scenario
        );
        return match epicycle_sim::viewer::serve_on(&args.scenario, args.seed, addr) {
            Ok(()) => exit::OK,
            Err(e) => report_error(&e),
        };
    }
    let options = ScenarioOptions {
        record: args.record.clone(),
        ..Default::default()
    };
    match run_scenario(&args.scenario, args.seed, options) {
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
