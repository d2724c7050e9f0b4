//! A team's metrics from the event lines its robots print when each runs as its own process
//! (`epicycle robot`): the same [`TeamReport`] [`run_team`](crate::run_team) computes in one.

use super::{reassignment_summary, KillReport, RoleChange, TeamConfig, TeamReport};
use crate::assign::Assignment;
use crate::role::{RobotId, RoleSet};
use serde::{Deserialize, Serialize};
use std::collections::BTreeMap;

/// One line a robot running on its own reports (as JSON, one object per line); `time` is in
/// seconds since the team's common start.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(tag = "event", rename_all = "snake_case")]
pub enum RobotEvent {
    /// The robot's transport is open; the robot waits for the start time.
    Ready {
        /// The robot.
        robot: RobotId,
    },
    /// The robot's role changed (its first role too).
    Role {
        /// When.
        time: f64,
        /// The robot.
        robot: RobotId,
        /// The role's name before, if it had one.
        from: Option<String>,
        /// The role's name after, if it has one.
        to: Option<String>,
    },
    /// The robot's computed assignment changed.
    Assignment {
        /// When.
        time: f64,
        /// The robot.
        robot: RobotId,
        /// The assignment it computed.
        assignment: Assignment,
    },
    /// Message counts so far (every second and at the end).
    Stats {
        /// When.
        time: f64,
        /// The robot.
        robot: RobotId,
        /// Messages broadcast.
        sent: u64,
        /// Their bytes.
        bytes: u64,
        /// Broadcasts dropped (the loss probability, or refused by the transport).
        dropped: u64,
        /// Messages received and accepted.
        received: u64,
    },
    /// The robot ran its duration and exits.
    End {
        /// When.
        time: f64,
        /// The robot.
        robot: RobotId,
    },
}

/// Rounds to 0.1 ms, the resolution of the event lines.
pub(crate) fn round_event_time(t: f64) -> f64 {
    (t * 1e4).round() / 1e4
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

// The events sorted out: the role timeline, the time-ordered points of the sweep and each
// robot's last counts (time, sent, bytes, dropped).
struct Sorted<'a> {
    timeline: Vec<RoleChange>,
    points: Vec<(f64, Point<'a>)>,
    last_stats: BTreeMap<RobotId, (f64, u64, u64, u64)>,
}

fn sort<'a>(config: &TeamConfig, events: &'a [RobotEvent]) -> Sorted<'a> {
    let kill_time = |r: RobotId| config.kills.iter().find(|k| k.0 == r).map(|k| k.1);
    // A killed robot's lines after its kill cannot exist; drop them should the clocks disagree.
    let alive_at = |r: RobotId, t: f64| kill_time(r).is_none_or(|k| t <= k);
    let mut sorted = Sorted {
        timeline: Vec::new(),
        points: config
            .kills
            .iter()
            .map(|&(r, t)| (t, Point::Kill(r)))
            .collect(),
        last_stats: BTreeMap::new(),
    };
    for e in events {
        match e {
            RobotEvent::Role {
                time,
                robot,
                from,
                to,
            } if alive_at(*robot, *time) => {
                sorted.timeline.push(RoleChange {
                    time: *time,
                    robot: *robot,
                    from: from.clone(),
                    to: to.clone(),
                });
                sorted.points.push((*time, Point::Role(*robot, to)));
            }
            RobotEvent::Assignment {
                time,
                robot,
                assignment,
            } if alive_at(*robot, *time) => {
                sorted
                    .points
                    .push((*time, Point::Assignment(*robot, assignment)));
            }
            RobotEvent::Stats {
                time,
                robot,
                sent,
                bytes,
                dropped,
                ..
            } => {
                let entry = sorted.last_stats.entry(*robot).or_insert((0.0, 0, 0, 0));
                if *time >= entry.0 {
                    *entry = (*time, *sent, *bytes, *dropped);
                }
            }
            _ => {}
        }
    }
    sorted
        .timeline
        .sort_by(|a, b| a.time.total_cmp(&b.time).then(a.robot.cmp(&b.robot)));
    // A stable sort keeps the kills first among points at the same time, so a takeover in the
    // killing tick counts.
    sorted.points.sort_by(|a, b| a.0.total_cmp(&b.0));
    sorted
}

// The sweep's result: the kills with their takeovers, the duplicate and disagreement times,
// and the state at the end.
struct Swept {
    kills: Vec<KillReport>,
    duplicate_s: f64,
    disagreement_s: f64,
    state: State,
}

