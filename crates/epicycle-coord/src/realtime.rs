//! One robot's loop paced by the wall clock: the cycle of a robot that runs as its own process
//! (`epicycle robot`), on any [`Transport`].
//!
//! The [`Coordinator`](crate::Coordinator) never reads a clock; this is the one place in the
//! crate that does. Time is seconds since a start given as Unix milliseconds, so the robots of
//! a team on machines with synchronised clocks report on one time base.

use crate::robot::{RobotLoop, RoleExecution};
use crate::role::RobotId;
use crate::team::{round_event_time, RobotEvent};
use crate::transport::{Transport, TransportError};
use std::collections::BTreeSet;
use std::time::{Duration, SystemTime, UNIX_EPOCH};

/// How [`run_realtime`] paces a robot; times are in seconds.
#[derive(Clone, Debug, PartialEq)]
pub struct RealTimeConfig {
    /// The control cycle. Default 0.05 s, as in [`TeamConfig::tick`](crate::TeamConfig::tick).
    pub tick: f64,
    /// How long the robot runs after the start. Default 30 s.
    pub duration: f64,
    /// Time between two [`RobotEvent::Stats`]. Default 1 s.
    pub stats_every: f64,
    /// The teammates the robot expects to hear from. Default none.
    pub expect: Vec<RobotId>,
    /// How long after the start every expected teammate must have been heard at least once.
    /// Default 20 s.
    pub peer_timeout: f64,
}

impl Default for RealTimeConfig {
    fn default() -> Self {
        Self {
            tick: 0.05,
            duration: 30.0,
            stats_every: 1.0,
            expect: Vec::new(),
            peer_timeout: 20.0,
        }
    }
}

