//! The world model: the deliberative level's symbolic view of the operative level's numeric data.

use epicycle_task::{FluentId, KnowledgeState, Literal, Truth};

/// Evaluates symbolic fluents from the robot's numeric data (poses, ball estimates, teammates'
/// messages): true, false, or unknown when the robot cannot tell.
///
/// The executor reads it to monitor steps, to take sensing branches and to look for recovery
/// states. A fluent the world model reports as unknown never contradicts a plan node, so a
/// world model that says `Unknown` too readily makes the executor optimistic; one that guesses
/// makes it follow wrong branches.
///
/// ```
/// use epicycle_exec::WorldModel;
/// use epicycle_task::{FluentId, Truth};
///
/// struct BallSeen { distance: Option<f64> }
/// impl WorldModel for BallSeen {
///     fn truth(&self, fluent: FluentId) -> Truth {
///         match (fluent.0, self.distance) {
///             (0, Some(d)) if d < 0.3 => Truth::True, // (near-ball)
///             (0, Some(_)) => Truth::False,
///             _ => Truth::Unknown,
///         }
///     }
/// }
/// assert_eq!(BallSeen { distance: None }.truth(FluentId(0)), Truth::Unknown);
/// ```
pub trait WorldModel {
    /// Returns what the world model says of `fluent` now.
    fn truth(&self, fluent: FluentId) -> Truth;
}

/// A knowledge state is a world model: known fluents are reported, the rest are unknown.
impl WorldModel for KnowledgeState {
    fn truth(&self, fluent: FluentId) -> Truth {
        KnowledgeState::truth(self, fluent)
    }
}

/// Returns whether the world model reports `literal` as holding (`True`), as contradicted
/// (`False`), or cannot tell (`Unknown`).
pub fn literal_truth<W: WorldModel + ?Sized>(world: &W, literal: Literal) -> Truth {
    match (world.truth(literal.fluent), literal.positive) {
        (Truth::Unknown, _) => Truth::Unknown,
        (Truth::True, true) | (Truth::False, false) => Truth::True,
        _ => Truth::False,
    }
}
