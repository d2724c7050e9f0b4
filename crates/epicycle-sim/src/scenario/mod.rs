//! The scenarios of the seed paper's experiment ([`table`]: data, one row each), and the loop
//! that runs them headless.
//!
//! | name | set-up | purpose |
//! |---|---|---|
//! | `exchange` | robot 1 is goalkeeper, slow; the ball is placed in front of it at 2 s | robot 1 becomes attacker and clears the ball; robot 2 becomes goalkeeper and enters only after sensing the area free |
//! | `exchange-no-sensing` | the same, robot 2 runs the baseline plan without `sense-free-area` | the baseline violates the two-defender rule |
//! | `pass-back` | as `exchange`, robot 1's first attacker plan is `attacker-pass` | robot 1 passes, robot 2 becomes attacker and pushes the ball; robot 1 goes back to goalkeeper |
//! | `stuck` | as `exchange`, robot 1 cannot leave the area | robot 1's attacker plan fails, the attacker role passes to robot 2, robot 1 goes back to goal; robot 2's sensing loop is bounded |
//! | `removal` | three robots; robot 2 runs the baseline plan and violates | robot 2 is removed for 30 s, a teammate (robot 3 in the paper) takes over the goalkeeper role, robot 2 rejoins |

mod frames;
mod judge;
pub mod table;

use crate::agent::Agent;
use crate::field::{SimConfig, Vec2};
use crate::library::PlanLibrary;
use crate::params::{Events, Noise, Params, Sensing, Start};
use crate::physics::{PhysicsEvent, Robot, World};
use crate::record::{FrameEvent, Header, Recording};
use crate::referee::{Referee, RefereeEvent};
use crate::report::{Monitor, ScenarioReport};
use crate::variation::{draw_ball_drop, draw_pose, Actuation, Pushes};
use crate::world_model::Senses;
use crate::SimError;
use epicycle_coord::{MemoryBus, MemoryBusConfig, RobotId, SplitMix64};
use frames::{agent_frame_event, event, frame};
use std::path::PathBuf;
pub use table::{describe, SCENARIOS};
use table::{Place, Scenario};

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
    let scenario = table::find(name)
        .ok_or_else(|| SimError::UnknownScenario(name.to_string(), SCENARIOS.join(", ")))?;
    let mut run = Run::new(scenario, seed, options)?;
    let duration = options.duration.unwrap_or(scenario.duration);
    let steps = (duration / options.config.dt).round() as u64;
    for _ in 0..steps {
        run.step(options.record_every);
    }
    Ok(run.finish(started))
}

/// The roles whose coverage is measured (those of [`agent::soccer_roles`](crate::agent::soccer_roles)).
const ROLES: [&str; 3] = ["attacker", "goalkeeper", "defender"];

/// A run in progress: the world, the robots' deliberative levels and what is measured.
struct Run {
    scenario: &'static Scenario,
    seed: u64,
    world: World,
    agents: Vec<Agent>,
    senses: Senses,
    bus: MemoryBus,
    actuation: Actuation,
    pushes: Pushes,
    referee: Referee,
    monitor: Monitor,
    /// When and where (relative to the first robot) the ball is placed.
    ball_drop: (f64, Vec2),
    frames: Vec<crate::record::Frame>,
    pending: Vec<FrameEvent>,
    removed_at: Option<f64>,
    noise: Noise,
}

impl Run {
    fn new(
        scenario: &'static Scenario,
        seed: u64,
        options: &ScenarioOptions,
    ) -> Result<Run, SimError> {
        let config = options.config;
        let library = match options.library {
            Some(l) => l,
            None => PlanLibrary::shared()?,
        };
        let mut rng = SplitMix64::new(seed);
        let robots: Vec<Robot> = scenario
            .robots
            .iter()
            .map(|r| {
                let nominal = match r.place {
                    Place::GoalPosition => config.goal_position(),
                    Place::At(x, y) => Vec2::new(x, y),
                };
                let pose = draw_pose(&config, &options.start, &mut rng, nominal);
                let mut robot = Robot::new(RobotId(r.id), pose);
                robot.speed_factor = r.speed_factor;
                robot.confined_to_area = r.confined;
                robot
            })
            .collect();
        let (dx, dy) = scenario.ball_drop;
        let ball_drop = draw_ball_drop(&config, &options.start, &mut rng, Vec2::new(dx, dy));
        let (bx, by) = scenario.ball;
        let world = World::new(config, robots, Vec2::new(bx, by));
        let bus = MemoryBus::new(MemoryBusConfig {
            loss: config.message_loss,
            delay: config.message_delay,
            jitter: 0.0,
            seed,
        });
        let agents = scenario
            .robots
            .iter()
            .map(|r| {
                let id = RobotId(r.id);
                let mut agent = Agent::new(id, bus.endpoint(id), library, r.without_sensing);
                if let Some(utility) = &options.utility {
                    agent.set_utility(utility.clone());
                }
                if let Some((role, plan)) = r.opening {
                    agent.set_opening(role, plan);
                }
                agent
            })
            .collect();
        Ok(Run {
            scenario,
            seed,
            actuation: Actuation::new(options.noise, seed, world.robots.len()),
            pushes: Pushes::new(options.events, seed),
            senses: Senses::with_noise(&world, seed, options.noise, options.sensing),
            referee: Referee::new(&world),
            world,
            agents,
            bus,
            monitor: Monitor::default(),
            ball_drop,
            frames: Vec::new(),
            pending: Vec::new(),
            removed_at: None,
            noise: options.noise,
        })
    }

