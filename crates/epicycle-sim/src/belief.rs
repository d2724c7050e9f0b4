//! What a robot's sensing actions found ([`Belief`]), and the context its executor and
//! behaviours share for one tick ([`RobotContext`]): the fluents of the soccer domains that
//! perception alone cannot give (`(area-free)`, `(teammate-has-ball)`) are read from it.

use crate::field::Vec2;
use crate::physics::Command;
use crate::world_model::{FluentKind, Perception};
use epicycle_coord::RobotId;
use epicycle_exec::WorldModel;
use epicycle_task::{FluentId, Truth};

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
    /// What the robot's sensing actions found (kept by the agent across ticks).
    pub belief: Belief,
    /// Set by the behaviours that enter the goal area; every other walk stays out of it.
    pub entering: bool,
}

/// What a robot's sensing actions found: the part of its belief perception alone cannot give.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct Belief {
    /// The last `sense-free-area` reading and its time; `None`: never sensed, or the area was
    /// not in view.
    pub area_reading: Option<(bool, f64)>,
    /// The teammate the robot's last pass went to (set by `pass-to-teammate` when it kicks).
    pub pass_receiver: Option<RobotId>,
}

/// A ball slower than this, m/s, is under the control of the robot at it (not rolling past).
pub const CONTROLLED_SPEED: f64 = 0.25;

impl RobotContext {
    /// Returns the belief's `(area-free)`: the last reading while it is valid, false at once
    /// when a newer observation puts a teammate in the area, otherwise unknown.
    pub fn area_free(&self) -> Truth {
        let p = &self.perception;
        match self.belief.area_reading {
            Some((value, at)) if p.now - at <= p.sensing.validity => {
                if value && !p.teammate_in_area_since(at) {
                    Truth::True
                } else {
                    Truth::False
                }
            }
            _ => Truth::Unknown,
        }
    }

    /// Returns the belief's `(teammate-has-ball)`: the ball is slow and within the reach of the
    /// teammate the last pass went to, nearer to it than to this robot. A teammate walking past
    /// the ball, a ball rolling past the receiver, or a ball by another teammate is not
    /// possession.
    pub fn teammate_has_ball(&self) -> Truth {
        let p = &self.perception;
        let c = &p.config;
        let Some(receiver) = self.belief.pass_receiver else {
            return Truth::False;
        };
        let (Some(ball), Some(at)) = (
            p.ball.filter(|b| p.now - b.time < 0.5),
            p.present_teammates()
                .find(|(id, _)| *id == receiver)
                .map(|(_, q)| q),
        ) else {
            return Truth::Unknown;
        };
        // The pass is played into the space in front of the receiver: the ball is its once it
        // has (nearly) stopped there, nearer to it than to the passer.
        let reach = c.robot_radius + c.ball_radius + crate::behaviours::LEAD_METRES + 0.15;
        let d = ball.position.distance(at);
        let held = d < reach
            && d < 0.8 * ball.position.distance(p.pose.position)
            && ball.velocity.length() < CONTROLLED_SPEED;
        if held {
            Truth::True
        } else {
            Truth::False
        }
    }

    /// Returns the truth of a soccer fluent in the robot's belief.
    pub fn truth_of(&self, kind: FluentKind) -> Truth {
        match kind {
            FluentKind::AreaFree => self.area_free(),
            FluentKind::TeammateHasBall => self.teammate_has_ball(),
            other => self.perception.truth(other),
        }
    }
}

impl WorldModel for RobotContext {
    fn truth(&self, fluent: FluentId) -> Truth {
        let kind = self
            .fluents
            .get(fluent.index())
            .copied()
            .unwrap_or(FluentKind::Unmodelled);
        self.truth_of(kind)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::field::SimConfig;
    use crate::params::Sensing;
    use crate::physics::Pose;
    use crate::world_model::Estimate;

    /// Robot 1 at the origin has passed (or not) to robot 2 at (1, 0); the ball is at `ball`
    /// with `speed`.
    fn context(receiver: Option<RobotId>, ball: Vec2, speed: f64) -> RobotContext {
        let estimate = |position, velocity| Estimate {
            position,
            time: 10.0,
            own: true,
            velocity,
        };
        RobotContext {
            perception: Perception {
                me: RobotId(1),
                pose: Pose {
                    position: Vec2::default(),
                    heading: 0.0,
                },
                now: 10.0,
                config: SimConfig::default(),
                ball: Some(estimate(ball, Vec2::new(speed, 0.0))),
                ball_in_view: true,
                teammates: vec![(RobotId(2), estimate(Vec2::new(1.0, 0.0), Vec2::default()))],
                area_look: None,
                sensing: Sensing::default(),
            },
            fluents: &[],
            command: Command::default(),
            kick_target: Vec2::default(),
            belief: Belief {
                area_reading: None,
                pass_receiver: receiver,
            },
            entering: false,
        }
    }

    /// The planned pass's outcome (the WIP's bug: a teammate walking past the ball counted as
    /// receiving it): only the intended receiver, with the ball slow and nearer it, has it.
    #[test]
    fn teammate_has_the_ball_only_when_the_intended_receiver_controls_it() {
        let at_feet = Vec2::new(0.8, 0.0);
        assert_eq!(
            context(None, at_feet, 0.0).truth_of(FluentKind::TeammateHasBall),
            Truth::False,
            "no pass was played: a teammate by the ball is not a received pass"
        );
        let passed = Some(RobotId(2));
        assert_eq!(
            context(passed, at_feet, 0.0).teammate_has_ball(),
            Truth::True
        );
        assert_eq!(
            context(passed, at_feet, 0.6).teammate_has_ball(),
            Truth::False,
            "rolling past the receiver"
        );
        assert_eq!(
            context(Some(RobotId(3)), at_feet, 0.0).teammate_has_ball(),
            Truth::Unknown,
            "the receiver is not known to be on the field"
        );
        assert_eq!(
            context(passed, Vec2::new(0.4, 0.0), 0.0).teammate_has_ball(),
            Truth::False,
            "the ball stopped nearer the passer"
        );
    }
}
