//! The symbolic world model of one robot: a belief fed only by what it perceives (its own
//! noisy camera and localisation, its teammates' broadcast poses, which may be lost) and by its
//! own sensing actions; the fluents of the soccer domains are read from it.
//!
//! Sensing is local: a robot knows the ball only if it saw it recently (or a teammate reported
//! it), and knows where a teammate is only if it sees it or heard its last pose broadcast.
//! `(area-free)` is **unknown** until the robot runs `sense-free-area` (one look at the area,
//! which may misread with [`Noise::sense_error`], combined with fresh teammate reports), and it
//! becomes unknown again after [`Sensing::validity`] seconds (the fluent is non-inertial), or
//! false as soon as a fresh observation puts a teammate in the area.

pub use crate::belief::{Belief, RobotContext, CONTROLLED_SPEED};
use crate::field::{wrap_angle, Rect, SimConfig, Vec2};
use crate::params::{Noise, Sensing};
use crate::physics::{Pose, World};
use epicycle_coord::{RobotId, SplitMix64};
use epicycle_task::{Task, Truth};

/// The soccer fluents the world model can evaluate, by predicate name.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum FluentKind {
    /// `(in-area me)`: the robot's centre is in its own goal area.
    InArea,
    /// `(near-area me)`: outside the area, at the waiting point in front of it.
    NearArea,
    /// `(at-goal-pos me)`: at the goalkeeper's position.
    AtGoalPos,
    /// `(area-free)`: no teammate is in the area, as far as the robot can tell.
    AreaFree,
    /// `(ball-seen me)`: the robot knows where the ball is (seen or reported recently).
    BallSeen,
    /// `(has-ball me)`: the ball is at the robot's feet.
    HasBall,
    /// `(ball-advanced)`: the ball is deep in the opponent half.
    BallAdvanced,
    /// `(at-defence-pos me)`: at the field defender's position for the current ball.
    AtDefencePos,
    /// `(teammate-has-ball)`: the ball has come to the feet of the teammate this robot passed
    /// to (see [`Belief::pass_receiver`]).
    TeammateHasBall,
    /// A fluent the soccer world model does not know: always unknown.
    Unmodelled,
}

impl FluentKind {
    /// Returns the kind of a ground fluent name such as `(in-area me)`.
    pub fn of_name(name: &str) -> FluentKind {
        match epicycle_exec::schema_name(name) {
            "in-area" => FluentKind::InArea,
            "near-area" => FluentKind::NearArea,
            "at-goal-pos" => FluentKind::AtGoalPos,
            "area-free" => FluentKind::AreaFree,
            "ball-seen" => FluentKind::BallSeen,
            "has-ball" => FluentKind::HasBall,
            "ball-advanced" => FluentKind::BallAdvanced,
            "at-defence-pos" => FluentKind::AtDefencePos,
            "teammate-has-ball" => FluentKind::TeammateHasBall,
            _ => FluentKind::Unmodelled,
        }
    }

    /// Returns the kind of every fluent of `task`, indexed by [`FluentId`].
    pub fn bind(task: &Task) -> Vec<FluentKind> {
        task.fluents
            .iter()
            .map(|f| FluentKind::of_name(&f.name))
            .collect()
    }
}

/// A remembered estimate of something's position.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Estimate {
    /// Where it was.
    pub position: Vec2,
    /// Simulated time of the observation or message.
    pub time: f64,
    /// Whether the robot saw it itself (false: a teammate's message).
    pub own: bool,
    /// Its velocity when observed (zero when unknown).
    pub velocity: Vec2,
}

/// One robot's perception at one instant: its own pose, and estimates of the ball and of
/// every teammate.
#[derive(Clone, Debug)]
pub struct Perception {
    /// The robot.
    pub me: RobotId,
    /// Its pose (odometry and localisation are assumed perfect).
    pub pose: Pose,
    /// The time of the perception.
    pub now: f64,
    /// The world's numbers.
    pub config: SimConfig,
    /// Where the ball is believed to be.
    pub ball: Option<Estimate>,
    /// Whether the ball is in view right now.
    pub ball_in_view: bool,
    /// Where each teammate is believed to be.
    pub teammates: Vec<(RobotId, Estimate)>,
    /// What the camera reads of the goal area right now: `Some(true)` free, `Some(false)`
    /// occupied (either may be a misreading), `None` the area is not in view.
    pub area_look: Option<bool>,
    /// How the belief about the area is formed.
    pub sensing: Sensing,
}

