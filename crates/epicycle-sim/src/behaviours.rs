//! The operative level: one behaviour per primitive action of the soccer domains.
//!
//! A behaviour reads the robot's [`Perception`] and writes its [`Command`](crate::physics::Command)
//! through the shared [`RobotContext`]; it succeeds when the action's effect holds in the world
//! model and fails when it stops making progress (no 3 cm closer to its target in 3 s) —
//! which is how a robot that cannot leave its area finds out.

use crate::field::{wrap_angle, Vec2};
use crate::world_model::{FluentKind, Perception, RobotContext};
use epicycle_coord::RobotId;
use epicycle_exec::{schema_name, Behaviour, BehaviourStatus};
use epicycle_task::{ActionId, Task, Truth};

/// Seconds without progress after which a walking behaviour fails.
pub const STALL_SECONDS: f64 = 3.0;
/// Progress that counts, metres.
pub const STALL_METRES: f64 = 0.03;

/// Returns the behaviour for a ground action of a soccer domain, by schema name, or `None`
/// for an action the simulated robot cannot do.
pub fn create(task: &Task, action: ActionId) -> Option<Box<dyn Behaviour<RobotContext>>> {
    let b: Box<dyn Behaviour<RobotContext>> = match schema_name(&task.action(action).name) {
        "go-near-area" => Box::new(GoTo::new(Target::NearArea, FluentKind::NearArea, true)),
        "enter-area" => Box::new(GoTo::new(Target::AreaEntry, FluentKind::InArea, true)),
        "go-to-goal-pos" => Box::new(GoTo::new(Target::GoalPosition, FluentKind::AtGoalPos, true)),
        "leave-area" => Box::new(GoTo::new(Target::AreaExit, FluentKind::InArea, false)),
        "go-to-defence-pos" => Box::new(GoTo::new(
            Target::DefencePosition,
            FluentKind::AtDefencePos,
            true,
        )),
        "sense-free-area" => Box::new(SenseFreeArea { until: 0.0 }),
        "look-for-ball" => Box::new(LookForBall { since: 0.0 }),
        "track-ball" => Box::new(TrackBall),
        "go-to-ball" => Box::new(GoToBall {
            progress: Progress::default(),
        }),
        "push-ball-to-goal" => Box::new(PushBall {
            kicked_at: None,
            progress: Progress::default(),
        }),
        "pass-to-teammate" => Box::new(PassBall {
            kicked_at: None,
            launched: false,
            since: 0.0,
        }),
        _ => return None,
    };
    Some(b)
}

/// Remembers the best distance to a target and when it was reached.
#[derive(Clone, Copy, Debug, Default)]
struct Progress {
    best: f64,
    since: f64,
}

impl Progress {
    fn start(&mut self, distance: f64, now: f64) {
        self.best = distance;
        self.since = now;
    }
    /// Returns true when there has been no progress for [`STALL_SECONDS`].
    fn stalled(&mut self, distance: f64, now: f64) -> bool {
        if distance < self.best - STALL_METRES {
            self.start(distance, now);
        }
        now - self.since > STALL_SECONDS
    }
}

/// Sets the command to walk towards `target` (slowing down near it), sidestepping teammates,
/// and to turn towards `face`.
pub fn walk_to(context: &mut RobotContext, target: Vec2, face: Vec2) {
    let p = &context.perception;
    let c = &p.config;
    let here = p.pose.position;
    let to = target - here;
    let mut v = to.normalised() * (c.robot_speed * (to.length() / 0.15).min(1.0));
    // Sidestep teammates close ahead: steer perpendicular to the line to them.
    for (_, q) in p.present_teammates() {
        let d = q - here;
        let len = d.length();
        if len < 2.0 * c.robot_radius + 0.15 && d.dot(v) > 0.0 && to.length() > len {
            let side = Vec2::new(-d.y, d.x).normalised();
            let sign = if side.dot(to) >= 0.0 { 1.0 } else { -1.0 };
            v = v + side * (sign * c.robot_speed * 0.8);
        }
    }
    // The two-defender rule for every role: a robot outside its goal area walks in only in
    // an action that enters the area (and that the goalkeeper's plan guards by sensing).
    // Everyone else treats the area, grown by `keep_out`, as a wall.
    if !context.entering && !c.own_area().contains(here) {
        let area = c.own_area();
        let wall = keep_out_wall(p);
        let next = here + v * (3.0 * c.dt);
        // Inside the margin already (pushed, or the estimate moved): step back out.
        let out = if wall.contains(here) { 0.1 } else { 0.0 };
        if wall.contains(next) || wall.contains(here) {
            if here.x >= area.max.x {
                v.x = v.x.max(out);
            } else if here.y >= 0.0 {
                v.y = v.y.max(out);
            } else {
                v.y = v.y.min(-out);
            }
        }
    }
    context.command.velocity = v;
    turn_to(context, face);
}

