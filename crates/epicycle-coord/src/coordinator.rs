//! One robot's side of the protocol: what it sends, what it keeps, which role it holds.

use crate::assign::{assign, Assignment, Bid};
use crate::message::{quantise, Message, Quantised, PENALISED};
use crate::role::{RobotId, RoleId, RoleSet};
use serde::{Deserialize, Serialize};
use std::collections::BTreeMap;

/// Timing and hysteresis of the protocol; all times are in seconds.
///
/// Every robot of a team should use the same values.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
#[serde(default)]
pub struct CoordConfig {
    /// How often a robot broadcasts. Default 0.2 s (5 Hz).
    pub period: f64,
    /// A teammate not heard from for longer than this is treated as gone. Default 1.0 s.
    ///
    /// IMPORTANT: with message loss `p`, a live teammate is wrongly dropped when
    /// about `timeout / period` messages in a row are lost (`p^5` per message at the
    /// defaults: 0.24 % at 30 % loss). Raise it on lossy links.
    pub timeout: f64,
    /// Utility added to the role a robot already holds. Default 0.1 (10 % of the range).
    pub hysteresis_bonus: f32,
    /// A robot switches to a new role only after the assignment has given it that
    /// role for this long, unless nobody else holds the new role. Default 1.0 s.
    pub hold_time: f64,
    /// After [`Coordinator::report_failure`], the robot bids [`PENALISED`] for the
    /// failed role for this long. Default 4.0 s.
    pub failure_penalty_time: f64,
}

impl Default for CoordConfig {
    fn default() -> Self {
        Self {
            period: 0.2,
            timeout: 1.0,
            hysteresis_bonus: 0.1,
            hold_time: 1.0,
            failure_penalty_time: 4.0,
        }
    }
}

impl CoordConfig {
    /// Returns this configuration with hysteresis off: no bonus and no hold time.
    pub fn without_hysteresis(self) -> Self {
        Self {
            hysteresis_bonus: 0.0,
            hold_time: 0.0,
            ..self
        }
    }
}

/// Why [`Coordinator::receive`] ignored a message.
#[derive(Clone, Debug, PartialEq, Eq, thiserror::Error)]
pub enum ReceiveError {
    /// The message is this robot's own (a broadcast echoed back).
    #[error("message from this robot itself")]
    OwnMessage,
    /// The sequence number is not newer than the last one from this sender.
    #[error("stale message {sequence} from {robot}: already have {last}")]
    Stale {
        /// The sender.
        robot: RobotId,
        /// The message's sequence number.
        sequence: u32,
        /// The newest sequence number already received from the sender.
        last: u32,
    },
    /// The message carries utilities for a different number of roles.
    #[error("message from {robot} has {got} utilities, the team has {expected} roles")]
    RoleCount {
        /// The sender.
        robot: RobotId,
        /// The number of utilities in the message.
        got: usize,
        /// The number of roles of this robot's [`RoleSet`].
        expected: usize,
    },
    /// The bytes were not a message.
    #[error(transparent)]
    Decode(#[from] crate::message::DecodeError),
}

#[derive(Clone, Debug)]
struct Teammate {
    message: Message,
    received_at: f64,
}

// Tolerance on period comparisons, so a tick that lands exactly on a period boundary sends.
const EPSILON: f64 = 1e-9;

/// One robot's coordinator: call [`tick`](Self::tick) every control cycle,
/// [`receive`](Self::receive) for every teammate message, and send what `tick` returns.
///
/// Time is passed in (seconds from any fixed origin, non-decreasing); the
/// coordinator never reads a clock, so simulations are deterministic.
///
/// The assignment is computed from the utilities this robot last *broadcast*
/// (not the newest ones), so that it uses exactly the data its teammates have.
#[derive(Clone, Debug)]
pub struct Coordinator {
    me: RobotId,
    roles: RoleSet,
    config: CoordConfig,
    sequence: u32,
    last_sent: Option<f64>,
    // What this robot last broadcast: the data its teammates use for it.
    broadcast_utilities: Vec<Quantised>,
    broadcast_role: Option<RoleId>,
    teammates: BTreeMap<RobotId, Teammate>,
    penalised_until: Vec<f64>,
    failed_role: Option<RoleId>,
    send_now: bool,
    role: Option<RoleId>,
    pending: Option<(Option<RoleId>, f64)>,
    assignment: Assignment,
}

impl Coordinator {
    /// Returns the coordinator of robot `me` for a team with these roles.
    pub fn new(me: RobotId, roles: RoleSet, config: CoordConfig) -> Self {
        let n = roles.len();
        Self {
            me,
            roles,
            config,
            sequence: 0,
            last_sent: None,
            broadcast_utilities: vec![PENALISED; n],
            broadcast_role: None,
            teammates: BTreeMap::new(),
            penalised_until: vec![f64::NEG_INFINITY; n],
            failed_role: None,
            send_now: true,
            role: None,
            pending: None,
            assignment: Assignment::default(),
        }
    }

