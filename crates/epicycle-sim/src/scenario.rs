//! The scenarios of the seed paper's experiment, and the loop that runs them headless.
//!
//! | name | set-up | purpose |
//! |---|---|---|
//! | `exchange` | robot 1 is goalkeeper, slow; the ball is placed in front of it at 2 s | robot 1 becomes attacker and clears the ball; robot 2 becomes goalkeeper and enters only after sensing the area free |
//! | `exchange-no-sensing` | the same, robot 2 runs the baseline plan without `sense-free-area` | the baseline violates the two-defender rule |
//! | `pass-back` | as `exchange`, robot 1 passes the ball to robot 2 | robot 2 becomes attacker; robot 1 goes back to goalkeeper |
//! | `stuck` | as `exchange`, robot 1 cannot leave the area | robot 1's attacker plan fails, the attacker role passes to robot 2, robot 1 goes back to goal; robot 2's sensing loop is bounded |
//! | `removal` | three robots; robot 2 runs the baseline plan and violates | robot 2 is removed for 30 s, a teammate (robot 3 in the paper) takes over the goalkeeper role, robot 2 rejoins |

use crate::agent::Agent;
use crate::field::{SimConfig, Vec2};
use crate::library::PlanLibrary;
use crate::params::{Events, Noise, Params, Sensing, Start};
use crate::physics::{PhysicsEvent, Robot, World};
use crate::record::{Frame, FrameEvent, Header, Recording, RobotFrame};
use crate::referee::{Referee, RefereeEvent};
use crate::report::{Monitor, ScenarioReport};
use crate::variation::{draw_ball_drop, draw_pose, Actuation, Pushes};
use crate::world_model::Senses;
use crate::SimError;
use epicycle_coord::{MemoryBus, MemoryBusConfig, RobotId, SplitMix64};
use std::path::PathBuf;

/// The scenarios [`run_scenario`] knows, in the order of the seed paper.
pub const SCENARIOS: [&str; 5] = [
    "exchange",
    "exchange-no-sensing",
    "pass-back",
    "stuck",
    "removal",
];

/// Returns a one-line description of a scenario's set-up and purpose.
pub fn describe(name: &str) -> Option<&'static str> {
    Some(match name {
        "exchange" => "goalkeeper exchange: robot 1 clears the ball and becomes attacker; robot 2 becomes goalkeeper and enters the area only after sensing it free",
        "exchange-no-sensing" => "baseline: as exchange, but robot 2 enters the area without sensing (violates the two-defender rule)",
        "pass-back" => "robot 1 passes the ball to robot 2, who becomes attacker; robot 1 returns to goal",
        "stuck" => "robot 1 cannot leave the area: its attacker plan fails, robot 2 takes the attacker role, robot 1 returns to goal",
        "removal" => "three robots: robot 2 violates and is removed for the penalty; robot 3 takes the goalkeeper role; robot 2 rejoins",
        _ => return None,
    })
}

/// Options of a run.
#[derive(Clone)]
pub struct ScenarioOptions {
    /// Write the recording (JSON lines) to this file.
    pub record: Option<PathBuf>,
    /// One frame every this many steps. Default 5 (10 frames per simulated second).
    pub record_every: u64,
    /// Simulated seconds to run; `None`: the scenario's own duration.
    pub duration: Option<f64>,
    /// The world's numbers (`message_loss` included).
    pub config: SimConfig,
    /// Sensor and actuation noise.
    pub noise: Noise,
    /// How start positions are drawn from the seed.
    pub start: Start,
    /// Exogenous events.
    pub events: Events,
    /// How the belief about the goal area is formed.
    pub sensing: Sensing,
    /// Every robot's utility function; `None`: [`agent::utilities`](crate::agent::utilities).
    pub utility: Option<crate::agent::UtilityFunction>,
    /// The role plans; `None`: generated from the embedded `examples/soccer/` domains.
    pub library: Option<&'static PlanLibrary>,
}

impl ScenarioOptions {
    /// Returns the options of a parameter file (no recording, the scenario's duration).
    pub fn from_params(params: &Params) -> Self {
        Self {
            config: params.world,
            noise: params.noise,
            start: params.start,
            events: params.events,
            sensing: params.sensing,
            ..Self::default()
        }
    }