/// Sets the command to turn towards `face`.
pub fn turn_to(context: &mut RobotContext, face: Vec2) {
    let p = &context.perception;
    let d = face - p.pose.position;
    if d.length() > 1e-6 {
        context.command.turn = wrap_angle(d.angle() - p.pose.heading) * 4.0;
    }
}

fn look_point(p: &Perception) -> Vec2 {
    p.ball_position().unwrap_or(p.config.opponent_goal())
}

/// Where a walking behaviour goes.
#[derive(Clone, Copy, Debug)]
enum Target {
    NearArea,
    AreaEntry,
    GoalPosition,
    AreaExit,
    DefencePosition,
}

impl Target {
    fn point(self, p: &Perception) -> Vec2 {
        let c = &p.config;
        let area = c.own_area();
        match self {
            Target::NearArea => c.near_area_point(),
            Target::AreaEntry => Vec2::new(area.max.x - 0.12, c.near_area_point().y),
            Target::GoalPosition => c.goal_position(),
            Target::AreaExit => Vec2::new(
                area.max.x + c.robot_radius + 0.2,
                p.pose.position.y.clamp(area.min.y - 0.2, area.max.y + 0.2),
            ),
            Target::DefencePosition => c.defence_position(),
        }
    }
}

/// Walks to a point until a fluent has the wanted value.
struct GoTo {
    target: Target,
    done: FluentKind,
    wanted: bool,
    progress: Progress,
}

impl GoTo {
    fn new(target: Target, done: FluentKind, wanted: bool) -> Self {
        Self {
            target,
            done,
            wanted,
            progress: Progress::default(),
        }
    }
    fn finished(&self, p: &Perception) -> bool {
        p.truth(self.done)
            == if self.wanted {
                Truth::True
            } else {
                Truth::False
            }
    }
}

impl Behaviour<RobotContext> for GoTo {
    fn start(&mut self, context: &mut RobotContext, now: f64) {
        let p = &context.perception;
        self.progress
            .start(p.pose.position.distance(self.target.point(p)), now);
    }
    fn tick(&mut self, context: &mut RobotContext, now: f64) -> BehaviourStatus {
        let p = &context.perception;
        if self.finished(p) {
            return BehaviourStatus::Success;
        }
        // Entering on a reading that a newer observation contradicts would break the
        // two-defender rule: stop, and let the executor take the plan back to sensing.
        if matches!(self.target, Target::AreaEntry) && context.area_free() == Truth::False {
            return BehaviourStatus::Failure;
        }
        let target = self.target.point(p);
        if self.progress.stalled(p.pose.position.distance(target), now) {
            return BehaviourStatus::Failure;
        }
        let face = look_point(p);
        context.entering = matches!(self.target, Target::AreaEntry | Target::GoalPosition);
        walk_to(context, target, face);
        BehaviourStatus::Running
    }
    fn halt(&mut self, _: &mut RobotContext, _: f64) {}
}

/// `SenseFreeArea`: looks at the goal area for a moment and records what it read in the
/// robot's belief (free, occupied, or nothing when the area was not in view); the executor then
/// reads `(area-free)` from the belief and branches (or senses again when it is unknown).
struct SenseFreeArea {
    until: f64,
}

/// How long one look at the area takes, seconds.
pub const SENSE_SECONDS: f64 = 0.2;

impl Behaviour<RobotContext> for SenseFreeArea {
    fn start(&mut self, _: &mut RobotContext, now: f64) {
        self.until = now + SENSE_SECONDS;
    }
    fn tick(&mut self, context: &mut RobotContext, now: f64) -> BehaviourStatus {
        let centre = context.perception.config.own_area().centre();
        turn_to(context, centre);
        if now + 1e-9 >= self.until {
            context.belief.area_reading = context.perception.sense_area().map(|free| (free, now));
            BehaviourStatus::Success
        } else {
            BehaviourStatus::Running
        }
    }
    fn halt(&mut self, _: &mut RobotContext, _: f64) {}
}

/// Turns on the spot until the ball is in view.
struct LookForBall {
    since: f64,
}

impl Behaviour<RobotContext> for LookForBall {
    fn start(&mut self, _: &mut RobotContext, now: f64) {
        self.since = now;
    }
    fn tick(&mut self, context: &mut RobotContext, now: f64) -> BehaviourStatus {
        let p = &context.perception;
        if p.ball_in_view || p.truth(FluentKind::BallSeen) == Truth::True {
            return BehaviourStatus::Success;
        }
        if now - self.since > 8.0 {
            return BehaviourStatus::Failure;
        }
        context.command.turn = p.config.robot_turn_rate;
        BehaviourStatus::Running
    }
    fn halt(&mut self, _: &mut RobotContext, _: f64) {}
}