    /// Returns this robot's id.
    pub fn id(&self) -> RobotId {
        self.me
    }

    /// Returns the team's roles.
    pub fn roles(&self) -> &RoleSet {
        &self.roles
    }

    /// Returns the configuration.
    pub fn config(&self) -> &CoordConfig {
        &self.config
    }

    /// Returns the role this robot holds now (after hysteresis), if any.
    pub fn my_role(&self) -> Option<RoleId> {
        self.role
    }

    /// Returns the assignment computed at the last [`tick`](Self::tick).
    ///
    /// It may differ from [`my_role`](Self::my_role) while a switch waits out the hold time.
    pub fn assignment(&self) -> &Assignment {
        &self.assignment
    }

    /// Returns the teammates heard from within the timeout at the last tick, lowest id first.
    pub fn teammates(&self) -> impl Iterator<Item = RobotId> + '_ {
        self.teammates.keys().copied()
    }

    /// Returns the last message received from `robot`, if it is still present.
    pub fn last_message(&self, robot: RobotId) -> Option<&Message> {
        self.teammates.get(&robot).map(|t| &t.message)
    }

    /// Stores a teammate's message received at `now`; the assignment changes at the next tick.
    ///
    /// A message from a teammate that had timed out is accepted whatever its
    /// sequence number, so a rebooted robot rejoins.
    pub fn receive(&mut self, message: &Message, now: f64) -> Result<(), ReceiveError> {
        if message.robot == self.me {
            return Err(ReceiveError::OwnMessage);
        }
        if message.utilities.len() != self.roles.len() {
            return Err(ReceiveError::RoleCount {
                robot: message.robot,
                got: message.utilities.len(),
                expected: self.roles.len(),
            });
        }
        if let Some(t) = self.teammates.get(&message.robot) {
            let fresh = now - t.received_at <= self.config.timeout;
            if fresh && message.sequence <= t.message.sequence {
                return Err(ReceiveError::Stale {
                    robot: message.robot,
                    sequence: message.sequence,
                    last: t.message.sequence,
                });
            }
        }
        self.teammates.insert(
            message.robot,
            Teammate {
                message: message.clone(),
                received_at: now,
            },
        );
        Ok(())
    }

    /// Decodes bytes from a transport and [`receive`](Self::receive)s the message.
    pub fn receive_bytes(&mut self, bytes: &[u8], now: f64) -> Result<(), ReceiveError> {
        let message = Message::decode(bytes)?;
        self.receive(&message, now)
    }

    /// Records that this robot failed in `role` at `now`: it bids [`PENALISED`] for
    /// the role for [`CoordConfig::failure_penalty_time`], tells its teammates at
    /// the next tick, and leaves the role as soon as another robot can take it.
    pub fn report_failure(&mut self, role: RoleId, now: f64) {
        if let Some(until) = self.penalised_until.get_mut(role.index()) {
            *until = now + self.config.failure_penalty_time;
            self.failed_role = Some(role);
            self.send_now = true;
        }
    }

    /// Returns true if this robot's utility for `role` is penalised at `now`.
    pub fn is_penalised(&self, role: RoleId, now: f64) -> bool {
        self.penalised_until
            .get(role.index())
            .is_some_and(|&until| now < until)
    }