impl Perception {
    /// Returns the ball position if the estimate is fresh (under 2 s old).
    pub fn ball_position(&self) -> Option<Vec2> {
        self.ball
            .filter(|b| self.now - b.time < 2.0)
            .map(|b| b.position)
    }

    /// Returns where the ball will stop, from its fresh estimate and velocity (friction only).
    pub fn ball_rest_point(&self) -> Option<Vec2> {
        let b = self.ball.filter(|b| self.now - b.time < 2.0)?;
        let v = b.velocity.length();
        Some(b.position + b.velocity.normalised() * (v * v / (2.0 * self.config.ball_friction)))
    }

    /// Returns the teammates believed on the field (heard from or seen within the timeout).
    pub fn present_teammates(&self) -> impl Iterator<Item = (RobotId, Vec2)> + '_ {
        self.teammates
            .iter()
            .filter(|(_, e)| self.now - e.time <= self.config.teammate_timeout)
            .map(|(id, e)| (*id, e.position))
    }

    /// Returns the goal area grown by the sensing margin: a teammate in it counts as inside.
    pub fn guarded_area(&self) -> Rect {
        let a = self.config.own_area();
        let m = Vec2::new(self.sensing.margin, self.sensing.margin);
        Rect {
            min: a.min - m,
            max: a.max + m,
        }
    }

    /// Returns whether a fresh observation or message (newer than `since` and than the
    /// message freshness) puts a teammate in the (guarded) goal area.
    pub fn teammate_in_area_since(&self, since: f64) -> bool {
        let area = self.guarded_area();
        let fresh = self.now - self.sensing.message_freshness;
        self.teammates
            .iter()
            .any(|(_, e)| e.time >= since.max(fresh) && area.contains(e.position))
    }

    /// Returns the reading of one `sense-free-area` look: the camera's view of the area, unless
    /// a fresh teammate report says the area is occupied; `None` when the area is not in view.
    pub fn sense_area(&self) -> Option<bool> {
        let look = self.area_look?;
        Some(look && !self.teammate_in_area_since(f64::NEG_INFINITY))
    }

    /// Returns the truth of a soccer fluent for this robot, from its perception alone
    /// (`(area-free)` is unknown without a sensing action: see [`Belief`]).
    pub fn truth(&self, kind: FluentKind) -> Truth {
        let c = &self.config;
        let p = self.pose.position;
        let area = c.own_area();
        let b = |v: bool| if v { Truth::True } else { Truth::False };
        match kind {
            FluentKind::InArea => b(area.contains(p)),
            FluentKind::NearArea => b(!area.contains(p) && p.distance(c.near_area_point()) < 0.2),
            FluentKind::AtGoalPos => b(p.distance(c.goal_position()) < 0.1),
            FluentKind::AreaFree => Truth::Unknown,
            FluentKind::BallSeen => b(self.ball.is_some_and(|e| self.now - e.time < 1.0)),
            FluentKind::HasBall => match self.ball_position() {
                Some(q) => b(q.distance(p) < c.robot_radius + c.ball_radius + 0.06),
                None => Truth::False,
            },
            FluentKind::BallAdvanced => match self.ball_position() {
                Some(q) => b(c.ball_advanced(q)),
                None => Truth::Unknown,
            },
            FluentKind::AtDefencePos => b(p.distance(c.defence_position()) < 0.15),
            // Possession by the intended receiver needs the belief (who was passed to).
            FluentKind::TeammateHasBall => Truth::Unknown,
            FluentKind::Unmodelled => Truth::Unknown,
        }
    }
}

