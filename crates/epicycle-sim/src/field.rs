//! The field: geometry, the simulator's configuration and small 2D vector helpers.
//!
//! Coordinates are metres with the origin at the centre spot; our own goal is on the left
//! (negative x), the opponent goal on the right. Angles are radians, counter-clockwise from +x.

use serde::{Deserialize, Serialize};

/// A 2D vector or point, in metres (or metres per second).
#[derive(Clone, Copy, Debug, Default, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Vec2 {
    /// Along the field, towards the opponent goal.
    pub x: f64,
    /// Across the field.
    pub y: f64,
}

impl Vec2 {
    /// Returns the vector `(x, y)`.
    pub const fn new(x: f64, y: f64) -> Self {
        Self { x, y }
    }
    /// Returns the Euclidean length.
    pub fn length(self) -> f64 {
        self.x.hypot(self.y)
    }
    /// Returns the distance to `other`.
    pub fn distance(self, other: Vec2) -> f64 {
        (self - other).length()
    }
    /// Returns the unit vector in the same direction, or zero for a (near) zero vector.
    pub fn normalised(self) -> Vec2 {
        let l = self.length();
        if l < 1e-9 {
            Vec2::default()
        } else {
            self * (1.0 / l)
        }
    }
    /// Returns the dot product.
    pub fn dot(self, other: Vec2) -> f64 {
        self.x * other.x + self.y * other.y
    }
    /// Returns the direction of the vector (`atan2`).
    pub fn angle(self) -> f64 {
        self.y.atan2(self.x)
    }
    /// Returns the unit vector at angle `a`.
    pub fn from_angle(a: f64) -> Vec2 {
        Vec2::new(a.cos(), a.sin())
    }
    /// Returns the vector shortened to at most `max` long.
    pub fn clamp_length(self, max: f64) -> Vec2 {
        let l = self.length();
        if l > max && l > 0.0 {
            self * (max / l)
        } else {
            self
        }
    }
}

impl std::ops::Add for Vec2 {
    type Output = Vec2;
    fn add(self, o: Vec2) -> Vec2 {
        Vec2::new(self.x + o.x, self.y + o.y)
    }
}
impl std::ops::Sub for Vec2 {
    type Output = Vec2;
    fn sub(self, o: Vec2) -> Vec2 {
        Vec2::new(self.x - o.x, self.y - o.y)
    }
}
impl std::ops::Mul<f64> for Vec2 {
    type Output = Vec2;
    fn mul(self, k: f64) -> Vec2 {
        Vec2::new(self.x * k, self.y * k)
    }
}

/// Wraps an angle into `(-π, π]`.
pub fn wrap_angle(a: f64) -> f64 {
    let mut a = a % std::f64::consts::TAU;
    if a > std::f64::consts::PI {
        a -= std::f64::consts::TAU;
    } else if a <= -std::f64::consts::PI {
        a += std::f64::consts::TAU;
    }
    a
}

/// An axis-aligned rectangle.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct Rect {
    /// The corner with the smallest coordinates.
    pub min: Vec2,
    /// The corner with the largest coordinates.
    pub max: Vec2,
}

impl Rect {
    /// Returns whether `p` lies inside or on the border.
    pub fn contains(&self, p: Vec2) -> bool {
        p.x >= self.min.x && p.x <= self.max.x && p.y >= self.min.y && p.y <= self.max.y
    }
    /// Returns the nearest point of the rectangle shrunk by `margin` on every side.
    pub fn clamp(&self, p: Vec2, margin: f64) -> Vec2 {
        Vec2::new(
            p.x.clamp(self.min.x + margin, self.max.x - margin),
            p.y.clamp(self.min.y + margin, self.max.y - margin),
        )
    }
    /// Returns the centre.
    pub fn centre(&self) -> Vec2 {
        (self.min + self.max) * 0.5
    }
}

