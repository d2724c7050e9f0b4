//! What a scenario run measured: the [`ScenarioReport`], and the [`Monitor`] that collects it.

use crate::agent::AgentEvent;
use crate::referee::Violation;
use epicycle_coord::RobotId;
use serde::Serialize;
use std::collections::BTreeMap;

/// One entry of the role timeline.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct RoleChange {
    /// Simulated time, seconds.
    pub time: f64,
    /// The robot.
    pub robot: RobotId,
    /// Its role before.
    pub from: Option<String>,
    /// Its role after.
    pub to: Option<String>,
}

/// One plan failure an executor reported to its coordinator.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct PlanFailure {
    /// Simulated time, seconds.
    pub time: f64,
    /// The robot.
    pub robot: RobotId,
    /// The role it failed in.
    pub role: String,
    /// The executor's reason (`loop-bound`, `behaviour-failed`…).
    pub reason: String,
    /// The executor's explanation.
    pub detail: String,
}

/// The measurements of one scenario run (serialisable as JSON).
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct ScenarioReport {
    /// The scenario.
    pub scenario: String,
    /// The seed.
    pub seed: u64,
    /// Whether the scenario's purpose was reached (see [`crate::scenario::describe`]).
    pub completed: bool,
    /// Two-defender violations (every robot).
    pub violations: usize,
    /// Violations by robots running the goalkeeper plan *with* sensing (must be 0).
    pub violations_with_sensing: usize,
    /// Every violation, with time and robot.
    pub violation_log: Vec<Violation>,
    /// Control steps during which two teammates were in the area together.
    pub steps_crowded: u64,
    /// From the old goalkeeper becoming attacker to the new goalkeeper at the goal position.
    pub exchange_time_s: Option<f64>,
    /// `sense-free-area` readings that found the area occupied (loop iterations).
    pub sensing_loops: u64,
    /// Role changes, all robots (the first assignment included).
    pub role_changes: usize,
    /// From the scenario's trigger (ball placed, pass, failure, removal) to the expected new role.
    pub reassignment_latency_s: Option<f64>,
    /// Plan failures reported to the coordinators.
    pub plan_failures: usize,
    /// Every plan failure.
    pub failure_log: Vec<PlanFailure>,
    /// Recovery states the executors continued from.
    pub recoveries: u64,
    /// Kicks that connected.
    pub kicks: usize,
    /// Goals scored (either side).
    pub goals: usize,
    /// For each role, the fraction of the run during which a robot on the field held it.
    pub role_coverage: BTreeMap<String, f64>,
    /// Simulated time, seconds.
    pub sim_seconds: f64,
    /// The message loss probability the run had (per message, per receiver).
    pub loss: f64,
    /// The noise level the run had (`--noise`; with a config file, its `sense_error`).
    pub noise: f64,
    /// Messages sent, counted per receiver (coordination and pose broadcasts).
    pub messages_sent: u64,
    /// Messages lost, counted per receiver.
    pub messages_lost: u64,
    /// Wall-clock time of the run, seconds (the only non-deterministic number).
    pub wall_seconds: f64,
    /// Every role change, in time order.
    pub role_timeline: Vec<RoleChange>,
}