/// Returns whether a robot at `pose` sees the point `target`.
pub fn in_view(config: &SimConfig, pose: Pose, target: Vec2) -> bool {
    let d = target - pose.position;
    d.length() <= config.view_range
        && wrap_angle(d.angle() - pose.heading).abs() <= config.view_half_angle
}

/// A pose broadcast in flight.
#[derive(Clone, Copy, Debug)]
struct PoseMessage {
    deliver_at: f64,
    from: RobotId,
    to: RobotId,
    sent_at: f64,
    position: Vec2,
    ball: Option<Estimate>,
}

/// Every robot's memory of what it saw and heard, and the pose broadcast between robots.
#[derive(Clone, Debug)]
pub struct Senses {
    ball: Vec<Option<Estimate>>,
    teammates: Vec<Vec<(RobotId, Estimate)>>,
    in_flight: Vec<PoseMessage>,
    last_broadcast: f64,
    rng: SplitMix64,
    noise_rng: SplitMix64,
    noise: Noise,
    sensing: Sensing,
    /// Each robot's self-localisation error (a slowly drifting bias).
    bias: Vec<Vec2>,
    area_look: Vec<Option<bool>>,
    /// Pose messages sent, per receiver.
    pub poses_sent: u64,
    /// Pose messages lost.
    pub poses_lost: u64,
}

/// Correlation time of the self-localisation error, seconds.
const BIAS_SECONDS: f64 = 2.0;

/// Returns a normal deviate with standard deviation `sigma` (Box–Muller); no draw for 0.
pub fn gaussian(rng: &mut SplitMix64, sigma: f64) -> f64 {
    if sigma <= 0.0 {
        return 0.0;
    }
    let u = rng.next_f64().max(1e-300);
    let v = rng.next_f64();
    sigma * (-2.0 * u.ln()).sqrt() * (std::f64::consts::TAU * v).cos()
}

/// Returns a point off `p` by a normal error of `sigma` per axis.
pub fn jitter(rng: &mut SplitMix64, p: Vec2, sigma: f64) -> Vec2 {
    Vec2::new(p.x + gaussian(rng, sigma), p.y + gaussian(rng, sigma))
}

impl Senses {
    /// Returns empty memories for the robots of `world`, with exact sensors; `seed` drives
    /// message loss.
    pub fn new(world: &World, seed: u64) -> Self {
        Senses::with_noise(world, seed, Noise::default(), Sensing::default())
    }

    /// Returns empty memories for the robots of `world`, with sensor `noise`; `seed` drives
    /// message loss and the noise (from separate streams, so exact sensors leave the losses
    /// as they were).
    pub fn with_noise(world: &World, seed: u64, noise: Noise, sensing: Sensing) -> Self {
        let n = world.robots.len();
        let mut noise_rng = SplitMix64::new(seed ^ 0x0_15E5_EED5);
        let bias = (0..n)
            .map(|_| jitter(&mut noise_rng, Vec2::default(), noise.localisation))
            .collect();
        Self {
            ball: vec![None; n],
            teammates: vec![Vec::new(); n],
            in_flight: Vec::new(),
            last_broadcast: f64::NEG_INFINITY,
            rng: SplitMix64::new(seed ^ 0x5EED_0F5E_45E5),
            noise_rng,
            noise,
            sensing,
            bias,
            area_look: vec![None; n],
            poses_sent: 0,
            poses_lost: 0,
        }
    }

    /// Returns where robot `index` believes it is (its position plus its localisation error).
    pub fn believed_position(&self, world: &World, index: usize) -> Vec2 {
        world.robots[index].pose.position + self.bias[index]
    }

