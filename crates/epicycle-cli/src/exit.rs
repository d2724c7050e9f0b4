//! The documented exit codes (`docs/exit-codes.md`).

/// A process exit code with a meaning.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Exit(pub u8);

impl From<Exit> for std::process::ExitCode {
    fn from(e: Exit) -> Self {
        std::process::ExitCode::from(e.0)
    }
}

/// Success: parsed, grounded, a plan found, a plan valid.
pub const OK: Exit = Exit(0);
/// `verify`: the plan does not have the guarantee it claims.
pub const INVALID_PLAN: Exit = Exit(1);
/// No plan of the requested guarantee exists (the reachable graph was exhausted).
pub const UNSOLVABLE: Exit = Exit(10);
/// The search ended without a plan and without a proof.
pub const INCOMPLETE: Exit = Exit(11);
/// The time limit was reached.
pub const TIMEOUT: Exit = Exit(20);
/// The memory limit was reached.
pub const OUT_OF_MEMORY: Exit = Exit(21);
/// The run was interrupted (the budget was cancelled; 128 + SIGINT, the shell's convention).
pub const INTERRUPTED: Exit = Exit(130);
/// stdout or stderr was closed by its reader (128 + SIGPIPE, what a shell shows for a pipe
/// writer the reader left); nothing more is printed.
pub const BROKEN_PIPE: Exit = Exit(141);
/// The input has errors (diagnostics were printed).
pub const INPUT_ERROR: Exit = Exit(30);
/// The input uses something epicycle does not support.
pub const UNSUPPORTED: Exit = Exit(31);
/// A bug in epicycle.
pub const INTERNAL_ERROR: Exit = Exit(32);
