"""The conformance corpus (tests/conformance) through the Python API: the same expectations
as crates/epicycle-cli/tests/conformance.rs, each plan checked by epicycle.verify."""

from __future__ import annotations

import sys
from pathlib import Path
from typing import Any

import pytest

import epicycle
from epicycle import Guarantee, Outcome

if sys.version_info >= (3, 11):
    import tomllib
else:  # pragma: no cover - the corpus's metadata needs a TOML reader
    tomllib = pytest.importorskip("tomli")

CORPUS = Path(__file__).resolve().parents[2] / "tests" / "conformance"
CASES = sorted(p.parent for p in CORPUS.glob("*/*/expected.toml"))


def test_the_corpus_is_there() -> None:
    assert len(CASES) >= 15


def _accepted(expected: Any) -> list[Guarantee]:
    names = expected if isinstance(expected, list) else [expected]
    return [Guarantee(name) for name in names]


@pytest.mark.parametrize("case", CASES, ids=lambda p: f"{p.parent.name}/{p.name}")
def test_every_case_gets_its_expected_answer(case: Path) -> None:
    expected = tomllib.loads((case / "expected.toml").read_text())
    assert expected["why"].strip()
    if "error" in expected:  # an input the front end must reject (s7-constraints)
        with pytest.raises(epicycle.InputError) as caught:
            epicycle.ground(case / "domain.pddl", case / "problem.pddl")
        errors = caught.value.errors
        assert expected["error"] in [d.code for d in errors], case.name
        assert all(d.line and d.column for d in errors if d.code == expected["error"])
        return
    task = epicycle.ground(case / "domain.pddl", case / "problem.pddl")
    for run in expected.get("solve", []):
        request = run.get("request", "auto")
        parallel = run.get("max_parallel", 1)
        result = epicycle.solve(task, request, time_limit=60, max_parallel=parallel)
        where = f"{case.name} --guarantee {request} --max-parallel {parallel}"
        assert result.status is Outcome(run["outcome"]), where
        if "by_cases" in run:
            assert (result.stats["worlds"] is not None) == run["by_cases"], where
        if result.status is Outcome.SOLVED:
            assert result.plan is not None
            assert result.plan.guarantee in _accepted(run["guarantee"]), where
            assert epicycle.verify(task, result.plan).ok, where
        else:
            assert result.plan is None, where
