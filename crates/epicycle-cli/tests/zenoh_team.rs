//! Robots as separate `epicycle robot` processes over Zenoh on loopback with explicit
//! endpoints: a killed robot's role moves to another robot, a lossy `epicycle team` run ends
//! with every role held once, and a robot whose teammates never appear stops with a message.
//!
//! Slow to build (the `zenoh` feature): `cargo test -p epicycle-cli --features zenoh --profile ci --test zenoh_team`.
#![cfg(feature = "zenoh")]

use serde_json::Value;
use std::io::{BufRead, BufReader};
use std::process::{Child, Command, Stdio};
use std::sync::{mpsc, Mutex};
use std::thread;
use std::time::{Duration, Instant, SystemTime, UNIX_EPOCH};

const ROLES: [&str; 3] = ["goalkeeper", "defender", "attacker"];

// The two tests run their teams one at a time: six Zenoh processes on two cores blur the timing.
static ONE_TEAM_AT_A_TIME: Mutex<()> = Mutex::new(());

fn one_team_at_a_time() -> std::sync::MutexGuard<'static, ()> {
    ONE_TEAM_AT_A_TIME
        .lock()
        .unwrap_or_else(std::sync::PoisonError::into_inner)
}

fn epicycle() -> Command {
    Command::new(env!("CARGO_BIN_EXE_epicycle"))
}

fn free_ports(n: usize) -> Vec<u16> {
    let listeners: Vec<_> = (0..n)
        .map(|_| std::net::TcpListener::bind("127.0.0.1:0").expect("binds port 0"))
        .collect();
    listeners
        .iter()
        .map(|l| l.local_addr().unwrap().port())
        .collect()
}

fn unix_ms() -> u64 {
    SystemTime::now()
        .duration_since(UNIX_EPOCH)
        .unwrap()
        .as_millis() as u64
}

fn since(start_ms: u64) -> f64 {
    let now = SystemTime::now()
        .duration_since(UNIX_EPOCH)
        .unwrap()
        .as_secs_f64();
    now - start_ms as f64 / 1000.0
}

// Kills every robot process still running when the test ends, passed or not.
struct Team(Vec<Child>);

impl Drop for Team {
    fn drop(&mut self) {
        for c in &mut self.0 {
            let _ = c.kill();
            let _ = c.wait();
        }
    }
}

fn tcp(port: u16) -> String {
    format!("tcp/127.0.0.1:{port}")
}

/// Starts `n` `epicycle robot` processes at once, as on `n` machines: robot `i` listens on its
/// own port and connects to the robots before it, all with one start time two seconds away.
/// Returns them with the start time and a channel of their JSON lines.
fn start_team(n: u16, duration: f64) -> (Team, u64, mpsc::Receiver<Value>) {
    let ports = free_ports(usize::from(n));
    let start_ms = unix_ms() + 2000;
    let (tx, rx) = mpsc::channel();
    let mut team = Team(Vec::new());
    for id in 1..=n {
        let index = usize::from(id) - 1;
        let mut command = epicycle();
        command.args([
            "robot",
            "--id",
            &id.to_string(),
            "--listen",
            &tcp(ports[index]),
            "--robots",
            &n.to_string(),
            "--duration",
            &duration.to_string(),
            "--seed",
            "7",
            "--start-unix-ms",
            &start_ms.to_string(),
        ]);
        for &peer in &ports[..index] {
            command.args(["--connect", &tcp(peer)]);
        }
        let mut child = command
            .stdout(Stdio::piped())
            .spawn()
            .expect("starts a robot");
        let stdout = child.stdout.take().unwrap();
        let tx = tx.clone();
        thread::spawn(move || {
            for line in BufReader::new(stdout).lines().map_while(Result::ok) {
                let value: Value = serde_json::from_str(&line).expect("robot lines are JSON");
                if tx.send(value).is_err() {
                    break;
                }
            }
        });
        team.0.push(child);
    }
    (team, start_ms, rx)
}

/// Returns each robot's role after these role changes (objects with `robot` and `to`).
fn last_roles<'a>(changes: impl IntoIterator<Item = &'a Value>) -> Vec<(u64, Option<String>)> {
    let mut roles: Vec<(u64, Option<String>)> = Vec::new();
    for e in changes {
        let robot = e["robot"].as_u64().unwrap();
        let to = e["to"].as_str().map(str::to_owned);
        match roles.iter_mut().find(|r| r.0 == robot) {
            Some(r) => r.1 = to,
            None => roles.push((robot, to)),
        }
    }
    roles
}

