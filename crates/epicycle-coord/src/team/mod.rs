//! A seeded team simulation: coordinators on a lossy bus, drifting utilities, kills, metrics;
//! and the same metrics from the events of robots that each run as their own process.

use crate::coordinator::{CoordConfig, Coordinator};
use crate::rng::SplitMix64;
use crate::robot::RobotLoop;
use crate::role::{RobotId, RoleId, RoleSet};
use crate::transport::{MemoryBus, MemoryBusConfig, MemoryEndpoint};
use drift::drifts;
use serde::{Deserialize, Serialize};

mod drift;
mod events;

pub use drift::DriftingUtilities;
pub(crate) use events::round_event_time;
pub use events::{report_from_events, RobotEvent};

/// What to simulate; times are in seconds. Robots are numbered `1..=robots`.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(default)]
pub struct TeamConfig {
    /// Number of robots, with ids 1 to `robots`. Default 3.
    pub robots: u16,
    /// The roles in priority order. Default [`RoleSet::soccer`].
    pub roles: RoleSet,
    /// Probability that a message copy is lost. Default 0.
    pub loss: f64,
    /// Message delay. Default 0.02 s.
    pub delay: f64,
    /// Extra random delay in `[0, jitter)`. Default 0.
    pub jitter: f64,
    /// Robots removed (crash, referee) and when; a removed robot stops sending. Default none.
    pub kills: Vec<(RobotId, f64)>,
    /// Simulated time. Default 60 s.
    pub duration: f64,
    /// Seed of the utilities' drift and noise and of the bus. Default 0.
    pub seed: u64,
    /// If false, the bonus and the hold time of `coord` are set to 0. Default true.
    pub hysteresis: bool,
    /// The protocol's configuration. Default [`CoordConfig::default`].
    pub coord: CoordConfig,
    /// Simulated time step. Default 0.05 s.
    pub tick: f64,
    /// Amplitude of the per-tick noise on each utility, like perception noise. Default 0.05.
    pub utility_noise: f32,
    /// Multiplies the frequencies of the utilities' drift. Default 1 (periods of 7 s to 100 s).
    pub drift_speed: f64,
}

impl Default for TeamConfig {
    fn default() -> Self {
        Self {
            robots: 3,
            roles: RoleSet::soccer(),
            loss: 0.0,
            delay: 0.02,
            jitter: 0.0,
            kills: Vec::new(),
            duration: 60.0,
            seed: 0,
            hysteresis: true,
            coord: CoordConfig::default(),
            tick: 0.05,
            utility_noise: 0.05,
            drift_speed: 1.0,
        }
    }
}

/// Why a [`TeamConfig`] cannot be simulated.
#[derive(Clone, Debug, PartialEq, thiserror::Error)]
pub enum TeamConfigError {
    /// The team has no robot.
    #[error("the team needs at least one robot")]
    NoRobots,
    /// The role set is empty.
    #[error("the team needs at least one role")]
    NoRoles,
    /// A time (tick, duration, delay, jitter, kill time or protocol time) is negative, zero where it must not be, or not finite.
    #[error("invalid time `{name}` = {value}")]
    InvalidTime {
        /// Which setting.
        name: &'static str,
        /// Its value.
        value: f64,
    },
    /// The loss probability is outside `[0, 1]`.
    #[error("loss probability {0} is not in [0, 1]")]
    InvalidLoss(f64),
    /// A kill names a robot that is not in the team.
    #[error("kill of {0}, which is not in the team of robots 1..={1}")]
    UnknownRobot(RobotId, u16),
}

/// One change of one robot's role.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct RoleChange {
    /// Simulated time of the change.
    pub time: f64,
    /// The robot.
    pub robot: RobotId,
    /// The role's name before, if it had one.
    pub from: Option<String>,
    /// The role's name after, if it has one.
    pub to: Option<String>,
}

/// What happened after one kill.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct KillReport {
    /// The removed robot.
    pub robot: RobotId,
    /// When it was removed.
    pub time: f64,
    /// The role it held then.
    pub role: Option<String>,
    /// True if the role should be taken over: it is among the first `live robots` roles.
    pub expected_takeover: bool,
    /// The live robot that first held the role afterwards.
    pub taken_over_by: Option<RobotId>,
    /// Seconds from the kill until another live robot held the role.
    pub latency_s: Option<f64>,
}

