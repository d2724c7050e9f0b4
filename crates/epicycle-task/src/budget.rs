//! What one run may spend: a deadline, a memory cap and a cancellation flag.
//!
//! A [`Budget`] is made once by the caller (the CLI's `main`, the Python binding, the UP engine)
//! before any work starts and handed to every stage: parsing, lowering, grounding, search,
//! verification, output. Stages check it cooperatively, every few hundred steps, with
//! [`Budget::exhausted`]: a clock read and two atomic loads, no system call beyond the clock.
//!
//! Memory is measured by a *probe*, a function returning the bytes the process holds. A binary
//! that counts its allocations installs one with [`set_memory_probe`] (the CLI does); without a
//! probe, stages fall back to estimates of their own structures
//! ([`Budget::exhausted_with_estimate`]).
//!
//! ```
//! use epicycle_task::{Budget, Exhausted};
//! use std::time::Duration;
//!
//! let budget = Budget::unlimited().with_time_limit(Duration::from_secs(60));
//! assert_eq!(budget.exhausted(), None);
//! let flag = budget.clone();          // clones share the flag
//! flag.cancel();
//! assert_eq!(budget.exhausted(), Some(Exhausted::Cancelled));
//! ```

use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::{Arc, OnceLock};
use std::time::{Duration, Instant};

/// Why a budget ran out.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum Exhausted {
    /// The deadline passed.
    Time,
    /// The process (or, without a probe, the stage's estimate) holds more than the cap.
    Memory,
    /// Someone called [`Budget::cancel`] (Ctrl-C in Python, a caller's stop request).
    Cancelled,
}

/// A deadline, a memory cap and a cancellation flag shared by the stages of one run.
///
/// Cloning is cheap; clones share the cancellation flag. [`Budget::share`] makes a child that
/// ends earlier (a portfolio slot) but stops with its parent.
#[derive(Clone, Debug, Default)]
pub struct Budget {
    deadline: Option<Instant>,
    memory_limit: Option<usize>,
    cancel: Arc<AtomicBool>,
}

static MEMORY_PROBE: OnceLock<fn() -> usize> = OnceLock::new();

/// Installs the process-wide memory probe (bytes currently allocated). The first call wins;
/// later ones are ignored and return `false`.
pub fn set_memory_probe(probe: fn() -> usize) -> bool {
    MEMORY_PROBE.set(probe).is_ok()
}

/// The bytes the process holds, when a probe is installed.
pub fn memory_in_use() -> Option<usize> {
    MEMORY_PROBE.get().map(|probe| probe())
}

impl Budget {
    /// No deadline, no memory cap, not cancelled.
    pub fn unlimited() -> Self {
        Budget::default()
    }

    /// This budget with a deadline `limit` from now. A limit too large to represent as an
    /// instant means no deadline.
    pub fn with_time_limit(self, limit: Duration) -> Self {
        let deadline = Instant::now().checked_add(limit);
        Budget { deadline, ..self }
    }

    /// This budget ending at `deadline` (or never, with `None`).
    pub fn with_deadline(self, deadline: Option<Instant>) -> Self {
        Budget { deadline, ..self }
    }

    /// This budget with a memory cap of `bytes`.
    pub fn with_memory_limit(self, bytes: usize) -> Self {
        Budget {
            memory_limit: Some(bytes),
            ..self
        }
    }

    /// The deadline, if any.
    pub fn deadline(&self) -> Option<Instant> {
        self.deadline
    }

    /// The memory cap in bytes, if any.
    pub fn memory_limit(&self) -> Option<usize> {
        self.memory_limit
    }

    /// The time left before the deadline (zero once it passed), or `None` without one.
    pub fn remaining(&self) -> Option<Duration> {
        self.deadline
            .map(|d| d.saturating_duration_since(Instant::now()))
    }

    /// A child budget that ends after `share` from now, or with this one, whichever comes
    /// first; it has the same memory cap and the same cancellation flag.
    pub fn share(&self, share: Duration) -> Budget {
        let own = Instant::now().checked_add(share);
        let deadline = match (self.deadline, own) {
            (Some(a), Some(b)) => Some(a.min(b)),
            (a, b) => a.or(b),
        };
        Budget {
            deadline,
            ..self.clone()
        }
    }

    /// Asks every stage holding this budget (or a clone) to stop.
    pub fn cancel(&self) {
        self.cancel.store(true, Ordering::Relaxed);
    }

    /// Whether [`Budget::cancel`] was called.
    pub fn is_cancelled(&self) -> bool {
        self.cancel.load(Ordering::Relaxed)
    }

    /// The shared cancellation flag, for a signal handler or another thread to set.
    pub fn cancel_flag(&self) -> Arc<AtomicBool> {
        Arc::clone(&self.cancel)
    }

    /// Whether the budget ran out: cancelled, past the deadline, or over the memory cap as the
    /// installed probe measures it (no probe: memory is not checked here).
    pub fn exhausted(&self) -> Option<Exhausted> {
        self.exhausted_with_estimate(0)
    }

    /// Like [`Budget::exhausted`], but without a probe the memory cap is checked against
    /// `estimate`, the caller's own count of the bytes its structures hold.
    pub fn exhausted_with_estimate(&self, estimate: usize) -> Option<Exhausted> {
        self.out_of_time()
            .or_else(|| self.over_memory(estimate).then_some(Exhausted::Memory))
    }

    /// Cancelled or past the deadline: the cheap part of [`Budget::exhausted`], for a check
    /// at every step.
    pub fn out_of_time(&self) -> Option<Exhausted> {
        if self.is_cancelled() {
            Some(Exhausted::Cancelled)
        } else if self.deadline.is_some_and(|d| Instant::now() >= d) {
            Some(Exhausted::Time)
        } else {
            None
        }
    }

    /// Whether the process (by the probe) or, without a probe, `estimate` is over the cap.
    pub fn over_memory(&self, estimate: usize) -> bool {
        self.memory_limit
            .is_some_and(|cap| memory_in_use().unwrap_or(estimate) > cap)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_past_deadline_is_time() {
        let b = Budget::unlimited().with_time_limit(Duration::ZERO);
        assert_eq!(b.exhausted(), Some(Exhausted::Time));
        assert_eq!(b.remaining(), Some(Duration::ZERO));
    }

    #[test]
    fn a_huge_limit_is_no_deadline() {
        let b = Budget::unlimited().with_time_limit(Duration::MAX);
        assert_eq!(b.deadline(), None);
        assert_eq!(b.exhausted(), None);
    }

    #[test]
    fn a_share_ends_first_and_stops_with_its_parent() {
        let parent = Budget::unlimited().with_time_limit(Duration::from_secs(3600));
        let child = parent.share(Duration::ZERO);
        assert_eq!(child.exhausted(), Some(Exhausted::Time));
        assert_eq!(parent.exhausted(), None);
        let long = parent.share(Duration::from_secs(7200));
        assert_eq!(long.deadline(), parent.deadline());
        parent.cancel();
        assert_eq!(long.exhausted(), Some(Exhausted::Cancelled));
    }

    #[test]
    fn the_estimate_counts_without_a_probe() {
        // No test in this crate installs a probe.
        let b = Budget::unlimited().with_memory_limit(1000);
        assert_eq!(b.exhausted_with_estimate(999), None);
        assert_eq!(b.exhausted_with_estimate(1001), Some(Exhausted::Memory));
    }
}