    /// Advances the coordinator to `now` with this robot's current utilities
    /// (one per role, in priority order; missing ones count as 0) and returns
    /// the message to broadcast, if one is due.
    ///
    /// A message is due every [`CoordConfig::period`], and at once when the
    /// robot's role changes or it reports a failure.
    pub fn tick(&mut self, now: f64, utilities: &[f32]) -> Option<Message> {
        let timeout = self.config.timeout;
        self.teammates.retain(|_, t| now - t.received_at <= timeout);
        if self.failed_role.is_some_and(|r| !self.is_penalised(r, now)) {
            self.failed_role = None;
            self.send_now = true;
        }

        let due = self
            .last_sent
            .is_none_or(|t| now - t >= self.config.period - EPSILON);
        let sending = due || self.send_now;
        if sending {
            self.broadcast_utilities = (0..self.roles.len())
                .map(|i| {
                    if now < self.penalised_until[i] {
                        PENALISED
                    } else {
                        quantise(utilities.get(i).copied().unwrap_or(0.0))
                    }
                })
                .collect();
        }

        self.assignment = self.compute();
        let changed = self.update_role(now);

        if !(sending || changed) {
            return None;
        }
        self.send_now = false;
        self.last_sent = Some(now);
        self.sequence = self.sequence.wrapping_add(1);
        self.broadcast_role = self.role;
        Some(Message {
            robot: self.me,
            sequence: self.sequence,
            role: self.role,
            utilities: self.broadcast_utilities.clone(),
            failed_role: self.failed_role,
        })
    }

    fn compute(&self) -> Assignment {
        let mut bids: Vec<Bid<'_>> = Vec::with_capacity(self.teammates.len() + 1);
        bids.push(Bid {
            robot: self.me,
            current: self.broadcast_role,
            utilities: &self.broadcast_utilities,
        });
        bids.extend(self.teammates.values().map(|t| Bid {
            robot: t.message.robot,
            current: t.message.role,
            utilities: &t.message.utilities,
        }));
        assign(&self.roles, &bids, self.config.hysteresis_bonus)
    }

