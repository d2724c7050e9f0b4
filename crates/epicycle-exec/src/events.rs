//! The event log: every transition of the executor, serialisable as JSON lines for debugging
//! and for the viewer.

use crate::behaviour::BehaviourStatus;
use crate::status::FailureReason;
use epicycle_plan::NodeId;
use serde::Serialize;
use std::io::{self, Write};

/// Why the executor looked for a recovery state.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, Serialize)]
#[serde(rename_all = "kebab-case")]
pub enum RecoveryCause {
    /// Before starting a step, the world contradicted the current node (an exogenous event, a
    /// teammate's action).
    Inconsistent,
    /// Before starting a step, the world ruled out its precondition.
    PreconditionFailed,
    /// After a step, the world matched none of the expected successor nodes (the action had
    /// other effects).
    UnexpectedOutcome,
    /// A behaviour failed or the step timed out.
    StepFailed,
}

/// One transition of the executor.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct ExecEvent {
    /// The executor tick it happened in (1 for the first tick).
    pub tick: u64,
    /// The time passed to that tick.
    pub at: f64,
    /// What happened.
    #[serde(flatten)]
    pub kind: ExecEventKind,
}

/// What happened, with the nodes, actions and fluents involved (named as PDDL prints them).
#[derive(Clone, Debug, PartialEq, Serialize)]
#[serde(tag = "event", rename_all = "kebab-case")]
pub enum ExecEventKind {
    /// The first tick: execution begins at `node`.
    Started {
        /// The plan's initial node.
        node: NodeId,
    },
    /// A step's behaviours were started.
    StepStarted {
        /// The node whose step it is.
        node: NodeId,
        /// The step's actions.
        actions: Vec<String>,
    },
    /// One behaviour of the running step ended.
    BehaviourEnded {
        /// The node whose step it is.
        node: NodeId,
        /// The action.
        action: String,
        /// How it ended.
        status: BehaviourStatus,
    },
    /// A running behaviour was halted (by `halt`, a failing sibling or a timeout).
    BehaviourHalted {
        /// The node whose step it is.
        node: NodeId,
        /// The action.
        action: String,
    },
    /// The running step ran past [`ExecConfig::step_timeout`](crate::ExecConfig::step_timeout).
    StepTimedOut {
        /// The node whose step it is.
        node: NodeId,
    },
    /// The step ended: all behaviours succeeded, or one failed.
    StepEnded {
        /// The node whose step it is.
        node: NodeId,
        /// Whether every behaviour succeeded.
        success: bool,
    },
    /// A sensing step read a fluent from the world model.
    Sensed {
        /// The sensing node.
        node: NodeId,
        /// The fluent.
        fluent: String,
        /// The reading; `null` when the world model cannot tell.
        value: Option<bool>,
    },
    /// The world contradicts the node the executor is at.
    Inconsistent {
        /// The node.
        node: NodeId,
        /// The node's literals the world contradicts.
        contradicted: Vec<String>,
    },
    /// An edge of the plan was followed after a step.
    Transition {
        /// The node left.
        from: NodeId,
        /// The node entered.
        to: NodeId,
        /// When the edge re-enters a visited node: the iteration count of the current loop;
        /// 0 otherwise.
        loop_iteration: u32,
    },
    /// Execution continues from a recovery state.
    Recovered {
        /// The node left.
        from: NodeId,
        /// The recovery state.
        to: NodeId,
        /// Why a recovery state was needed.
        cause: RecoveryCause,
        /// As in [`ExecEventKind::Transition`].
        loop_iteration: u32,
    },
    /// A goal node was reached.
    Succeeded {
        /// The goal node.
        node: NodeId,
    },
    /// A failure was reported.
    Failed {
        /// Why.
        reason: FailureReason,
        /// Where.
        node: NodeId,
        /// Explanation.
        detail: String,
    },
    /// Execution was halted.
    Halted {
        /// The node the executor was at (`None` if it had not started).
        node: Option<NodeId>,
    },
}

impl ExecEvent {
    /// Returns the event as one line of JSON (no trailing newline).
    pub fn to_json_line(&self) -> String {
        serde_json::to_string(self).expect("events serialise")
    }
}

/// Writes `events` as JSON lines, one event per line.
pub fn write_json_lines<W: Write>(events: &[ExecEvent], mut out: W) -> io::Result<()> {
    for e in events {
        writeln!(out, "{}", e.to_json_line())?;
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn events_are_flat_json_objects_tagged_by_kind() {
        let e = ExecEvent {
            tick: 3,
            at: 0.25,
            kind: ExecEventKind::Recovered {
                from: NodeId(2),
                to: NodeId(1),
                cause: RecoveryCause::Inconsistent,
                loop_iteration: 1,
            },
        };
        assert_eq!(
            e.to_json_line(),
            r#"{"tick":3,"at":0.25,"event":"recovered","from":2,"to":1,"cause":"inconsistent","loop_iteration":1}"#
        );
    }
}
