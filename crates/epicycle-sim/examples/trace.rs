//! Prints a scenario's frames once a second, with events: `cargo run -p epicycle-sim --example trace -- stuck 1`.
fn main() {
    let args: Vec<String> = std::env::args().collect();
    let name = args.get(1).map_or("exchange", String::as_str);
    let seed = args.get(2).and_then(|s| s.parse().ok()).unwrap_or(1);
    let every = args.get(3).and_then(|s| s.parse().ok()).unwrap_or(10usize);
    let (_, recording) =
        epicycle_sim::simulate(name, seed, &epicycle_sim::ScenarioOptions::default()).unwrap();
    for (i, f) in recording.frames.iter().enumerate() {
        for e in &f.events {
            if e.kind != "sensing-loop" {
                println!("  {:6.2} {} {}", e.t, e.kind, e.text);
            }
        }
        if i % every == 0 {
            let robots: Vec<String> = f
                .robots
                .iter()
                .map(|r| {
                    format!(
                        "r{} {:>10} ({:5.2},{:5.2}) {} {}",
                        r.id,
                        r.role.as_deref().unwrap_or("-"),
                        r.x,
                        r.y,
                        r.node.map_or("-".into(), |n| n.to_string()),
                        r.action.as_deref().unwrap_or("-")
                    )
                })
                .collect();
            println!(
                "{:6.2} ball ({:5.2},{:5.2}) | {}",
                f.t,
                f.ball[0],
                f.ball[1],
                robots.join(" | ")
            );
        }
    }
}