    // Moves this robot to its assigned role after the hold time, or at once when it
    // has no role, the new role is free, the old one is penalised or duplicated.
    // Returns true on a change.
    fn update_role(&mut self, now: f64) -> bool {
        let target = self.assignment.role_of(self.me);
        if target == self.role {
            self.pending = None;
            return false;
        }
        let held_by_teammate =
            |r: RoleId| self.teammates.values().any(|t| t.message.role == Some(r));
        // Taking a free role cannot create a duplicate: this is how a lost robot's role is refilled.
        let free = target.is_some_and(|r| !held_by_teammate(r));
        let leaving_failed = self
            .role
            .is_some_and(|r| self.broadcast_utilities.get(r.index()) == Some(&PENALISED));
        // Two holders of an at-most-one role: the one the assignment does not keep leaves at once.
        let duplicated = self.role.is_some_and(|r| {
            self.roles.get(r).is_some_and(|spec| spec.at_most_one)
                && self.teammates.values().any(|t| {
                    t.message.role == Some(r) && self.assignment.role_of(t.message.robot) == Some(r)
                })
        });
        let since = match self.pending {
            Some((pending, since)) if pending == target => since,
            _ => {
                self.pending = Some((target, now));
                now
            }
        };
        let immediate = self.role.is_none() || free || leaving_failed || duplicated;
        if immediate || now - since >= self.config.hold_time - EPSILON {
            self.role = target;
            self.pending = None;
            true
        } else {
            false
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    const A: RoleId = RoleId(0);
    const D: RoleId = RoleId(1);
    const S: RoleId = RoleId(2);

    fn coordinator(id: u16) -> Coordinator {
        Coordinator::new(RobotId(id), RoleSet::soccer(), CoordConfig::default())
    }

    fn message(robot: u16, sequence: u32, role: Option<RoleId>, us: &[f32]) -> Message {
        Message {
            robot: RobotId(robot),
            sequence,
            role,
            utilities: us.iter().map(|&u| quantise(u)).collect(),
            failed_role: None,
        }
    }

    #[test]
    fn a_lone_robot_takes_the_first_role_and_sends_at_once() {
        let mut c = coordinator(1);
        let m = c.tick(0.0, &[0.1, 0.9, 0.9]).expect("first tick sends");
        assert_eq!(c.my_role(), Some(A));
        assert_eq!(m.role, Some(A));
        assert_eq!(m.sequence, 1);
        assert!(c.tick(0.05, &[0.1, 0.9, 0.9]).is_none());
        assert_eq!(c.tick(0.2, &[0.1, 0.9, 0.9]).map(|m| m.sequence), Some(2));
    }

    #[test]
    fn receive_rejects_own_stale_and_misshaped_messages() {
        let mut c = coordinator(1);
        assert_eq!(
            c.receive(&message(1, 1, None, &[0.0; 3]), 0.0),
            Err(ReceiveError::OwnMessage)
        );
        assert!(c.receive(&message(2, 5, None, &[0.0; 3]), 0.0).is_ok());
        assert!(matches!(
            c.receive(&message(2, 5, None, &[0.0; 3]), 0.1),
            Err(ReceiveError::Stale { .. })
        ));
        assert!(matches!(
            c.receive(&message(2, 9, None, &[0.0; 2]), 0.1),
            Err(ReceiveError::RoleCount { got: 2, .. })
        ));
        assert!(c.receive_bytes(&[0xff], 0.1).is_err());
        // After a timeout a restarted teammate is accepted from sequence 1 again.
        c.tick(2.0, &[0.5; 3]);
        assert!(c.receive(&message(2, 1, None, &[0.0; 3]), 2.0).is_ok());
    }

    #[test]
    fn the_better_teammate_takes_the_first_role_and_ties_go_to_the_lower_id() {
        let mut c = coordinator(2);
        c.receive(&message(1, 1, None, &[0.5, 0.5, 0.5]), 0.0)
            .unwrap();
        c.tick(0.0, &[0.5, 0.5, 0.5]);
        assert_eq!(c.assignment().role_of(RobotId(1)), Some(A));
        assert_eq!(c.my_role(), Some(D));
    }

    #[test]
    fn a_silent_teammate_is_dropped_after_the_timeout_and_its_role_taken() {
        let mut c = coordinator(2);
        c.receive(&message(1, 1, Some(A), &[0.9, 0.1, 0.1]), 0.0)
            .unwrap();
        c.tick(0.0, &[0.5, 0.5, 0.5]);
        assert_eq!(c.my_role(), Some(D));
        c.tick(1.0, &[0.5, 0.5, 0.5]);
        assert_eq!(
            c.teammates().count(),
            1,
            "exactly at the timeout it is still present"
        );
        c.tick(1.05, &[0.5, 0.5, 0.5]);
        assert_eq!(c.teammates().count(), 0);
        // Nobody else holds the attacker role, so the switch does not wait for the hold time.
        assert_eq!(c.my_role(), Some(A));
    }

    #[test]
    fn hold_time_delays_a_switch_into_a_held_role() {
        let mut c = coordinator(2);
        c.receive(&message(1, 1, Some(A), &[0.5, 0.5, 0.5]), 0.0)
            .unwrap();
        c.tick(0.0, &[0.4, 0.6, 0.5]);
        assert_eq!(c.my_role(), Some(D));
        // Robot 2 becomes much better at attacking than robot 1.
        let mut t = 0.2;
        let mut seq = 2;
        let mut switched_at = None;
        while t < 3.0 {
            c.receive(
                &message(
                    1,
                    seq,
                    c.last_message(RobotId(1)).unwrap().role,
                    &[0.5, 0.5, 0.5],
                ),
                t,
            )
            .unwrap();
            // Robot 1 follows the common assignment once it is announced.
            c.tick(t, &[0.9, 0.6, 0.5]);
            if c.my_role() == Some(A) && switched_at.is_none() {
                switched_at = Some(t);
            }
            t += 0.2;
            seq += 1;
        }
        let at = switched_at.expect("robot 2 eventually attacks");
        assert!((1.15..1.45).contains(&at), "switched at {at}");
    }

    #[test]
    fn without_hysteresis_a_small_advantage_switches_at_once() {
        let config = CoordConfig::default().without_hysteresis();
        let mut c = Coordinator::new(RobotId(2), RoleSet::soccer(), config);
        c.receive(&message(1, 1, Some(A), &[0.5, 0.5, 0.5]), 0.0)
            .unwrap();
        c.tick(0.0, &[0.4, 0.6, 0.5]);
        assert_eq!(c.my_role(), Some(D));
        c.receive(&message(1, 2, Some(A), &[0.5, 0.5, 0.5]), 0.2)
            .unwrap();
        c.tick(0.2, &[0.52, 0.6, 0.5]);
        assert_eq!(c.assignment().role_of(RobotId(2)), Some(A));
        assert_eq!(c.my_role(), Some(A));
        // With the default bonus robot 1 would keep attacking.
        let mut h = coordinator(2);
        h.receive(&message(1, 1, Some(A), &[0.5, 0.5, 0.5]), 0.0)
            .unwrap();
        h.tick(0.0, &[0.52, 0.6, 0.5]);
        assert_eq!(h.assignment().role_of(RobotId(1)), Some(A));
    }

    #[test]
    fn a_failure_penalises_the_role_announces_it_and_expires() {
        let mut c = coordinator(1);
        c.receive(&message(2, 1, Some(D), &[0.2, 0.5, 0.5]), 0.0)
            .unwrap();
        c.tick(0.0, &[0.9, 0.5, 0.5]);
        assert_eq!(c.my_role(), Some(A));
        c.report_failure(A, 0.1);
        let m = c
            .tick(0.1, &[0.9, 0.5, 0.5])
            .expect("a failure is sent at once");
        assert_eq!(m.failed_role, Some(A));
        assert_eq!(m.utilities[0], PENALISED);
        // It leaves the failed role without waiting for the hold time.
        assert_eq!(c.my_role(), Some(D));
        assert!(c.is_penalised(A, 4.0));
        let mut t = 0.2;
        let mut seq = 2;
        while t < 4.2 {
            c.receive(
                &message(2, seq, c.assignment().role_of(RobotId(2)), &[0.2, 0.5, 0.5]),
                t,
            )
            .unwrap();
            c.tick(t, &[0.9, 0.5, 0.5]);
            t += 0.2;
            seq += 1;
        }
        assert!(!c.is_penalised(A, t));
        let m = c.tick(t, &[0.9, 0.5, 0.5]).unwrap();
        assert_eq!(m.failed_role, None);
        assert_ne!(m.utilities[0], PENALISED);
        assert_eq!(c.assignment().role_of(RobotId(1)), Some(A));
    }

    #[test]
    fn giving_up_a_role_to_an_idle_robot_waits_for_the_hold_time() {
        let roles = RoleSet::new().with("a", true).with("b", true);
        let mut c = Coordinator::new(RobotId(2), roles, CoordConfig::default());
        c.receive(&message(1, 1, Some(A), &[0.9, 0.9]), 0.0)
            .unwrap();
        c.receive(&message(3, 1, None, &[0.1, 0.1]), 0.0).unwrap();
        c.tick(0.0, &[0.5, 0.5]);
        assert_eq!(c.my_role(), Some(D));
        // Robot 3 becomes the better second robot; robot 2 must not drop its role at once.
        c.receive(&message(1, 2, Some(A), &[0.9, 0.9]), 0.2)
            .unwrap();
        c.receive(&message(3, 2, None, &[0.9, 0.9]), 0.2).unwrap();
        c.tick(0.2, &[0.5, 0.5]);
        assert_eq!(c.assignment().role_of(RobotId(2)), None);
        assert_eq!(c.my_role(), Some(D));
        c.receive(&message(1, 3, Some(A), &[0.9, 0.9]), 1.2)
            .unwrap();
        c.receive(&message(3, 3, None, &[0.9, 0.9]), 1.2).unwrap();
        c.tick(1.2, &[0.5, 0.5]);
        assert_eq!(c.my_role(), None);
    }

    #[test]
    fn the_robot_the_assignment_drops_leaves_a_duplicated_role_at_once() {
        let mut c = coordinator(2);
        c.tick(0.0, &[0.5, 0.5, 0.5]);
        assert_eq!(c.my_role(), Some(A), "alone, it attacks");
        // Robot 1 also attacks and wins the tie; robot 2 leaves for the supporter
        // role without waiting, although robot 4 holds it.
        c.receive(&message(1, 1, Some(A), &[0.5, 0.5, 0.5]), 0.05)
            .unwrap();
        c.receive(&message(3, 1, Some(D), &[0.1, 0.9, 0.1]), 0.05)
            .unwrap();
        c.receive(&message(4, 1, Some(S), &[0.1, 0.1, 0.1]), 0.05)
            .unwrap();
        c.tick(0.05, &[0.5, 0.5, 0.5]);
        assert_eq!(c.assignment().role_of(RobotId(1)), Some(A));
        assert_eq!(c.my_role(), Some(S));
    }

    #[test]
    fn extra_robots_share_the_supporter_role() {
        let mut c = coordinator(4);
        for r in 1..=3 {
            c.receive(&message(r, 1, None, &[0.9, 0.9, 0.9]), 0.0)
                .unwrap();
        }
        c.tick(0.0, &[0.1, 0.1, 0.1]);
        assert_eq!(c.my_role(), Some(S));
        assert_eq!(c.assignment().holders(S).count(), 2);
    }
}
