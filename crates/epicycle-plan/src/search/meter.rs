//! The engines' one limit mechanism: a [`Budget`] checked cooperatively, the reason it ran out,
//! and the progress reports.
//!
//! Every engine asks [`Meter::out_of_time`] at each step (a clock read and an atomic load),
//! [`Meter::over_memory`] with its own size estimate every so often (the budget uses the
//! process's allocation counter instead when one is installed), and reports progress through
//! [`Meter::report`]. Once a limit is hit the meter stays stopped, and [`Meter::outcome`] says
//! which limit it was.

use super::{Progress, SolveOutcome};
use epicycle_task::{Budget, Exhausted};
use std::sync::Arc;
use std::time::{Duration, Instant};

/// Called with the search's progress (see [`super::SearchConfig::progress`]).
pub(super) type ProgressFn = Arc<dyn Fn(Progress) + Send + Sync>;

pub(super) struct Meter {
    budget: Budget,
    progress: Option<ProgressFn>,
    interval: Duration,
    start: Instant,
    last_progress: Instant,
    checks: u32,
    stopped: Option<Exhausted>,
}

impl Meter {
    /// A meter for `budget`, reporting to `progress` at most once per `interval`.
    pub fn new(budget: Budget, progress: Option<ProgressFn>, interval: Duration) -> Self {
        let start = Instant::now();
        Meter {
            budget,
            progress,
            interval,
            start,
            last_progress: start,
            checks: 0,
            stopped: None,
        }
    }

    /// The budget metered.
    pub fn budget(&self) -> &Budget {
        &self.budget
    }

    /// Time since the meter was made.
    pub fn elapsed(&self) -> Duration {
        self.start.elapsed()
    }

    /// Whether a limit was hit.
    pub fn stopped(&self) -> bool {
        self.stopped.is_some()
    }

    /// Whether the budget is cancelled or past its deadline (or a limit was hit before).
    #[track_caller]
    pub fn out_of_time(&mut self) -> bool {
        if self.stopped.is_some() {
            return true;
        }
        self.stopped = self.budget.out_of_time();
        self.stopped.is_some()
    }

    /// Whether `estimate` (or the process, with a probe installed) is over the memory cap.
    pub fn over_memory(&mut self, estimate: usize) -> bool {
        if self.budget.over_memory(estimate) {
            self.stopped = Some(Exhausted::Memory);
        }
        self.stopped.is_some()
    }

    /// Counts a check; true on every `every`th, when the costlier checks are due.
    pub fn tick(&mut self, every: u32) -> bool {
        self.checks = self.checks.wrapping_add(1);
        self.checks.is_multiple_of(every)
    }

    /// Reports progress when the interval has passed since the last report; `progress` is
    /// given the elapsed time.
    pub fn report(&mut self, progress: impl FnOnce(Duration) -> Progress) {
        if let Some(cb) = &self.progress {
            if self.last_progress.elapsed() >= self.interval {
                self.last_progress = Instant::now();
                cb(progress(self.start.elapsed()));
            }
        }
    }

    /// The outcome of a run stopped by the limit hit: `timeout` unless memory or cancellation.
    pub fn outcome(&self) -> SolveOutcome {
        match self.stopped {
            Some(Exhausted::Memory) => SolveOutcome::OutOfMemory,
            Some(Exhausted::Cancelled) => SolveOutcome::Cancelled,
            _ => SolveOutcome::Timeout,
        }
    }
}