    /// Updates every robot's memory from its camera, delivers due pose messages and sends new
    /// ones. Removed robots neither see nor send, but still hear.
    pub fn update(&mut self, world: &World) {
        let c = world.config;
        let now = world.time;
        let sigma = self.noise.observation;
        // The localisation error drifts: an AR(1) process with the configured deviation.
        let a = (-c.dt / BIAS_SECONDS).exp();
        let kick = (1.0 - a * a).sqrt();
        for b in &mut self.bias {
            let step = jitter(
                &mut self.noise_rng,
                Vec2::default(),
                self.noise.localisation,
            );
            *b = *b * a + step * kick;
        }
        let area = c.own_area();
        let guarded = Rect {
            min: area.min - Vec2::new(self.sensing.margin, self.sensing.margin),
            max: area.max + Vec2::new(self.sensing.margin, self.sensing.margin),
        };
        for (i, r) in world.robots.iter().enumerate() {
            self.area_look[i] = None;
            if !r.on_field {
                continue;
            }
            // What the camera sees is relative to the robot: in field coordinates it carries
            // the robot's own localisation error, plus the observation's.
            let bias = self.bias[i];
            if in_view(&c, r.pose, world.ball.position) {
                let position = jitter(&mut self.noise_rng, world.ball.position + bias, sigma);
                let velocity = jitter(&mut self.noise_rng, world.ball.velocity, sigma);
                self.ball[i] = Some(Estimate {
                    position,
                    time: now,
                    own: true,
                    velocity,
                });
            }
            let mut occupied = false;
            for other in world.robots.iter().filter(|o| o.id != r.id && o.on_field) {
                if in_view(&c, r.pose, other.pose.position) {
                    let seen = jitter(&mut self.noise_rng, other.pose.position, sigma);
                    occupied |= other.team == r.team && guarded.contains(seen);
                    remember(&mut self.teammates[i], other.id, seen + bias, now, true);
                }
            }
            if in_view(&c, r.pose, area.centre()) {
                let misread = self.noise_rng.chance(self.noise.sense_error);
                self.area_look[i] = Some(occupied == misread);
            }
        }
        let (due, later): (Vec<_>, Vec<_>) = self
            .in_flight
            .iter()
            .partition(|m| m.deliver_at <= now + 1e-9);
        self.in_flight = later;
        for m in due {
            let Some(i) = world.robots.iter().position(|r| r.id == m.to) else {
                continue;
            };
            remember(&mut self.teammates[i], m.from, m.position, m.sent_at, false);
            if let Some(b) = m.ball {
                if self.ball[i].is_none_or(|own| own.time < b.time) {
                    self.ball[i] = Some(Estimate { own: false, ..b });
                }
            }
        }
        if now - self.last_broadcast >= c.pose_period - 1e-9 {
            self.last_broadcast = now;
            for (i, r) in world.robots.iter().enumerate().filter(|(_, r)| r.on_field) {
                for to in world.robots.iter().filter(|o| o.id != r.id) {
                    self.poses_sent += 1;
                    if self.rng.chance(c.message_loss) {
                        self.poses_lost += 1;
                        continue;
                    }
                    self.in_flight.push(PoseMessage {
                        deliver_at: now + c.message_delay,
                        from: r.id,
                        to: to.id,
                        sent_at: now,
                        position: r.pose.position + self.bias[i],
                        ball: self.ball[i].filter(|b| b.own),
                    });
                }
            }
        }
    }

    /// Returns what robot `index` of `world` perceives now.
    pub fn perception(&self, world: &World, index: usize) -> Perception {
        let r = &world.robots[index];
        Perception {
            me: r.id,
            pose: Pose {
                position: self.believed_position(world, index),
                heading: r.pose.heading,
            },
            now: world.time,
            config: world.config,
            ball: self.ball[index],
            ball_in_view: r.on_field && in_view(&world.config, r.pose, world.ball.position),
            teammates: self.teammates[index].clone(),
            area_look: self.area_look[index],
            sensing: self.sensing,
        }
    }
}

