//! What makes one run differ from another: start positions drawn from the seed, noise on the
//! robots' legs and kicks, and exogenous pushes of the ball. Sensor noise and message loss are
//! in [`world_model`](crate::world_model) and the coordination bus.

use crate::field::{SimConfig, Vec2};
use crate::params::{Events, Noise, Start};
use crate::physics::{Pose, World};
use crate::world_model::gaussian;
use epicycle_coord::SplitMix64;

/// Returns a start pose drawn around `nominal`: a robot whose nominal position is in the goal
/// area stays in it, one outside stays clearly outside (it is not a defender yet).
pub fn draw_pose(config: &SimConfig, start: &Start, rng: &mut SplitMix64, nominal: Vec2) -> Pose {
    let s = start.robot_spread;
    let mut p = Vec2::new(nominal.x + rng.range(-s, s), nominal.y + rng.range(-s, s));
    let area = config.own_area();
    if area.contains(nominal) {
        p = area.clamp(p, 0.12);
    } else {
        p = config.field().clamp(p, config.robot_radius + 0.05);
        let clear = area.max.x + config.robot_radius + 0.3;
        if p.x < clear && p.y.abs() < area.max.y + config.robot_radius + 0.3 {
            p.x = clear;
        }
    }
    let h = start.heading_spread;
    Pose {
        position: p,
        heading: rng.range(-h, h),
    }
}

/// Returns the ball placement `(time, offset)` drawn around the nominal offset.
pub fn draw_ball_drop(
    config: &SimConfig,
    start: &Start,
    rng: &mut SplitMix64,
    nominal: Vec2,
) -> (f64, Vec2) {
    let [lo, hi] = start.ball_drop_time;
    let t = if hi > lo { rng.range(lo, hi) } else { lo };
    // Round to a step so the placement happens exactly once.
    let t = (t / config.dt).round() * config.dt;
    let s = start.ball_spread;
    let p = Vec2::new(nominal.x + rng.range(-s, s), nominal.y + rng.range(-s, s));
    (t, p)
}

/// Noise on every robot's legs and kicks: a slowly drifting speed factor and heading error per
/// robot (so a walk is really off, not jittering around the command), and a fresh error per kick.
#[derive(Clone, Debug)]
pub struct Actuation {
    noise: Noise,
    rng: SplitMix64,
    speed: Vec<f64>,
    heading: Vec<f64>,
}

/// Correlation time of the walking errors, seconds.
const WALK_SECONDS: f64 = 1.0;

impl Actuation {
    /// Returns the actuation noise of `robots` robots, drawn from `seed`.
    pub fn new(noise: Noise, seed: u64, robots: usize) -> Self {
        let mut rng = SplitMix64::new(seed ^ 0xAC7_0A7E);
        let speed = (0..robots)
            .map(|_| gaussian(&mut rng, noise.walk_speed))
            .collect();
        let heading = (0..robots)
            .map(|_| gaussian(&mut rng, noise.walk_heading))
            .collect();
        Self {
            noise,
            rng,
            speed,
            heading,
        }
    }

    /// Perturbs every robot's command before the physics step.
    pub fn apply(&mut self, world: &mut World) {
        let a = (-world.config.dt / WALK_SECONDS).exp();
        let k = (1.0 - a * a).sqrt();
        for (i, r) in world.robots.iter_mut().enumerate() {
            self.speed[i] = a * self.speed[i] + k * gaussian(&mut self.rng, self.noise.walk_speed);
            self.heading[i] =
                a * self.heading[i] + k * gaussian(&mut self.rng, self.noise.walk_heading);
            let v = r.command.velocity;
            r.command.velocity = rotate(v, self.heading[i]) * (1.0 + self.speed[i]).max(0.0);
            if let Some((dir, speed)) = r.command.kick {
                let dir = rotate(dir, gaussian(&mut self.rng, self.noise.kick_direction));
                let factor = (1.0 + gaussian(&mut self.rng, self.noise.kick_speed)).max(0.0);
                r.command.kick = Some((dir, speed * factor));
            }
        }
    }
}

fn rotate(v: Vec2, a: f64) -> Vec2 {
    if a == 0.0 {
        return v;
    }
    let (s, c) = a.sin_cos();
    Vec2::new(v.x * c - v.y * s, v.x * s + v.y * c)
}

/// Exogenous pushes of the ball (someone else's kick), a Poisson process.
#[derive(Clone, Debug)]
pub struct Pushes {
    events: Events,
    rng: SplitMix64,
}

impl Pushes {
    /// Returns the pushes drawn from `seed`.
    pub fn new(events: Events, seed: u64) -> Self {
        Self {
            events,
            rng: SplitMix64::new(seed ^ 0xB0_5E5),
        }
    }

    /// With probability rate × dt, pushes the ball in a random direction; returns its new
    /// velocity when it did.
    pub fn step(&mut self, world: &mut World) -> Option<Vec2> {
        if self.events.ball_push_rate <= 0.0 {
            return None;
        }
        if !self
            .rng
            .chance(self.events.ball_push_rate * world.config.dt)
        {
            return None;
        }
        let [lo, hi] = self.events.ball_push_speed;
        let speed = if hi > lo { self.rng.range(lo, hi) } else { lo };
        let angle = self.rng.range(-std::f64::consts::PI, std::f64::consts::PI);
        let v = Vec2::from_angle(angle) * speed;
        world.ball.velocity = v;
        Some(v)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn start_poses_vary_with_the_seed_and_keep_their_side_of_the_area_line() {
        let c = SimConfig::default();
        let start = Start::default();
        let area = c.own_area();
        let mut seen = Vec::new();
        for seed in 0..50 {
            let mut rng = SplitMix64::new(seed);
            let inside = draw_pose(&c, &start, &mut rng, c.goal_position());
            let outside = draw_pose(&c, &start, &mut rng, Vec2::new(-0.7, -0.9));
            assert!(area.contains(inside.position));
            assert!(!area.contains(outside.position));
            seen.push((
                (inside.position.x * 1000.0).round() as i64,
                (inside.position.y * 1000.0).round() as i64,
            ));
        }
        seen.sort_unstable();
        seen.dedup();
        assert!(seen.len() > 40, "{} distinct", seen.len());
    }

    #[test]
    fn exact_legs_leave_the_commands_alone() {
        let c = SimConfig::default();
        let robot = crate::physics::Robot::new(epicycle_coord::RobotId(1), Pose::default());
        let mut w = World::new(c, vec![robot], Vec2::default());
        w.robots[0].command.velocity = Vec2::new(0.3, 0.1);
        Actuation::new(Noise::default(), 3, 1).apply(&mut w);
        assert_eq!(w.robots[0].command.velocity, Vec2::new(0.3, 0.1));
        let mut noisy = Actuation::new(Noise::level(0.05), 3, 1);
        noisy.apply(&mut w);
        assert_ne!(w.robots[0].command.velocity, Vec2::new(0.3, 0.1));
    }
}
