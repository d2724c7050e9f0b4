//! The words epicycle answers with, defined once: outcomes, guarantees, limits and exit codes.
//!
//! The CLI prints these names and exits with these codes, the Python package exposes them as
//! enums (`epicycle.Outcome`, `epicycle.Guarantee`, `epicycle.ExitCode`, `epicycle.Limit`), and
//! `tests/vocabulary.rs` checks that the tables of `docs/exit-codes.md`, `docs/answers.md` and
//! `docs/python.md` say the same. A new word is added here first.
//!
//! ```
//! use epicycle_plan::vocab::{ExitCode, OutcomeKind};
//! let kind: OutcomeKind = "out-of-memory".parse().unwrap();
//! assert_eq!(kind.exit_code(), ExitCode::OutOfMemory);
//! assert_eq!(kind.exit_code().code(), 21);
//! // The Python package's word before 0.1 is still read.
//! assert_eq!("memory-limit".parse::<OutcomeKind>(), Ok(OutcomeKind::OutOfMemory));
//! ```

use crate::{Guarantee, Plan, SolveOutcome};
use epicycle_task::Exhausted;
use serde::{Deserialize, Serialize};
use std::fmt;
use std::str::FromStr;

/// A name that is not one of the vocabulary's words.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct UnknownName {
    /// What the name was meant to be (`outcome`, `guarantee`, …).
    pub what: &'static str,
    /// The name given.
    pub name: String,
    /// The accepted names.
    pub expected: &'static [&'static str],
}

impl fmt::Display for UnknownName {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(
            f,
            "unknown {} {:?}: expected one of {}",
            self.what,
            self.name,
            self.expected.join(", ")
        )
    }
}

impl std::error::Error for UnknownName {}

