//! `epicycle team --transport zenoh`: one OS process per robot over Zenoh on loopback.
//!
//! The parent picks free loopback ports, spawns one hidden `epicycle team-robot`
//! child per robot (one after the other, each connecting to the ones already
//! listening), sends them a common start time on stdin, SIGKILLs the robots of
//! `--kill` on time, collects the JSON lines the children print ([`RobotEvent`])
//! and turns them into the same [`TeamReport`] the memory transport prints.

use crate::exit::{self, Exit};
use crate::team::TeamArgs;
use epicycle_coord::RoleSet;

#[cfg(not(feature = "zenoh"))]
pub fn run(_args: &TeamArgs, _roles: RoleSet) -> Exit {
    eprintln!(
        "error: this epicycle was built without Zenoh\n  = help: build with `cargo build --release -p epicycle-cli --features zenoh`"
    );
    exit::UNSUPPORTED
}

#[cfg(feature = "zenoh")]
pub use with_zenoh::{robot, run, RobotArgs};

#[cfg(feature = "zenoh")]
mod with_zenoh {
    use super::*;
    use crate::team::role_set;
    use clap::Args;
    use epicycle_coord::transport::{ZenohConfig, ZenohTransport};
    use epicycle_coord::{
        Assignment, CoordConfig, Coordinator, KillReport, Message, RobotId, RoleChange, RoleId,
        SplitMix64, TeamConfig, TeamReport, Transport,
    };
    use serde::{Deserialize, Serialize};
    use std::collections::BTreeMap;
    use std::f64::consts::TAU;
    use std::io::{BufRead, BufReader, Read, Write};
    use std::process::{Child, ChildStdin, Command, Stdio};
    use std::sync::mpsc;
    use std::thread;
    use std::time::{Duration, Instant, SystemTime, UNIX_EPOCH};

    /// The control cycle of every robot process, in seconds.
    const TICK: f64 = 0.05;
    /// Amplitude of the per-tick utility noise, as in the memory transport.
    const UTILITY_NOISE: f64 = 0.05;
    /// How long a child may take to open its Zenoh session.
    const READY_TIMEOUT: Duration = Duration::from_secs(20);
    /// Time between the last child being ready and the start, for the sessions to connect.
    const SETTLE: Duration = Duration::from_millis(500);
    /// How long after the duration the parent waits before killing stragglers.
    const GRACE: Duration = Duration::from_secs(5);
    /// Seconds between two `stats` lines of a child.
    const STATS_EVERY: f64 = 1.0;