fn remember(
    list: &mut Vec<(RobotId, Estimate)>,
    id: RobotId,
    position: Vec2,
    time: f64,
    own: bool,
) {
    let e = Estimate {
        position,
        time,
        own,
        velocity: Vec2::default(),
    };
    match list.iter_mut().find(|(i, _)| *i == id) {
        Some((_, old)) if old.time <= time => *old = e,
        Some(_) => {}
        None => list.push((id, e)),
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::physics::{Command, Robot};

    fn pose(x: f64, y: f64, heading: f64) -> Pose {
        Pose {
            position: Vec2::new(x, y),
            heading,
        }
    }

    #[test]
    fn area_free_is_unknown_until_sensed_and_expires() {
        let c = SimConfig::default();
        // Robot 2 outside the area looks away from robot 1, the goalkeeper inside.
        let robots = vec![
            Robot::new(
                RobotId(1),
                Pose {
                    position: c.goal_position(),
                    heading: 0.0,
                },
            ),
            Robot::new(RobotId(2), pose(-1.2, -0.3, 0.0)),
        ];
        let mut world = World::new(c, robots, Vec2::new(1.0, 0.0));
        let mut senses = Senses::new(&world, 1);
        let context = |p: Perception, reading| RobotContext {
            perception: p,
            fluents: &[],
            command: Command::default(),
            kick_target: Vec2::default(),
            belief: Belief {
                area_reading: reading,
                pass_receiver: None,
            },
            entering: false,
        };
        let p = senses.perception(&world, 1);
        assert_eq!(p.truth(FluentKind::AreaFree), Truth::Unknown);
        assert_eq!(context(p.clone(), None).area_free(), Truth::Unknown);
        assert_eq!(p.area_look, None, "nothing seen before the first update");
        // A (wrong) reading "free" is believed until a report puts robot 1 in the area.
        assert_eq!(
            context(p.clone(), Some((true, 0.0))).area_free(),
            Truth::True
        );
        senses.update(&world);
        world.time += c.message_delay;
        senses.update(&world);
        let p = senses.perception(&world, 1);
        assert_eq!(p.area_look, None, "robot 2 looks away from the area");
        assert_eq!(
            context(p.clone(), Some((true, 0.0))).area_free(),
            Truth::False,
            "robot 1's broadcast"
        );
        assert_eq!(p.sense_area(), None);
        assert_eq!(p.truth(FluentKind::NearArea), Truth::True);
        assert_eq!(p.truth(FluentKind::BallSeen), Truth::True);
        assert_eq!(p.truth(FluentKind::HasBall), Truth::False);
        // Non-inertial: a reading older than the validity is unknown again.
        world.time += p.sensing.validity + 0.1;
        let p = senses.perception(&world, 1);
        assert_eq!(context(p, Some((false, 0.0))).area_free(), Truth::Unknown);
        // Robot 2 turns to the area: its camera sees robot 1 in it.
        world.robots[1].pose.heading = std::f64::consts::PI;
        senses.update(&world);
        let p = senses.perception(&world, 1);
        assert_eq!(p.area_look, Some(false));
        assert_eq!(p.sense_area(), Some(false));
        assert_eq!(
            senses.perception(&world, 0).truth(FluentKind::AtGoalPos),
            Truth::True
        );
    }

    #[test]
    fn a_noisy_look_misreads_at_the_configured_rate() {
        let c = SimConfig::default();
        let robots = vec![
            Robot::new(RobotId(1), pose(-1.9, 0.0, 0.0)),
            Robot::new(RobotId(2), pose(-1.2, -0.3, std::f64::consts::PI)),
        ];
        let mut world = World::new(c, robots, Vec2::new(1.0, 0.0));
        let noise = Noise {
            sense_error: 0.2,
            ..Noise::default()
        };
        let mut senses = Senses::with_noise(&world, 7, noise, Sensing::default());
        let mut free = 0;
        for _ in 0..2000 {
            senses.update(&world);
            world.time += c.dt;
            if senses.perception(&world, 1).area_look == Some(true) {
                free += 1;
            }
        }
        assert!((300..500).contains(&free), "{free} of 2000 looks read free");
    }

    #[test]
    fn fluent_names_bind_by_predicate() {
        assert_eq!(FluentKind::of_name("(in-area me)"), FluentKind::InArea);
        assert_eq!(FluentKind::of_name("(area-free)"), FluentKind::AreaFree);
        assert_eq!(FluentKind::of_name("(holding me)"), FluentKind::Unmodelled);
    }
}