/// Defines a word enum: variants with their names, `ALL`, `NAMES`, `name()`, `Display` and
/// `FromStr` (which also reads the listed old spellings).
macro_rules! words {
    (
        $(#[$meta:meta])* $vis:vis enum $ty:ident as $what:literal {
            $($(#[$vmeta:meta])* $variant:ident = $name:literal $(| $alias:literal)*,)*
        }
    ) => {
        $(#[$meta])*
        #[derive(Clone, Copy, Debug, PartialEq, Eq, PartialOrd, Ord, Hash, Serialize, Deserialize)]
        $vis enum $ty {
            $($(#[$vmeta])* #[serde(rename = $name $(, alias = $alias)*)] $variant,)*
        }

        impl $ty {
            /// Every value, in the order of the docs' tables.
            pub const ALL: &'static [$ty] = &[$($ty::$variant),*];
            /// Every name, in the order of [`Self::ALL`].
            pub const NAMES: &'static [&'static str] = &[$($name),*];

            /// Returns the name printed by the CLI, the JSON summary and Python.
            pub fn name(self) -> &'static str {
                match self {
                    $($ty::$variant => $name,)*
                }
            }
        }

        impl fmt::Display for $ty {
            fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
                f.write_str(self.name())
            }
        }

        impl FromStr for $ty {
            type Err = UnknownName;
            fn from_str(name: &str) -> Result<Self, UnknownName> {
                match name {
                    $($name $(| $alias)* => Ok($ty::$variant),)*
                    _ => Err(UnknownName { what: $what, name: name.to_string(), expected: Self::NAMES }),
                }
            }
        }
    };
}

words! {
    /// What a search answered, without its plan: [`SolveOutcome`] as a word.
    pub enum OutcomeKind as "outcome" {
        /// A plan of the requested guarantee was found.
        Solved = "solved",
        /// Proven: no plan of the requested guarantee exists.
        Unsolvable = "unsolvable",
        /// No plan found and none proven impossible.
        Incomplete = "incomplete",
        /// The time limit was reached.
        Timeout = "timeout",
        /// The memory limit was reached. Python said `memory-limit` before 0.1; it is still
        /// read (and compares equal in Python).
        OutOfMemory = "out-of-memory" | "memory-limit",
        /// The budget was cancelled (Ctrl-C, a caller's stop request).
        Cancelled = "cancelled",
    }
}

words! {
    /// A resource limit a caller sets on a run.
    pub enum Limit as "limit" {
        /// Wall-clock seconds (`--time-limit S`, Python `time_limit=`).
        Time = "time-limit",
        /// Mebibytes the process may hold (`--memory-limit MIB`, Python `memory_limit_mb=`).
        Memory = "memory-limit",
    }
}

words! {
    /// The process exit codes of every `epicycle` command (`docs/exit-codes.md`), in Fast
    /// Downward's blocks: 0 solved; 10–19 no plan; 20–29 resource limits; 30–39 input,
    /// unsupported or internal error; 128 + N a signal's.
    pub enum ExitCode as "exit code" {
        /// Success: the input is valid, a plan was found, the plan is valid, the run completed.
        Ok = "ok",
        /// `verify`: the plan does not have the guarantee it claims.
        InvalidPlan = "invalid-plan",
        /// No plan of the requested guarantee exists.
        Unsolvable = "unsolvable",
        /// The search ended without a plan and without a proof.
        Incomplete = "incomplete",
        /// The time limit was reached.
        Timeout = "timeout",
        /// The memory limit was reached.
        OutOfMemory = "out-of-memory",
        /// The input has errors (diagnostics were printed), or a bad command line.
        InputError = "input-error",
        /// The input uses something epicycle does not support.
        Unsupported = "unsupported",
        /// A bug in epicycle.
        InternalError = "internal-error",
        /// The budget was cancelled (128 + SIGINT, the shell's convention).
        Interrupted = "interrupted",
        /// stdout or stderr was closed by its reader (128 + SIGPIPE).
        BrokenPipe = "broken-pipe",
    }
}

impl ExitCode {
    /// Returns the process exit status.
    pub const fn code(self) -> u8 {
        match self {
            ExitCode::Ok => 0,
            ExitCode::InvalidPlan => 1,
            ExitCode::Unsolvable => 10,
            ExitCode::Incomplete => 11,
            ExitCode::Timeout => 20,
            ExitCode::OutOfMemory => 21,
            ExitCode::InputError => 30,
            ExitCode::Unsupported => 31,
            ExitCode::InternalError => 32,
            ExitCode::Interrupted => 130,
            ExitCode::BrokenPipe => 141,
        }
    }

    /// Returns the exit code with status `code`, if it is one of ours.
    pub fn from_code(code: u8) -> Option<ExitCode> {
        ExitCode::ALL.iter().copied().find(|e| e.code() == code)
    }
}

impl OutcomeKind {
    /// Returns the exit code `epicycle solve` ends with for this outcome.
    pub const fn exit_code(self) -> ExitCode {
        match self {
            OutcomeKind::Solved => ExitCode::Ok,
            OutcomeKind::Unsolvable => ExitCode::Unsolvable,
            OutcomeKind::Incomplete => ExitCode::Incomplete,
            OutcomeKind::Timeout => ExitCode::Timeout,
            OutcomeKind::OutOfMemory => ExitCode::OutOfMemory,
            OutcomeKind::Cancelled => ExitCode::Interrupted,
        }
    }

    /// Returns the outcome of a run whose budget ran out for `reason`.
    pub const fn exhausted(reason: Exhausted) -> OutcomeKind {
        match reason {
            Exhausted::Time => OutcomeKind::Timeout,
            Exhausted::Memory => OutcomeKind::OutOfMemory,
            Exhausted::Cancelled => OutcomeKind::Cancelled,
        }
    }

    /// Whether the run's budget, not the search, ended it.
    pub const fn is_budget(self) -> bool {
        matches!(
            self,
            OutcomeKind::Timeout | OutcomeKind::OutOfMemory | OutcomeKind::Cancelled
        )
    }
}

impl Limit {
    /// Returns the outcome of a run that reached this limit.
    pub const fn outcome(self) -> OutcomeKind {
        match self {
            Limit::Time => OutcomeKind::Timeout,
            Limit::Memory => OutcomeKind::OutOfMemory,
        }
    }

    /// Returns the CLI flag that sets the limit.
    pub const fn flag(self) -> &'static str {
        match self {
            Limit::Time => "--time-limit",
            Limit::Memory => "--memory-limit",
        }
    }

    /// Returns the keyword argument of Python's `solve` that sets the limit.
    pub const fn python_keyword(self) -> &'static str {
        match self {
            Limit::Time => "time_limit",
            Limit::Memory => "memory_limit_mb",
        }
    }
}

