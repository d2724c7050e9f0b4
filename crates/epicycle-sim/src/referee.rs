//! The referee: enforces the two-defender (illegal defender) rule.
//!
//! A robot that enters its own goal area while a teammate is already in it is removed from
//! the field for [`SimConfig::penalty_time`] and then re-enters at [`SimConfig::reentry`].
//! "In the area" means the robot's centre is inside the area rectangle.

use crate::field::{SimConfig, Vec2};
use crate::physics::World;
use epicycle_coord::RobotId;
use serde::Serialize;

/// One violation of the two-defender rule.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct Violation {
    /// Simulated time of the violation, seconds.
    pub time: f64,
    /// The robot that entered (and was removed).
    pub robot: RobotId,
    /// The teammates already in the area.
    pub defenders: Vec<RobotId>,
}

/// What the referee did in one step.
#[derive(Clone, Debug, PartialEq)]
pub enum RefereeEvent {
    /// A robot violated the rule and was removed.
    Removed(Violation),
    /// A removed robot came back at the re-entry point.
    Returned(RobotId),
}

/// Watches the goal area of every team and removes offenders.
#[derive(Clone, Debug, Default)]
pub struct Referee {
    in_area: Vec<bool>,
    removed_until: Vec<Option<f64>>,
    violations: Vec<Violation>,
    steps_crowded: u64,
}

impl Referee {
    /// Returns a referee for a world with `robots` robots (none in the area yet counts as
    /// entering: robots placed in the area at the start are not violators).
    pub fn new(world: &World) -> Self {
        let area = world.config.own_area();
        Self {
            in_area: world
                .robots
                .iter()
                .map(|r| area.contains(r.pose.position))
                .collect(),
            removed_until: vec![None; world.robots.len()],
            violations: Vec::new(),
            steps_crowded: 0,
        }
    }

    /// Returns every violation so far, in time order.
    pub fn violations(&self) -> &[Violation] {
        &self.violations
    }

    /// Returns the number of steps in which two robots of a team were in its area together.
    pub fn steps_crowded(&self) -> u64 {
        self.steps_crowded
    }

    /// Returns when a removed robot may come back, or `None` when it is on the field.
    pub fn removed_until(&self, index: usize) -> Option<f64> {
        self.removed_until.get(index).copied().flatten()
    }

    /// Checks the world after a step: removes robots that just entered an occupied area, and
    /// brings back robots whose penalty is over.
    pub fn check(&mut self, world: &mut World) -> Vec<RefereeEvent> {
        let config = world.config;
        let area = config.own_area();
        let mut events = Vec::new();
        for i in 0..world.robots.len() {
            if let Some(until) = self.removed_until[i] {
                if world.time + 1e-9 >= until {
                    self.removed_until[i] = None;
                    let p = free_reentry_point(&config, world);
                    let r = &mut world.robots[i];
                    r.on_field = true;
                    r.pose.position = p;
                    r.pose.heading = std::f64::consts::FRAC_PI_2;
                    self.in_area[i] = false;
                    events.push(RefereeEvent::Returned(r.id));
                }
            }
        }
        let now: Vec<bool> = world
            .robots
            .iter()
            .map(|r| r.on_field && area.contains(r.pose.position))
            .collect();
        let mut crowded = false;
        for i in 0..world.robots.len() {
            let team = world.robots[i].team;
            let others: Vec<RobotId> = (0..world.robots.len())
                .filter(|&j| j != i && now[j] && world.robots[j].team == team)
                .map(|j| world.robots[j].id)
                .collect();
            crowded |= now[i] && !others.is_empty();
            // Only the robot that enters is at fault; the one already inside is not.
            let entered = now[i] && !self.in_area[i];
            let defenders: Vec<RobotId> = others
                .into_iter()
                .filter(|id| {
                    let j = world.robots.iter().position(|r| r.id == *id).unwrap_or(i);
                    self.in_area[j]
                })
                .collect();
            if entered && !defenders.is_empty() {
                let r = &mut world.robots[i];
                r.on_field = false;
                r.velocity = Vec2::default();
                self.removed_until[i] = Some(world.time + config.penalty_time);
                let v = Violation {
                    time: world.time,
                    robot: r.id,
                    defenders,
                };
                self.violations.push(v.clone());
                events.push(RefereeEvent::Removed(v));
            }
        }
        if crowded {
            self.steps_crowded += 1;
        }
        self.in_area = world
            .robots
            .iter()
            .map(|r| r.on_field && area.contains(r.pose.position))
            .collect();
        events
    }
}

/// Returns the re-entry point, moved along the halfway line past any robot standing on it.
fn free_reentry_point(config: &SimConfig, world: &World) -> Vec2 {
    let mut p = config.reentry;
    let step = Vec2::new(0.0, 2.0 * config.robot_radius + 0.02);
    let toward_centre = if p.y < 0.0 { 1.0 } else { -1.0 };
    for _ in 0..8 {
        let blocked = world
            .robots
            .iter()
            .any(|r| r.on_field && r.pose.position.distance(p) < 2.0 * config.robot_radius);
        if !blocked {
            break;
        }
        p = p + step * toward_centre;
    }
    p
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::physics::{Pose, Robot};

    fn world_with(positions: &[Vec2]) -> World {
        let robots = positions
            .iter()
            .enumerate()
            .map(|(i, &p)| {
                Robot::new(
                    RobotId(i as u16 + 1),
                    Pose {
                        position: p,
                        heading: 0.0,
                    },
                )
            })
            .collect();
        World::new(SimConfig::default(), robots, Vec2::default())
    }

    #[test]
    fn second_robot_entering_is_removed_then_returns() {
        let c = SimConfig::default();
        let mut w = world_with(&[c.goal_position(), c.near_area_point()]);
        let mut referee = Referee::new(&w);
        assert!(referee.check(&mut w).is_empty());
        w.robots[1].pose.position = Vec2::new(-1.7, -0.2);
        let events = referee.check(&mut w);
        assert_eq!(events.len(), 1);
        assert!(!w.robots[1].on_field);
        assert!(
            w.robots[0].on_field,
            "the goalkeeper already inside is not at fault"
        );
        assert_eq!(referee.violations()[0].robot, RobotId(2));
        w.time = 29.0;
        assert!(referee.check(&mut w).is_empty());
        w.time = 30.0;
        assert_eq!(
            referee.check(&mut w),
            vec![RefereeEvent::Returned(RobotId(2))]
        );
        assert!(w.robots[1].on_field);
        assert_eq!(w.robots[1].pose.position, c.reentry);
        assert_eq!(referee.violations().len(), 1);
    }

    #[test]
    fn entering_an_empty_area_is_legal() {
        let c = SimConfig::default();
        let mut w = world_with(&[Vec2::new(0.0, 0.0), c.near_area_point()]);
        let mut referee = Referee::new(&w);
        w.robots[1].pose.position = c.goal_position();
        assert!(referee.check(&mut w).is_empty());
        assert_eq!(referee.steps_crowded(), 0);
    }
}
