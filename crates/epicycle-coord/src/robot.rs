//! One robot's control cycle, the same on every transport: receive what arrived, ask the robot
//! for its utilities, tick the [`Coordinator`], broadcast, and tell the robot its role.
//!
//! What is specific to the robot (its executor, its perception, a simulator, or the drifting
//! utilities of [`run_team`](crate::run_team)) comes in through [`RoleExecution`]; what carries
//! the bytes is a [`Transport`]. [`run_team_with`](crate::run_team_with) steps one [`RobotLoop`]
//! per robot on a [`MemoryBus`](crate::MemoryBus) in simulated time;
//! [`run_realtime`](crate::run_realtime) paces one on the wall clock, as `epicycle robot` does
//! over Zenoh.

use crate::assign::Assignment;
use crate::coordinator::Coordinator;
use crate::message::Message;
use crate::rng::SplitMix64;
use crate::role::{RobotId, RoleId};
use crate::transport::{Transport, TransportError};
use serde::{Deserialize, Serialize};

/// The robot side of the coordination loop: the Plan Execution Module, or what stands in for it.
///
/// The coordinator asks for utilities before it ticks and hands the resulting role over after
/// it; a role the robot failed in goes back to the coordinator, which then bids nothing for it
/// for [`CoordConfig::failure_penalty_time`](crate::CoordConfig::failure_penalty_time).
pub trait RoleExecution {
    /// Fills `utilities` with robot `robot`'s utility for each role, in priority order, at `now`.
    fn utilities(&mut self, robot: RobotId, now: f64, utilities: &mut [f32]);

    /// Runs the robot for one cycle in `role` (the coordinator's choice after the tick at `now`)
    /// and returns the role it failed in, if it failed. The default runs nothing and never fails.
    fn execute(&mut self, robot: RobotId, now: f64, role: Option<RoleId>) -> Option<RoleId> {
        let _ = (robot, now, role);
        None
    }
}

/// A closure `utility(robot, now, utilities)` is a [`RoleExecution`] that never fails.
impl<F: FnMut(RobotId, f64, &mut [f32])> RoleExecution for F {
    fn utilities(&mut self, robot: RobotId, now: f64, utilities: &mut [f32]) {
        self(robot, now, utilities);
    }
}

/// What one robot's link has carried so far.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Serialize, Deserialize)]
pub struct LinkStats {
    /// Messages the coordinator broadcast (dropped ones included).
    pub sent: u64,
    /// Their encoded bytes.
    pub bytes: u64,
    /// Broadcasts dropped on purpose (the loss probability) or refused by the transport.
    pub dropped: u64,
    /// Messages received and accepted by the coordinator (own echoes and stale ones excluded).
    pub received: u64,
}

/// What one [`RobotLoop::tick`] changed.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct TickOutcome {
    /// The role before and after, if the tick changed it (the first role too).
    pub role_change: Option<(Option<RoleId>, Option<RoleId>)>,
    /// The new assignment, if the computed assignment changed (the first one too).
    pub assignment: Option<Assignment>,
    /// Whether the coordinator broadcast a message this tick.
    pub sent: bool,
}

/// One robot's coordinator on its transport.
///
/// ```
/// use epicycle_coord::{CoordConfig, Coordinator, MemoryBus, MemoryBusConfig, RobotId, RobotLoop, RoleSet};
/// let bus = MemoryBus::new(MemoryBusConfig::default());
/// let coordinator = Coordinator::new(RobotId(1), RoleSet::soccer(), CoordConfig::default());
/// let mut robot = RobotLoop::new(coordinator, bus.endpoint(RobotId(1)));
/// let mut utilities = |_, _, u: &mut [f32]| u.fill(0.5);
/// let outcome = robot.step(0.0, &mut utilities).unwrap();
/// assert!(outcome.sent && outcome.role_change.is_some(), "alone, it takes the first role at once");
/// ```
#[derive(Debug)]
pub struct RobotLoop<T> {
    coordinator: Coordinator,
    transport: T,
    // The probability of dropping an outgoing message and the draws, for lossy runs on a
    // transport that loses nothing by itself.
    send_loss: Option<(f64, SplitMix64)>,
    stats: LinkStats,
    utilities: Vec<f32>,
    last_assignment: Option<Assignment>,
}

impl<T: Transport> RobotLoop<T> {
    /// Returns the loop of `coordinator`'s robot on `transport`.
    pub fn new(coordinator: Coordinator, transport: T) -> Self {
        let roles = coordinator.roles().len();
        Self {
            coordinator,
            transport,
            send_loss: None,
            stats: LinkStats::default(),
            utilities: vec![0.0; roles],
            last_assignment: None,
        }
    }

    /// Drops each outgoing message with probability `loss` (drawn from `seed`), as a lossy
    /// link would; the loss is counted in [`LinkStats::dropped`].
    pub fn with_send_loss(mut self, loss: f64, seed: u64) -> Self {
        self.send_loss = (loss > 0.0).then(|| (loss, SplitMix64::new(seed)));
        self
    }

    /// Returns the robot's id.
    pub fn id(&self) -> RobotId {
        self.coordinator.id()
    }

    /// Returns the coordinator.
    pub fn coordinator(&self) -> &Coordinator {
        &self.coordinator
    }

    /// Returns what the link has carried so far.
    pub fn stats(&self) -> LinkStats {
        self.stats
    }