fn sweep(config: &TeamConfig, points: &[(f64, Point<'_>)]) -> Swept {
    let roles = &config.roles;
    let mut swept = Swept {
        kills: Vec::new(),
        duplicate_s: 0.0,
        disagreement_s: 0.0,
        state: State::default(),
    };
    let mut previous = 0.0f64;
    let close_interval = |swept: &mut Swept, until: f64, previous: &mut f64| {
        let until = until.min(config.duration);
        if until > *previous {
            if swept.state.duplicated(roles) {
                swept.duplicate_s += until - *previous;
            }
            if swept.state.disagree() {
                swept.disagreement_s += until - *previous;
            }
            *previous = until;
        }
    };
    for (time, point) in points {
        close_interval(&mut swept, *time, &mut previous);
        let state = &mut swept.state;
        match point {
            Point::Kill(r) => {
                state.dead.push(*r);
                let role = state.role.get(r).cloned().flatten();
                let live = usize::from(config.robots) - state.dead.len();
                swept.kills.push(KillReport {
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
        for k in swept.kills.iter_mut().filter(|k| k.taken_over_by.is_none()) {
            let Some(role) = k.role.as_deref() else {
                continue;
            };
            if let Some((holder, _)) = swept.state.live_roles().find(|(_, n)| *n == role) {
                k.taken_over_by = Some(holder);
                k.latency_s = Some(round_event_time((time - k.time).max(0.0)));
            }
        }
    }
    close_interval(&mut swept, config.duration, &mut previous);
    swept
}

/// Computes [`run_team`](crate::run_team)'s metrics from the robots' events and the kill
/// times in `config.kills` (measured by whoever killed them, on the same time base).
///
/// The events of all robots may come in any order; a killed robot's events after its kill
/// time are ignored. Messages lost are those the robots dropped on sending.
pub fn report_from_events(config: TeamConfig, events: &[RobotEvent]) -> TeamReport {
    let Sorted {
        timeline,
        points,
        last_stats,
    } = sort(&config, events);
    let swept = sweep(&config, &points);
    let (reassignment_latency_s, unrecovered_kills) = reassignment_summary(&swept.kills);
    let role_changes = timeline.iter().filter(|c| c.from.is_some()).count();
    let (live_s, sent, bytes, dropped) = last_stats.values().fold((0.0, 0, 0, 0), |a, s| {
        (a.0 + s.0, a.1 + s.1, a.2 + s.2, a.3 + s.3)
    });
    let ratio = |a: f64, b: f64| if b > 0.0 { a / b } else { 0.0 };
    let killed = |r: RobotId| config.kills.iter().any(|k| k.0 == r);
    let final_roles = (1..=config.robots)
        .map(RobotId)
        .map(|r| {
            let role = (!killed(r))
                .then(|| swept.state.role.get(&r).cloned().flatten())
                .flatten();
            (r, role)
        })
        .collect();
    TeamReport {
        kills: swept.kills,
        reassignment_latency_s,
        unrecovered_kills,
        duplicate_role_s: round_event_time(swept.duplicate_s),
        disagreement_s: round_event_time(swept.disagreement_s),
        role_changes,
        role_changes_per_minute: ratio(role_changes as f64, config.duration / 60.0),
        bytes_per_message: ratio(bytes as f64, sent as f64),
        messages_per_second: ratio(sent as f64, live_s),
        messages_sent: sent,
        messages_lost: dropped,
        final_roles,
        timeline,
        config,
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn role(time: f64, robot: u16, from: Option<&str>, to: Option<&str>) -> RobotEvent {
        RobotEvent::Role {
            time,
            robot: RobotId(robot),
            from: from.map(str::to_owned),
            to: to.map(str::to_owned),
        }
    }

    fn stats(time: f64, robot: u16, sent: u64, dropped: u64) -> RobotEvent {
        RobotEvent::Stats {
            time,
            robot: RobotId(robot),
            sent,
            bytes: sent * 10,
            dropped,
            received: 0,
        }
    }

    #[test]
    fn the_events_of_two_robots_give_takeover_duplicates_and_counts() {
        let config = TeamConfig {
            robots: 2,
            duration: 10.0,
            kills: vec![(RobotId(1), 4.0)],
            ..TeamConfig::default()
        };
        // Out of order, as lines of two processes arrive.
        let events = [
            role(5.2, 2, Some("defender"), Some("attacker")),
            role(0.0, 1, None, Some("attacker")),
            role(0.0, 2, None, Some("defender")),
            role(1.0, 2, Some("defender"), Some("attacker")),
            role(2.0, 2, Some("attacker"), Some("defender")),
            // After robot 1's kill: cannot have happened, ignored.
            role(6.0, 1, Some("attacker"), Some("defender")),
            stats(2.0, 1, 9, 0),
            stats(4.0, 1, 20, 1),
            stats(10.0, 2, 50, 4),
        ];
        let report = report_from_events(config, &events);
        let kill = &report.kills[0];
        assert_eq!(kill.role.as_deref(), Some("attacker"));
        assert!(kill.expected_takeover);
        assert_eq!(kill.taken_over_by, Some(RobotId(2)));
        assert_eq!(kill.latency_s, Some(1.2));
        assert_eq!(report.reassignment_latency_s, Some(1.2));
        assert_eq!(report.timeline.len(), 5);
        assert_eq!(report.role_changes, 3);
        assert_eq!(
            report.duplicate_role_s, 1.0,
            "both attackers from 1 s to 2 s"
        );
        assert_eq!(report.messages_sent, 70, "the last counts of each robot");
        assert_eq!(report.messages_lost, 5);
        assert_eq!(report.bytes_per_message, 10.0);
        assert_eq!(
            report.messages_per_second, 5.0,
            "70 messages in 4 + 10 robot-seconds"
        );
        assert_eq!(
            report.final_roles,
            [
                (RobotId(1), None),
                (RobotId(2), Some("attacker".to_owned()))
            ]
        );
    }
}
