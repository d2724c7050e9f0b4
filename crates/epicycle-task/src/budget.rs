//! What one run may spend: a deadline, a memory cap and a cancellation flag.
//!
//! The deadline is on the wall clock, or on the process's CPU time
//! ([`Budget::with_cpu_time_limit`], the way planning competitions count): the latter keeps a
//! limit independent of what else the machine runs. CPU time is read from the kernel
//! (`/proc/self/stat`, Linux only), rarely: a process cannot spend more CPU time than wall time
//! per busy thread, so the clock is read only when half the CPU time left could have passed.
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

use std::panic::Location;
use std::sync::atomic::{AtomicBool, AtomicU64, Ordering};
use std::sync::{Arc, Mutex, OnceLock};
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
    cpu: Option<Arc<CpuDeadline>>,
    memory_limit: Option<usize>,
    cancel: Arc<AtomicBool>,
}

/// A deadline on the process's CPU time.
#[derive(Debug)]
struct CpuDeadline {
    /// The CPU time (since the process started) at which the budget ends.
    at: Duration,
    /// Before this (nanoseconds on [`clock_origin`]) the CPU time cannot have reached `at`.
    next_read: AtomicU64,
}

impl CpuDeadline {
    fn new(at: Duration) -> Arc<Self> {
        Arc::new(CpuDeadline {
            at,
            next_read: AtomicU64::new(0),
        })
    }

    /// Whether the CPU time reached `at`; reads the clock only when it may have.
    fn passed(&self) -> bool {
        let now = nanos_since_origin();
        if now < self.next_read.load(Ordering::Relaxed) {
            return false;
        }
        let used = process_cpu_time().unwrap_or(Duration::ZERO);
        if used >= self.at {
            return true;
        }
        // Two busy threads spend CPU time twice as fast as the wall clock runs: waiting half
        // the time left (at least a millisecond) never overshoots by more than that.
        let wait = ((self.at - used) / 2).max(Duration::from_millis(1));
        self.next_read.store(
            now.saturating_add(wait.as_nanos() as u64),
            Ordering::Relaxed,
        );
        false
    }

    fn remaining(&self) -> Duration {
        self.at
            .saturating_sub(process_cpu_time().unwrap_or(Duration::ZERO))
    }
}

fn clock_origin() -> Instant {
    static ORIGIN: OnceLock<Instant> = OnceLock::new();
    *ORIGIN.get_or_init(Instant::now)
}

fn nanos_since_origin() -> u64 {
    clock_origin().elapsed().as_nanos() as u64
}

