//! Runs a three-robot team at 0 %, 10 % and 30 % message loss, removing the
//! attacker after 20 s, and prints the metrics of each run.
//!
//! `cargo run -p epicycle-coord --example team`

use epicycle_coord::{run_team, TeamConfig, TeamReport};

/// Runs `config` once without kills to find the attacker at `at`, then again with that robot removed then.
fn kill_the_attacker(config: &TeamConfig, at: f64) -> TeamReport {
    let baseline = run_team(config).expect("the configuration is valid");
    let attacker = baseline.holders_at("attacker", at)[0];
    run_team(&TeamConfig {
        kills: vec![(attacker, at)],
        ..config.clone()
    })
    .expect("the configuration is valid")
}

fn main() {
    for loss in [0.0, 0.1, 0.3] {
        for hysteresis in [true, false] {
            let config = TeamConfig {
                loss,
                hysteresis,
                duration: 120.0,
                seed: 7,
                ..TeamConfig::default()
            };
            let r = kill_the_attacker(&config, 20.0);
            println!(
                "loss {loss:.1} hysteresis {hysteresis:5}: latency {:?} s, duplicate {:.2} s, \
                 disagreement {:.2} s, role changes {} ({:.1}/min), {:.2} B/message, \
                 {:.2} messages/s/robot",
                r.reassignment_latency_s,
                r.duplicate_role_s,
                r.disagreement_s,
                r.role_changes,
                r.role_changes_per_minute,
                r.bytes_per_message,
                r.messages_per_second,
            );
        }
    }
}
