//! Long native work (grounding, search, verification) on a thread of its own, so that Ctrl-C
//! in Python interrupts it.

use pyo3::prelude::*;
use std::time::Duration;

/// How often the waiting thread runs Python's signal handlers.
const SIGNAL_POLL: Duration = Duration::from_millis(50);
/// How long interrupted work may take to notice its cancelled budget before the call stops
/// waiting for it.
const CANCEL_GRACE: Duration = Duration::from_millis(200);
/// The worker's stack, as large as a main thread's could be (only used pages count).
const STACK_BYTES: usize = 64 << 20;

/// Runs `work` on a thread named `name` while this thread, without the GIL, wakes every
/// [`SIGNAL_POLL`] to run Python's signal handlers (`PyErr_CheckSignals`). When a handler raises
/// (Ctrl-C's `KeyboardInterrupt`), `cancel` is called (it cancels the work's budget, so the
/// work stops at its next check) and the exception is returned after at most [`CANCEL_GRACE`]:
/// work that has not stopped by then (a stage with no budget check, such as verification) is
/// left to finish on its own thread, so Ctrl-C never waits on it. A panic in `work` reaches the
/// caller as a panic.
pub(crate) fn run_until_signal<T: Send + 'static>(
    py: Python<'_>,
    name: &str,
    work: impl FnOnce() -> T + Send + 'static,
    cancel: impl FnOnce(),
) -> PyResult<T> {
    use std::sync::mpsc::{channel, Receiver, RecvTimeoutError};
    let (sender, receiver) = channel();
    let spawned = std::thread::Builder::new()
        .name(name.into())
        .stack_size(STACK_BYTES)
        .spawn(move || {
            let outcome = std::panic::catch_unwind(std::panic::AssertUnwindSafe(work));
            let _ = sender.send(outcome);
        });
    if spawned.is_err() {
        return Err(pyo3::exceptions::PyRuntimeError::new_err(format!(
            "cannot start the {name} thread"
        )));
    }
    // `Receiver` is `Send` but not `Sync`: each wait takes it along and hands it back.
    let wait = |receiver: Receiver<_>, timeout: Duration| {
        py.detach(move || {
            let received = receiver.recv_timeout(timeout);
            (received, receiver)
        })
    };
    let mut receiver = receiver;
    loop {
        let (received, back) = wait(receiver, SIGNAL_POLL);
        receiver = back;
        match received {
            Ok(Ok(result)) => return Ok(result),
            Ok(Err(panic)) => std::panic::resume_unwind(panic),
            Err(RecvTimeoutError::Disconnected) => {
                return Err(pyo3::exceptions::PyRuntimeError::new_err(format!(
                    "the {name} thread ended without a result"
                )))
            }
            Err(RecvTimeoutError::Timeout) => {
                if let Err(interrupt) = py.check_signals() {
                    cancel();
                    let _ = wait(receiver, CANCEL_GRACE);
                    return Err(interrupt);
                }
            }
        }
    }
}
