//! Grounds one domain/problem pair and prints its sizes (or its diagnostics).
//!
//! `cargo run -p epicycle-lang --example ground_one --profile ci -- DOMAIN PROBLEM`

use std::path::Path;

fn main() {
    let args: Vec<String> = std::env::args().collect();
    if args.len() < 3 {
        eprintln!("usage: ground_one DOMAIN PROBLEM");
        std::process::exit(2);
    }
    let t = std::time::Instant::now();
    match epicycle_lang::load(Path::new(&args[1]), Path::new(&args[2])) {
        Ok(l) => {
            for d in &l.diagnostics {
                eprint!("{}", epicycle_lang::render(d, &l.sources));
            }
            println!("{:?} (total {:.2?})", l.stats, t.elapsed());
        }
        Err(e) => {
            eprint!("{}", e.render());
            std::process::exit(30);
        }
    }
}
