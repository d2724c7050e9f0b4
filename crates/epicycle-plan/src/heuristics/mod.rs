//! Heuristic estimates for the search.

mod hadd;
mod mutex;

pub use hadd::{AdditiveHeuristic, Estimate, INFINITE};
pub use mutex::MutexGroups;
