//! The recording's frames and events of a run.

use crate::agent::Agent;
use crate::physics::World;
use crate::record::{Frame, FrameEvent, RobotFrame};
use crate::world_model::Senses;

/// Returns an event of the recording.
pub fn event(t: f64, robot: Option<u16>, kind: &str, text: String) -> FrameEvent {
    FrameEvent {
        t,
        robot,
        kind: kind.to_string(),
        text,
    }
}

/// Returns the recording's event for an agent's event.
pub fn agent_frame_event(t: f64, e: &crate::agent::AgentEvent) -> FrameEvent {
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

/// Returns the frame of the world now: every robot's pose, role, plan position and belief.
pub fn frame(world: &World, agents: &[Agent], senses: &Senses, events: Vec<FrameEvent>) -> Frame {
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
