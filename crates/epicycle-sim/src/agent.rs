//! The deliberative level of one robot: its Coordinator (which role), its plan library and an
//! Executor running the plan of its current role, with failure reports going back to the
//! coordinator.

use crate::behaviours::{self, turn_to, walk_to};
use crate::library::{PlanLibrary, RolePlan};
use crate::physics::Command;
use crate::world_model::{Belief, Perception, RobotContext};
use epicycle_coord::{
    CoordConfig, Coordinator, MemoryEndpoint, RobotId, RoleId, RoleSet, Transport,
};
use epicycle_exec::{literal_truth, ExecConfig, ExecEventKind, ExecStatus, Executor};
use epicycle_task::Truth;
use serde::Serialize;

/// The team's roles, in priority order: `attacker`, then `goalkeeper` (the seed's "defender":
/// the robot defending the goal from inside the area), then `defender` (a field defender in
/// front of the area, shared by the robots left over).
pub fn soccer_roles() -> RoleSet {
    RoleSet::new()
        .with("attacker", true)
        .with("goalkeeper", true)
        .with("defender", false)
}

/// Returns the robot's utility for each of [`soccer_roles`], from its own perception.
///
/// Attacker: closeness to where the ball will stop (0.85, within 2 m) and facing it (0.15):
/// a pass makes the receiver the better attacker at once. Goalkeeper: closeness to the goal
/// position. Defender: closeness to the defence position, scaled by 0.9.
pub fn utilities(p: &Perception) -> [f32; 3] {
    let c = &p.config;
    let dmax = c.field_length.hypot(c.field_width);
    let here = p.pose.position;
    let close = |q: crate::field::Vec2| (1.0 - here.distance(q) / dmax).max(0.0);
    let attacker = match p.ball_rest_point() {
        Some(b) => {
            let bearing = crate::field::wrap_angle((b - here).angle() - p.pose.heading).abs();
            let near = (1.0 - here.distance(b) / 2.0).max(0.0);
            let u = 0.85 * near + 0.15 * (std::f64::consts::PI - bearing) / std::f64::consts::PI;
            if playable(p, b) {
                u
            } else {
                0.2 * u
            }
        }
        None => 0.05,
    };
    let goalkeeper = close(c.goal_position());
    let defender = 0.9 * close(c.defence_position());
    [attacker as f32, goalkeeper as f32, defender as f32]
}

/// Returns whether the robot can play a ball at `ball` (see [`behaviours::push_aim`]): a ball
/// by the goal area may be one a teammate outside cannot get behind without walking into the
/// area (the two-defender rule forbids it); it is the goalkeeper's to clear, so that teammate is
/// not the better attacker however close it is.
pub fn playable(p: &Perception, ball: crate::field::Vec2) -> bool {
    behaviours::push_aim(p, ball, p.config.opponent_goal()).is_some()
}

/// The factor on a robot's attacker utility while the teammate it passed to has the ball.
pub const PASSER_DISCOUNT: f32 = 0.3;

/// A utility function replacing [`utilities`]: one value per role of [`soccer_roles`] from the
/// robot's perception (set with [`ScenarioOptions::utility`](crate::ScenarioOptions::utility)).
pub type UtilityFunction = std::sync::Arc<dyn Fn(&Perception) -> [f32; 3] + Send + Sync>;

/// Returns the executor settings for a role's plan. A sensing loop (the goalkeeper's) is
/// bounded at 5 s (then the executor reports failure instead of livelocking); a loop without
/// sensing (the attacker's chase-and-push, the pass) is progress on the field, so its bound is
/// loose, and a walk to the ball is retried twice before the plan fails.
///
/// A plan with sensing actions recovers strictly: a recovery state must be confirmed by the
/// belief, not merely consistent with it, or a robot whose `(area-free)` is unknown could
/// "recover" straight to the node after the sensing (and enter an occupied area).
pub fn exec_config(plan: &RolePlan) -> ExecConfig {
    // A plan that senses the area loops on waiting (bounded tightly); every other loop is a
    // robot chasing the ball, which is progress on the field.
    let senses = plan.task.actions.iter().any(|a| !a.observes.is_empty());
    ExecConfig {
        max_loop_iterations: if senses { 60 } else { 200 },
        max_loop_seconds: if senses { 5.0 } else { 90.0 },
        max_step_failures: if senses { 1 } else { 2 },
        step_timeout: Some(30.0),
        strict_recovery: senses,
    }
}