impl SolveOutcome {
    /// Returns the outcome as a word, without its plan.
    pub fn kind(&self) -> OutcomeKind {
        match self {
            SolveOutcome::Solved(_) => OutcomeKind::Solved,
            SolveOutcome::Unsolvable => OutcomeKind::Unsolvable,
            SolveOutcome::Incomplete => OutcomeKind::Incomplete,
            SolveOutcome::Timeout => OutcomeKind::Timeout,
            SolveOutcome::OutOfMemory => OutcomeKind::OutOfMemory,
            SolveOutcome::Cancelled => OutcomeKind::Cancelled,
        }
    }

    /// Returns the plan, when the search found one.
    pub fn plan(&self) -> Option<&Plan> {
        match self {
            SolveOutcome::Solved(plan) => Some(plan),
            _ => None,
        }
    }
}

impl Guarantee {
    /// Every guarantee, strongest first.
    pub const ALL: &'static [Guarantee] =
        &[Guarantee::Strong, Guarantee::StrongCyclic, Guarantee::Weak];
    /// Every guarantee's name, in the order of [`Guarantee::ALL`].
    pub const NAMES: &'static [&'static str] = &["strong", "strong-cyclic", "weak"];
}

impl FromStr for Guarantee {
    type Err = UnknownName;
    fn from_str(name: &str) -> Result<Self, UnknownName> {
        Guarantee::from_name(name).ok_or_else(|| UnknownName {
            what: "guarantee",
            name: name.to_string(),
            expected: Guarantee::NAMES,
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn every_name_parses_back_to_its_value() {
        for &k in OutcomeKind::ALL {
            assert_eq!(k.name().parse::<OutcomeKind>(), Ok(k));
            assert_eq!(serde_json::to_string(&k).unwrap(), format!("\"{k}\""));
        }
        for (i, &g) in Guarantee::ALL.iter().enumerate() {
            assert_eq!(Guarantee::NAMES[i], g.name());
            assert_eq!(g.name().parse::<Guarantee>(), Ok(g));
            assert_eq!(serde_json::to_string(&g).unwrap(), format!("\"{g}\""));
        }
        for &e in ExitCode::ALL {
            assert_eq!(e.name().parse::<ExitCode>(), Ok(e));
            assert_eq!(ExitCode::from_code(e.code()), Some(e));
        }
        for &l in Limit::ALL {
            assert_eq!(l.name().parse::<Limit>(), Ok(l));
        }
    }

    #[test]
    fn the_old_python_word_is_still_read() {
        assert_eq!(
            serde_json::from_str::<OutcomeKind>("\"memory-limit\"").unwrap(),
            OutcomeKind::OutOfMemory
        );
        // …but never written.
        assert_eq!(OutcomeKind::OutOfMemory.name(), "out-of-memory");
    }

    #[test]
    fn an_unknown_name_lists_the_accepted_ones() {
        let e = "strongest".parse::<Guarantee>().unwrap_err();
        assert_eq!(
            e.to_string(),
            "unknown guarantee \"strongest\": expected one of strong, strong-cyclic, weak"
        );
    }

    #[test]
    fn exit_codes_are_distinct_and_in_their_blocks() {
        let mut codes: Vec<u8> = ExitCode::ALL.iter().map(|e| e.code()).collect();
        codes.sort_unstable();
        codes.dedup();
        assert_eq!(codes.len(), ExitCode::ALL.len());
        for &k in OutcomeKind::ALL {
            let code = k.exit_code().code();
            let block = match k {
                OutcomeKind::Solved => 0..=0,
                OutcomeKind::Unsolvable | OutcomeKind::Incomplete => 10..=19,
                OutcomeKind::Timeout | OutcomeKind::OutOfMemory => 20..=29,
                OutcomeKind::Cancelled => 130..=130,
            };
            assert!(block.contains(&code), "{k} exits {code}");
        }
    }
}
