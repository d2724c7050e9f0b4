"""Shared fixtures: the repository's example and benchmark files, the goalkeeper task and plan."""

from __future__ import annotations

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
