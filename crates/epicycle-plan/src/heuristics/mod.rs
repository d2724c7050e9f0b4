//! Heuristic estimates for the search.

mod hadd;

pub use hadd::{AdditiveHeuristic, Estimate, INFINITE};