/// `track-ball`: keeps the head (here: the heading, the robot walks holonomically) on the ball
/// while the legs do something else in the same step; succeeds once the ball is seen, scanning
/// until then.
struct TrackBall;

impl Behaviour<RobotContext> for TrackBall {
    fn start(&mut self, _: &mut RobotContext, _: f64) {}
    fn tick(&mut self, context: &mut RobotContext, _: f64) -> BehaviourStatus {
        let p = &context.perception;
        if p.truth(FluentKind::BallSeen) == Truth::True {
            if let Some(ball) = p.ball_position() {
                turn_to(context, ball);
            }
            return BehaviourStatus::Success;
        }
        context.command.turn = p.config.robot_turn_rate;
        BehaviourStatus::Running
    }
    fn halt(&mut self, _: &mut RobotContext, _: f64) {}
}

/// Returns the goal area grown by the keep-out margin: the wall of every robot that is not
/// entering the area.
pub fn keep_out_wall(p: &Perception) -> crate::field::Rect {
    let area = p.config.own_area();
    let k = Vec2::new(p.sensing.keep_out, p.sensing.keep_out);
    crate::field::Rect {
        min: area.min - k,
        max: area.max + k,
    }
}

/// Returns where a robot pushes a ball at `ball` that it would push towards `aim`: there, unless
/// the point behind the ball is inside the keep-out wall (and the robot is outside the area);
/// then along the wall, towards the nearer side line, so the ball leaves the wall's reach.
/// `None`: not even that is possible (the ball is the goalkeeper's to clear).
pub fn push_aim(p: &Perception, ball: Vec2, aim: Vec2) -> Option<Vec2> {
    let c = &p.config;
    if c.own_area().contains(p.pose.position) {
        return Some(aim);
    }
    let wall = keep_out_wall(p);
    let reach = c.robot_radius + c.ball_radius + 0.02;
    let behind = |aim: Vec2| ball - (aim - ball).normalised() * reach;
    if !wall.contains(behind(aim)) {
        return Some(aim);
    }
    let side = ball + Vec2::new(0.0, if ball.y >= 0.0 { 1.0 } else { -1.0 });
    (!wall.contains(behind(side))).then_some(side)
}

/// Returns the point to walk to for pushing the ball towards `aim`: behind the ball, or beside
/// it first when the robot is on the wrong side.
fn approach_point(p: &Perception, ball: Vec2, aim: Vec2) -> Vec2 {
    let c = &p.config;
    let dir = (aim - ball).normalised();
    let behind = ball - dir * (c.robot_radius + c.ball_radius + 0.02);
    let from_ball = p.pose.position - ball;
    if from_ball.dot(dir) > -0.05 && from_ball.length() < 0.45 {
        let perp = Vec2::new(-dir.y, dir.x);
        let sign = if from_ball.dot(perp) >= 0.0 {
            1.0
        } else {
            -1.0
        };
        return ball - dir * 0.3 + perp * (0.28 * sign);
    }
    behind
}

/// Walks to the ball, approaching it from behind with respect to where it will be pushed.
struct GoToBall {
    progress: Progress,
}

impl Behaviour<RobotContext> for GoToBall {
    fn start(&mut self, context: &mut RobotContext, now: f64) {
        let p = &context.perception;
        let d = p
            .ball_position()
            .map_or(10.0, |b| b.distance(p.pose.position));
        self.progress.start(d, now);
    }
    fn tick(&mut self, context: &mut RobotContext, now: f64) -> BehaviourStatus {
        let p = &context.perception;
        if p.truth(FluentKind::HasBall) == Truth::True {
            return BehaviourStatus::Success;
        }
        let Some(ball) = p.ball_position() else {
            return BehaviourStatus::Failure;
        };
        if self.progress.stalled(ball.distance(p.pose.position), now) {
            return BehaviourStatus::Failure;
        }
        let aim = push_aim(p, ball, context.kick_target).unwrap_or(context.kick_target);
        let target = approach_point(p, ball, aim);
        walk_to(context, target, ball);
        BehaviourStatus::Running
    }
    fn halt(&mut self, _: &mut RobotContext, _: f64) {}
}

/// Lines up behind the ball and kicks it towards the kick target; ends once the ball has left
/// (the executor then sees whether it went far enough or must be chased again).
struct PushBall {
    kicked_at: Option<f64>,
    progress: Progress,
}

