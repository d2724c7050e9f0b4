"""Shared fixtures: the repository's example and benchmark files, the goalkeeper task and plan."""

from __future__ import annotations

import os
from pathlib import Path

import pytest

import epicycle

ROOT = Path(__file__).resolve().parents[2]
GOALKEEPER = ROOT / "examples" / "goalkeeper"
# The reference instances vendored as plain files (benchmarks/suites/SOURCES.md).
BENCHMARKS = ROOT / "benchmarks" / "suites" / "ref"


@pytest.fixture(scope="session")
def goalkeeper() -> epicycle.Task:
    return epicycle.ground(GOALKEEPER / "domain.pddl", GOALKEEPER / "problem.pddl")


@pytest.fixture(scope="session")
def goalkeeper_plan(goalkeeper: epicycle.Task) -> epicycle.Plan:
    result = epicycle.solve(goalkeeper)
    assert result.status == "solved" and result.plan is not None
    return result.plan


# What CI needs present (`.ci/run` sets EPICYCLE_REQUIRE=chromium,graphviz,zenoh): a test that
# skips for want of one of them (its reason names it) fails instead.
REQUIRED = {r.strip().lower() for r in os.environ.get("EPICYCLE_REQUIRE", "").split(",") if r.strip()}


@pytest.hookimpl(hookwrapper=True)
def pytest_runtest_makereport(item, call):  # noqa: ANN001 (pytest hook)
    outcome = yield
    report = outcome.get_result()
    if report.skipped and REQUIRED:
        longrepr = report.longrepr
        reason = str(longrepr[2]) if isinstance(longrepr, tuple) else str(longrepr)
        named = sorted(r for r in REQUIRED if r in reason.lower())
        if named:
            report.outcome = "failed"
            report.longrepr = f"skipped ({reason}), but EPICYCLE_REQUIRE requires {named[0]}"