    /// Returns the options as a parameter file.
    pub fn params(&self) -> Params {
        Params {
            world: self.config,
            noise: self.noise,
            start: self.start,
            events: self.events,
            sensing: self.sensing,
        }
    }
}

impl std::fmt::Debug for ScenarioOptions {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("ScenarioOptions")
            .field("record", &self.record)
            .field("record_every", &self.record_every)
            .field("duration", &self.duration)
            .field("config", &self.config)
            .field("noise", &self.noise)
            .field("start", &self.start)
            .field("events", &self.events)
            .field("sensing", &self.sensing)
            .field("utility", &self.utility.as_ref().map(|_| "custom"))
            .field("library", &self.library.map(|_| "custom"))
            .finish()
    }
}

impl Default for ScenarioOptions {
    fn default() -> Self {
        Self {
            record: None,
            record_every: 5,
            duration: None,
            config: SimConfig::default(),
            noise: Noise::default(),
            start: Start::default(),
            events: Events::default(),
            sensing: Sensing::default(),
            utility: None,
            library: None,
        }
    }
}

/// One robot of a scenario's set-up.
#[derive(Clone, Copy, Debug)]
struct RobotSetup {
    id: u16,
    position: Vec2,
    speed_factor: f64,
    confined: bool,
    without_sensing: bool,
}

/// A scenario's set-up.
#[derive(Clone, Debug)]
struct Setup {
    robots: Vec<RobotSetup>,
    ball: Vec2,
    /// Where the ball is put (the experimenter's hand), relative to robot 1 wherever it is then:
    /// nominally in front of it; the time and the exact offset are drawn from the seed ([`Start`]).
    ball_drop: Vec2,
    /// Robot 1's first attacker plan is `attacker-pass` (pass to a teammate, observe whether it
    /// arrived); its first kick is the pass.
    pass_back: bool,
    duration: f64,
}

fn setup(name: &str, config: &SimConfig) -> Option<Setup> {
    let robot = |id, x, y| RobotSetup {
        id,
        position: Vec2::new(x, y),
        speed_factor: 1.0,
        confined: false,
        without_sensing: false,
    };
    let goalie = RobotSetup {
        speed_factor: 0.35, // slow to leave: robot 2 must wait for it
        ..robot(1, config.goal_position().x, config.goal_position().y)
    };
    let second = robot(2, -0.7, -0.9);
    let mut s = Setup {
        robots: vec![goalie, second],
        ball: Vec2::new(0.4, -0.7),
        ball_drop: Vec2::new(0.3, 0.15),
        pass_back: false,
        duration: 30.0,
    };
    match name {
        "exchange" => {}
        "exchange-no-sensing" => s.robots[1].without_sensing = true,
        "pass-back" => {
            s.robots[0].speed_factor = 0.6;
            s.robots[1].position = Vec2::new(-0.3, 0.9);
            // Before it is placed the ball lies nearer robot 2, as in `exchange`: robot 1 starts
            // as goalkeeper (the paper's initial roles), not as an attacker walking out to a ball
            // no one is near.
            s.ball = Vec2::new(0.3, 0.5);
            s.pass_back = true;
        }
        "stuck" => {
            s.robots[0].speed_factor = 1.0;
            s.robots[0].confined = true;
            s.duration = 40.0;
        }
        "removal" => {
            s.robots[1].without_sensing = true;
            s.robots.push(robot(3, 0.3, -1.0));
            s.ball = Vec2::new(0.6, -0.7);
            s.duration = 50.0;
        }
        _ => return None,
    }
    Some(s)
}

/// Runs a scenario headless and returns its report; with [`ScenarioOptions::record`], also
/// writes the recording.
///
/// The run is a function of `name`, `seed` and the options (the seed draws the start
/// positions and the ball placement, and drives message loss, sensor and actuation noise and
/// the exogenous pushes), except for [`ScenarioReport::wall_seconds`].
pub fn run_scenario(
    name: &str,
    seed: u64,
    options: ScenarioOptions,
) -> Result<ScenarioReport, SimError> {
    let (report, recording) = simulate(name, seed, &options)?;
    if let Some(path) = &options.record {
        recording
            .write(path)
            .map_err(|e| SimError::Io(format!("cannot write {}: {e}", path.display())))?;
    }
    Ok(report)
}

