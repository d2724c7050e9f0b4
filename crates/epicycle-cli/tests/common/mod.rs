//! Helpers shared by the CLI's end-to-end tests (each test file uses some of them).
#![allow(dead_code)]

use std::path::{Path, PathBuf};
use std::process::{Command, Output};

/// The repository root: the tests run the binary from there, as the README's commands do.
pub fn root() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("../..")
}

/// Runs `epicycle ARGS…` from the repository root.
pub fn epicycle(args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_epicycle"))
        .args(args)
        .current_dir(root())
        .output()
        .expect("runs")
}

/// Skips the calling test because `what` (a tool or feature) is missing: prints
/// `SKIPPED: <test>: <reason>` straight to stderr, past libtest's capture, so that a passing run
/// shows it and `scripts/test` counts it. When `EPICYCLE_REQUIRE` (comma-separated; `.ci/run`
/// sets it) names `what`, the missing tool is a failure instead.
pub fn skip(what: &str, reason: &str) {
    use std::io::Write;
    let required = std::env::var("EPICYCLE_REQUIRE").unwrap_or_default();
    if required
        .split(',')
        .any(|r| r.trim().eq_ignore_ascii_case(what))
    {
        panic!("{reason}, and EPICYCLE_REQUIRE={required} requires {what}");
    }
    let test = std::thread::current().name().unwrap_or("?").to_string();
    let _ = writeln!(std::io::stderr(), "SKIPPED: {test}: {reason}");
}