/// What a robot's deliberative level did in one tick.
#[derive(Clone, Debug, PartialEq, Serialize)]
#[serde(tag = "kind", rename_all = "kebab-case")]
pub enum AgentEvent {
    /// The coordinator changed the robot's role.
    RoleChange {
        /// The robot.
        robot: RobotId,
        /// The role before, by name.
        from: Option<String>,
        /// The role now, by name.
        to: Option<String>,
    },
    /// The executor reported a plan failure to the coordinator.
    PlanFailure {
        /// The robot.
        robot: RobotId,
        /// The role it failed in.
        role: String,
        /// Why (the executor's reason).
        reason: String,
        /// The executor's explanation.
        detail: String,
    },
    /// A sensing action read a fluent (`value` `None`: the reading was unknown).
    Sensed {
        /// The robot.
        robot: RobotId,
        /// The fluent read.
        fluent: String,
        /// What it read.
        value: Option<bool>,
    },
    /// A sensing action read false (or unknown) and the plan loops back (one `SenseFreeArea*`
    /// iteration).
    SensingLoop {
        /// The robot.
        robot: RobotId,
        /// The fluent read.
        fluent: String,
    },
    /// The executor continued from a recovery state.
    Recovery {
        /// The robot.
        robot: RobotId,
    },
    /// The plan reached its goal.
    PlanSucceeded {
        /// The robot.
        robot: RobotId,
        /// The plan.
        plan: String,
    },
}

/// One robot's deliberative level.
pub struct Agent {
    id: RobotId,
    coordinator: Coordinator,
    endpoint: MemoryEndpoint,
    library: &'static PlanLibrary,
    role: Option<RoleId>,
    plan: Option<&'static RolePlan>,
    executor: Option<Executor<'static, RobotContext>>,
    restart_at: Option<f64>,
    goal_lost_since: Option<f64>,
    without_sensing: bool,
    utility: Option<UtilityFunction>,
    belief: Belief,
    /// A plan to run the first time the robot gets a role, instead of the role's own plan
    /// (role, plan): robot 1's pass in the paper's situation a).
    opening: Option<(String, String)>,
    /// Coordination messages this robot broadcast.
    pub messages_sent: u64,
}

impl Agent {
    /// Returns the agent of robot `id` on a coordination endpoint. With `without_sensing`, the
    /// robot uses the baseline goalkeeper plan (it enters the area without sensing).
    pub fn new(
        id: RobotId,
        endpoint: MemoryEndpoint,
        library: &'static PlanLibrary,
        without_sensing: bool,
    ) -> Self {
        // A 0.2 bonus (the top of the 10-20 % range) keeps a slow goalkeeper on the attack
        // after its clearance instead of handing over to a teammate that walks past the ball.
        let config = CoordConfig {
            hysteresis_bonus: 0.2,
            hold_time: 0.4,
            failure_penalty_time: 8.0,
            ..CoordConfig::default()
        };
        Self {
            id,
            coordinator: Coordinator::new(id, soccer_roles(), config),
            endpoint,
            library,
            role: None,
            plan: None,
            executor: None,
            restart_at: None,
            goal_lost_since: None,
            without_sensing,
            utility: None,
            belief: Belief::default(),
            opening: None,
            messages_sent: 0,
        }
    }

    /// Makes `plan` the robot's plan the first time it gets `role` (e.g. `attacker-pass` for
    /// `attacker`: pass to a teammate first, the paper's situation a); afterwards the role's own
    /// plan runs.
    pub fn set_opening(&mut self, role: &str, plan: &str) {
        self.opening = Some((role.to_string(), plan.to_string()));
    }

    /// Computes the robot's utilities with `utility` instead of [`utilities`].
    pub fn set_utility(&mut self, utility: UtilityFunction) {
        self.utility = Some(utility);
    }

    /// Returns the robot's current role, by name.
    pub fn role_name(&self) -> Option<&str> {
        self.role.map(|r| self.coordinator.roles().name(r))
    }

