//! Stands in for the tests of `tests/zenoh_team.rs` when the `zenoh` feature is off (they compile only with
//! it): one test that says so with a `SKIPPED:` line, or fails when `EPICYCLE_REQUIRE` names
//! `zenoh` (as `.ci/run` does, which runs `cargo test -p epicycle-cli --features zenoh --test zenoh_team`).
#![cfg(not(feature = "zenoh"))]

#[test]
fn zenoh_tests_need_the_zenoh_feature() {
    skip(
        "zenoh",
        "the Zenoh tests (tests/zenoh_team.rs) need `--features zenoh` (cargo test -p epicycle-cli --features zenoh --test zenoh_team)",
    );
}

/// Skips the calling test because `what` (a tool or feature) is missing: prints
/// `SKIPPED: <test>: <reason>` straight to stderr, past libtest's capture, so that a passing run
/// shows it and `scripts/test` counts it. When `EPICYCLE_REQUIRE` (comma-separated; `.ci/run`
/// sets it) names `what`, the missing tool is a failure instead.
fn skip(what: &str, reason: &str) {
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