    /// The hidden `epicycle team-robot`: one robot of a Zenoh team, started by `epicycle team`.
    #[derive(Args, Debug)]
    pub struct RobotArgs {
        /// This robot's id (1..N).
        #[arg(long)]
        pub id: u16,
        /// Loopback TCP port to listen on.
        #[arg(long)]
        pub listen: u16,
        /// Loopback ports of the peers to connect to.
        #[arg(long, value_delimiter = ',')]
        pub peers: Vec<u16>,
        /// Roles in priority order, as for `epicycle team`.
        #[arg(
            long,
            value_delimiter = ',',
            default_value = "goalkeeper,defender,attacker"
        )]
        pub roles: Vec<String>,
        /// Probability that an outgoing message is dropped.
        #[arg(long, default_value_t = 0.0)]
        pub loss: f64,
        /// Seconds to run after the start.
        #[arg(long, default_value_t = 30.0)]
        pub duration: f64,
        /// Seed of the utilities' drift and of the losses.
        #[arg(long, default_value_t = 0)]
        pub seed: u64,
        /// Turn off hysteresis.
        #[arg(long)]
        pub no_hysteresis: bool,
        /// Start time in milliseconds since the Unix epoch; without it, read from one line of stdin.
        #[arg(long)]
        pub start_unix_ms: Option<u64>,
    }

    /// One line a robot process prints on stdout; `time` is seconds since the common start.
    #[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
    #[serde(tag = "event", rename_all = "snake_case")]
    pub enum RobotEvent {
        /// The Zenoh session is open and listening; the robot waits for the start time.
        Ready { robot: RobotId },
        /// The robot's role changed (its first role too).
        Role {
            time: f64,
            robot: RobotId,
            from: Option<String>,
            to: Option<String>,
        },
        /// The robot's computed assignment changed.
        Assignment {
            time: f64,
            robot: RobotId,
            assignment: Assignment,
        },
        /// Message counts so far (every second and at the end).
        Stats {
            time: f64,
            robot: RobotId,
            sent: u64,
            bytes: u64,
            dropped: u64,
            received: u64,
        },
        /// The robot ran its duration and exits.
        End { time: f64, robot: RobotId },
    }

    fn emit(event: &RobotEvent) {
        // Stdout is line-buffered: each event reaches the parent as soon as it is printed.
        println!(
            "{}",
            serde_json::to_string(event).expect("events serialise")
        );
    }

    fn unix_ms() -> u64 {
        SystemTime::now()
            .duration_since(UNIX_EPOCH)
            .map_or(0, |d| d.as_millis() as u64)
    }

    /// Seconds since the Unix time `start_ms` (negative before it).
    fn since(start_ms: u64) -> f64 {
        let now = SystemTime::now()
            .duration_since(UNIX_EPOCH)
            .map_or(0.0, |d| d.as_secs_f64());
        now - start_ms as f64 / 1000.0
    }

    fn round_time(t: f64) -> f64 {
        (t * 1e4).round() / 1e4
    }

    // The memory transport's utility model: offset plus a slow and a fast sinusoid.
    struct Drift {
        offset: f64,
        waves: [(f64, f64, f64); 2],
    }

    impl Drift {
        fn new(rng: &mut SplitMix64) -> Self {
            let offset = rng.range(0.35, 0.65);
            let slow = (
                rng.range(0.15, 0.3),
                rng.range(0.01, 0.04),
                rng.range(0.0, TAU),
            );
            let fast = (
                rng.range(0.03, 0.08),
                rng.range(0.05, 0.15),
                rng.range(0.0, TAU),
            );
            Self {
                offset,
                waves: [slow, fast],
            }
        }

        fn at(&self, t: f64) -> f64 {
            let wave = |&(a, f, p): &(f64, f64, f64)| a * (TAU * f * t + p).sin();
            self.offset + self.waves.iter().map(wave).sum::<f64>()
        }
    }

    /// Returns robot `id`'s drifts: the same draws as robot `id` of `run_team` with this seed.
    fn drifts(seed: u64, id: u16, roles: usize) -> Vec<Drift> {
        let mut rng = SplitMix64::new(seed);
        let mut all: Vec<Drift> = (0..usize::from(id) * roles)
            .map(|_| Drift::new(&mut rng))
            .collect();
        all.split_off((usize::from(id) - 1) * roles)
    }

    fn robot_rng(seed: u64, id: u16, stream: u64) -> SplitMix64 {
        SplitMix64::new(seed ^ stream ^ u64::from(id).wrapping_mul(0x9e37_79b9_7f4a_7c15))
    }

    /// Runs one robot: opens Zenoh, waits for the start, ticks every 50 ms for the duration.
    pub fn robot(args: RobotArgs) -> Exit {
        let roles = match role_set(&args.roles) {
            Ok(r) => r,
            Err(e) => {
                eprintln!("error: {e}");
                return exit::INPUT_ERROR;
            }
        };
        if args.id == 0 || !(0.0..=1.0).contains(&args.loss) || !args.duration.is_finite() {
            eprintln!(
                "error: team-robot needs --id >= 1, --loss in [0, 1] and a finite --duration"
            );
            return exit::INPUT_ERROR;
        }
        let me = RobotId(args.id);
        let mut transport =
            match ZenohTransport::open(&ZenohConfig::loopback(args.listen, &args.peers)) {
                Ok(t) => t,
                Err(e) => {
                    eprintln!("error: robot {}: cannot open Zenoh: {e}", args.id);
                    return exit::INTERNAL_ERROR;
                }
            };
        emit(&RobotEvent::Ready { robot: me });
        let start_ms = match args.start_unix_ms {
            Some(ms) => ms,
            None => {
                let mut line = String::new();
                let read = std::io::stdin().lock().read_line(&mut line);
                match line.trim().parse() {
                    Ok(ms) if read.is_ok() => ms,
                    // The parent went away before the start: nothing to do.
                    _ => return exit::OK,
                }
            }
        };

        let config = if args.no_hysteresis {
            CoordConfig::default().without_hysteresis()
        } else {
            CoordConfig::default()
        };
        let mut coordinator = Coordinator::new(me, roles.clone(), config);
        let drift = drifts(args.seed, args.id, roles.len());
        let mut noise = robot_rng(args.seed, args.id, 1);
        let mut loss = robot_rng(args.seed, args.id, 0x5eed_b005);
        let name = |r: Option<RoleId>| r.map(|r| roles.name(r).to_owned());
        let mut utilities = vec![0.0f32; roles.len()];
        let (mut sent, mut bytes, mut dropped, mut received) = (0u64, 0u64, 0u64, 0u64);
        let mut last_assignment: Option<Assignment> = None;
        let mut next_stats = STATS_EVERY;
        let mut last_now = f64::NEG_INFINITY;
        let mut step: u64 = 0;
        let stats = |time: f64, sent, bytes, dropped, received| RobotEvent::Stats {
            time: round_time(time),
            robot: me,
            sent,
            bytes,
            dropped,
            received,
        };
        loop {
            let scheduled = step as f64 * TICK;
            let wait = scheduled - since(start_ms);
            if wait > 0.0 {
                thread::sleep(Duration::from_secs_f64(wait));
            }
            // On schedule, the tick's own time: sleep overshoot would otherwise make every
            // fourth tick fall a hair short of the 0.2 s period and send at 4 Hz, not 5.
            let actual = since(start_ms);
            let now = if actual - scheduled < TICK {
                scheduled
            } else {
                actual
            };
            // The coordinator needs non-decreasing time; the wall clock may step back.
            let now = now.max(last_now);
            last_now = now;
            if now >= args.duration {
                break;
            }
            for packet in transport.receive().unwrap_or_default() {
                // The robot's own echoes and stale messages are the protocol's to ignore.
                if coordinator.receive_bytes(&packet, now).is_ok() {
                    received += 1;
                }
            }
            for (u, d) in utilities.iter_mut().zip(&drift) {
                *u = (d.at(now) + UTILITY_NOISE * noise.range(-1.0, 1.0)) as f32;
            }
            let before = coordinator.my_role();
            if let Some(message) = coordinator.tick(now, &utilities) {
                let encoded = Message::encode(&message);
                sent += 1;
                bytes += encoded.len() as u64;
                if loss.chance(args.loss) || transport.send(&encoded).is_err() {
                    dropped += 1;
                }
            }
            let after = coordinator.my_role();
            if after != before {
                emit(&RobotEvent::Role {
                    time: round_time(now),
                    robot: me,
                    from: name(before),
                    to: name(after),
                });
            }
            if last_assignment.as_ref() != Some(coordinator.assignment()) {
                last_assignment = Some(coordinator.assignment().clone());
                emit(&RobotEvent::Assignment {
                    time: round_time(now),
                    robot: me,
                    assignment: coordinator.assignment().clone(),
                });
            }
            if now >= next_stats {
                emit(&stats(now, sent, bytes, dropped, received));
                next_stats += STATS_EVERY;
            }
            // Skip the ticks missed while the machine was busy rather than bunch them up.
            step = (step + 1).max((now / TICK).floor() as u64 + 1);
        }
        let end = args.duration.max(0.0);
        emit(&stats(end, sent, bytes, dropped, received));
        emit(&RobotEvent::End {
            time: round_time(end),
            robot: me,
        });
        exit::OK
    }

    /// Returns `n` distinct free TCP ports on 127.0.0.1, found by binding port 0.
    ///
    /// The ports are released before the robots bind them; another process could
    /// take one in between, which then fails that robot's start loudly.
    pub fn free_ports(n: usize) -> std::io::Result<Vec<u16>> {
        let listeners = (0..n)
            .map(|_| std::net::TcpListener::bind("127.0.0.1:0"))
            .collect::<std::io::Result<Vec<_>>>()?;
        listeners
            .iter()
            .map(|l| l.local_addr().map(|a| a.port()))
            .collect()
    }

    struct Robot {
        id: u16,
        child: Child,
        stdin: Option<ChildStdin>,
        stderr: Option<thread::JoinHandle<String>>,
        killed_at: Option<f64>,
    }

    // Kills and reaps whatever is still running, also when the parent unwinds from a panic.
    struct Robots(Vec<Robot>);

    impl Drop for Robots {
        fn drop(&mut self) {
            for r in &mut self.0 {
                if matches!(r.child.try_wait(), Ok(None)) {
                    let _ = r.child.kill();
                    let _ = r.child.wait();
                }
            }
        }
    }

    fn validate(args: &TeamArgs) -> Result<(), String> {
        if args.robots == 0 {
            return Err("the team needs at least one robot".into());
        }
        if args.robots > 64 {
            return Err(format!(
                "{} robots: the Zenoh transport starts one process per robot, at most 64",
                args.robots
            ));
        }
        if !(0.0..=1.0).contains(&args.loss) {
            return Err(format!("loss probability {} is not in [0, 1]", args.loss));
        }
        if !(args.duration.is_finite() && args.duration >= 0.0) {
            return Err(format!("invalid duration {}", args.duration));
        }
        if let Some(&(r, _)) = args.kill.iter().find(|k| k.0 == 0 || k.0 > args.robots) {
            return Err(format!(
                "kill of robot {r}, which is not in the team of robots 1..={}",
                args.robots
            ));
        }
        Ok(())
    }

    fn spawn(args: &TeamArgs, id: u16, ports: &[u16]) -> std::io::Result<Child> {
        let index = usize::from(id) - 1;
        let peers: Vec<String> = ports[..index].iter().map(u16::to_string).collect();
        let mut command = Command::new(std::env::current_exe()?);
        command
            .arg("team-robot")
            .args(["--id", &id.to_string()])
            .args(["--listen", &ports[index].to_string()])
            .args(["--roles", &args.roles.join(",")])
            .args(["--loss", &args.loss.to_string()])
            .args(["--duration", &args.duration.to_string()])
            .args(["--seed", &args.seed.to_string()]);
        // Each robot connects to the ones already listening, so every pair is linked once.
        if !peers.is_empty() {
            command.args(["--peers", &peers.join(",")]);
        }
        if args.no_hysteresis {
            command.arg("--no-hysteresis");
        }
        command
            .stdin(Stdio::piped())
            .stdout(Stdio::piped())
            .stderr(Stdio::piped())
            .spawn()
    }

    /// Runs the team as one process per robot and prints the report like the memory transport.
    pub fn run(args: &TeamArgs, roles: RoleSet) -> Exit {
        if let Err(e) = validate(args) {
            eprintln!("error: {e}");
            return exit::INPUT_ERROR;
        }
        let n = args.robots;
        let ports = match free_ports(usize::from(n)) {
            Ok(p) => p,
            Err(e) => {
                eprintln!("error: cannot find free loopback ports: {e}");
                return exit::INTERNAL_ERROR;
            }
        };
        let (lines_tx, lines_rx) = mpsc::channel::<(u16, String)>();
        let mut robots = Robots(Vec::new());
        let mut lines: BTreeMap<u16, Vec<String>> = BTreeMap::new();
        let mut readers = Vec::new();
        for id in 1..=n {
            let mut child = match spawn(args, id, &ports) {
                Ok(c) => c,
                Err(e) => {
                    eprintln!("error: cannot start robot {id}: {e}");
                    return exit::INTERNAL_ERROR;
                }
            };
            let stdout = child.stdout.take().expect("stdout is piped");
            let tx = lines_tx.clone();
            readers.push(thread::spawn(move || {
                for line in BufReader::new(stdout).lines().map_while(Result::ok) {
                    if tx.send((id, line)).is_err() {
                        break;
                    }
                }
            }));
            let mut stderr = child.stderr.take().expect("stderr is piped");
            let stderr = thread::spawn(move || {
                let mut s = String::new();
                let _ = stderr.read_to_string(&mut s);
                s
            });
            robots.0.push(Robot {
                id,
                stdin: child.stdin.take(),
                child,
                stderr: Some(stderr),
                killed_at: None,
            });
            // Wait until this robot listens, so the next one can connect to it at once.
            let deadline = Instant::now() + READY_TIMEOUT;
            let robot = robots.0.last_mut().expect("just pushed");
            let ready = loop {
                match lines_rx.recv_timeout(Duration::from_millis(100)) {
                    Ok((from, line)) => {
                        let is_ready = from == id && line.contains("\"ready\"");
                        lines.entry(from).or_default().push(line);
                        if is_ready {
                            break true;
                        }
                    }
                    // A robot that cannot listen (its port taken) exits at once.
                    Err(_)
                        if Instant::now() < deadline
                            && matches!(robot.child.try_wait(), Ok(None)) => {}
                    Err(_) => break false,
                }
            };
            if !ready {
                let _ = robot.child.kill();
                let _ = robot.child.wait();
                let err = robot
                    .stderr
                    .take()
                    .and_then(|h| h.join().ok())
                    .unwrap_or_default();
                eprintln!("error: robot {id} did not open its Zenoh session\n{err}");
                return exit::INTERNAL_ERROR;
            }
        }
        drop(lines_tx);

        thread::sleep(SETTLE);
        let start_ms = unix_ms() + 100;
        for r in &mut robots.0 {
            if let Some(mut stdin) = r.stdin.take() {
                // A robot that died already shows up in its exit status below.
                let _ = writeln!(stdin, "{start_ms}");
            }
        }

        let mut kills: Vec<(u16, f64)> = args
            .kill
            .iter()
            .copied()
            .filter(|k| k.1 < args.duration)
            .collect();
        kills.sort_by(|a, b| a.1.total_cmp(&b.1));
        for (id, at) in kills {
            let wait = at - since(start_ms);
            if wait > 0.0 {
                thread::sleep(Duration::from_secs_f64(wait));
            }
            let r = &mut robots.0[usize::from(id) - 1];
            if r.killed_at.is_none() {
                let _ = r.child.kill();
                r.killed_at = Some(round_time(since(start_ms)));
            }
        }

        let deadline = Instant::now()
            + Duration::from_secs_f64((args.duration - since(start_ms)).max(0.0))
            + GRACE;
        let mut failed = Vec::new();
        for r in &mut robots.0 {
            let status = loop {
                match r.child.try_wait() {
                    Ok(Some(status)) => break Some(status),
                    Ok(None) if Instant::now() < deadline => {
                        thread::sleep(Duration::from_millis(50));
                    }
                    _ => {
                        let _ = r.child.kill();
                        let _ = r.child.wait();
                        break None;
                    }
                }
            };
            let err = r
                .stderr
                .take()
                .and_then(|h| h.join().ok())
                .unwrap_or_default();
            match status {
                _ if r.killed_at.is_some() => {}
                Some(s) if s.success() => {}
                Some(s) => failed.push(format!("robot {} exited with {s}\n{err}", r.id)),
                None => failed.push(format!("robot {} did not end in time; killed", r.id)),
            }
        }
        for reader in readers {
            let _ = reader.join();
        }
        for (from, line) in lines_rx.try_iter() {
            lines.entry(from).or_default().push(line);
        }

        let killed: Vec<(RobotId, f64)> = robots
            .0
            .iter()
            .filter_map(|r| r.killed_at.map(|t| (RobotId(r.id), t)))
            .collect();
        let events: Vec<RobotEvent> = lines
            .values()
            .flatten()
            .filter_map(|l| serde_json::from_str(l).ok())
            .collect();
        let config = TeamConfig {
            robots: n,
            roles,
            loss: args.loss,
            delay: 0.0,
            kills: killed,
            duration: args.duration,
            seed: args.seed,
            hysteresis: !args.no_hysteresis,
            tick: TICK,
            ..TeamConfig::default()
        };
        let report = report(config, &events);
        crate::team::print_report(&report, "zenoh", args.format);
        if failed.is_empty() {
            exit::OK
        } else {
            for f in failed {
                eprintln!("error: {f}");
            }
            exit::INTERNAL_ERROR
        }
    }

    // What the sweep over the merged events knows at one moment.
    #[derive(Default)]
    struct State {
        role: BTreeMap<RobotId, Option<String>>,
        assignment: BTreeMap<RobotId, Assignment>,
        dead: Vec<RobotId>,
    }

    impl State {
        fn live_roles(&self) -> impl Iterator<Item = (RobotId, &str)> + '_ {
            self.role
                .iter()
                .filter(|(r, _)| !self.dead.contains(r))
                .filter_map(|(&r, role)| role.as_deref().map(|name| (r, name)))
        }

        fn duplicated(&self, roles: &RoleSet) -> bool {
            roles.iter().any(|(_, spec)| {
                spec.at_most_one && self.live_roles().filter(|(_, n)| *n == spec.name).count() > 1
            })
        }

        fn disagree(&self) -> bool {
            let mut live = self
                .assignment
                .iter()
                .filter(|(r, _)| !self.dead.contains(r))
                .map(|(_, a)| a);
            live.next().is_some_and(|first| live.any(|a| a != first))
        }
    }

    enum Point<'a> {
        Kill(RobotId),
        Role(RobotId, &'a Option<String>),
        Assignment(RobotId, &'a Assignment),
    }

    /// Computes the memory transport's metrics from the robots' events and the kill times.
    pub fn report(config: TeamConfig, events: &[RobotEvent]) -> TeamReport {
        let roles = &config.roles;
        let kill_time = |r: RobotId| config.kills.iter().find(|k| k.0 == r).map(|k| k.1);
        // A killed robot's lines after its kill cannot exist; drop them should the clocks disagree.
        let alive_at = |r: RobotId, t: f64| kill_time(r).is_none_or(|k| t <= k);
        let mut timeline: Vec<RoleChange> = Vec::new();
        let mut points: Vec<(f64, Point<'_>)> = config
            .kills
            .iter()
            .map(|&(r, t)| (t, Point::Kill(r)))
            .collect();
        let mut last_stats: BTreeMap<RobotId, (f64, u64, u64, u64)> = BTreeMap::new();
        for e in events {
            match e {
                RobotEvent::Role {
                    time,
                    robot,
                    from,
                    to,
                } if alive_at(*robot, *time) => {
                    timeline.push(RoleChange {
                        time: *time,
                        robot: *robot,
                        from: from.clone(),
                        to: to.clone(),
                    });
                    points.push((*time, Point::Role(*robot, to)));
                }
                RobotEvent::Assignment {
                    time,
                    robot,
                    assignment,
                } if alive_at(*robot, *time) => {
                    points.push((*time, Point::Assignment(*robot, assignment)));
                }
                RobotEvent::Stats {
                    time,
                    robot,
                    sent,
                    bytes,
                    dropped,
                    ..
                } => {
                    let entry = last_stats.entry(*robot).or_insert((0.0, 0, 0, 0));
                    if *time >= entry.0 {
                        *entry = (*time, *sent, *bytes, *dropped);
                    }
                }
                _ => {}
            }
        }
        timeline.sort_by(|a, b| a.time.total_cmp(&b.time).then(a.robot.cmp(&b.robot)));
        // Events at the same time: kills first, so a takeover in the killing tick counts.
        points.sort_by(|a, b| a.0.total_cmp(&b.0));

        let mut kills: Vec<KillReport> = Vec::new();
        let mut state = State::default();
        let (mut duplicate_s, mut disagreement_s) = (0.0, 0.0);
        let mut previous = 0.0f64;
        let end = config.duration;
        let mut close_interval = |state: &State, until: f64, previous: &mut f64| {
            let until = until.min(end);
            if until > *previous {
                if state.duplicated(roles) {
                    duplicate_s += until - *previous;
                }
                if state.disagree() {
                    disagreement_s += until - *previous;
                }
                *previous = until;
            }
        };
        for (time, point) in &points {
            close_interval(&state, *time, &mut previous);
            match point {
                Point::Kill(r) => {
                    state.dead.push(*r);
                    let role = state.role.get(r).cloned().flatten();
                    let live = usize::from(config.robots) - state.dead.len();
                    kills.push(KillReport {
                        robot: *r,
                        time: *time,
                        expected_takeover: role
                            .as_deref()
                            .and_then(|n| roles.find(n))
                            .is_some_and(|id| id.index() < live),
                        role,
                        taken_over_by: None,
                        latency_s: None,
                    });
                }
                Point::Role(r, to) => {
                    state.role.insert(*r, (*to).clone());
                }
                Point::Assignment(r, a) => {
                    state.assignment.insert(*r, (*a).clone());
                }
            }
            for k in kills.iter_mut().filter(|k| k.taken_over_by.is_none()) {
                let Some(role) = k.role.as_deref() else {
                    continue;
                };
                if let Some((holder, _)) = state.live_roles().find(|(_, n)| *n == role) {
                    k.taken_over_by = Some(holder);
                    k.latency_s = Some(round_time((time - k.time).max(0.0)));
                }
            }
        }
        close_interval(&state, end, &mut previous);

        let (reassignment_latency_s, unrecovered_kills) =
            epicycle_coord::reassignment_summary(&kills);
        let role_changes = timeline.iter().filter(|c| c.from.is_some()).count();
        let minutes = config.duration / 60.0;
        let (live_s, sent, bytes, dropped) = last_stats.values().fold((0.0, 0, 0, 0), |a, s| {
            (a.0 + s.0, a.1 + s.1, a.2 + s.2, a.3 + s.3)
        });
        let ratio = |a: f64, b: f64| if b > 0.0 { a / b } else { 0.0 };
        let final_roles = (1..=config.robots)
            .map(RobotId)
            .map(|r| {
                let role = kill_time(r)
                    .is_none()
                    .then(|| state.role.get(&r).cloned().flatten())
                    .flatten();
                (r, role)
            })
            .collect();
        TeamReport {
            kills,
            reassignment_latency_s,
            unrecovered_kills,
            duplicate_role_s: round_time(duplicate_s),
            disagreement_s: round_time(disagreement_s),
            role_changes,
            role_changes_per_minute: ratio(role_changes as f64, minutes),
            bytes_per_message: ratio(bytes as f64, sent as f64),
            messages_per_second: ratio(sent as f64, live_s),
            messages_sent: sent,
            messages_lost: dropped,
            final_roles,
            timeline,
            config,
        }
    }
}
