//! `epicycle robot`: one robot of a team as its own process, over Zenoh on explicit endpoints,
//! so a team can span machines. `epicycle team --transport zenoh` starts its local robots
//! through this same command.
//!
//! The loop itself is [`epicycle_coord::run_realtime`]; this module parses the endpoints,
//! opens the transport, picks the start time and prints the robot's [`RobotEvent`]s as JSON
//! lines on stdout.

use crate::exit::{self, Exit};
use clap::Args;

/// A Zenoh endpoint of the form `tcp/HOST:PORT`, checked when the command line is read.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct Endpoint {
    /// The host: a name, an IPv4 address or an IPv6 address in brackets.
    pub host: String,
    /// The TCP port, 1 to 65535.
    pub port: u16,
}

impl std::fmt::Display for Endpoint {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(f, "tcp/{}:{}", self.host, self.port)
    }
}

const EXAMPLE: &str = "expected tcp/HOST:PORT, e.g. tcp/192.168.1.10:7447";

/// Parses `tcp/HOST:PORT`; the message says what is wrong (clap adds the flag and the value).
pub fn endpoint(s: &str) -> Result<Endpoint, String> {
    let Some((protocol, address)) = s.split_once('/') else {
        return Err(format!("{EXAMPLE} (no protocol: write tcp/{s})"));
    };
    if protocol != "tcp" {
        return Err(format!(
            "{EXAMPLE} (`{protocol}`: this epicycle's Zenoh speaks tcp only)"
        ));
    }
    let Some((host, port)) = address.rsplit_once(':') else {
        return Err(format!("{EXAMPLE} (no port after the host)"));
    };
    let port: u16 = match port.parse() {
        Ok(p) if p > 0 => p,
        _ => {
            return Err(format!(
                "{EXAMPLE} (`{port}` is not a port from 1 to 65535)"
            ))
        }
    };
    let bracketed = host.len() > 2 && host.starts_with('[') && host.ends_with(']');
    let allowed = |c: char| c.is_ascii_alphanumeric() || matches!(c, '.' | '-' | '_');
    if host.is_empty() {
        return Err(format!("{EXAMPLE} (no host before the port)"));
    }
    if bracketed {
        let inner = &host[1..host.len() - 1];
        if inner.parse::<std::net::Ipv6Addr>().is_err() {
            return Err(format!("{EXAMPLE} (`{inner}` is not an IPv6 address)"));
        }
    } else if host.contains(':') {
        return Err(format!(
            "{EXAMPLE} (an IPv6 address goes in brackets: tcp/[{host}]:{port})"
        ));
    } else if !host.chars().all(allowed) {
        return Err(format!(
            "{EXAMPLE} (`{host}` is not a host name or address)"
        ));
    }
    Ok(Endpoint {
        host: host.to_owned(),
        port,
    })
}

/// A robot id: 1 to 64, as for `--robots`.
fn robot_id(s: &str) -> Result<u16, String> {
    crate::args::int_in(s, 1, 64, "a robot id")
}

/// The arguments of `epicycle robot`.
#[derive(Args, Debug)]
pub struct RobotArgs {
    /// This robot's id (1 to 64), unique in the team.
    #[arg(long, value_parser = robot_id)]
    pub id: u16,
    /// A Zenoh endpoint to listen on for teammates, tcp/HOST:PORT (repeatable).
    #[arg(long, value_name = "ENDPOINT", value_parser = endpoint)]
    pub listen: Vec<Endpoint>,
    /// Teammates' endpoints to connect to, tcp/HOST:PORT (repeatable or comma-separated).
    #[arg(long, value_name = "ENDPOINT", value_delimiter = ',', value_parser = endpoint)]
    pub connect: Vec<Endpoint>,
    /// The team's size: every robot 1..=N must be heard by --peer-timeout, or this robot
    /// stops with exit 20 (without it, the robot plays with whoever it hears).
    #[arg(long, value_name = "N", value_parser = crate::args::robots)]
    pub robots: Option<u16>,
    /// Seconds after the start by which every teammate of --robots must have been heard.
    #[arg(long, value_name = "SECONDS", default_value_t = 20.0, value_parser = crate::args::sim_seconds)]
    pub peer_timeout: f64,
    /// Roles in priority order, the same on every robot of the team.
    #[arg(
        long,
        value_delimiter = ',',
        default_value = "goalkeeper,defender,attacker"
    )]
    pub roles: Vec<String>,
    /// Probability that an outgoing message is dropped (to test a lossy link).
    #[arg(long, default_value_t = 0.0, value_parser = crate::args::probability)]
    pub loss: f64,
    /// Seconds to run after the start.
    #[arg(long, default_value_t = 30.0, value_parser = crate::args::sim_seconds)]
    pub duration: f64,
    /// Seed of the utilities' drift and of the losses (the team's seed: each robot draws its own).
    #[arg(long, default_value_t = 0, value_parser = crate::args::seed)]
    pub seed: u64,
    /// Turn off hysteresis (bonus for the current role, minimum hold time).
    #[arg(long)]
    pub no_hysteresis: bool,
    /// The team's common start, in milliseconds since the Unix epoch (needs synchronised
    /// clocks); the event times count from it [default: when the session is open].
    #[arg(long, value_name = "MS", conflicts_with = "start_from_stdin")]
    pub start_unix_ms: Option<u64>,
    /// Read the start (Unix milliseconds) from one line of stdin: how `epicycle team` starts
    /// its robots together.
    #[arg(long, hide = true)]
    pub start_from_stdin: bool,
}

