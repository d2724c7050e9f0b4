//! Distributed dynamic role assignment by utility functions: the Coordination
//! Module of epicycle.
//!
//! In the architecture each robot's Plan Execution Module reports its progress
//! and failures to its Coordinator, and the Coordinators of a team decide, with
//! no leader, which robot plays which role (attacker, defender, supporter ...).
//! The protocol is the one of Castelpietra et al. (ART / SPQR, RoboCup 2000):
//!
//! 1. Every robot computes a utility per role from its own perception
//!    ([`Utility`], [`UtilityTable`]) and broadcasts it periodically in a small
//!    [`Message`] with its id, a sequence number, its current role and the role
//!    it last failed in.
//! 2. Every robot runs the same deterministic greedy [`assign`]ment on its own
//!    values and the last ones received: roles in priority order ([`RoleSet`]),
//!    each to the best robot not yet assigned, ties to the lowest [`RobotId`].
//!    Robots with the same data therefore agree.
//! 3. Hysteresis keeps roles from flapping: the current role gets a bonus, and a
//!    switch into a role someone else still holds waits until the assignment has
//!    held for a time. A teammate silent for longer than a timeout is gone, and a
//!    robot that reports a failure bids nothing for that role for a while
//!    ([`CoordConfig`]).
//!
//! [`Coordinator`] is one robot's side; it never reads a clock (time is passed
//! in), so runs repeat exactly. [`Transport`] carries the bytes: [`MemoryBus`]
//! is a seeded in-process bus with loss, delay and partitions. [`RobotLoop`] is
//! one robot's cycle on any transport (receive, utilities, tick, broadcast,
//! execute), with the robot's own part injected through [`RoleExecution`].
//! [`run_team`] steps one loop per robot in simulated time and measures
//! takeover latency, duplicates and disagreement; [`run_realtime`] paces one
//! loop on the wall clock for a robot that runs as its own process, and
//! [`report_from_events`] measures such a team from its robots' [`RobotEvent`]s.
//!
//! # Message size
//!
//! A message encodes (postcard, varints) in `5 + R` bytes at the smallest,
//! `7 + R` in steady play and `11 + R` at the largest, for `R` roles, robot ids
//! below 128 and fewer than 128 roles: 1 byte of robot id, 1–5 of sequence
//! number (2 from message 128 to 16 383, under 55 minutes at 5 Hz), 1–2 of
//! current role, 1 + `R` of utilities (one byte each) and 1–2 of failed role.
//! With the three soccer roles that is 10 bytes per message in steady play.
//!
//! # Example
//!
//! Two robots on a bus: robot 1 is the better attacker, until it fails.
//!
//! ```
//! use epicycle_coord::{
//!     CoordConfig, Coordinator, MemoryBus, MemoryBusConfig, MemoryEndpoint, RobotId, RoleSet,
//!     Transport,
//! };
//!
//! let roles = RoleSet::soccer();
//! let attacker = roles.find("attacker").unwrap();
//! let bus = MemoryBus::new(MemoryBusConfig::default());
//! let mut team: Vec<(Coordinator, MemoryEndpoint)> = [1, 2]
//!     .into_iter()
//!     .map(|i| {
//!         let id = RobotId(i);
//!         (Coordinator::new(id, roles.clone(), CoordConfig::default()), bus.endpoint(id))
//!     })
//!     .collect();
//! let utilities = [[0.9, 0.5, 0.3], [0.6, 0.7, 0.3]];
//!
//! // One control cycle of the whole team at time `now`.
//! let step = |team: &mut Vec<(Coordinator, MemoryEndpoint)>, now: f64| {
//!     bus.set_now(now);
//!     for ((coordinator, endpoint), u) in team.iter_mut().zip(&utilities) {
//!         for bytes in endpoint.receive().unwrap() {
//!             coordinator.receive_bytes(&bytes, now).unwrap();
//!         }
//!         if let Some(message) = coordinator.tick(now, u) {
//!             endpoint.send(&message.encode()).unwrap();
//!         }
//!     }
//! };
//! for i in 0..20 {
//!     step(&mut team, f64::from(i) * 0.05);
//! }
//! assert_eq!(team[0].0.my_role(), Some(attacker));
//! assert_eq!(team[0].0.assignment(), team[1].0.assignment());
//!
//! // Robot 1 loses the ball: it gives up attacking and robot 2 takes over.
//! team[0].0.report_failure(attacker, 1.0);
//! for i in 20..40 {
//!     step(&mut team, f64::from(i) * 0.05);
//! }
//! assert_eq!(team[1].0.my_role(), Some(attacker));
//! assert_ne!(team[0].0.my_role(), Some(attacker));
//! ```

mod assign;
mod coordinator;
mod message;
mod realtime;
mod rng;
mod robot;
mod role;
mod team;
pub mod transport;

pub use assign::{assign, bonus_steps, Assignment, Bid};
pub use coordinator::{CoordConfig, Coordinator, ReceiveError};
pub use message::{dequantise, quantise, DecodeError, Message, Quantised, PENALISED, STEPS};
pub use realtime::{run_realtime, unix_ms, RealTimeConfig, RealTimeError};
pub use rng::SplitMix64;
pub use robot::{LinkStats, RobotLoop, RoleExecution, TickOutcome};
pub use role::{RobotId, RoleId, RoleSet, RoleSpec, Utility, UtilityTable, MAX_ROLES};
pub use team::{
    reassignment_summary, report_from_events, run_team, run_team_with, DriftingUtilities,
    KillReport, RobotEvent, RoleChange, TeamConfig, TeamConfigError, TeamReport,
};
pub use transport::{MemoryBus, MemoryBusConfig, MemoryEndpoint, Transport, TransportError};
