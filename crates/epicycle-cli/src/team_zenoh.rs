//! `epicycle team --transport zenoh`: one `epicycle robot` process per robot over Zenoh on
//! loopback.
//!
//! The parent picks free loopback ports, starts one `epicycle robot` per robot (one after the
//! other, each connecting to the ones already listening), sends them a common start time on
//! stdin, SIGKILLs the robots of `--kill` on time, collects the JSON lines the robots print
//! ([`RobotEvent`](epicycle_coord::RobotEvent)) and turns them into the same
//! [`TeamReport`](epicycle_coord::TeamReport) the memory transport prints
//! ([`epicycle_coord::report_from_events`]).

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
pub use with_zenoh::run;

#[cfg(feature = "zenoh")]
mod with_zenoh {
    use super::*;
    use epicycle_coord::{report_from_events, unix_ms, RobotEvent, RobotId, TeamConfig};
    use std::collections::BTreeMap;
    use std::io::{BufRead, BufReader, Read, Write};
    use std::process::{Child, ChildStdin, Command, Stdio};
    use std::sync::mpsc;
    use std::thread;
    use std::time::{Duration, Instant};

    /// How long a robot may take to open its Zenoh session.
    const READY_TIMEOUT: Duration = Duration::from_secs(20);
    /// Time between the last robot being ready and the start, for the sessions to connect.
    const SETTLE: Duration = Duration::from_millis(500);
    /// How long after the duration the parent waits before killing stragglers.
    const GRACE: Duration = Duration::from_secs(5);

    /// Seconds since the Unix time `start_ms` (negative before it).
    fn since(start_ms: u64) -> f64 {
        (unix_ms() as f64 - start_ms as f64) / 1000.0
    }

    fn round_time(t: f64) -> f64 {
        (t * 1e4).round() / 1e4
    }