/// Checks what clap cannot: the flags that depend on each other.
fn validate(args: &RobotArgs) -> Result<(), String> {
    if args.listen.is_empty() && args.connect.is_empty() {
        return Err(
            "robot needs --listen or --connect (or both): without an endpoint it can reach nobody\n  = help: e.g. --listen tcp/0.0.0.0:7447 on one robot and --connect tcp/HOST:7447 on the others"
                .into(),
        );
    }
    if let Some(n) = args.robots {
        if args.id > n {
            return Err(format!(
                "--id {} is not in the team of --robots {n} (ids 1 to {n})",
                args.id
            ));
        }
    }
    Ok(())
}

/// Runs `epicycle robot`.
pub fn robot(args: RobotArgs) -> Exit {
    let roles = match crate::team::role_set(&args.roles) {
        Ok(r) => r,
        Err(e) => {
            eprintln!("error: {e}");
            return exit::INPUT_ERROR;
        }
    };
    if let Err(e) = validate(&args) {
        eprintln!("error: {e}");
        return exit::INPUT_ERROR;
    }
    run(&args, roles)
}

#[cfg(not(feature = "zenoh"))]
fn run(_args: &RobotArgs, _roles: epicycle_coord::RoleSet) -> Exit {
    eprintln!(
        "error: this epicycle was built without Zenoh\n  = help: build with `cargo build --release -p epicycle-cli --features zenoh`"
    );
    exit::UNSUPPORTED
}

#[cfg(feature = "zenoh")]
fn run(args: &RobotArgs, roles: epicycle_coord::RoleSet) -> Exit {
    use epicycle_coord::transport::{ZenohConfig, ZenohTransport};
    use epicycle_coord::{
        run_realtime, unix_ms, CoordConfig, Coordinator, DriftingUtilities, RealTimeConfig,
        RealTimeError, RobotEvent, RobotId, RobotLoop,
    };

    let me = RobotId(args.id);
    let zenoh = ZenohConfig {
        key: "epicycle/coord".to_owned(),
        listen: args.listen.iter().map(Endpoint::to_string).collect(),
        connect: args.connect.iter().map(Endpoint::to_string).collect(),
    };
    let transport = match ZenohTransport::open(&zenoh) {
        Ok(t) => t,
        Err(e) => return open_failed(args, &e.to_string()),
    };
    let emit = |event: &RobotEvent| {
        // Stdout is line-buffered: each event reaches a reader as soon as it is printed.
        println!(
            "{}",
            serde_json::to_string(event).expect("events serialise")
        );
    };
    emit(&RobotEvent::Ready { robot: me });
    let start_ms = if args.start_from_stdin {
        let mut line = String::new();
        let read = std::io::stdin().read_line(&mut line);
        match line.trim().parse() {
            Ok(ms) if read.is_ok() => ms,
            // The parent went away before the start: nothing to do.
            _ => return exit::OK,
        }
    } else {
        args.start_unix_ms.unwrap_or_else(unix_ms)
    };
    let config = if args.no_hysteresis {
        CoordConfig::default().without_hysteresis()
    } else {
        CoordConfig::default()
    };
    let coordinator = Coordinator::new(me, roles.clone(), config);
    let loss_seed =
        args.seed ^ 0x5eed_b005 ^ u64::from(args.id).wrapping_mul(0x9e37_79b9_7f4a_7c15);
    let mut robot = RobotLoop::new(coordinator, transport).with_send_loss(args.loss, loss_seed);
    let mut utilities = DriftingUtilities::for_robot(args.seed, me, roles.len(), 0.05);
    let realtime = RealTimeConfig {
        duration: args.duration,
        expect: args
            .robots
            .map_or_else(Vec::new, |n| (1..=n).map(RobotId).collect()),
        peer_timeout: args.peer_timeout,
        ..RealTimeConfig::default()
    };
    match run_realtime(&mut robot, &mut utilities, &realtime, start_ms, emit) {
        Ok(()) => exit::OK,
        Err(e @ RealTimeError::PeersMissing { .. }) => {
            eprintln!(
                "error: robot {}: {e}\n  = help: start the missing robots, and check that the endpoints reach them (this robot {})",
                args.id,
                endpoints(args)
            );
            Exit::from(epicycle_plan::vocab::ExitCode::Timeout)
        }
        Err(e) => {
            eprintln!("error: robot {}: {e}", args.id);
            exit::INTERNAL_ERROR
        }
    }
}