impl ScenarioReport {
    /// Renders the report as a few lines of text.
    pub fn to_text(&self) -> String {
        let opt = |v: Option<f64>| v.map_or("-".to_string(), |v| format!("{v:.2} s"));
        let mut s = format!(
            "scenario {} (seed {}): {}\n",
            self.scenario,
            self.seed,
            if self.completed {
                "completed"
            } else {
                "NOT completed"
            }
        );
        s += &format!(
            "  violations {} (with sensing {}), crowded steps {}\n",
            self.violations, self.violations_with_sensing, self.steps_crowded
        );
        s += &format!(
            "  exchange {}, reassignment latency {}, sensing loops {}\n",
            opt(self.exchange_time_s),
            opt(self.reassignment_latency_s),
            self.sensing_loops
        );
        s += &format!(
            "  role changes {}, plan failures {}, recoveries {}, kicks {}, goals {}\n",
            self.role_changes, self.plan_failures, self.recoveries, self.kicks, self.goals
        );
        let coverage: Vec<String> = self
            .role_coverage
            .iter()
            .map(|(r, f)| format!("{r} {:.0}%", f * 100.0))
            .collect();
        s += &format!("  role coverage: {}\n", coverage.join(", "));
        s += &format!(
            "  {:.1} simulated s in {:.3} wall s ({:.0}x real time)\n",
            self.sim_seconds,
            self.wall_seconds,
            self.sim_seconds / self.wall_seconds.max(1e-9)
        );
        for c in &self.role_timeline {
            s += &format!(
                "  {:6.2} s  {}: {} -> {}\n",
                c.time,
                c.robot,
                c.from.as_deref().unwrap_or("none"),
                c.to.as_deref().unwrap_or("none")
            );
        }
        for v in &self.violation_log {
            s += &format!("  {:6.2} s  violation by {}\n", v.time, v.robot);
        }
        for f in &self.failure_log {
            s += &format!(
                "  {:6.2} s  plan failure {} as {}: {}\n",
                f.time, f.robot, f.role, f.reason
            );
        }
        s
    }
}

/// Collects measurements while a scenario runs.
#[derive(Clone, Debug, Default)]
pub struct Monitor {
    /// Every role change.
    pub timeline: Vec<RoleChange>,
    /// Every plan failure.
    pub failures: Vec<PlanFailure>,
    /// Sensing loop iterations.
    pub sensing_loops: u64,
    /// Sensing readings (every `sense-free-area` look).
    pub sensings: u64,
    /// Recoveries.
    pub recoveries: u64,
    /// Plans that reached their goal: (time, robot, plan).
    pub successes: Vec<(f64, RobotId, String)>,
    /// Kicks: (time, robot).
    pub kicks: Vec<(f64, RobotId)>,
    /// Goals scored.
    pub goals: usize,
    /// Seconds each role was held by a robot on the field.
    pub covered: BTreeMap<String, f64>,
}

impl Monitor {
    /// Records an agent's events at `time`.
    pub fn agent_events(&mut self, time: f64, events: &[AgentEvent]) {
        for e in events {
            match e {
                AgentEvent::RoleChange { robot, from, to } => self.timeline.push(RoleChange {
                    time,
                    robot: *robot,
                    from: from.clone(),
                    to: to.clone(),
                }),
                AgentEvent::PlanFailure {
                    robot,
                    role,
                    reason,
                    detail,
                } => self.failures.push(PlanFailure {
                    time,
                    robot: *robot,
                    role: role.clone(),
                    reason: reason.clone(),
                    detail: detail.clone(),
                }),
                AgentEvent::SensingLoop { .. } => self.sensing_loops += 1,
                AgentEvent::Sensed { .. } => self.sensings += 1,
                AgentEvent::Recovery { .. } => self.recoveries += 1,
                AgentEvent::PlanSucceeded { robot, plan } => {
                    self.successes.push((time, *robot, plan.clone()))
                }
            }
        }
    }

    /// Returns the first time at or after `after` that `robot` took `role`.
    pub fn took_role(&self, robot: u16, role: &str, after: f64) -> Option<f64> {
        self.timeline
            .iter()
            .find(|c| c.robot == RobotId(robot) && c.time >= after && c.to.as_deref() == Some(role))
            .map(|c| c.time)
    }

    /// Returns the first time at or after `after` that `robot`'s plan `plan` reached its goal.
    pub fn succeeded(&self, robot: u16, plan: &str, after: f64) -> Option<f64> {
        self.successes
            .iter()
            .find(|(t, r, p)| *r == RobotId(robot) && *t >= after && p.starts_with(plan))
            .map(|(t, _, _)| *t)
    }

    /// Returns `robot`'s role at the end of the run.
    pub fn final_role(&self, robot: u16) -> Option<&str> {
        self.timeline
            .iter()
            .rev()
            .find(|c| c.robot == RobotId(robot))
            .and_then(|c| c.to.as_deref())
    }
}