/// Runs a scenario headless and returns its report and its recording (in memory).
pub fn simulate(
    name: &str,
    seed: u64,
    options: &ScenarioOptions,
) -> Result<(ScenarioReport, Recording), SimError> {
    let started = std::time::Instant::now();
    let config = options.config;
    let setup = setup(name, &config)
        .ok_or_else(|| SimError::UnknownScenario(name.to_string(), SCENARIOS.join(", ")))?;
    let library = match options.library {
        Some(l) => l,
        None => PlanLibrary::shared()?,
    };
    let mut rng = SplitMix64::new(seed);
    let robots: Vec<Robot> = setup
        .robots
        .iter()
        .map(|r| {
            let pose = draw_pose(&config, &options.start, &mut rng, r.position);
            let mut robot = Robot::new(RobotId(r.id), pose);
            robot.speed_factor = r.speed_factor;
            robot.confined_to_area = r.confined;
            robot
        })
        .collect();
    let ball_drop = draw_ball_drop(&config, &options.start, &mut rng, setup.ball_drop);
    let mut world = World::new(config, robots, setup.ball);
    let mut actuation = Actuation::new(options.noise, seed, world.robots.len());
    let mut pushes = Pushes::new(options.events, seed);
    let bus = MemoryBus::new(MemoryBusConfig {
        loss: config.message_loss,
        delay: config.message_delay,
        jitter: 0.0,
        seed,
    });
    let mut agents: Vec<Agent> = setup
        .robots
        .iter()
        .map(|r| {
            let mut agent = Agent::new(
                RobotId(r.id),
                bus.endpoint(RobotId(r.id)),
                library,
                r.without_sensing,
            );
            if let Some(utility) = &options.utility {
                agent.set_utility(utility.clone());
            }
            if setup.pass_back && r.id == 1 {
                agent.set_opening("attacker", "attacker-pass");
            }
            agent
        })
        .collect();
    let mut senses = Senses::with_noise(&world, seed, options.noise, options.sensing);
    let mut referee = Referee::new(&world);
    let mut monitor = Monitor::default();
    let mut frames = Vec::new();
    let mut pending: Vec<FrameEvent> = Vec::new();
    let mut passed = !setup.pass_back;
    let mut pass_time = None;
    let mut removed_at = None;
    let duration = options.duration.unwrap_or(setup.duration);
    let steps = (duration / config.dt).round() as u64;
    let roles = ["attacker", "goalkeeper", "defender"];

    for _ in 0..steps {
        let now = world.time;
        if (now - ball_drop.0).abs() < config.dt / 2.0 {
            let front = world.robots[0].pose.position + ball_drop.1;
            world.ball.position = config.field().clamp(front, config.ball_radius + 0.05);
            world.ball.velocity = Vec2::default();
            pending.push(event(
                now,
                None,
                "ball-placed",
                "the ball is placed in front of robot 1".into(),
            ));
        }
        bus.set_now(now);
        senses.update(&world);
        for (i, agent) in agents.iter_mut().enumerate() {
            let perception = senses.perception(&world, i);
            if !world.robots[i].on_field {
                agent.suspend(perception, now);
                continue;
            }
            let (command, events) = agent.tick(perception, config.opponent_goal(), now);
            world.robots[i].command = command;
            for e in &events {
                pending.push(agent_frame_event(now, e));
            }
            monitor.agent_events(now, &events);
        }
        if now > ball_drop.0 {
            if let Some(v) = pushes.step(&mut world) {
                let text = format!("the ball is pushed at {:.2} m/s", v.length());
                pending.push(event(now, None, "ball-pushed", text));
            }
        }
        actuation.apply(&mut world);
        for e in world.step() {
            match e {
                PhysicsEvent::Kick(id) => {
                    monitor.kicks.push((world.time, id));
                    if !passed && id == RobotId(1) {
                        passed = true;
                        pass_time = Some(world.time);
                    }
                    pending.push(event(world.time, Some(id.0), "kick", format!("{id} kicks")));
                }
                PhysicsEvent::Goal(ours) => {
                    monitor.goals += 1;
                    let text = if ours { "goal!" } else { "own goal" };
                    pending.push(event(world.time, None, "goal", text.into()));
                }
            }
        }
        for e in referee.check(&mut world) {
            match e {
                RefereeEvent::Removed(v) => {
                    removed_at.get_or_insert(v.time);
                    let text = format!(
                        "{} enters the occupied area: removed for {} s",
                        v.robot, config.penalty_time
                    );
                    pending.push(event(v.time, Some(v.robot.0), "violation", text));
                }
                RefereeEvent::Returned(id) => {
                    pending.push(event(
                        world.time,
                        Some(id.0),
                        "returned",
                        format!("{id} re-enters"),
                    ));
                }
            }
        }
        for role in roles {
            let held = agents
                .iter()
                .zip(&world.robots)
                .any(|(a, r)| r.on_field && a.role_name() == Some(role));
            if held {
                *monitor.covered.entry(role.to_string()).or_default() += config.dt;
            }
        }
        if world.steps.is_multiple_of(options.record_every.max(1)) {
            let mut f = frame(&world, &agents, &senses, std::mem::take(&mut pending));
            let stats = bus.stats();
            f.messages_sent =
                stats.sent * (agents.len() as u64).saturating_sub(1) + senses.poses_sent;
            f.messages_lost = stats.lost + senses.poses_lost;
            frames.push(f);
        }
    }

    let sim_seconds = world.time;
    let violation_log = referee.violations().to_vec();
    let with_sensing = violation_log
        .iter()
        .filter(|v| {
            setup
                .robots
                .iter()
                .any(|r| RobotId(r.id) == v.robot && !r.without_sensing)
        })
        .count();
    let (completed, exchange_time, latency) =
        judge(name, &monitor, &world, ball_drop.0, pass_time, removed_at);
    let report = ScenarioReport {
        scenario: name.to_string(),
        seed,
        completed,
        violations: violation_log.len(),
        violations_with_sensing: with_sensing,
        violation_log,
        steps_crowded: referee.steps_crowded(),
        exchange_time_s: exchange_time,
        sensing_loops: monitor.sensing_loops,
        role_changes: monitor.timeline.len(),
        reassignment_latency_s: latency,
        plan_failures: monitor.failures.len(),
        failure_log: monitor.failures.clone(),
        recoveries: monitor.recoveries,
        kicks: monitor.kicks.len(),
        goals: monitor.goals,
        role_coverage: roles
            .iter()
            .map(|r| {
                (
                    r.to_string(),
                    monitor.covered.get(*r).copied().unwrap_or(0.0) / sim_seconds,
                )
            })
            .collect(),
        sim_seconds,
        loss: config.message_loss,
        noise: options.noise.summary(),
        messages_sent: bus.stats().sent * (agents.len().max(1) as u64 - 1).max(1)
            + senses.poses_sent,
        messages_lost: bus.stats().lost + senses.poses_lost,
        wall_seconds: started.elapsed().as_secs_f64(),
        role_timeline: monitor.timeline,
    };
    let recording = Recording {
        header: Header {
            scenario: name.to_string(),
            seed,
            config,
            noise: options.noise.summary(),
        },
        frames,
    };
    Ok((report, recording))
}