/// Why [`run_realtime`] stopped before the end of its duration.
#[derive(Debug, thiserror::Error)]
pub enum RealTimeError {
    /// Some expected teammates sent nothing (or nothing that reached this robot) by
    /// [`RealTimeConfig::peer_timeout`].
    #[error("no message from {} within {after} s of the start", list(.missing))]
    PeersMissing {
        /// The teammates never heard.
        missing: Vec<RobotId>,
        /// The timeout, in seconds.
        after: f64,
    },
    /// The transport failed.
    #[error(transparent)]
    Transport(#[from] TransportError),
}

fn list(robots: &[RobotId]) -> String {
    let ids: Vec<String> = robots.iter().map(|r| format!("robot {}", r.0)).collect();
    ids.join(", ")
}

/// Returns the time now in milliseconds since the Unix epoch.
pub fn unix_ms() -> u64 {
    SystemTime::now()
        .duration_since(UNIX_EPOCH)
        .map_or(0, |d| d.as_millis() as u64)
}

// Seconds since the Unix time `start_ms` (negative before it).
fn since(start_ms: u64) -> f64 {
    let now = SystemTime::now()
        .duration_since(UNIX_EPOCH)
        .map_or(0.0, |d| d.as_secs_f64());
    now - start_ms as f64 / 1000.0
}

/// Runs `robot` from `start_unix_ms` for `config.duration` seconds, one
/// [`step`](RobotLoop::step) per tick, and reports what happens through `emit`: its role and
/// assignment changes, its message counts every `stats_every` seconds and at the end, and
/// [`RobotEvent::End`].
///
/// Sleeps until the start if it is in the future. Ticks missed while the machine was busy are
/// skipped, not bunched up. Stops early with [`RealTimeError::PeersMissing`] when an expected
/// teammate has not been heard by `peer_timeout`: a robot whose endpoints are wrong says so
/// instead of playing alone.
pub fn run_realtime<T: Transport>(
    robot: &mut RobotLoop<T>,
    execution: &mut impl RoleExecution,
    config: &RealTimeConfig,
    start_unix_ms: u64,
    mut emit: impl FnMut(&RobotEvent),
) -> Result<(), RealTimeError> {
    let me = robot.id();
    let roles = robot.coordinator().roles().clone();
    let name = |r: Option<crate::RoleId>| r.map(|r| roles.name(r).to_owned());
    let mut heard = BTreeSet::new();
    let mut next_stats = config.stats_every;
    let mut last_now = f64::NEG_INFINITY;
    let mut step: u64 = 0;
    let stats = |time: f64, robot: &RobotLoop<T>| {
        let s = robot.stats();
        RobotEvent::Stats {
            time: round_event_time(time),
            robot: me,
            sent: s.sent,
            bytes: s.bytes,
            dropped: s.dropped,
            received: s.received,
        }
    };
    loop {
        let scheduled = step as f64 * config.tick;
        let wait = scheduled - since(start_unix_ms);
        if wait > 0.0 {
            std::thread::sleep(Duration::from_secs_f64(wait));
        }
        // On schedule, the tick's own time: sleep overshoot would otherwise make every
        // fourth tick fall a hair short of the 0.2 s period and send at 4 Hz, not 5.
        let actual = since(start_unix_ms);
        let now = if actual - scheduled < config.tick {
            scheduled
        } else {
            actual
        };
        // The coordinator needs non-decreasing time; the wall clock may step back.
        let now = now.max(last_now);
        last_now = now;
        if now >= config.duration {
            break;
        }
        let outcome = robot.step(now, execution)?;
        heard.extend(robot.coordinator().teammates());
        if now >= config.peer_timeout {
            let missing: Vec<RobotId> = config
                .expect
                .iter()
                .copied()
                .filter(|r| *r != me && !heard.contains(r))
                .collect();
            if !missing.is_empty() {
                return Err(RealTimeError::PeersMissing {
                    missing,
                    after: config.peer_timeout,
                });
            }
        }
        if let Some((from, to)) = outcome.role_change {
            emit(&RobotEvent::Role {
                time: round_event_time(now),
                robot: me,
                from: name(from),
                to: name(to),
            });
        }
        if let Some(assignment) = outcome.assignment {
            emit(&RobotEvent::Assignment {
                time: round_event_time(now),
                robot: me,
                assignment,
            });
        }
        if now >= next_stats {
            emit(&stats(now, robot));
            next_stats += config.stats_every;
        }
        step = (step + 1).max((now / config.tick).floor() as u64 + 1);
    }
    let end = config.duration.max(0.0);
    emit(&stats(end, robot));
    emit(&RobotEvent::End {
        time: round_event_time(end),
        robot: me,
    });
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::{CoordConfig, Coordinator, MemoryBus, MemoryBusConfig, RoleSet};

    #[test]
    fn a_teammate_never_heard_ends_the_run_at_the_peer_timeout() {
        let bus = MemoryBus::new(MemoryBusConfig::default());
        let coordinator = Coordinator::new(RobotId(1), RoleSet::soccer(), CoordConfig::default());
        let mut robot = RobotLoop::new(coordinator, bus.endpoint(RobotId(1)));
        let config = RealTimeConfig {
            duration: 5.0,
            expect: vec![RobotId(1), RobotId(2), RobotId(3)],
            peer_timeout: 0.3,
            ..RealTimeConfig::default()
        };
        let mut events = Vec::new();
        let started = std::time::Instant::now();
        let result = run_realtime(
            &mut robot,
            &mut |_, _, u: &mut [f32]| u.fill(0.5),
            &config,
            unix_ms(),
            |e| events.push(e.clone()),
        );
        let Err(RealTimeError::PeersMissing { missing, after }) = result else {
            panic!("{result:?}");
        };
        assert_eq!(missing, [RobotId(2), RobotId(3)]);
        assert_eq!(after, 0.3);
        assert!(started.elapsed() < Duration::from_secs(2), "no hang");
        assert!(!events.iter().any(|e| matches!(e, RobotEvent::End { .. })));
        assert_eq!(
            RealTimeError::PeersMissing { missing, after }.to_string(),
            "no message from robot 2, robot 3 within 0.3 s of the start"
        );
    }

    #[test]
    fn a_robot_alone_runs_its_duration_and_reports_its_counts() {
        let bus = MemoryBus::new(MemoryBusConfig::default());
        let coordinator = Coordinator::new(RobotId(1), RoleSet::soccer(), CoordConfig::default());
        let mut robot = RobotLoop::new(coordinator, bus.endpoint(RobotId(1)));
        let config = RealTimeConfig {
            duration: 0.6,
            stats_every: 0.25,
            ..RealTimeConfig::default()
        };
        let mut events = Vec::new();
        let mut utilities = |_: RobotId, _: f64, u: &mut [f32]| u.fill(0.5);
        run_realtime(&mut robot, &mut utilities, &config, unix_ms(), |e| {
            events.push(e.clone())
        })
        .unwrap();
        assert!(matches!(events[0], RobotEvent::Role { time, .. } if time == 0.0));
        assert!(matches!(events.last(), Some(RobotEvent::End { time, .. }) if *time == 0.6));
        let Some(RobotEvent::Stats { sent, .. }) = events.iter().rev().nth(1) else {
            panic!("{events:?}");
        };
        // Broadcasts at 0, 0.2 and 0.4 s (the 0.2 s period).
        assert_eq!(*sent, 3, "{events:?}");
    }
}
