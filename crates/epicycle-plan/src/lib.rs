//! Planning over knowledge states: strong, strong cyclic and weak plans, plans as graphs, and
//! an independent verifier.
//!
//! Stage 4 and 5 of parse → lower → ground → **solve** → **verify** → execute. The search reads
//! a ground [`Task`](epicycle_task::Task) only.
//!
//! ```
//! use epicycle_plan::{solve, verify, Guarantee, SearchConfig, SolveOutcome};
//! let task = epicycle_plan::examples::goalkeeper();
//! let result = solve(&task, &SearchConfig::default());
//! let SolveOutcome::Solved(plan) = result.outcome else { panic!("no plan") };
//! assert_eq!(plan.guarantee, Guarantee::StrongCyclic); // robot 2 loops on sensing the area
//! assert!(verify(&task, &plan).is_ok());
//! ```

pub mod examples;
pub mod heuristics;
mod plan;
mod render;
pub mod search;
mod shortcut;
mod verify;
pub mod vocab;

pub use plan::{
    dot_to_svg, Guarantee, NodeId, Plan, PlanEdge, PlanFormatError, PlanNode, Reasoning, SvgError,
};
pub use search::{
    certify, solve, Certificate, Progress, Request, SearchConfig, SearchStats, SolveOutcome,
    SolveResult,
};
pub use verify::{verify, Verdict, Violation};
