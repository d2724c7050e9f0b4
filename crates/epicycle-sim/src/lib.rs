//! The RoboCup legged-league soccer simulator of epicycle (work in progress).

pub mod agent;
pub mod behaviours;
pub mod field;
pub mod library;
pub mod physics;
pub mod record;
pub mod referee;
pub mod report;
pub mod scenario;
pub mod viewer;
pub mod world_model;

pub use scenario::{run_scenario, simulate, ScenarioOptions, SCENARIOS};
pub use report::ScenarioReport;
pub use viewer::{serve, write_replay_html};

/// Why a simulation could not run.
#[derive(Clone, Debug, PartialEq, Eq, thiserror::Error)]
pub enum SimError {
    /// A soccer domain did not load, solve or verify.
    #[error("soccer domain `{0}`: {1}")]
    Domain(String, String),
    /// No scenario has this name.
    #[error("unknown scenario `{0}` (known: {1})")]
    UnknownScenario(String, String),
    /// Reading or writing a file, or serving, failed.
    #[error("{0}")]
    Io(String),
}