#[test]
fn the_first_role_moves_to_another_robot_within_two_seconds_of_a_kill() {
    let _guard = one_team_at_a_time();
    let (mut team, start_ms, rx) = start_team(3, 9.0);
    let mut events = Vec::new();
    while since(start_ms) < 4.0 {
        if let Ok(e) = rx.recv_timeout(Duration::from_millis(20)) {
            events.push(e);
        }
    }
    events.extend(rx.try_iter());
    let ready = events.iter().filter(|e| e["event"] == "ready").count();
    assert_eq!(ready, 3, "every robot opened its session: {events:?}");
    let roles = last_roles(events.iter().filter(|e| e["event"] == "role"));
    let mut held: Vec<&str> = roles.iter().filter_map(|r| r.1.as_deref()).collect();
    held.sort_unstable();
    assert_eq!(
        held,
        ["attacker", "defender", "goalkeeper"],
        "the three robots found each other and split the roles by 4 s after the start: {events:?}"
    );
    let holder = roles
        .into_iter()
        .find(|r| r.1.as_deref() == Some(ROLES[0]))
        .map(|r| r.0)
        .unwrap_or_else(|| panic!("someone holds {} at 4 s: {events:?}", ROLES[0]));
    team.0[holder as usize - 1].kill().unwrap();
    let killed_at = since(start_ms);

    let deadline = Instant::now() + Duration::from_secs(15);
    let mut ended = 0;
    while ended < 2 && Instant::now() < deadline {
        if let Ok(e) = rx.recv_timeout(Duration::from_millis(100)) {
            ended += usize::from(e["event"] == "end");
            events.push(e);
        }
    }
    assert_eq!(ended, 2, "both survivors run to the end");
    let takeover = events
        .iter()
        .filter(|e| e["event"] == "role" && e["to"] == ROLES[0])
        .filter(|e| e["robot"] != holder)
        .map(|e| e["time"].as_f64().unwrap())
        .find(|&t| t >= killed_at - 0.05)
        .unwrap_or_else(|| panic!("nobody took {} after the kill: {events:?}", ROLES[0]));
    let latency = takeover - killed_at;
    eprintln!(
        "robot {holder} killed at {killed_at:.3} s; {} taken over after {latency:.3} s",
        ROLES[0]
    );
    assert!(latency < 2.0, "takeover after {latency} s");
    // Within about one timeout, not instantly: the survivors only notice the silence.
    assert!(
        latency > 0.5,
        "takeover after {latency} s, before the timeout"
    );
}

#[test]
fn at_ten_percent_loss_every_role_ends_held_by_exactly_one_robot() {
    let _guard = one_team_at_a_time();
    let out = epicycle()
        .args([
            "team",
            "--transport",
            "zenoh",
            "--robots",
            "3",
            "--loss",
            "0.1",
            "--duration",
            "8",
            "--seed",
            "3",
            "--format",
            "json",
        ])
        .output()
        .expect("runs");
    let stdout = String::from_utf8_lossy(&out.stdout);
    assert!(
        out.status.success(),
        "exit {:?}\nstdout:\n{stdout}\nstderr:\n{}",
        out.status,
        String::from_utf8_lossy(&out.stderr)
    );
    let lines: Vec<Value> = stdout
        .lines()
        .map(|l| serde_json::from_str(l).expect("JSON lines"))
        .collect();
    let (metrics, timeline) = lines.split_last().expect("a metrics line");
    assert_eq!(metrics["transport"], "zenoh");
    assert_eq!(metrics["unrecovered_kills"], 0);
    let sent = metrics["messages_sent"].as_f64().unwrap();
    let lost = metrics["messages_lost"].as_f64().unwrap();
    assert!(
        sent > 3.0 * 8.0 * 4.0,
        "about 5 messages per robot per second: {metrics}"
    );
    assert!(
        (0.02..0.25).contains(&(lost / sent)),
        "about 10 % dropped: {metrics}"
    );
    let bytes = metrics["bytes_per_message"].as_f64().unwrap();
    assert!((8.0..=14.0).contains(&bytes), "{metrics}");

    let finals = last_roles(timeline);
    assert_eq!(finals.len(), 3, "every robot took a role: {finals:?}");
    for role in ROLES {
        let holders = finals
            .iter()
            .filter(|r| r.1.as_deref() == Some(role))
            .count();
        assert_eq!(holders, 1, "{role} at the end: {finals:?}");
    }
}

#[test]
fn a_robot_whose_teammates_never_appear_stops_at_the_peer_timeout() {
    let _guard = one_team_at_a_time();
    let ports = free_ports(2);
    let started = Instant::now();
    let out = epicycle()
        .args([
            "robot",
            "--id",
            "1",
            "--robots",
            "3",
            "--listen",
            &tcp(ports[0]),
            "--connect",
            &tcp(ports[1]),
            "--peer-timeout",
            "1",
            "--duration",
            "60",
        ])
        .output()
        .expect("runs");
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert_eq!(out.status.code(), Some(20), "{stderr}");
    assert!(
        started.elapsed() < Duration::from_secs(15),
        "no hang: {:?}",
        started.elapsed()
    );
    assert!(
        stderr.contains("no message from robot 2, robot 3 within 1 s of the start"),
        "{stderr}"
    );
    assert!(
        stderr.contains(&tcp(ports[1])),
        "names the endpoints: {stderr}"
    );
}

#[test]
fn a_listen_port_already_taken_is_an_input_error_naming_the_flag() {
    let taken = std::net::TcpListener::bind("127.0.0.1:0").unwrap();
    let endpoint = tcp(taken.local_addr().unwrap().port());
    let out = epicycle()
        .args([
            "robot",
            "--id",
            "1",
            "--listen",
            &endpoint,
            "--duration",
            "5",
        ])
        .output()
        .expect("runs");
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert_eq!(out.status.code(), Some(30), "{stderr}");
    assert!(
        stderr.contains(&format!("--listen {endpoint}: cannot listen there")),
        "{stderr}"
    );
    assert!(
        out.stdout.is_empty(),
        "no ready line for a robot that cannot listen"
    );
}