    /// Returns the current plan node and the running actions, for the viewer.
    pub fn plan_position(&self) -> (Option<u32>, Option<String>) {
        match (&self.executor, self.plan) {
            (Some(e), Some(p)) => {
                let actions: Vec<String> = e
                    .running_actions()
                    .iter()
                    .map(|&a| p.task.action(a).name.clone())
                    .collect();
                let action = if actions.is_empty() {
                    format!("{:?}", e.status()).to_lowercase()
                } else {
                    actions.join(" | ")
                };
                (Some(e.current_node().0), Some(action))
            }
            _ => (None, None),
        }
    }

    /// Returns the robot's belief of the sensed fluents (for the viewer).
    pub fn belief(&self) -> Belief {
        self.belief
    }

    /// Returns the truth of every fluent of the running plan in the robot's belief, by name
    /// (`None`: unknown), for the viewer.
    pub fn believed_fluents(&self, perception: &Perception) -> Vec<(String, Option<bool>)> {
        let Some(plan) = self.plan else {
            return Vec::new();
        };
        let context = self.context(perception.clone(), plan, Default::default());
        plan.task
            .fluents
            .iter()
            .zip(&plan.fluents)
            .filter(|(f, _)| !f.hidden)
            .map(|(f, &kind)| {
                let value = match context.truth_of(kind) {
                    Truth::True => Some(true),
                    Truth::False => Some(false),
                    Truth::Unknown => None,
                };
                (f.name.clone(), value)
            })
            .collect()
    }

