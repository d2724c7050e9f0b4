//! The symbolic world model of one robot: what it perceives (its own camera and its teammates'
//! broadcast poses), and the fluents of the soccer domains computed from it.
//!
//! Sensing is local: a robot knows the ball only if it saw it recently (or a teammate reported
//! it), and knows where a teammate is only if it sees it or heard its last pose broadcast. So
//! `area-free` is what the robot can tell from its own view and its teammates' messages, not
//! the simulator's ground truth.

use crate::field::{wrap_angle, SimConfig, Vec2};
use crate::physics::{Command, Pose, World};
use epicycle_coord::{RobotId, SplitMix64};
use epicycle_exec::WorldModel;
use epicycle_task::{FluentId, Task, Truth};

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

    /// Returns the truth of a soccer fluent for this robot.
    pub fn truth(&self, kind: FluentKind) -> Truth {
        let c = &self.config;
        let p = self.pose.position;
        let area = c.own_area();
        let b = |v: bool| if v { Truth::True } else { Truth::False };
        match kind {
            FluentKind::InArea => b(area.contains(p)),
            FluentKind::NearArea => b(!area.contains(p) && p.distance(c.near_area_point()) < 0.2),
            FluentKind::AtGoalPos => b(p.distance(c.goal_position()) < 0.1),
            FluentKind::AreaFree => b(!self.present_teammates().any(|(_, q)| area.contains(q))),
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
}

impl Senses {
    /// Returns empty memories for the robots of `world`; `seed` drives message loss.
    pub fn new(world: &World, seed: u64) -> Self {
        let n = world.robots.len();
        Self {
            ball: vec![None; n],
            teammates: vec![Vec::new(); n],
            in_flight: Vec::new(),
            last_broadcast: f64::NEG_INFINITY,
            rng: SplitMix64::new(seed ^ 0x5EED_0F5E_45E5),
        }
    }

    /// Updates every robot's memory from its camera, delivers due pose messages and sends new
    /// ones. Removed robots neither see nor send, but still hear.
    pub fn update(&mut self, world: &World) {
        let c = world.config;
        let now = world.time;
        for (i, r) in world.robots.iter().enumerate() {
            if !r.on_field {
                continue;
            }
            if in_view(&c, r.pose, world.ball.position) {
                self.ball[i] = Some(Estimate {
                    position: world.ball.position,
                    time: now,
                    own: true,
                    velocity: world.ball.velocity,
                });
            }
            for other in world.robots.iter().filter(|o| o.id != r.id && o.on_field) {
                if in_view(&c, r.pose, other.pose.position) {
                    remember(
                        &mut self.teammates[i],
                        other.id,
                        other.pose.position,
                        now,
                        true,
                    );
                }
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
                    if self.rng.chance(c.message_loss) {
                        continue;
                    }
                    self.in_flight.push(PoseMessage {
                        deliver_at: now + c.message_delay,
                        from: r.id,
                        to: to.id,
                        sent_at: now,
                        position: r.pose.position,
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
            pose: r.pose,
            now: world.time,
            config: world.config,
            ball: self.ball[index],
            ball_in_view: r.on_field && in_view(&world.config, r.pose, world.ball.position),
            teammates: self.teammates[index].clone(),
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

/// The operative context a robot's executor and behaviours share for one tick: the robot's
/// perception (read) and its command (written), with the fluent binding of the running plan.
#[derive(Clone, Debug)]
pub struct RobotContext {
    /// What the robot perceives.
    pub perception: Perception,
    /// The kind of each fluent of the running plan's task.
    pub fluents: &'static [FluentKind],
    /// What the behaviours command for the next step.
    pub command: Command,
    /// Where pushes and kicks aim (the opponent goal unless a scenario passes to a teammate).
    pub kick_target: Vec2,
}

impl WorldModel for RobotContext {
    fn truth(&self, fluent: FluentId) -> Truth {
        let kind = self
            .fluents
            .get(fluent.index())
            .copied()
            .unwrap_or(FluentKind::Unmodelled);
        self.perception.truth(kind)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::physics::Robot;

    fn pose(x: f64, y: f64, heading: f64) -> Pose {
        Pose {
            position: Vec2::new(x, y),
            heading,
        }
    }

    #[test]
    fn area_free_comes_from_sight_or_broadcast_only() {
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
        let p = senses.perception(&world, 1);
        assert_eq!(
            p.truth(FluentKind::AreaFree),
            Truth::True,
            "nothing heard yet"
        );
        senses.update(&world);
        world.time += c.message_delay;
        senses.update(&world);
        let p = senses.perception(&world, 1);
        assert_eq!(
            p.truth(FluentKind::AreaFree),
            Truth::False,
            "robot 1's broadcast"
        );
        assert_eq!(p.truth(FluentKind::NearArea), Truth::True);
        assert_eq!(p.truth(FluentKind::BallSeen), Truth::True);
        assert_eq!(p.truth(FluentKind::HasBall), Truth::False);
        assert_eq!(
            senses.perception(&world, 0).truth(FluentKind::AtGoalPos),
            Truth::True
        );
    }

    #[test]
    fn fluent_names_bind_by_predicate() {
        assert_eq!(FluentKind::of_name("(in-area me)"), FluentKind::InArea);
        assert_eq!(FluentKind::of_name("(area-free)"), FluentKind::AreaFree);
        assert_eq!(FluentKind::of_name("(holding me)"), FluentKind::Unmodelled);
    }
}
