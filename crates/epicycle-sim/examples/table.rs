//! Runs every scenario on seeds 1..=N headless and prints a Markdown table of the metrics:
//! `cargo run -p epicycle-sim --example table -- 50`.
use epicycle_sim::{simulate, ScenarioOptions, SCENARIOS};

fn mean(v: &[f64]) -> String {
    if v.is_empty() {
        "-".into()
    } else {
        format!("{:.2}", v.iter().sum::<f64>() / v.len() as f64)
    }
}

fn main() {
    let n: u64 = std::env::args()
        .nth(1)
        .and_then(|s| s.parse().ok())
        .unwrap_or(50);
    println!("| scenario | completed | runs with violations | violations (sensing plan) | exchange s | latency s | sensing loops | role changes | plan failures | recoveries | sim s / wall s |");
    println!("|---|---|---|---|---|---|---|---|---|---|---|");
    for name in SCENARIOS {
        let (mut done, mut viol_runs, mut viol, mut viol_s) = (0, 0, 0, 0);
        let (mut ex, mut lat, mut loops, mut changes, mut fails, mut recs) =
            (vec![], vec![], vec![], vec![], vec![], vec![]);
        let (mut sim, mut wall) = (0.0, 0.0);
        for seed in 1..=n {
            let opts = ScenarioOptions {
                record_every: u64::MAX,
                ..Default::default()
            };
            let (r, _) = simulate(name, seed, &opts).unwrap();
            done += usize::from(r.completed);
            viol_runs += usize::from(r.violations > 0);
            viol += r.violations;
            viol_s += r.violations_with_sensing;
            ex.extend(r.exchange_time_s);
            lat.extend(r.reassignment_latency_s);
            loops.push(r.sensing_loops as f64);
            changes.push(r.role_changes as f64);
            fails.push(r.plan_failures as f64);
            recs.push(r.recoveries as f64);
            sim += r.sim_seconds;
            wall += r.wall_seconds;
        }
        println!(
            "| {name} | {done}/{n} | {viol_runs}/{n} | {viol} ({viol_s}) | {} | {} | {} | {} | {} | {} | {:.0} |",
            mean(&ex), mean(&lat), mean(&loops), mean(&changes), mean(&fails), mean(&recs), sim / wall
        );
    }
}
