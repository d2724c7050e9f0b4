//! Shared test helpers.
pub mod bench;