    /// Hands every message that arrived to the coordinator, stamped `now`.
    ///
    /// Malformed messages, the robot's own echoes and stale ones are the protocol's to ignore;
    /// only a failing transport is an error.
    pub fn receive(&mut self, now: f64) -> Result<(), TransportError> {
        for packet in self.transport.receive()? {
            if self.coordinator.receive_bytes(&packet, now).is_ok() {
                self.stats.received += 1;
            }
        }
        Ok(())
    }

    /// Asks `execution` for the utilities, ticks the coordinator at `now`, broadcasts what it
    /// returns, then runs `execution` in the resulting role and reports its failure, if any.
    ///
    /// A broadcast the transport refuses is counted as dropped, not returned: the protocol
    /// already tolerates lost messages.
    pub fn tick(&mut self, now: f64, execution: &mut impl RoleExecution) -> TickOutcome {
        let me = self.coordinator.id();
        execution.utilities(me, now, &mut self.utilities);
        let before = self.coordinator.my_role();
        let mut outcome = TickOutcome::default();
        if let Some(message) = self.coordinator.tick(now, &self.utilities) {
            let encoded = Message::encode(&message);
            self.stats.sent += 1;
            self.stats.bytes += encoded.len() as u64;
            outcome.sent = true;
            let lost = self
                .send_loss
                .as_mut()
                .is_some_and(|(p, rng)| rng.chance(*p));
            if lost || self.transport.send(&encoded).is_err() {
                self.stats.dropped += 1;
            }
        }
        let after = self.coordinator.my_role();
        if after != before {
            outcome.role_change = Some((before, after));
        }
        if self.last_assignment.as_ref() != Some(self.coordinator.assignment()) {
            let assignment = self.coordinator.assignment().clone();
            self.last_assignment = Some(assignment.clone());
            outcome.assignment = Some(assignment);
        }
        if let Some(failed) = execution.execute(me, now, after) {
            self.coordinator.report_failure(failed, now);
        }
        outcome
    }

    /// [`receive`](Self::receive), then [`tick`](Self::tick).
    pub fn step(
        &mut self,
        now: f64,
        execution: &mut impl RoleExecution,
    ) -> Result<TickOutcome, TransportError> {
        self.receive(now)?;
        Ok(self.tick(now, execution))
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::{CoordConfig, MemoryBus, MemoryBusConfig, RoleSet};

    fn pair() -> (
        RobotLoop<crate::MemoryEndpoint>,
        RobotLoop<crate::MemoryEndpoint>,
        MemoryBus,
    ) {
        let bus = MemoryBus::new(MemoryBusConfig::default());
        let make = |i| {
            let id = RobotId(i);
            RobotLoop::new(
                Coordinator::new(id, RoleSet::soccer(), CoordConfig::default()),
                bus.endpoint(id),
            )
        };
        (make(1), make(2), bus)
    }

    // Robot 1 is the better first role ("attacker") until its executor fails in it.
    struct FailsOnce {
        failed: bool,
    }

    impl RoleExecution for FailsOnce {
        fn utilities(&mut self, robot: RobotId, _: f64, u: &mut [f32]) {
            u.copy_from_slice(if robot.0 == 1 {
                &[0.9, 0.5, 0.3]
            } else {
                &[0.6, 0.7, 0.3]
            });
        }

        fn execute(&mut self, robot: RobotId, now: f64, role: Option<RoleId>) -> Option<RoleId> {
            if robot.0 == 1 && now >= 2.0 && !self.failed && role.is_some_and(|r| r.index() == 0) {
                self.failed = true;
                return role;
            }
            None
        }
    }

    #[test]
    fn a_failure_the_execution_reports_hands_the_role_to_a_teammate() {
        let (mut a, mut b, bus) = pair();
        let mut execution = FailsOnce { failed: false };
        let first = RoleId(0);
        for i in 0..80 {
            let now = f64::from(i) * 0.05;
            bus.set_now(now);
            a.receive(now).unwrap();
            b.receive(now).unwrap();
            a.tick(now, &mut execution);
            b.tick(now, &mut execution);
            if i == 30 {
                assert_eq!(
                    a.coordinator().my_role(),
                    Some(first),
                    "robot 1 leads before"
                );
            }
        }
        assert!(execution.failed);
        assert_eq!(b.coordinator().my_role(), Some(first), "robot 2 took over");
        assert_ne!(a.coordinator().my_role(), Some(first));
    }

    #[test]
    fn send_loss_drops_about_that_share_and_counts_it() {
        let (a, mut b, bus) = pair();
        let mut a = a.with_send_loss(0.5, 9);
        let mut execution = |_, _, u: &mut [f32]| u.fill(0.5);
        for i in 0..1000 {
            let now = f64::from(i) * 0.05;
            bus.set_now(now);
            a.tick(now, &mut execution);
            b.receive(now).unwrap();
        }
        let (sa, sb) = (a.stats(), b.stats());
        assert!(sa.sent >= 240, "5 Hz for 50 s: {sa:?}");
        assert_eq!(
            sb.received,
            sa.sent - sa.dropped,
            "every other copy arrives"
        );
        let share = sa.dropped as f64 / sa.sent as f64;
        assert!((0.4..0.6).contains(&share), "{sa:?}");
    }
}
