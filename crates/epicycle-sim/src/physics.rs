//! Plain kinematics: velocity-limited holonomic robots, a rolling ball with friction that
//! bounces off walls and robots, and kicks. Fixed time step; no randomness, so a run is a
//! function of its inputs.

use crate::field::{wrap_angle, SimConfig, Vec2};
use epicycle_coord::RobotId;
use serde::Serialize;

/// A robot's position and heading.
#[derive(Clone, Copy, Debug, Default, PartialEq, Serialize)]
pub struct Pose {
    /// Position of the body centre.
    pub position: Vec2,
    /// Heading, radians counter-clockwise from +x.
    pub heading: f64,
}

/// What a robot's behaviours ask of its legs for the next step.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct Command {
    /// Desired velocity in field coordinates (clamped to the top speed).
    pub velocity: Vec2,
    /// Desired turning rate (clamped to the top rate).
    pub turn: f64,
    /// Kick the ball in this direction (unit vector) with this speed, if it is within reach.
    pub kick: Option<(Vec2, f64)>,
}

/// A simulated robot.
#[derive(Clone, Debug)]
pub struct Robot {
    /// Its id (shared with the coordination module).
    pub id: RobotId,
    /// Its team (0 in every scenario; the referee checks each team's own area).
    pub team: u8,
    /// Where it is.
    pub pose: Pose,
    /// Its velocity in the last step.
    pub velocity: Vec2,
    /// False while removed by the referee.
    pub on_field: bool,
    /// Multiplies the top speed (1 = normal; scenarios slow a robot down).
    pub speed_factor: f64,
    /// If true, the robot cannot leave the goal area (the `stuck` scenario).
    pub confined_to_area: bool,
    /// The command for the next step.
    pub command: Command,
}

impl Robot {
    /// Returns a robot of team 0 at `pose`, on the field, at normal speed.
    pub fn new(id: RobotId, pose: Pose) -> Self {
        Self {
            id,
            team: 0,
            pose,
            velocity: Vec2::default(),
            on_field: true,
            speed_factor: 1.0,
            confined_to_area: false,
            command: Command::default(),
        }
    }
}

/// The ball.
#[derive(Clone, Copy, Debug, Default, PartialEq, Serialize)]
pub struct Ball {
    /// Centre.
    pub position: Vec2,
    /// Velocity.
    pub velocity: Vec2,
}

/// Something that happened during a physics step.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum PhysicsEvent {
    /// A robot's kick connected.
    Kick(RobotId),
    /// The ball went into the opponent goal (`true`) or ours (`false`), and was put back on the centre spot.
    Goal(bool),
}

/// The robots and the ball, advanced one fixed step at a time.
#[derive(Clone, Debug)]
pub struct World {
    /// The configuration.
    pub config: SimConfig,
    /// The robots, in id order.
    pub robots: Vec<Robot>,
    /// The ball.
    pub ball: Ball,
    /// Simulated time, seconds.
    pub time: f64,
    /// Steps taken.
    pub steps: u64,
}

impl World {
    /// Returns a world with these robots and the ball at rest at `ball`.
    pub fn new(config: SimConfig, robots: Vec<Robot>, ball: Vec2) -> Self {
        Self {
            config,
            robots,
            ball: Ball {
                position: ball,
                velocity: Vec2::default(),
            },
            time: 0.0,
            steps: 0,
        }
    }

    /// Returns the robot with this id.
    pub fn robot(&self, id: RobotId) -> Option<&Robot> {
        self.robots.iter().find(|r| r.id == id)
    }

    /// Advances the world by one time step, executing every robot's command, and returns
    /// what happened. Commands are cleared afterwards.
    pub fn step(&mut self) -> Vec<PhysicsEvent> {
        let c = self.config;
        let dt = c.dt;
        let mut events = Vec::new();
        let field = c.field();
        let area = c.own_area();
        for r in self.robots.iter_mut().filter(|r| r.on_field) {
            let v = r
                .command
                .velocity
                .clamp_length(c.robot_speed * r.speed_factor);
            let turn = r.command.turn.clamp(-c.robot_turn_rate, c.robot_turn_rate);
            let before = r.pose.position;
            let mut p = before + v * dt;
            p = field.clamp(p, c.robot_radius);
            if r.confined_to_area {
                p = area.clamp(p, 0.01);
            }
            r.pose.position = p;
            r.pose.heading = wrap_angle(r.pose.heading + turn * dt);
            r.velocity = (p - before) * (1.0 / dt);
        }
        self.separate_robots();
        for r in self.robots.iter_mut().filter(|r| r.on_field) {
            if let Some((dir, speed)) = r.command.kick.take() {
                let to_ball = self.ball.position - r.pose.position;
                let gap = to_ball.length() - c.robot_radius - c.ball_radius;
                let bearing = wrap_angle(to_ball.angle() - r.pose.heading).abs();
                if gap <= c.kick_reach && bearing <= c.kick_cone {
                    self.ball.velocity = dir.normalised() * speed;
                    events.push(PhysicsEvent::Kick(r.id));
                }
            }
            r.command = Command::default();
        }
        if let Some(goal) = self.roll_ball() {
            events.push(PhysicsEvent::Goal(goal));
        }
        self.time += dt;
        self.steps += 1;
        events
    }

