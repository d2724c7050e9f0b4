//! Runs one scenario headless and prints its report: `cargo run -p epicycle-sim --example scenario -- exchange 1`.
fn main() {
    let args: Vec<String> = std::env::args().collect();
    let name = args.get(1).map_or("exchange", String::as_str);
    let seed = args.get(2).and_then(|s| s.parse().ok()).unwrap_or(1);
    let record = args.get(3).map(std::path::PathBuf::from);
    let options = epicycle_sim::ScenarioOptions {
        record,
        ..Default::default()
    };
    match epicycle_sim::run_scenario(name, seed, options) {
        Ok(report) => print!("{}", report.to_text()),
        Err(e) => eprintln!("error: {e}"),
    }
}
