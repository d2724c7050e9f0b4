//! The RoboCup legged-league soccer simulator of epicycle: the world the seed paper's
//! experiment ran in (Farinelli, Iocchi, Nardi et al., "partially correct plans").
//!
//! It sits on top of the pipeline: the role plans are *generated* off-line from
//! `examples/soccer/` (`epicycle-lang` → `epicycle-plan::solve`, checked by `verify`), every
//! simulated robot *executes* the plan of its current role with `epicycle-exec`'s
//! [`Executor`](epicycle_exec::Executor), and the robots' `epicycle-coord`
//! [`Coordinator`](epicycle_coord::Coordinator)s assign the roles from utilities, lowering a
//! role's utility when its executor reports a failure.
//!
//! * [`field`], [`physics`]: a 2D field (defaults 4.2 × 2.7 m, **unverified** for 2002), discs
//!   walking holonomically at 0.3 m/s, a rolling ball with friction, kicks; fixed 20 ms steps,
//!   deterministic, thousands of times faster than real time headless.
//! * [`referee`]: the two-defender rule: an offender is removed for 30 s, then re-enters.
//! * [`world_model`], [`behaviours`]: the operative level: each robot's belief, fed only by its
//!   own noisy perception, its teammates' (lossy) broadcasts and its sensing actions
//!   (`(area-free)` is unknown until sensed), one behaviour per primitive action.
//! * [`params`], [`variation`]: every parameter as one TOML file (`--config`), message loss,
//!   sensor and actuation noise, start positions drawn from the seed, exogenous ball pushes.
//! * [`sweep`], [`plot`]: the experiment over loss × noise × seeds, CSV, Markdown and SVG.
//! * [`library`], [`agent`]: the deliberative level on every robot; [`rule`]: the two-defender
//!   rule as a state constraint every role's plan is checked against.
//! * [`scenario`], [`report`], [`record`]: the five scenarios, their measurements, JSON-lines
//!   recordings; [`viewer`]: a replay page and a tiny HTTP server.
//!
//! ```
//! use epicycle_sim::{run_scenario, ScenarioOptions};
//! let report = run_scenario("exchange", 1, ScenarioOptions::default()).unwrap();
//! assert!(report.completed);           // robot 2 is in goal, robot 1 attacks
//! assert_eq!(report.violations, 0);    // robot 2 sensed the area free before entering
//! assert!(report.sensing_loops > 0);   // ... after waiting for robot 1 to leave
//! let baseline = run_scenario("exchange-no-sensing", 1, ScenarioOptions::default()).unwrap();
//! assert!(baseline.violations > 0);
//! ```

pub mod agent;
pub mod behaviours;
pub mod belief;
pub mod field;
pub mod library;
pub mod params;
pub mod physics;
pub mod plot;
pub mod record;
pub mod referee;
pub mod report;
pub mod rule;
pub mod scenario;
pub mod sweep;
pub mod variation;
pub mod viewer;
pub mod world_model;

pub use report::ScenarioReport;
pub use scenario::{describe, run_scenario, simulate, ScenarioOptions, SCENARIOS};
pub use viewer::{serve, write_demo, write_replay_html};

/// Why a simulation could not run.
#[derive(Clone, Debug, PartialEq, Eq, thiserror::Error)]
pub enum SimError {
    /// A soccer domain did not load, solve or verify.
    #[error("soccer domain `{0}`: {1}")]
    Domain(String, String),
    /// No scenario has this name.
    #[error("unknown scenario `{0}` (known: {1})")]
    UnknownScenario(String, String),
    /// A parameter file (or a parameter) is wrong: `file:line:column: message`.
    #[error("{0}")]
    Config(String),
    /// Reading or writing a file, or serving, failed.
    #[error("{0}")]
    Io(String),
}