/// The timeline and metrics of one [`run_team`].
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct TeamReport {
    /// The configuration that was run.
    pub config: TeamConfig,
    /// Every role change, in time order (including each robot's first role).
    pub timeline: Vec<RoleChange>,
    /// One entry per kill that happened within the duration.
    pub kills: Vec<KillReport>,
    /// The largest kill-to-takeover time over the kills that expected a takeover;
    /// `None` if there was no such kill or one was never taken over.
    pub reassignment_latency_s: Option<f64>,
    /// Kills that expected a takeover and got none by the end.
    pub unrecovered_kills: usize,
    /// Total time during which two live robots held the same `at_most_one` role.
    pub duplicate_role_s: f64,
    /// Total time during which the live robots' computed assignments differed.
    pub disagreement_s: f64,
    /// Role changes after each robot's first role.
    pub role_changes: usize,
    /// `role_changes` per minute of simulated time.
    pub role_changes_per_minute: f64,
    /// Mean encoded message size in bytes.
    pub bytes_per_message: f64,
    /// Messages sent per live robot per second.
    pub messages_per_second: f64,
    /// Messages broadcast in total.
    pub messages_sent: u64,
    /// Message copies lost on the bus.
    pub messages_lost: u64,
    /// Each robot's role at the end (`None` for a removed robot).
    pub final_roles: Vec<(RobotId, Option<String>)>,
}

impl TeamReport {
    /// Returns the robots holding the role named `role` at `time` (after that tick's changes), lowest id first.
    pub fn holders_at(&self, role: &str, time: f64) -> Vec<RobotId> {
        let mut current: Vec<(RobotId, Option<&str>)> = Vec::new();
        for change in self.timeline.iter().take_while(|c| c.time <= time) {
            match current.iter_mut().find(|c| c.0 == change.robot) {
                Some(entry) => entry.1 = change.to.as_deref(),
                None => current.push((change.robot, change.to.as_deref())),
            }
        }
        let killed = |robot: RobotId| {
            self.kills
                .iter()
                .any(|k| k.robot == robot && k.time <= time)
        };
        let mut holders: Vec<RobotId> = current
            .into_iter()
            .filter(|c| c.1 == Some(role) && !killed(c.0))
            .map(|c| c.0)
            .collect();
        holders.sort();
        holders
    }
}

// One robot of the simulation: its loop on the bus, and whether and when it is removed.
struct Member {
    robot: RobotLoop<MemoryEndpoint>,
    alive: bool,
    kill_at: Option<f64>,
}

impl Member {
    fn role(&self) -> Option<RoleId> {
        self.robot.coordinator().my_role()
    }
}

// Rounds to microseconds, so sums of ticks print as 0.95 rather than 0.9500000000000028.
fn round_time(t: f64) -> f64 {
    (t * 1e6).round() / 1e6
}

fn check_time(name: &'static str, value: f64, positive: bool) -> Result<(), TeamConfigError> {
    if !value.is_finite() || value < 0.0 || (positive && value == 0.0) {
        return Err(TeamConfigError::InvalidTime { name, value });
    }
    Ok(())
}

fn validate(config: &TeamConfig) -> Result<(), TeamConfigError> {
    if config.robots == 0 {
        return Err(TeamConfigError::NoRobots);
    }
    if config.roles.is_empty() {
        return Err(TeamConfigError::NoRoles);
    }
    if !(0.0..=1.0).contains(&config.loss) {
        return Err(TeamConfigError::InvalidLoss(config.loss));
    }
    check_time("tick", config.tick, true)?;
    check_time("duration", config.duration, false)?;
    check_time("delay", config.delay, false)?;
    check_time("jitter", config.jitter, false)?;
    check_time("coord.period", config.coord.period, true)?;
    check_time("coord.timeout", config.coord.timeout, true)?;
    check_time("coord.hold_time", config.coord.hold_time, false)?;
    check_time(
        "coord.failure_penalty_time",
        config.coord.failure_penalty_time,
        false,
    )?;
    for &(robot, time) in &config.kills {
        if robot.0 == 0 || robot.0 > config.robots {
            return Err(TeamConfigError::UnknownRobot(robot, config.robots));
        }
        check_time("kill time", time, false)?;
    }
    Ok(())
}