    /// Returns the name of the plan the robot runs, if any.
    pub fn plan_name(&self) -> Option<&'static str> {
        self.plan.map(|p| p.name)
    }

    /// Reads the messages that arrived; a removed robot still listens but does nothing else.
    fn listen(&mut self, now: f64) {
        if let Ok(messages) = self.endpoint.receive() {
            for bytes in messages {
                // Stale or echoed messages are expected on a broadcast bus and are dropped.
                let _ = self.coordinator.receive_bytes(&bytes, now);
            }
        }
    }

    /// Stops the running plan (the robot was removed from the field).
    pub fn suspend(&mut self, perception: Perception, now: f64) {
        self.listen(now);
        if let (Some(mut e), Some(p)) = (self.executor.take(), self.plan) {
            let mut context = self.context(perception, p, Default::default());
            e.halt(&mut context, now);
        }
        self.restart_at = Some(now);
    }

    fn context(
        &self,
        perception: Perception,
        plan: &'static RolePlan,
        kick: crate::field::Vec2,
    ) -> RobotContext {
        RobotContext {
            perception,
            fluents: &plan.fluents,
            command: Command::default(),
            kick_target: kick,
            belief: self.belief,
            entering: false,
        }
    }

    /// Returns whether this robot's last pass is believed received (see
    /// [`RobotContext::teammate_has_ball`]).
    fn passed(&self, perception: &Perception) -> bool {
        self.belief.pass_receiver.is_some()
            && RobotContext {
                perception: perception.clone(),
                fluents: &[],
                command: Command::default(),
                kick_target: perception.config.opponent_goal(),
                belief: self.belief,
                entering: false,
            }
            .teammate_has_ball()
                == Truth::True
    }

    fn start_plan(&mut self) {
        self.plan = self.role.and_then(|r| {
            let role = self.coordinator.roles().name(r);
            let name = match &self.opening {
                Some((opening_role, plan)) if opening_role == role => plan.as_str(),
                _ if role == "goalkeeper" && self.without_sensing => "goalkeeper-no-sensing",
                _ => role,
            };
            self.library.get(name)
        });
        self.executor = self.plan.map(|p| {
            let mut e = Executor::new(&p.task, &p.plan, behaviours::create, exec_config(p));
            e.set_recording(true);
            e
        });
        self.goal_lost_since = None;
        // A new plan has passed to no one yet.
        self.belief.pass_receiver = None;
    }

    /// Runs one control cycle at `now`: coordination, then one executor tick. Returns the
    /// command for the robot's legs and what happened.
    pub fn tick(
        &mut self,
        perception: Perception,
        kick_target: crate::field::Vec2,
        now: f64,
    ) -> (Command, Vec<AgentEvent>) {
        let mut events = Vec::new();
        self.listen(now);
        let mut u = match &self.utility {
            Some(f) => f(&perception),
            None => utilities(&perception),
        };
        if self.passed(&perception) {
            // The ball is the receiver's now: the passer does not bid for it while the receiver
            // has it, so the assignment hands the attacker role over (the paper's situation a).
            u[0] *= PASSER_DISCOUNT;
        }
        if let Some(message) = self.coordinator.tick(now, &u) {
            // The in-process bus cannot fail to send.
            let _ = self.endpoint.send(&message.encode());
            self.messages_sent += 1;
        }
        let role = self.coordinator.my_role();
        if role != self.role || self.restart_at.is_some_and(|t| now >= t) {
            if role != self.role {
                let roles = self.coordinator.roles();
                events.push(AgentEvent::RoleChange {
                    robot: self.id,
                    from: self.role.map(|r| roles.name(r).to_string()),
                    to: role.map(|r| roles.name(r).to_string()),
                });
            }
            if let (Some(mut e), Some(p)) = (self.executor.take(), self.plan) {
                let mut context = self.context(perception.clone(), p, kick_target);
                e.halt(&mut context, now);
            }
            self.role = role;
            self.restart_at = None;
            self.start_plan();
        }
        let Some(plan) = self.plan else {
            return (Command::default(), events);
        };
        let mut context = self.context(perception, plan, kick_target);
        let status = match self.executor.as_mut() {
            Some(e) => e.tick(&mut context, now),
            None => ExecStatus::Halted,
        };
        self.belief = context.belief;
        if let Some(e) = self.executor.as_mut() {
            for event in e.take_events() {
                match event.kind {
                    ExecEventKind::Sensed { fluent, value, .. } => {
                        events.push(AgentEvent::Sensed {
                            robot: self.id,
                            fluent: fluent.clone(),
                            value,
                        });
                        if value != Some(true) {
                            events.push(AgentEvent::SensingLoop {
                                robot: self.id,
                                fluent,
                            });
                        }
                    }
                    ExecEventKind::Recovered { .. } => {
                        events.push(AgentEvent::Recovery { robot: self.id });
                    }
                    ExecEventKind::Succeeded { .. } => events.push(AgentEvent::PlanSucceeded {
                        robot: self.id,
                        plan: plan.name.to_string(),
                    }),
                    ExecEventKind::Failed { reason, detail, .. } => {
                        events.push(AgentEvent::PlanFailure {
                            robot: self.id,
                            role: self.role_name().unwrap_or("?").to_string(),
                            reason: reason.name().to_string(),
                            detail,
                        });
                    }
                    _ => {}
                }
            }
        }
        let opening = self
            .opening
            .as_ref()
            .is_some_and(|(_, name)| name == plan.name);
        if opening && status.is_terminal() {
            self.opening = None;
            // After the opening (the pass) the coordination may hand the role over; if it has
            // not within two seconds, the robot plays the role's own plan (it is still the
            // attacker, and no one else may be able to reach the ball).
            if status == ExecStatus::Succeeded {
                self.restart_at.get_or_insert(now + 2.0);
            }
        }
        match status {
            ExecStatus::Failed(_) => {
                if let Some(role) = self.role {
                    self.coordinator.report_failure(role, now);
                }
                self.executor = None;
                self.restart_at = Some(now + 0.5);
            }
            ExecStatus::Succeeded => self.hold(&mut context, plan, now),
            _ => {}
        }
        (context.command, events)
    }

    /// After the plan's goal: keep the role's position, and run the plan again once the goal
    /// has been lost for a second (the ball moved, the robot was pushed). After its pass, a
    /// robot walks back towards its goal (the paper's situation a); the area's keep-out wall
    /// stops it outside until the coordination makes it goalkeeper again.
    fn hold(&mut self, context: &mut RobotContext, plan: &'static RolePlan, now: f64) {
        let p = &context.perception;
        let ball = p.ball_position().unwrap_or_default();
        match plan.name {
            "attacker" => turn_to(context, ball),
            "defender" => walk_to(context, p.config.defence_position(), ball),
            _ => walk_to(context, p.config.goal_position(), ball),
        }
        let holds = plan.task.goal.disjuncts.iter().any(|c| {
            c.literals
                .iter()
                .all(|&l| literal_truth(context, l) != Truth::False)
        });
        if holds {
            self.goal_lost_since = None;
        } else if now - *self.goal_lost_since.get_or_insert(now) > 1.0 {
            self.restart_at = Some(now);
        }
    }
}