/// Decides whether the scenario's purpose was reached; returns it with the exchange time and
/// the reassignment latency.
fn judge(
    name: &str,
    m: &Monitor,
    world: &World,
    drop: f64,
    pass: Option<f64>,
    removed: Option<f64>,
) -> (bool, Option<f64>, Option<f64>) {
    let r1_attacker = m.took_role(1, "attacker", drop);
    let exchange = |keeper: u16, from: Option<f64>| {
        let from = from?;
        let at = m.succeeded(keeper, "goalkeeper", from)?;
        Some(at - from)
    };
    match name {
        "exchange" | "exchange-no-sensing" => {
            let time = exchange(2, r1_attacker);
            (time.is_some(), time, r1_attacker.map(|t| t - drop))
        }
        "pass-back" => {
            let Some(pass) = pass else {
                return (false, None, None);
            };
            // After the pass, robot 2 becomes attacker and pushes the ball, and robot 1 is back
            // at the goal position (in either order: robot 1 may be back before the swap).
            let r2 = m.took_role(2, "attacker", pass);
            let r2_kicked =
                r2.is_some_and(|t| m.kicks.iter().any(|(k, id)| *id == RobotId(2) && *k > t));
            let back = m.succeeded(1, "goalkeeper", pass);
            (
                r2_kicked && back.is_some(),
                exchange(2, r1_attacker),
                r2.map(|t| t - pass),
            )
        }
        "stuck" => {
            let failure = m
                .failures
                .iter()
                .find(|f| f.robot == RobotId(1) && f.role == "attacker")
                .map(|f| f.time);
            let r2 = failure.and_then(|t| m.took_role(2, "attacker", t));
            let r2_kicked =
                r2.is_some_and(|t| m.kicks.iter().any(|(k, id)| *id == RobotId(2) && *k > t));
            let done = r2_kicked
                && m.final_role(2) == Some("attacker")
                && m.final_role(1) == Some("goalkeeper");
            (done, None, failure.zip(r2).map(|(f, r)| r - f))
        }
        "removal" => {
            let Some(removed) = removed else {
                return (false, None, None);
            };
            // The removed robot's role (goalkeeper) is covered by a teammate: robot 3 in the
            // paper's run; with other start positions robot 1 may be the nearer one.
            let (keeper, r3) = [3, 1]
                .into_iter()
                .filter_map(|k| m.took_role(k, "goalkeeper", removed).map(|t| (k, t)))
                .min_by(|a, b| a.1.total_cmp(&b.1))
                .map_or((3, None), |(k, t)| (k, Some(t)));
            let r3_in_goal = r3.and_then(|t| m.succeeded(keeper, "goalkeeper", t));
            let back = world
                .robots
                .iter()
                .any(|r| r.id == RobotId(2) && r.on_field)
                && m.final_role(2).is_some();
            let covered = r3_in_goal.is_some_and(|t| t < removed + world.config.penalty_time);
            (
                covered && back,
                exchange(keeper, r3),
                r3.map(|t| t - removed),
            )
        }
        _ => (false, None, None),
    }
}