impl Behaviour<RobotContext> for PushBall {
    fn start(&mut self, context: &mut RobotContext, now: f64) {
        self.progress.start(0.0, now);
        let _ = context;
    }
    fn tick(&mut self, context: &mut RobotContext, now: f64) -> BehaviourStatus {
        let p = &context.perception;
        if p.truth(FluentKind::BallAdvanced) == Truth::True {
            return BehaviourStatus::Success;
        }
        if let Some(t) = self.kicked_at {
            return if now - t > 0.4 {
                BehaviourStatus::Success
            } else {
                BehaviourStatus::Running
            };
        }
        let Some(ball) = p.ball_position() else {
            return BehaviourStatus::Success;
        };
        if p.truth(FluentKind::HasBall) == Truth::False || now - self.progress.since > STALL_SECONDS
        {
            // The ball got away before the kick: the executor takes the "lost it" edge.
            return BehaviourStatus::Success;
        }
        let aim = push_aim(p, ball, context.kick_target).unwrap_or(context.kick_target);
        let dir = (aim - ball).normalised();
        let behind = ball - dir * (p.config.robot_radius + p.config.ball_radius + 0.02);
        let aligned = wrap_angle(dir.angle() - p.pose.heading).abs() < 0.35;
        if aligned && p.pose.position.distance(behind) < 0.06 {
            context.command.kick = Some((dir, p.config.kick_speed));
            self.kicked_at = Some(now);
        } else {
            let target = approach_point(p, ball, aim);
            walk_to(context, target, ball + dir * 0.3);
        }
        BehaviourStatus::Running
    }
    fn halt(&mut self, _: &mut RobotContext, _: f64) {}
}

/// Returns whom to pass to: the present teammate farthest from our own goal (the one that can
/// attack), with its believed position.
fn receiver(p: &Perception) -> Option<(RobotId, Vec2)> {
    let goal = p.config.own_goal();
    p.present_teammates()
        .max_by(|a, b| a.1.distance(goal).total_cmp(&b.1.distance(goal)))
}

/// `pass-to-teammate`: lines up behind the ball and kicks it into the space in front of a
/// teammate, paced to stop there, and remembers the receiver in the belief. Ends when the executor can
/// observe the outcome: the receiver controls the ball (`(teammate-has-ball)`), or the ball has
/// stopped elsewhere, or it got away before the kick.
struct PassBall {
    kicked_at: Option<f64>,
    /// Whether the ball was seen rolling after the kick.
    launched: bool,
    since: f64,
}

/// Longest wait for a pass to arrive, seconds.
const PASS_SECONDS: f64 = 4.0;
/// How far in front of the receiver (towards the opponent goal) a pass is played, metres.
pub const LEAD_METRES: f64 = 0.35;

impl Behaviour<RobotContext> for PassBall {
    fn start(&mut self, context: &mut RobotContext, now: f64) {
        self.since = now;
        context.belief.pass_receiver = None;
    }
    fn tick(&mut self, context: &mut RobotContext, now: f64) -> BehaviourStatus {
        let p = &context.perception;
        if let Some(t) = self.kicked_at {
            let rolling = p.ball.is_some_and(|b| b.velocity.length() > 0.2);
            if !self.launched && !rolling && now - t > 0.3 {
                // The kick did not connect (the ball never rolled): line up again.
                self.kicked_at = None;
                context.belief.pass_receiver = None;
                return BehaviourStatus::Running;
            }
            self.launched |= rolling;
            let arrived = context.teammate_has_ball() == Truth::True;
            let stopped = p.ball.is_some_and(|b| b.velocity.length() < 0.05) && now - t > 0.5;
            if arrived || stopped || now - t > PASS_SECONDS {
                return BehaviourStatus::Success;
            }
            if let Some(ball) = p.ball_position() {
                turn_to(context, ball);
            }
            return BehaviourStatus::Running;
        }
        let (Some(ball), Some((id, to))) = (p.ball_position(), receiver(p)) else {
            return BehaviourStatus::Success;
        };
        if p.truth(FluentKind::HasBall) == Truth::False || now - self.since > STALL_SECONDS {
            // The ball got away before the kick: the executor observes no pass.
            return BehaviourStatus::Success;
        }
        let c = &p.config;
        // Into the space in front of the receiver, towards the opponent goal: a ball stopped on
        // the receiver's own-goal side may be one it cannot get behind without entering the area.
        let to = to + (c.opponent_goal() - to).normalised() * LEAD_METRES;
        let dir = (to - ball).normalised();
        let behind = ball - dir * (c.robot_radius + c.ball_radius + 0.02);
        let aligned = wrap_angle(dir.angle() - p.pose.heading).abs() < 0.35;
        if aligned && p.pose.position.distance(behind) < 0.06 {
            // Paced to stop there (v² = 2·a·d), not to roll on.
            let d = ball.distance(to).max(0.2);
            let speed = (2.0 * c.ball_friction * d).sqrt();
            context.command.kick = Some((dir, speed));
            context.belief.pass_receiver = Some(id);
            self.kicked_at = Some(now);
        } else {
            let target = approach_point(p, ball, to);
            walk_to(context, target, ball + dir * 0.3);
        }
        BehaviourStatus::Running
    }
    fn halt(&mut self, _: &mut RobotContext, _: f64) {}
}
