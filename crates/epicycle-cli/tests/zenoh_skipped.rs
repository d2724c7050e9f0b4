//! Stands in for the tests of `tests/zenoh_team.rs` when the `zenoh` feature is off (they compile only with
//! it): one test that says so with a `SKIPPED:` line, or fails when `EPICYCLE_REQUIRE` names
//! `zenoh` (as `.ci/run` does, which runs `cargo test -p epicycle-cli --features zenoh --test zenoh_team`).
#![cfg(not(feature = "zenoh"))]

mod common;
use common::skip;

#[test]
fn zenoh_tests_need_the_zenoh_feature() {
    skip(
        "zenoh",
        "the Zenoh tests (tests/zenoh_team.rs) need `--features zenoh` (cargo test -p epicycle-cli --features zenoh --test zenoh_team)",
    );
}