fn event(t: f64, robot: Option<u16>, kind: &str, text: String) -> FrameEvent {
    FrameEvent {
        t,
        robot,
        kind: kind.to_string(),
        text,
    }
}

fn agent_frame_event(t: f64, e: &crate::agent::AgentEvent) -> FrameEvent {
    use crate::agent::AgentEvent as A;
    match e {
        A::RoleChange { robot, from, to } => event(
            t,
            Some(robot.0),
            "role-change",
            format!(
                "{robot}: {} -> {}",
                from.as_deref().unwrap_or("none"),
                to.as_deref().unwrap_or("none")
            ),
        ),
        A::PlanFailure {
            robot,
            role,
            reason,
            ..
        } => event(
            t,
            Some(robot.0),
            "plan-failure",
            format!("{robot} fails as {role}: {reason}"),
        ),
        A::SensingLoop { robot, fluent } => event(
            t,
            Some(robot.0),
            "sensing-loop",
            format!("{robot} senses {fluent} again"),
        ),
        A::Sensed {
            robot,
            fluent,
            value,
        } => event(
            t,
            Some(robot.0),
            "sensed",
            format!(
                "{robot} senses {fluent}: {}",
                match value {
                    Some(true) => "true",
                    Some(false) => "false",
                    None => "unknown (not in view)",
                }
            ),
        ),
        A::Recovery { robot } => event(t, Some(robot.0), "recovery", format!("{robot} recovers")),
        A::PlanSucceeded { robot, plan } => event(
            t,
            Some(robot.0),
            "plan-succeeded",
            format!("{robot} completes {plan}"),
        ),
    }
}

fn frame(world: &World, agents: &[Agent], senses: &Senses, events: Vec<FrameEvent>) -> Frame {
    let robots = world
        .robots
        .iter()
        .zip(agents)
        .enumerate()
        .map(|(i, (r, a))| {
            let (node, action) = a.plan_position();
            let perception = senses.perception(world, i);
            let area_reading = a
                .belief()
                .area_reading
                .filter(|(_, t)| world.time - t <= perception.sensing.validity)
                .map(|(v, _)| v);
            RobotFrame {
                id: r.id.0,
                role: a.role_name().map(str::to_string),
                x: r.pose.position.x,
                y: r.pose.position.y,
                heading: r.pose.heading,
                on_field: r.on_field,
                plan: a.plan_name().map(str::to_string),
                node,
                action,
                belief: a.believed_fluents(&perception),
                area_reading,
            }
        })
        .collect();
    Frame {
        t: world.time,
        robots,
        ball: [world.ball.position.x, world.ball.position.y],
        events,
        messages_sent: 0,
        messages_lost: 0,
    }
}
