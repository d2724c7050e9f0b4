//! The documented exit codes (`docs/exit-codes.md`), as defined once in
//! [`epicycle_plan::vocab::ExitCode`].

use epicycle_plan::vocab::ExitCode;

/// A process exit code with a meaning. The outcomes' codes come from
/// [`OutcomeKind::exit_code`](epicycle_plan::vocab::OutcomeKind::exit_code).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Exit(pub u8);

impl From<Exit> for std::process::ExitCode {
    fn from(e: Exit) -> Self {
        std::process::ExitCode::from(e.0)
    }
}

impl From<ExitCode> for Exit {
    fn from(e: ExitCode) -> Self {
        Exit(e.code())
    }
}

/// Success: parsed, grounded, a plan found, a plan valid.
pub const OK: Exit = Exit(ExitCode::Ok.code());
/// `verify`: the plan does not have the guarantee it claims.
pub const INVALID_PLAN: Exit = Exit(ExitCode::InvalidPlan.code());
/// The input has errors (diagnostics were printed).
pub const INPUT_ERROR: Exit = Exit(ExitCode::InputError.code());
/// The input uses something epicycle does not support.
pub const UNSUPPORTED: Exit = Exit(ExitCode::Unsupported.code());
/// A bug in epicycle.
pub const INTERNAL_ERROR: Exit = Exit(ExitCode::InternalError.code());
/// stdout or stderr was closed by its reader (128 + SIGPIPE, what a shell shows for a pipe
/// writer the reader left); nothing more is printed.
pub const BROKEN_PIPE: Exit = Exit(ExitCode::BrokenPipe.code());