    /// Advances the run by one control step: the experimenter's hand, perception and every
    /// robot's deliberation, exogenous pushes, physics, the referee; one frame every
    /// `record_every` steps.
    fn step(&mut self, record_every: u64) {
        let config = self.world.config;
        let now = self.world.time;
        if (now - self.ball_drop.0).abs() < config.dt / 2.0 {
            let front = self.world.robots[0].pose.position + self.ball_drop.1;
            self.world.ball.position = config.field().clamp(front, config.ball_radius + 0.05);
            self.world.ball.velocity = Vec2::default();
            let text = format!("the ball is placed in front of {}", self.world.robots[0].id);
            self.pending.push(event(now, None, "ball-placed", text));
        }
        self.bus.set_now(now);
        self.senses.update(&self.world);
        for (i, agent) in self.agents.iter_mut().enumerate() {
            let perception = self.senses.perception(&self.world, i);
            if !self.world.robots[i].on_field {
                agent.suspend(perception, now);
                continue;
            }
            let (command, events) = agent.tick(perception, config.opponent_goal(), now);
            self.world.robots[i].command = command;
            self.pending
                .extend(events.iter().map(|e| agent_frame_event(now, e)));
            self.monitor.agent_events(now, &events);
        }
        if now > self.ball_drop.0 {
            if let Some(v) = self.pushes.step(&mut self.world) {
                let text = format!("the ball is pushed at {:.2} m/s", v.length());
                self.pending.push(event(now, None, "ball-pushed", text));
            }
        }
        self.actuation.apply(&mut self.world);
        self.physics();
        for role in ROLES {
            let held = self
                .agents
                .iter()
                .zip(&self.world.robots)
                .any(|(a, r)| r.on_field && a.role_name() == Some(role));
            if held {
                *self.monitor.covered.entry(role.to_string()).or_default() += config.dt;
            }
        }
        if self.world.steps.is_multiple_of(record_every.max(1)) {
            let events = std::mem::take(&mut self.pending);
            let mut f = frame(&self.world, &self.agents, &self.senses, events);
            (f.messages_sent, f.messages_lost) = self.messages();
            self.frames.push(f);
        }
    }

    /// Steps the physics and the referee, and records what they report.
    fn physics(&mut self) {
        for e in self.world.step() {
            let t = self.world.time;
            match e {
                PhysicsEvent::Kick(id) => {
                    self.monitor.kicks.push((t, id));
                    self.pending
                        .push(event(t, Some(id.0), "kick", format!("{id} kicks")));
                }
                PhysicsEvent::Goal(ours) => {
                    self.monitor.goals += 1;
                    let text = if ours { "goal!" } else { "own goal" };
                    self.pending.push(event(t, None, "goal", text.into()));
                }
            }
        }
        let penalty = self.world.config.penalty_time;
        for e in self.referee.check(&mut self.world) {
            match e {
                RefereeEvent::Removed(v) => {
                    self.removed_at.get_or_insert(v.time);
                    let text = format!(
                        "{} enters the occupied area: removed for {penalty} s",
                        v.robot
                    );
                    self.pending
                        .push(event(v.time, Some(v.robot.0), "violation", text));
                }
                RefereeEvent::Returned(id) => {
                    let text = format!("{id} re-enters");
                    self.pending
                        .push(event(self.world.time, Some(id.0), "returned", text));
                }
            }
        }
    }

    /// Returns the messages sent and lost so far, counted per receiver (coordination messages
    /// and pose broadcasts).
    fn messages(&self) -> (u64, u64) {
        let stats = self.bus.stats();
        let receivers = (self.agents.len() as u64).saturating_sub(1).max(1);
        (
            stats.sent * receivers + self.senses.poses_sent,
            stats.lost + self.senses.poses_lost,
        )
    }

    /// Judges the run and returns its report and recording.
    fn finish(self, started: std::time::Instant) -> (ScenarioReport, Recording) {
        let config = self.world.config;
        let sim_seconds = self.world.time;
        let violation_log = self.referee.violations().to_vec();
        let with_sensing = violation_log
            .iter()
            .filter(|v| {
                self.scenario
                    .robots
                    .iter()
                    .any(|r| RobotId(r.id) == v.robot && !r.without_sensing)
            })
            .count();
        let (completed, exchange_time, latency) = judge::judge(
            self.scenario.purpose,
            &self.monitor,
            &self.world,
            self.ball_drop.0,
            self.removed_at,
        );
        let (messages_sent, messages_lost) = self.messages();
        let m = self.monitor;
        let report = ScenarioReport {
            scenario: self.scenario.name.to_string(),
            seed: self.seed,
            completed,
            violations: violation_log.len(),
            violations_with_sensing: with_sensing,
            violation_log,
            steps_crowded: self.referee.steps_crowded(),
            exchange_time_s: exchange_time,
            sensing_loops: m.sensing_loops,
            role_changes: m.timeline.len(),
            reassignment_latency_s: latency,
            plan_failures: m.failures.len(),
            failure_log: m.failures.clone(),
            recoveries: m.recoveries,
            kicks: m.kicks.len(),
            goals: m.goals,
            role_coverage: ROLES
                .iter()
                .map(|r| {
                    let held = m.covered.get(*r).copied().unwrap_or(0.0);
                    (r.to_string(), held / sim_seconds)
                })
                .collect(),
            sim_seconds,
            loss: config.message_loss,
            noise: self.noise.summary(),
            messages_sent,
            messages_lost,
            wall_seconds: started.elapsed().as_secs_f64(),
            role_timeline: m.timeline,
        };
        let recording = Recording {
            header: Header {
                scenario: self.scenario.name.to_string(),
                seed: self.seed,
                config,
                noise: self.noise.summary(),
            },
            frames: self.frames,
        };
        (report, recording)
    }
}