/// Simulates a team for `config.duration` seconds and returns its timeline and metrics.
///
/// Deterministic: the same configuration gives the same report. Each tick, every
/// live robot first receives what arrived, then ticks with its drifting utilities
/// and broadcasts what its coordinator returns; the metrics then look at the
/// robots' roles and assignments.
///
/// ```
/// use epicycle_coord::{run_team, RobotId, TeamConfig};
/// let report = run_team(&TeamConfig {
///     kills: vec![(RobotId(1), 5.0)],
///     duration: 10.0,
///     ..TeamConfig::default()
/// })
/// .unwrap();
/// assert_eq!(report.unrecovered_kills, 0);
/// assert!(report.final_roles[0].1.is_none(), "robot 1 was removed");
/// ```
pub fn run_team(config: &TeamConfig) -> Result<TeamReport, TeamConfigError> {
    validate(config)?;
    // Drawn robot by robot, role by role, as before the utility hook existed.
    let drift = drifts(
        config.seed,
        config.robots,
        config.roles.len(),
        config.drift_speed,
    );
    let mut noise_rng = SplitMix64::new(config.seed.wrapping_add(1));
    run_team_with(config, |robot, now, utilities| {
        for (u, d) in utilities.iter_mut().zip(&drift[usize::from(robot.0) - 1]) {
            let noise = f64::from(config.utility_noise) * noise_rng.range(-1.0, 1.0);
            *u = (d.at(now) + noise) as f32;
        }
    })
}

/// Like [`run_team`], with the utilities computed by `utility(robot, now, utilities)`, which
/// fills one value per role (priority order) for a live robot at time `now` (instead of the
/// drifting sinusoids; `drift_speed` and `utility_noise` are unused).
///
/// ```
/// use epicycle_coord::{run_team_with, TeamConfig};
/// // Robot 1 is the best at every role: it takes the first one, attacker.
/// let config = TeamConfig { duration: 5.0, ..TeamConfig::default() };
/// let report = run_team_with(&config, |robot, _, u| u.fill(if robot.0 == 1 { 0.9 } else { 0.3 })).unwrap();
/// assert_eq!(report.final_roles[0].1.as_deref(), Some("attacker"));
/// ```
pub fn run_team_with(
    config: &TeamConfig,
    mut utility: impl FnMut(RobotId, f64, &mut [f32]),
) -> Result<TeamReport, TeamConfigError> {
    validate(config)?;
    let coord = if config.hysteresis {
        config.coord
    } else {
        config.coord.without_hysteresis()
    };
    let bus = MemoryBus::new(MemoryBusConfig {
        loss: config.loss,
        delay: config.delay,
        jitter: config.jitter,
        seed: config.seed ^ 0x5eed_b005,
    });
    let mut members: Vec<Member> = (1..=config.robots)
        .map(|i| {
            let id = RobotId(i);
            let coordinator = Coordinator::new(id, config.roles.clone(), coord);
            Member {
                robot: RobotLoop::new(coordinator, bus.endpoint(id)),
                alive: true,
                kill_at: config
                    .kills
                    .iter()
                    .filter(|k| k.0 == id)
                    .map(|k| k.1)
                    .reduce(f64::min),
            }
        })
        .collect();

    let mut tally = Tally::new(&config.roles);
    let steps = (config.duration / config.tick).round() as u64;
    for step in 0..steps {
        let now = step as f64 * config.tick;
        bus.set_now(now);
        tally.remove_due(&mut members, &bus, now);
        // Everyone receives before anyone sends, so a zero delay still takes one tick.
        for m in members.iter_mut().filter(|m| m.alive) {
            // The bus is never closed under a live robot, so receive cannot fail here.
            let _ = m.robot.receive(now);
        }
        for m in members.iter_mut().filter(|m| m.alive) {
            if let Some((from, to)) = m.robot.tick(now, &mut utility).role_change {
                tally.timeline.push(RoleChange {
                    time: round_time(now),
                    robot: m.robot.id(),
                    from: tally.name(from),
                    to: tally.name(to),
                });
            }
        }
        tally.observe(&members, now, config.tick);
    }
    Ok(tally.report(config, &members, bus.stats().lost))
}

// The metrics of a simulated run, accumulated tick by tick.
struct Tally<'a> {
    roles: &'a RoleSet,
    timeline: Vec<RoleChange>,
    kills: Vec<KillReport>,
    duplicate_s: f64,
    disagreement_s: f64,
    live_robot_s: f64,
}

