//! Heuristic estimates for the search.

mod hadd;
mod mutex;

pub use hadd::{add_costs, AdditiveHeuristic, Estimate, INFINITE, MAX_FINITE};
pub use mutex::MutexGroups;