/// The CPU time (user and system, all threads) the process has used, where the platform
/// tells (Linux: `/proc/self/stat`, in clock ticks of 10 ms); `None` elsewhere.
pub fn process_cpu_time() -> Option<Duration> {
    let stat = std::fs::read_to_string("/proc/self/stat").ok()?;
    // The command name (field 2) is parenthesised and may hold spaces: count after it.
    let rest = &stat[stat.rfind(')')? + 1..];
    let mut fields = rest.split_whitespace().skip(11);
    let utime: u64 = fields.next()?.parse().ok()?;
    let stime: u64 = fields.next()?.parse().ok()?;
    // USER_HZ is 100 on every Linux configuration that exposes it to user space.
    Some(Duration::from_millis((utime + stime) * 10))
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

    /// This budget ending when the process has used `limit` of CPU time (counted from the
    /// process start, as a wall deadline from the start counts the whole run). Only where
    /// [`process_cpu_time`] works: check it first.
    pub fn with_cpu_time_limit(self, limit: Duration) -> Self {
        Budget {
            cpu: Some(CpuDeadline::new(limit)),
            ..self
        }
    }

    /// The CPU-time deadline (CPU time since the process start), if any.
    pub fn cpu_deadline(&self) -> Option<Duration> {
        self.cpu.as_ref().map(|c| c.at)
    }

    /// Whether the budget has a time limit of either kind.
    pub fn has_time_limit(&self) -> bool {
        self.deadline.is_some() || self.cpu.is_some()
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

    /// The time left before the deadline (zero once it passed), or `None` without one; with
    /// both kinds, the smaller.
    pub fn remaining(&self) -> Option<Duration> {
        let wall = self
            .deadline
            .map(|d| d.saturating_duration_since(Instant::now()));
        let cpu = self.cpu.as_ref().map(|c| c.remaining());
        match (wall, cpu) {
            (Some(a), Some(b)) => Some(a.min(b)),
            (a, b) => a.or(b),
        }
    }

    /// A child budget that ends after `share` from now, or with this one, whichever comes
    /// first; it has the same memory cap and the same cancellation flag. Under a CPU-time
    /// limit the share is CPU time too (so a loaded machine does not shorten it).
    pub fn share(&self, share: Duration) -> Budget {
        if let Some(cpu) = &self.cpu {
            let used = process_cpu_time().unwrap_or(Duration::ZERO);
            let at = cpu.at.min(used.saturating_add(share));
            return Budget {
                cpu: Some(CpuDeadline::new(at)),
                ..self.clone()
            };
        }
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
    #[track_caller]
    pub fn exhausted(&self) -> Option<Exhausted> {
        self.exhausted_with_estimate(0)
    }

    /// Like [`Budget::exhausted`], but without a probe the memory cap is checked against
    /// `estimate`, the caller's own count of the bytes its structures hold.
    #[track_caller]
    pub fn exhausted_with_estimate(&self, estimate: usize) -> Option<Exhausted> {
        self.out_of_time()
            .or_else(|| self.over_memory(estimate).then_some(Exhausted::Memory))
    }

    /// Cancelled or past the deadline: the cheap part of [`Budget::exhausted`], for a check
    /// at every step.
    #[track_caller]
    pub fn out_of_time(&self) -> Option<Exhausted> {
        // The caller's site, read here: a closure would name itself.
        let site = Location::caller();
        let gap = GAPS_ON.load(Ordering::Relaxed).then(|| note_check(site));
        let out = if self.is_cancelled() {
            Some(Exhausted::Cancelled)
        } else if self.deadline.is_some_and(|d| Instant::now() >= d)
            || self.cpu.as_ref().is_some_and(|c| c.passed())
        {
            Some(Exhausted::Time)
        } else {
            None
        };
        if let (Some(Some(gap)), Some(_)) = (gap, out) {
            if let Ok(mut first) = FIRST_STOP.lock() {
                first.get_or_insert(gap);
            }
        }
        out
    }

    /// Whether the process (by the probe) or, without a probe, `estimate` is over the cap.
    pub fn over_memory(&self, estimate: usize) -> bool {
        self.memory_limit
            .is_some_and(|cap| memory_in_use().unwrap_or(estimate) > cap)
    }
}

// Where a run goes longest without looking at its budget (`solve --stats`): a stage that
// overstays its limit does so in its longest stretch between two checks, and the call sites
// at both ends say which code that stretch is.

static GAPS_ON: AtomicBool = AtomicBool::new(false);

thread_local! {
    /// This thread's last check: when (nanoseconds on [`clock_origin`]) and where. Per
    /// thread, because a stretch is one thread not looking (the by-cases search has its own).
    static LAST_CHECK: std::cell::Cell<Option<(u64, &'static Location<'static>)>> =
        const { std::cell::Cell::new(None) };
}

/// The stretch that ended at the first check to find the budget out: the run overstayed by
/// at most its length.
static FIRST_STOP: Mutex<Option<CheckGap>> = Mutex::new(None);

/// The longest gap seen ending at each call site (few sites: a short list).
static GAPS: Mutex<Vec<CheckGap>> = Mutex::new(Vec::new());

/// A stretch between two budget checks of one thread: the longest one that ended at `to`.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct CheckGap {
    /// The wall-clock time between the two checks.
    pub length: Duration,
    /// The call site of the check that began it.
    pub from: &'static Location<'static>,
    /// The call site of the check that ended it.
    pub to: &'static Location<'static>,
    /// How many checks this site made.
    pub checks: u64,
}

/// Starts recording the stretches between budget checks (process-wide, for a diagnosis: it
/// costs a lock per check). Every check of every [`Budget`] counts, from the call on.
#[track_caller]
pub fn record_check_gaps() {
    GAPS_ON.store(true, Ordering::Relaxed);
    note_check(Location::caller());
}

/// Whether [`record_check_gaps`] was called.
pub fn recording_check_gaps() -> bool {
    GAPS_ON.load(Ordering::Relaxed)
}

/// Counts a check made outside [`Budget::out_of_time`] (a stage's end, where no budget is at
/// hand), so that the stretch up to it is measured too. Does nothing unless recording.
#[track_caller]
pub fn note_check_here() {
    if GAPS_ON.load(Ordering::Relaxed) {
        note_check(Location::caller());
    }
}

/// Counts a check at `site`; returns the stretch it ended (`None` for the first check).
fn note_check(site: &'static Location<'static>) -> Option<CheckGap> {
    let now = nanos_since_origin();
    let from = LAST_CHECK.replace(Some((now, site)));
    let mut gaps = GAPS.lock().ok()?;
    let (at, from) = from?;
    let length = Duration::from_nanos(now.saturating_sub(at));
    let entry = match gaps.iter_mut().position(|g| g.to == site) {
        Some(i) => &mut gaps[i],
        None => {
            gaps.push(CheckGap {
                length: Duration::ZERO,
                from,
                to: site,
                checks: 0,
            });
            gaps.last_mut().expect("pushed")
        }
    };
    entry.checks += 1;
    if length >= entry.length {
        (entry.length, entry.from) = (length, from);
    }
    Some(CheckGap {
        length,
        from,
        to: site,
        checks: entry.checks,
    })
}

/// The stretch that ended at the first check to find the budget out of time (or cancelled),
/// since [`record_check_gaps`]: the run overstayed its limit by at most its length.
pub fn first_stop_gap() -> Option<CheckGap> {
    FIRST_STOP.lock().ok().and_then(|g| *g)
}

/// The stretch from the last check up to here (a stage's end, the process's), ending it.
#[track_caller]
pub fn last_gap() -> Option<CheckGap> {
    if !GAPS_ON.load(Ordering::Relaxed) {
        return None;
    }
    note_check(Location::caller())
}

/// The longest stretch ending at each call site since [`record_check_gaps`], longest first.
pub fn check_gaps() -> Vec<CheckGap> {
    let mut gaps = GAPS.lock().map(|g| g.clone()).unwrap_or_default();
    gaps.sort_by_key(|g| std::cmp::Reverse(g.length));
    gaps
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
    fn a_cpu_deadline_passes_when_the_process_has_spent_it() {
        if process_cpu_time().is_none() {
            return; // not Linux: the CLI refuses `--clock cpu` there
        }
        let b = Budget::unlimited().with_cpu_time_limit(Duration::from_millis(30));
        let start = Instant::now();
        let mut spins = 0u64;
        while b.out_of_time().is_none() {
            spins = spins.wrapping_add(1);
            assert!(start.elapsed() < Duration::from_secs(20), "never ended");
        }
        assert!(spins > 0);
        assert!(process_cpu_time().unwrap() >= Duration::from_millis(30));
        assert_eq!(b.deadline(), None, "no wall deadline");
    }

    #[test]
    fn a_sleeping_process_keeps_its_cpu_budget() {
        let Some(used) = process_cpu_time() else {
            return;
        };
        let b = Budget::unlimited().with_cpu_time_limit(used + Duration::from_secs(5));
        std::thread::sleep(Duration::from_millis(50));
        assert_eq!(b.out_of_time(), None);
        let share = b.share(Duration::from_secs(1));
        assert!(share.cpu_deadline().unwrap() <= b.cpu_deadline().unwrap());
        assert_eq!(share.deadline(), None, "a CPU share has no wall deadline");
        assert!(share.remaining().unwrap() <= Duration::from_secs(1));
    }

    #[test]
    fn the_longest_stretch_between_checks_is_found_by_its_sites() {
        record_check_gaps();
        let b = Budget::unlimited();
        for _ in 0..3 {
            let _ = b.out_of_time();
        }
        std::thread::sleep(Duration::from_millis(30));
        let slow = Location::caller().line() + 1;
        let _ = b.out_of_time();
        let gaps = check_gaps();
        let gap = gaps.iter().find(|g| g.to.line() == slow).expect("the site");
        assert!(gap.length >= Duration::from_millis(30), "{gap:?}");
        assert_eq!(gap.checks, 1);
        // Stretches are per thread: other tests' checks meanwhile do not cut this one.
        assert_eq!(gap.from.line(), slow - 4, "{gap:?}");
    }

    #[test]
    fn the_estimate_counts_without_a_probe() {
        // No test in this crate installs a probe.
        let b = Budget::unlimited().with_memory_limit(1000);
        assert_eq!(b.exhausted_with_estimate(999), None);
        assert_eq!(b.exhausted_with_estimate(1001), Some(Exhausted::Memory));
    }
}