/// Every number of the simulated world, with the defaults used by the scenarios.
///
/// IMPORTANT: the 2002 legged-league rule book was not found. The field (4.2 × 2.7 m), goal
/// (0.6 m) and goal area (0.65 m deep × 1.0 m wide) defaults are the 2003–04 values as
/// remembered, **unverified** for 2002; the 30 s removal is the value the seed paper states.
/// Everything is a parameter.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct SimConfig {
    /// Field length, goal line to goal line. Default 4.2 m (unverified for 2002).
    pub field_length: f64,
    /// Field width, side line to side line. Default 2.7 m (unverified for 2002).
    pub field_width: f64,
    /// Goal mouth width. Default 0.6 m (unverified).
    pub goal_width: f64,
    /// Goal (penalty) area depth from the goal line. Default 0.65 m (unverified).
    pub area_depth: f64,
    /// Goal (penalty) area width. Default 1.0 m (unverified).
    pub area_width: f64,
    /// Simulation time step. Default 0.02 s (50 Hz); the deliberative level runs every step.
    pub dt: f64,
    /// Robot body radius (a disc). Default 0.15 m (an ERS-210 seen from above).
    pub robot_radius: f64,
    /// Top walking speed, any direction (holonomic). Default 0.3 m/s.
    pub robot_speed: f64,
    /// Top turning rate. Default 2.0 rad/s.
    pub robot_turn_rate: f64,
    /// Ball radius. Default 0.04 m (an 8 cm ball).
    pub ball_radius: f64,
    /// Rolling friction as a constant deceleration. Default 0.6 m/s².
    pub ball_friction: f64,
    /// Fraction of the normal speed kept when the ball bounces off a wall. Default 0.6.
    pub wall_restitution: f64,
    /// Fraction of the normal relative speed kept when the ball bounces off a robot. Default 0.3.
    pub robot_restitution: f64,
    /// Ball speed given by a kick. Default 1.0 m/s (rolls about 0.8 m).
    pub kick_speed: f64,
    /// Largest gap between a robot's body and the ball for a kick to connect. Default 0.06 m.
    pub kick_reach: f64,
    /// Largest angle between the heading and the ball for a kick to connect. Default 0.8 rad.
    pub kick_cone: f64,
    /// Time a robot is removed for after a two-defender violation. Default 30 s (seed paper).
    pub penalty_time: f64,
    /// Where a removed robot re-enters: on the halfway line, near our side line. Default (0, -1.15).
    pub reentry: Vec2,
    /// Half-angle of a robot's field of view. Default 1.4 rad (camera plus head pan).
    pub view_half_angle: f64,
    /// Range of a robot's camera. Default 4.5 m (the whole field).
    pub view_range: f64,
    /// Period of the pose broadcast robots use to track teammates. Default 0.2 s.
    pub pose_period: f64,
    /// Latency of pose and coordination messages. Default 0.05 s.
    pub message_delay: f64,
    /// Probability that a pose or coordination message is lost. Default 0.
    pub message_loss: f64,
    /// A teammate not seen nor heard from for this long is treated as off the field. Default 1.5 s.
    pub teammate_timeout: f64,
}

impl Default for SimConfig {
    fn default() -> Self {
        Self {
            field_length: 4.2,
            field_width: 2.7,
            goal_width: 0.6,
            area_depth: 0.65,
            area_width: 1.0,
            dt: 0.02,
            robot_radius: 0.15,
            robot_speed: 0.3,
            robot_turn_rate: 2.0,
            ball_radius: 0.04,
            ball_friction: 0.6,
            wall_restitution: 0.6,
            robot_restitution: 0.3,
            kick_speed: 1.0,
            kick_reach: 0.06,
            kick_cone: 0.8,
            penalty_time: 30.0,
            reentry: Vec2::new(0.0, -1.15),
            view_half_angle: 1.4,
            view_range: 4.5,
            pose_period: 0.2,
            message_delay: 0.05,
            message_loss: 0.0,
            teammate_timeout: 1.5,
        }
    }
}

impl SimConfig {
    /// Returns the field rectangle.
    pub fn field(&self) -> Rect {
        let (hx, hy) = (self.field_length / 2.0, self.field_width / 2.0);
        Rect {
            min: Vec2::new(-hx, -hy),
            max: Vec2::new(hx, hy),
        }
    }
    /// Returns our own goal area (left). A robot is in it when its centre is.
    pub fn own_area(&self) -> Rect {
        let hx = self.field_length / 2.0;
        Rect {
            min: Vec2::new(-hx, -self.area_width / 2.0),
            max: Vec2::new(-hx + self.area_depth, self.area_width / 2.0),
        }
    }
    /// Returns the centre of our own goal mouth.
    pub fn own_goal(&self) -> Vec2 {
        Vec2::new(-self.field_length / 2.0, 0.0)
    }
    /// Returns the centre of the opponent goal mouth.
    pub fn opponent_goal(&self) -> Vec2 {
        Vec2::new(self.field_length / 2.0, 0.0)
    }
    /// Returns the goalkeeper's position: in the area, in front of the goal centre.
    pub fn goal_position(&self) -> Vec2 {
        self.own_goal() + Vec2::new(0.2, 0.0)
    }
    /// Returns the point outside the area where a robot waits before entering it.
    pub fn near_area_point(&self) -> Vec2 {
        let a = self.own_area();
        Vec2::new(a.max.x + self.robot_radius + 0.08, -0.3)
    }
    /// Returns the field defender's position: just outside the goal area on the lower flank,
    /// out of the way of the goalkeeper's waiting point and of clearances up the middle.
    pub fn defence_position(&self) -> Vec2 {
        Vec2::new(self.own_area().max.x + self.robot_radius + 0.25, -0.8)
    }
    /// Returns whether a ball at `p` counts as advanced: deep in the opponent half.
    pub fn ball_advanced(&self, p: Vec2) -> bool {
        p.x > self.field_length / 4.0
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn default_geometry_is_consistent() {
        let c = SimConfig::default();
        let area = c.own_area();
        assert!(area.contains(c.goal_position()));
        assert!(!area.contains(c.near_area_point()));
        assert!(c.field().contains(c.reentry));
        assert!(!area.contains(c.defence_position()));
        assert!(c.defence_position().distance(c.near_area_point()) > 0.45);
        assert!(
            (wrap_angle(3.5 * std::f64::consts::PI) + std::f64::consts::FRAC_PI_2).abs() < 1e-9
        );
    }
}
