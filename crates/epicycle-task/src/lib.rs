//! Ground planning tasks over knowledge states, and their successor function.
//!
//! Stage 3½ of parse → lower → ground → **solve** → verify → execute: `epicycle-lang` grounds a
//! domain and problem into a [`Task`]; the planner, the verifier and the executor read only the
//! task. A [`KnowledgeState`] is what the robot *knows*: each fluent is known true, known false or
//! unknown, stored as two packed bitsets. The task's [`Signature`] says what each fluent,
//! action and event is an instance of (predicate or schema, argument objects), so that nothing
//! downstream has to take a name like `(at r1 l2)` apart.
//!
//! ```
//! use epicycle_task::{Action, Condition, ConditionalEffect, Literal, Outcome, Task, FluentId, ActionId};
//!
//! // One fluent, `(area-free)`, unknown and non-inertial; one sensing action.
//! let mut task = Task::new("demo", vec!["(area-free)".into()]);
//! let free = FluentId(0);
//! task.non_inertial.push(free);
//! task.actions.push(Action {
//!     name: "(sense-free-area)".into(),
//!     precondition: Condition::always(),
//!     outcomes: vec![Outcome::default()],
//!     observes: vec![free],
//!     resources: vec![],
//! });
//! task.goal = Condition::all(vec![Literal::pos(free)]);
//! task.finalize().unwrap();
//! let succ = task.successors(&task.initial, &[ActionId(0)]).unwrap();
//! assert_eq!(succ.items.len(), 2); // free, or not
//! assert!(succ.fair);              // the area can become free later
//! ```

mod budget;
mod clauses;
mod closure;
mod constraint;
mod ids;
mod signature;
mod state;
mod successor;
mod task;

pub use budget::{
    check_gaps, first_stop_gap, last_gap, memory_in_use, note_check_here, process_cpu_time,
    record_check_gaps, recording_check_gaps, set_memory_probe, Budget, CheckGap, Exhausted,
};
pub use clauses::clause_visits;
pub use constraint::{ConstraintRejection, StateConstraint};
pub use ids::{ActionId, EventId, FluentId, Literal, ObjectId, PredicateId, SchemaId, Truth};
pub use signature::{FluentOrigin, GroundAtom, GroundOperator, Signature};
pub use state::{words_for, Knowledge, KnowledgeState};
pub use successor::{NotApplicable, StepOutcome, Successor, Successors};
pub use task::{
    Action, Clause, ClauseKind, Condition, ConditionalEffect, Conjunction, Event, Fluent,
    InitialConstraint, Outcome, Rule, Task, TaskError,
};
