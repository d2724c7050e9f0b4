//! `epicycle team`: a team of robots assigning roles by utilities, with losses and kills.

use crate::exit::{self, Exit};
use crate::lang::TextOrJson;
use clap::{Args, ValueEnum};
use epicycle_coord::{run_team, RobotId, RoleSet, TeamConfig, TeamReport};

/// How the robots talk.
#[derive(Clone, Copy, Debug, PartialEq, Eq, ValueEnum, Default)]
pub enum TransportArg {
    /// The in-process bus (deterministic, simulated time).
    #[default]
    Memory,
    /// Zenoh on loopback, one OS process per robot (needs the `zenoh` cargo feature).
    Zenoh,
}

#[derive(Args)]
pub struct TeamArgs {
    /// Number of robots (ids 1..N).
    #[arg(long, default_value_t = 3, value_parser = crate::args::robots)]
    pub robots: u16,
    /// Roles in priority order; each is held by at most one robot.
    #[arg(
        long,
        value_delimiter = ',',
        default_value = "goalkeeper,defender,attacker"
    )]
    pub roles: Vec<String>,
    /// Transport.
    #[arg(long, value_enum, default_value_t)]
    pub transport: TransportArg,
    /// Probability that a message is lost.
    #[arg(long, default_value_t = 0.0, value_parser = crate::args::probability)]
    pub loss: f64,
    /// Remove a robot at a time: ROBOT@SECONDS (repeatable).
    #[arg(long, value_parser = parse_kill)]
    pub kill: Vec<(u16, f64)>,
    /// Seconds to run.
    #[arg(long, default_value_t = 30.0, value_parser = crate::args::sim_seconds)]
    pub duration: f64,
    /// Seed of the utilities' drift and of the message losses.
    #[arg(long, default_value_t = 0, value_parser = crate::args::seed)]
    pub seed: u64,
    /// Turn off hysteresis (bonus for the current role, minimum hold time).
    #[arg(long)]
    pub no_hysteresis: bool,
    /// Output format; with json the last line of stdout is one metrics object.
    #[arg(long, value_enum, default_value_t)]
    pub format: TextOrJson,
}

fn parse_kill(s: &str) -> Result<(u16, f64), String> {
    let (r, t) = s
        .split_once('@')
        .ok_or_else(|| format!("`{s}`: expected ROBOT@SECONDS, e.g. 2@10"))?;
    let robot = crate::args::robots(r).map_err(|e| format!("`{r}`: {e} (the robot id)"))?;
    let time = crate::args::sim_seconds(t).map_err(|e| format!("`{t}`: {e}"))?;
    Ok((robot, time))
}

/// Builds the role set from the names given.
pub fn role_set(names: &[String]) -> Result<RoleSet, String> {
    let mut roles = RoleSet::new();
    for n in names {
        let n = n.trim();
        if n.is_empty() {
            return Err("empty role name in --roles".into());
        }
        if roles.find(n).is_some() {
            return Err(format!("role `{n}` is listed twice"));
        }
        roles.add(n, true);
    }
    if roles.iter().next().is_none() {
        return Err("--roles names no role".into());
    }
    Ok(roles)
}

pub fn team(args: TeamArgs) -> Exit {
    let roles = match role_set(&args.roles) {
        Ok(r) => r,
        Err(e) => {
            eprintln!("error: {e}");
            return exit::INPUT_ERROR;
        }
    };
    if args.transport == TransportArg::Zenoh {
        return crate::team_zenoh::run(&args, roles);
    }
    let config = TeamConfig {
        robots: args.robots,
        roles,
        loss: args.loss,
        kills: args.kill.iter().map(|&(r, t)| (RobotId(r), t)).collect(),
        duration: args.duration,
        seed: args.seed,
        hysteresis: !args.no_hysteresis,
        ..TeamConfig::default()
    };
    let report = match run_team(&config) {
        Ok(r) => r,
        Err(e) => {
            eprintln!("error: {e}");
            return exit::INPUT_ERROR;
        }
    };
    print_report(&report, "memory", args.format);
    exit::OK
}

/// Prints a team's timeline and metrics, for people or as JSON lines (the last line one metrics object).
///
/// Shared by both transports, so `--transport memory` and `--transport zenoh` print the same shape.
pub fn print_report(report: &TeamReport, transport: &str, format: TextOrJson) {
    let metrics = serde_json::json!({
        "transport": transport,
        "robots": report.config.robots,
        "reassignment_latency_s": report.reassignment_latency_s,
        "unrecovered_kills": report.unrecovered_kills,
        "duplicate_role_s": report.duplicate_role_s,
        "disagreement_s": report.disagreement_s,
        "role_changes": report.role_changes,
        "role_changes_per_minute": report.role_changes_per_minute,
        "bytes_per_message": report.bytes_per_message,
        "messages_per_second": report.messages_per_second,
        "messages_sent": report.messages_sent,
        "messages_lost": report.messages_lost,
    });
    match format {
        TextOrJson::Json => {
            for c in &report.timeline {
                println!("{}", serde_json::to_string(c).expect("json"));
            }
            println!("{metrics}");
        }
        TextOrJson::Text => {
            println!(
                "role timeline ({} robots, loss {}, {} s):",
                report.config.robots, report.config.loss, report.config.duration
            );
            for c in &report.timeline {
                println!(
                    "  {:>7.2} s  robot {}: {} -> {}",
                    c.time,
                    c.robot.0,
                    c.from.as_deref().unwrap_or("-"),
                    c.to.as_deref().unwrap_or("-")
                );
            }
            for k in &report.kills {
                println!(
                    "  killed robot {} at {:.2} s (role {}): {}",
                    k.robot.0,
                    k.time,
                    k.role.as_deref().unwrap_or("-"),
                    match (k.taken_over_by, k.latency_s) {
                        (Some(r), Some(l)) => format!("taken over by robot {} after {l:.2} s", r.0),
                        _ if !k.expected_takeover => "no takeover needed".to_string(),
                        _ => "NOT taken over".to_string(),
                    }
                );
            }
            println!();
            let fmt = |o: Option<f64>| o.map_or("-".into(), |v| format!("{v:.2} s"));
            println!(
                "reassignment latency  {}",
                fmt(report.reassignment_latency_s)
            );
            println!("duplicate-role time   {:.2} s", report.duplicate_role_s);
            println!("disagreement time     {:.2} s", report.disagreement_s);
            println!(
                "role changes          {} ({:.1}/min)",
                report.role_changes, report.role_changes_per_minute
            );
            println!("bytes per message     {:.2}", report.bytes_per_message);
            println!(
                "messages per second   {:.2} per robot",
                report.messages_per_second
            );
        }
    }
}