impl<'a> Tally<'a> {
    fn new(roles: &'a RoleSet) -> Self {
        Self {
            roles,
            timeline: Vec::new(),
            kills: Vec::new(),
            duplicate_s: 0.0,
            disagreement_s: 0.0,
            live_robot_s: 0.0,
        }
    }

    fn name(&self, role: Option<RoleId>) -> Option<String> {
        role.map(|r| self.roles.name(r).to_owned())
    }

    // Takes the robots whose kill time has come off the bus and records what they held.
    fn remove_due(&mut self, members: &mut [Member], bus: &MemoryBus, now: f64) {
        let first_new = self.kills.len();
        for m in members.iter_mut() {
            if m.alive && m.kill_at.is_some_and(|t| now >= t - 1e-9) {
                m.alive = false;
                bus.disconnect(m.robot.id());
                self.kills.push(KillReport {
                    robot: m.robot.id(),
                    time: m.kill_at.unwrap_or(now),
                    role: self.name(m.role()),
                    expected_takeover: false,
                    taken_over_by: None,
                    latency_s: None,
                });
            }
        }
        let live = members.iter().filter(|m| m.alive).count();
        for k in &mut self.kills[first_new..] {
            let index = k
                .role
                .as_deref()
                .and_then(|r| self.roles.find(r))
                .map(RoleId::index);
            k.expected_takeover = index.is_some_and(|i| i < live);
        }
    }

    // Looks at the live robots' roles and assignments after one tick.
    fn observe(&mut self, members: &[Member], now: f64, tick: f64) {
        let alive: Vec<&Member> = members.iter().filter(|m| m.alive).collect();
        self.live_robot_s += alive.len() as f64 * tick;
        let disagree = alive.windows(2).any(|w| {
            w[0].robot.coordinator().assignment() != w[1].robot.coordinator().assignment()
        });
        if disagree {
            self.disagreement_s += tick;
        }
        let duplicated = self.roles.iter().any(|(role, spec)| {
            spec.at_most_one && alive.iter().filter(|m| m.role() == Some(role)).count() > 1
        });
        if duplicated {
            self.duplicate_s += tick;
        }
        for k in self.kills.iter_mut().filter(|k| k.taken_over_by.is_none()) {
            let Some(role) = k.role.as_deref().and_then(|r| self.roles.find(r)) else {
                continue;
            };
            if let Some(m) = alive.iter().find(|m| m.role() == Some(role)) {
                k.taken_over_by = Some(m.robot.id());
                k.latency_s = Some(round_time(now - k.time).max(0.0));
            }
        }
    }

    fn report(self, config: &TeamConfig, members: &[Member], lost: u64) -> TeamReport {
        let (reassignment_latency_s, unrecovered_kills) = reassignment_summary(&self.kills);
        let role_changes = self.timeline.iter().filter(|c| c.from.is_some()).count();
        let (messages, bytes) = members.iter().fold((0, 0), |(n, b), m| {
            (n + m.robot.stats().sent, b + m.robot.stats().bytes)
        });
        let ratio = |a: f64, b: f64| if b > 0.0 { a / b } else { 0.0 };
        TeamReport {
            config: config.clone(),
            reassignment_latency_s,
            unrecovered_kills,
            duplicate_role_s: round_time(self.duplicate_s),
            disagreement_s: round_time(self.disagreement_s),
            role_changes,
            role_changes_per_minute: ratio(role_changes as f64, config.duration / 60.0),
            bytes_per_message: ratio(bytes as f64, messages as f64),
            messages_per_second: ratio(messages as f64, self.live_robot_s),
            messages_sent: messages,
            messages_lost: lost,
            final_roles: members
                .iter()
                .map(|m| {
                    (
                        m.robot.id(),
                        if m.alive { self.name(m.role()) } else { None },
                    )
                })
                .collect(),
            kills: self.kills,
            timeline: self.timeline,
        }
    }
}

/// Returns the largest reassignment latency over the kills whose role someone should take over
/// (`None` if there is none, or if one was never taken over) and how many were never taken over.
pub fn reassignment_summary(kills: &[KillReport]) -> (Option<f64>, usize) {
    let expected: Vec<&KillReport> = kills.iter().filter(|k| k.expected_takeover).collect();
    let unrecovered = expected.iter().filter(|k| k.latency_s.is_none()).count();
    let latency = if expected.is_empty() || unrecovered > 0 {
        None
    } else {
        expected.iter().filter_map(|k| k.latency_s).reduce(f64::max)
    };
    (latency, unrecovered)
}