/// Describes this robot's endpoints for a message.
#[cfg(feature = "zenoh")]
fn endpoints(args: &RobotArgs) -> String {
    let join = |e: &[Endpoint]| {
        e.iter()
            .map(Endpoint::to_string)
            .collect::<Vec<_>>()
            .join(", ")
    };
    match (args.listen.is_empty(), args.connect.is_empty()) {
        (false, false) => format!(
            "listens on {} and connects to {}",
            join(&args.listen),
            join(&args.connect)
        ),
        (false, true) => format!("listens on {} and connects to nobody", join(&args.listen)),
        _ => format!("connects to {} and listens nowhere", join(&args.connect)),
    }
}

/// Reports a session that would not open, naming the `--listen` endpoint at fault when a
/// plain bind shows which one it is (taken, or not an address of this machine).
#[cfg(feature = "zenoh")]
fn open_failed(args: &RobotArgs, error: &str) -> Exit {
    for e in &args.listen {
        let host = e.host.trim_start_matches('[').trim_end_matches(']');
        if let Err(bind) = std::net::TcpListener::bind((host, e.port)) {
            eprintln!(
                "error: --listen {e}: cannot listen there: {bind}\n  = help: pick a free port, and an address of this machine (or 0.0.0.0 for all)"
            );
            return exit::INPUT_ERROR;
        }
    }
    eprintln!(
        "error: robot {}: cannot open the Zenoh session ({}): {error}",
        args.id,
        endpoints(args)
    );
    exit::INTERNAL_ERROR
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn endpoints_are_tcp_host_port() {
        let e = endpoint("tcp/192.168.1.10:7447").unwrap();
        assert_eq!((e.host.as_str(), e.port), ("192.168.1.10", 7447));
        assert_eq!(e.to_string(), "tcp/192.168.1.10:7447");
        assert_eq!(endpoint("tcp/[::1]:80").unwrap().host, "[::1]");
        assert_eq!(endpoint("tcp/robot-3.local:7447").unwrap().port, 7447);
    }

    #[test]
    fn a_bad_endpoint_says_what_is_wrong() {
        for (bad, why) in [
            ("127.0.0.1:7447", "no protocol"),
            ("udp/127.0.0.1:7447", "tcp only"),
            ("tcp/127.0.0.1", "no port"),
            ("tcp/127.0.0.1:0", "not a port"),
            ("tcp/127.0.0.1:70000", "not a port"),
            ("tcp/127.0.0.1:x", "not a port"),
            ("tcp/:7447", "no host"),
            ("tcp/::1:7447", "in brackets"),
            ("tcp/[zz]:7447", "not an IPv6 address"),
            ("tcp/a b:7447", "not a host name"),
        ] {
            let message = endpoint(bad).unwrap_err();
            assert!(message.contains(why), "{bad}: {message}");
            assert!(message.starts_with(EXAMPLE), "{bad}: {message}");
        }
    }
}