    /// Returns `n` distinct free TCP ports on 127.0.0.1, found by binding port 0.
    ///
    /// The ports are released before the robots bind them; another process could
    /// take one in between, which then fails that robot's start loudly.
    fn free_ports(n: usize) -> std::io::Result<Vec<u16>> {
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

    impl Robot {
        fn stderr(&mut self) -> String {
            self.stderr
                .take()
                .and_then(|h| h.join().ok())
                .unwrap_or_default()
        }
    }

    // The robots and their output; kills and reaps whatever is still running when dropped,
    // also when the parent unwinds from a panic.
    struct Team {
        robots: Vec<Robot>,
        lines: mpsc::Receiver<(u16, String)>,
        lines_tx: Option<mpsc::Sender<(u16, String)>>,
        log: BTreeMap<u16, Vec<String>>,
        readers: Vec<thread::JoinHandle<()>>,
    }

    impl Drop for Team {
        fn drop(&mut self) {
            for r in &mut self.robots {
                if matches!(r.child.try_wait(), Ok(None)) {
                    let _ = r.child.kill();
                    let _ = r.child.wait();
                }
            }
        }
    }

    fn validate(args: &TeamArgs) -> Result<(), String> {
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

    /// The command line of robot `id`: `epicycle robot` on loopback, connected to the robots
    /// started before it, so every pair is linked once.
    fn robot_command(args: &TeamArgs, id: u16, ports: &[u16]) -> std::io::Result<Command> {
        let index = usize::from(id) - 1;
        let tcp = |port: &u16| format!("tcp/127.0.0.1:{port}");
        let mut command = Command::new(std::env::current_exe()?);
        command
            .arg("robot")
            .args(["--id", &id.to_string()])
            .args(["--listen", &tcp(&ports[index])])
            .args(["--roles", &args.roles.join(",")])
            .args(["--loss", &args.loss.to_string()])
            .args(["--duration", &args.duration.to_string()])
            .args(["--seed", &args.seed.to_string()])
            .arg("--start-from-stdin");
        // No --robots: the parent checks that every robot is up, and a robot killed early or
        // a total loss must not end the others.
        if index > 0 {
            let peers: Vec<String> = ports[..index].iter().map(tcp).collect();
            command.args(["--connect", &peers.join(",")]);
        }
        if args.no_hysteresis {
            command.arg("--no-hysteresis");
        }
        command
            .stdin(Stdio::piped())
            .stdout(Stdio::piped())
            .stderr(Stdio::piped());
        Ok(command)
    }

    impl Team {
        /// Starts robot `id` and waits until it listens, so the next one can connect to it.
        fn start_robot(&mut self, args: &TeamArgs, id: u16, ports: &[u16]) -> Result<(), String> {
            let mut child = robot_command(args, id, ports)
                .and_then(|mut c| c.spawn())
                .map_err(|e| format!("cannot start robot {id}: {e}"))?;
            let stdout = child.stdout.take().expect("stdout is piped");
            let tx = self.lines_tx.clone().expect("open until the start");
            self.readers.push(thread::spawn(move || {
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
            self.robots.push(Robot {
                id,
                stdin: child.stdin.take(),
                child,
                stderr: Some(stderr),
                killed_at: None,
            });
            let deadline = Instant::now() + READY_TIMEOUT;
            let robot = self.robots.last_mut().expect("just pushed");
            loop {
                match self.lines.recv_timeout(Duration::from_millis(100)) {
                    Ok((from, line)) => {
                        let ready = from == id && line.contains("\"ready\"");
                        self.log.entry(from).or_default().push(line);
                        if ready {
                            return Ok(());
                        }
                    }
                    // A robot that cannot listen (its port taken) exits at once.
                    Err(_)
                        if Instant::now() < deadline
                            && matches!(robot.child.try_wait(), Ok(None)) => {}
                    Err(_) => break,
                }
            }
            let _ = robot.child.kill();
            let _ = robot.child.wait();
            Err(format!(
                "robot {id} did not open its Zenoh session\n{}",
                robot.stderr()
            ))
        }

        /// Sends every robot the common start time and returns it.
        fn start(&mut self) -> u64 {
            self.lines_tx = None;
            thread::sleep(SETTLE);
            let start_ms = unix_ms() + 100;
            for r in &mut self.robots {
                if let Some(mut stdin) = r.stdin.take() {
                    // A robot that died already shows up in its exit status later.
                    let _ = writeln!(stdin, "{start_ms}");
                }
            }
            start_ms
        }

        /// Kills the robots of `--kill`, each at its time.
        fn kill_on_time(&mut self, args: &TeamArgs, start_ms: u64) {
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
                let r = &mut self.robots[usize::from(id) - 1];
                if r.killed_at.is_none() {
                    let _ = r.child.kill();
                    r.killed_at = Some(round_time(since(start_ms)));
                }
            }
        }

        /// Waits for every robot to end and returns what went wrong with those not killed.
        fn wait(&mut self, args: &TeamArgs, start_ms: u64) -> Vec<String> {
            let deadline = Instant::now()
                + Duration::from_secs_f64((args.duration - since(start_ms)).max(0.0))
                + GRACE;
            let mut failed = Vec::new();
            for r in &mut self.robots {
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
                let err = r.stderr();
                match status {
                    _ if r.killed_at.is_some() => {}
                    Some(s) if s.success() => {}
                    Some(s) => failed.push(format!("robot {} exited with {s}\n{err}", r.id)),
                    None => failed.push(format!("robot {} did not end in time; killed", r.id)),
                }
            }
            for reader in self.readers.drain(..) {
                let _ = reader.join();
            }
            for (from, line) in self.lines.try_iter() {
                self.log.entry(from).or_default().push(line);
            }
            failed
        }

        fn events(&self) -> Vec<RobotEvent> {
            self.log
                .values()
                .flatten()
                .filter_map(|l| serde_json::from_str(l).ok())
                .collect()
        }

        fn killed(&self) -> Vec<(RobotId, f64)> {
            self.robots
                .iter()
                .filter_map(|r| r.killed_at.map(|t| (RobotId(r.id), t)))
                .collect()
        }
    }

    /// Runs the team as one `epicycle robot` process per robot and prints the report like the
    /// memory transport.
    pub fn run(args: &TeamArgs, roles: RoleSet) -> Exit {
        if let Err(e) = validate(args) {
            eprintln!("error: {e}");
            return exit::INPUT_ERROR;
        }
        let ports = match free_ports(usize::from(args.robots)) {
            Ok(p) => p,
            Err(e) => {
                eprintln!("error: cannot find free loopback ports: {e}");
                return exit::INTERNAL_ERROR;
            }
        };
        let (lines_tx, lines) = mpsc::channel();
        let mut team = Team {
            robots: Vec::new(),
            lines,
            lines_tx: Some(lines_tx),
            log: BTreeMap::new(),
            readers: Vec::new(),
        };
        for id in 1..=args.robots {
            if let Err(e) = team.start_robot(args, id, &ports) {
                eprintln!("error: {e}");
                return exit::INTERNAL_ERROR;
            }
        }
        let start_ms = team.start();
        team.kill_on_time(args, start_ms);
        let failed = team.wait(args, start_ms);
        let config = TeamConfig {
            robots: args.robots,
            roles,
            loss: args.loss,
            delay: 0.0,
            kills: team.killed(),
            duration: args.duration,
            seed: args.seed,
            hysteresis: !args.no_hysteresis,
            tick: epicycle_coord::RealTimeConfig::default().tick,
            ..TeamConfig::default()
        };
        let report = report_from_events(config, &team.events());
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
}