    /// Pushes overlapping robots apart, half each (confined robots stay in their area).
    fn separate_robots(&mut self) {
        let min = 2.0 * self.config.robot_radius;
        let area = self.config.own_area();
        for i in 0..self.robots.len() {
            for j in i + 1..self.robots.len() {
                let (a, b) = (&self.robots[i], &self.robots[j]);
                if !a.on_field || !b.on_field {
                    continue;
                }
                let d = b.pose.position - a.pose.position;
                let len = d.length();
                if len >= min {
                    continue;
                }
                // Coincident centres: separate along x, deterministically.
                let n = if len < 1e-9 {
                    Vec2::new(1.0, 0.0)
                } else {
                    d * (1.0 / len)
                };
                let push = n * ((min - len) / 2.0);
                let field = self.config.field();
                for (k, sign) in [(i, -1.0), (j, 1.0)] {
                    let r = &mut self.robots[k];
                    let mut p = r.pose.position + push * sign;
                    p = field.clamp(p, self.config.robot_radius);
                    if r.confined_to_area {
                        p = area.clamp(p, 0.01);
                    }
                    r.pose.position = p;
                }
            }
        }
    }

    /// Moves the ball one step: friction, robots, walls and goals. Returns a goal if one was scored.
    fn roll_ball(&mut self) -> Option<bool> {
        let c = self.config;
        let dt = c.dt;
        let ball = &mut self.ball;
        let speed = ball.velocity.length();
        let slowed = (speed - c.ball_friction * dt).max(0.0);
        ball.velocity = ball.velocity.normalised() * slowed;
        ball.position = ball.position + ball.velocity * dt;
        for r in self.robots.iter().filter(|r| r.on_field) {
            let d = ball.position - r.pose.position;
            let min = c.robot_radius + c.ball_radius;
            let len = d.length();
            if len >= min {
                continue;
            }
            let n = if len < 1e-9 {
                Vec2::from_angle(r.pose.heading)
            } else {
                d * (1.0 / len)
            };
            ball.position = r.pose.position + n * min;
            // Bounce relative to the robot, then carry the robot's own velocity: walking into
            // the ball pushes it.
            let rel = ball.velocity - r.velocity;
            let vn = rel.dot(n);
            if vn < 0.0 {
                let rel = rel - n * ((1.0 + c.robot_restitution) * vn);
                ball.velocity = rel + r.velocity;
            }
        }
        let f = c.field();
        let r = c.ball_radius;
        if ball.position.x.abs() > f.max.x - r && ball.position.y.abs() < c.goal_width / 2.0 {
            let ours = ball.position.x < 0.0;
            *ball = Ball::default();
            return Some(!ours);
        }
        if ball.position.x < f.min.x + r || ball.position.x > f.max.x - r {
            ball.position.x = ball.position.x.clamp(f.min.x + r, f.max.x - r);
            ball.velocity.x = -ball.velocity.x * c.wall_restitution;
        }
        if ball.position.y < f.min.y + r || ball.position.y > f.max.y - r {
            ball.position.y = ball.position.y.clamp(f.min.y + r, f.max.y - r);
            ball.velocity.y = -ball.velocity.y * c.wall_restitution;
        }
        None
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn one_robot() -> World {
        let pose = Pose {
            position: Vec2::new(0.0, 0.0),
            heading: 0.0,
        };
        World::new(
            SimConfig::default(),
            vec![Robot::new(RobotId(1), pose)],
            Vec2::new(0.5, 0.0),
        )
    }

    #[test]
    fn walking_is_velocity_limited() {
        let mut w = one_robot();
        for _ in 0..50 {
            w.robots[0].command.velocity = Vec2::new(10.0, 0.0);
            w.step();
        }
        assert!((w.robots[0].pose.position.x - 0.3).abs() < 1e-6);
    }

    #[test]
    fn kicked_ball_rolls_and_stops() {
        let mut w = one_robot();
        w.ball.position = Vec2::new(0.2, 0.0);
        w.robots[0].command.kick = Some((Vec2::new(1.0, 0.0), 1.0));
        let events = w.step();
        assert_eq!(events, vec![PhysicsEvent::Kick(RobotId(1))]);
        for _ in 0..200 {
            w.step();
        }
        assert_eq!(w.ball.velocity.length(), 0.0);
        // v²/2a = 1/1.2 ≈ 0.83 m
        assert!(
            (w.ball.position.x - 1.03).abs() < 0.05,
            "{:?}",
            w.ball.position
        );
    }

    #[test]
    fn ball_bounces_off_walls() {
        let mut w = one_robot();
        w.ball.position = Vec2::new(1.0, 1.2);
        w.ball.velocity = Vec2::new(0.0, 1.0);
        for _ in 0..20 {
            w.step();
        }
        assert!(w.ball.velocity.y < 0.0);
        assert!(w.config.field().contains(w.ball.position));
    }

    #[test]
    fn walking_into_the_ball_pushes_it() {
        let mut w = one_robot();
        w.ball.position = Vec2::new(0.25, 0.0);
        for _ in 0..50 {
            w.robots[0].command.velocity = Vec2::new(0.3, 0.0);
            w.step();
        }
        assert!(w.ball.position.x > 0.45, "{:?}", w.ball.position);
    }
}
