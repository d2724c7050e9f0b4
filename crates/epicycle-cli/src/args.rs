//! Value parsers for the command line: every number is range-checked here, so a bad value is
//! a usage error (exit 30) naming the flag and the accepted range, never a panic later.
//!
//! Each parser is a plain `fn(&str) -> Result<T, String>` for clap's `value_parser = …`; clap
//! prefixes the message with the flag (`invalid value '-1' for '--time-limit <SECONDS>'`).

use clap::Args;
use epicycle_task::Budget;
use std::time::{Duration, Instant};

/// The longest time limit accepted: about 31 years, far beyond any run, far below overflow.
pub const MAX_SECONDS: f64 = 1e9;
/// The largest memory limit accepted, in MiB (1 TiB).
pub const MAX_MIB: u64 = 1 << 20;

/// `--time-limit` and `--memory-limit`, shared by the subcommands that load a task.
#[derive(Args, Clone, Debug, Default)]
pub struct LimitArgs {
    /// Give up after this many seconds of wall-clock time, counted from the start of the
    /// process: parsing, grounding, search, verification and writing the output (exit 20).
    #[arg(long, value_name = "SECONDS", value_parser = seconds)]
    pub time_limit: Option<Duration>,
    /// Give up when the process holds more than this many MiB of heap (exit 21).
    #[arg(long, value_name = "MIB", value_parser = mebibytes)]
    pub memory_limit: Option<u64>,
    /// What `--time-limit` counts: `wall` time (the default) or the process's `cpu` time (user
    /// and system, as planning competitions count it; Linux only). With `cpu`, a loaded
    /// machine does not shorten the limit.
    #[arg(long, value_name = "CLOCK", value_enum, default_value_t = Clock::Wall)]
    pub clock: Clock,
}

/// The clock `--time-limit` is counted on.
#[derive(clap::ValueEnum, Clone, Copy, Debug, Default, PartialEq, Eq)]
pub enum Clock {
    /// Wall-clock time from the start of the process.
    #[default]
    Wall,
    /// CPU time (user and system) the process has used.
    Cpu,
}

impl LimitArgs {
    /// The run's budget: the deadline counted from `start` (the process start), or on the
    /// CPU time the process has used. Fails where the CPU clock cannot be read.
    pub fn budget(&self, start: Instant) -> Result<Budget, String> {
        let mut budget = Budget::unlimited();
        match (self.time_limit, self.clock) {
            (Some(limit), Clock::Wall) => budget = budget.with_deadline(start.checked_add(limit)),
            (Some(limit), Clock::Cpu) => {
                if epicycle_task::process_cpu_time().is_none() {
                    return Err(
                        "`--clock cpu` needs /proc/self/stat (Linux); use `--clock wall`".into(),
                    );
                }
                budget = budget.with_cpu_time_limit(limit);
            }
            (None, _) => {}
        }
        if let Some(mib) = self.memory_limit {
            budget = budget.with_memory_limit((mib as usize).saturating_mul(1024 * 1024));
        }
        Ok(budget)
    }
}

fn number(s: &str) -> Result<f64, String> {
    s.trim()
        .parse::<f64>()
        .map_err(|_| format!("`{s}` is not a number"))
}

/// A finite number in `lo..=hi`, with `what` naming the unit in the message.
pub fn float_in(s: &str, lo: f64, hi: f64, what: &str) -> Result<f64, String> {
    let x = number(s)?;
    if x.is_finite() && (lo..=hi).contains(&x) {
        Ok(x)
    } else {
        Err(format!("expected {what} from {lo} to {hi}"))
    }
}

/// An integer in `lo..=hi`.
pub fn int_in<T>(s: &str, lo: T, hi: T, what: &str) -> Result<T, String>
where
    T: std::str::FromStr + PartialOrd + std::fmt::Display + Copy,
{
    let x: T = s
        .trim()
        .parse()
        .map_err(|_| format!("expected {what}: an integer from {lo} to {hi}"))?;
    if (lo..=hi).contains(&x) {
        Ok(x)
    } else {
        Err(format!("expected {what}: an integer from {lo} to {hi}"))
    }
}

/// Seconds of a time limit: 0 to [`MAX_SECONDS`].
pub fn seconds(s: &str) -> Result<Duration, String> {
    float_in(s, 0.0, MAX_SECONDS, "a number of seconds").map(Duration::from_secs_f64)
}

/// Seconds of simulated time (durations, kill times): 0 to one day.
pub fn sim_seconds(s: &str) -> Result<f64, String> {
    float_in(s, 0.0, 86_400.0, "a number of seconds")
}

/// MiB of a memory limit: 1 to [`MAX_MIB`].
pub fn mebibytes(s: &str) -> Result<u64, String> {
    int_in(s, 1, MAX_MIB, "a number of MiB")
}

/// A probability: 0 to 1.
pub fn probability(s: &str) -> Result<f64, String> {
    float_in(s, 0.0, 1.0, "a probability")
}

/// A seed: any unsigned 64-bit integer.
pub fn seed(s: &str) -> Result<u64, String> {
    int_in(s, 0, u64::MAX, "a seed")
}

/// A TCP port: 1 to 65535 (0 would pick a random port nobody could find).
pub fn port(s: &str) -> Result<u16, String> {
    int_in(s, 1, u16::MAX, "a port")
}

/// A count of episodes: 1 to one million.
pub fn episodes(s: &str) -> Result<u32, String> {
    int_in(s, 1, 1_000_000, "a number of episodes")
}

/// A loop bound: 1 to one million iterations.
pub fn loop_bound(s: &str) -> Result<u32, String> {
    int_in(s, 1, 1_000_000, "a number of loop iterations")
}

/// A number of robots: 1 to 64.
pub fn robots(s: &str) -> Result<u16, String> {
    int_in(s, 1, 64, "a number of robots")
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn time_limits_reject_what_cannot_be_a_duration() {
        for bad in [
            "-1", "NaN", "nan", "inf", "-inf", "1e300", "1e10", "", "5s", "0x10",
        ] {
            assert!(seconds(bad).is_err(), "{bad:?} accepted");
        }
        assert_eq!(seconds("0").unwrap(), Duration::ZERO);
        assert_eq!(seconds("2.5").unwrap(), Duration::from_millis(2500));
        assert!(seconds("1e9").is_ok());
    }

    #[test]
    fn the_message_names_the_range() {
        assert_eq!(
            probability("1.5").unwrap_err(),
            "expected a probability from 0 to 1"
        );
        assert_eq!(
            mebibytes("0").unwrap_err(),
            "expected a number of MiB: an integer from 1 to 1048576"
        );
        assert!(port("0").is_err() && port("65536").is_err() && port("8017").is_ok());
        assert!(seed("-1").is_err() && seed("18446744073709551615").is_ok());
    }

    #[test]
    fn the_deadline_counts_from_the_start() {
        let start = Instant::now() - Duration::from_secs(10);
        let limits = LimitArgs {
            time_limit: Some(Duration::from_secs(5)),
            memory_limit: None,
            clock: Clock::Wall,
        };
        assert_eq!(
            limits.budget(start).unwrap().exhausted(),
            Some(epicycle_task::Exhausted::Time)
        );
        // On the CPU clock the same limit has not passed: this process has not spent 5 s.
        let cpu = LimitArgs {
            clock: Clock::Cpu,
            ..limits
        };
        if let Ok(budget) = cpu.budget(start) {
            assert_eq!(budget.deadline(), None);
            assert_eq!(budget.exhausted(), None);
        }
    }
}
