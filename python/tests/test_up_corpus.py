"""Every problem of UP's own example corpus, asked for by name: the status is right.

`unified_planning.test.examples` (the problems UP tests its engines with, plus the
multi-agent and TAMP modules that `get_example_problems` leaves out) and the contingent
PDDL files of `unified_planning/test/contingent_pddl`. For each problem:

* outside the supported kind: `UNSUPPORTED_PROBLEM`, with a log message naming what is not
  supported, and never an exception;
* inside it: a plan that a validator accepts (classical: UP's `sequential_plan_validator`;
  contingent: epicycle's validator, which runs the plan in every initial world), or
  `UNSOLVABLE_PROVEN` only where the corpus marks the problem unsolvable.
"""

from __future__ import annotations

import os
import warnings
from typing import Any

import pytest

up = pytest.importorskip("unified_planning")
import epicycle.up
import unified_planning.shortcuts as ups
import unified_planning.test as upstream_tests
from unified_planning.engines import PlanGenerationResultStatus as Status
from unified_planning.io import PDDLReader
from unified_planning.plans import ContingentPlan, SequentialPlan
from unified_planning.test.examples import get_example_problems

ups.get_environment().credits_stream = None
epicycle.up.register()

CONTINGENT_PDDL = os.path.join(
    os.path.dirname(upstream_tests.__file__), "contingent_pddl"
)


def corpus() -> dict[str, tuple[Any, bool]]:
    """Returns name -> (problem, solvable as the corpus marks it)."""
    import unified_planning.test.examples.multi_agent as multi_agent
    import unified_planning.test.examples.tamp as tamp

    cases = dict(get_example_problems())
    cases.update(multi_agent.get_example_problems())
    cases.update(tamp.get_example_problems())
    found = {name: (case.problem, bool(case.solvable)) for name, case in cases.items()}
    for folder in sorted(os.listdir(CONTINGENT_PDDL)):
        path = os.path.join(CONTINGENT_PDDL, folder)
        problem = PDDLReader().parse_problem(
            os.path.join(path, "domain.pddl"), os.path.join(path, "problem.pddl")
        )
        found[f"contingent_pddl/{folder}"] = (problem, True)
    return found


CORPUS = corpus()
SUPPORTED = sorted(
    name
    for name, (problem, _) in CORPUS.items()
    if isinstance(problem, up.model.Problem)
    and epicycle.up.EpicycleEngine.supports(problem.kind)
)


def solve_by_name(problem: Any) -> Any:
    with warnings.catch_warnings():
        # UP warns that it "cannot establish" whether a named engine solves the problem.
        warnings.simplefilter("ignore")
        with ups.OneshotPlanner(name="epicycle") as planner:
            return planner.solve(problem, timeout=60)


def test_the_corpus_has_problems_on_both_sides_of_the_kind() -> None:
    # The test below would pass vacuously if everything were refused or nothing were.
    assert len(CORPUS) >= 70
    assert len(SUPPORTED) >= 20, SUPPORTED
    assert {"basic", "robot_loader", "safe_road", "contingent_pddl/colorballs"} <= set(
        SUPPORTED
    )
    assert len(CORPUS) - len(SUPPORTED) >= 40


@pytest.mark.parametrize("name", sorted(CORPUS))
def test_every_corpus_problem_gets_a_right_status_by_name(name: str) -> None:
    problem, solvable = CORPUS[name]
    result = solve_by_name(problem)
    messages = [m.message for m in result.log_messages or []]
    if name not in SUPPORTED:
        assert result.status == Status.UNSUPPORTED_PROBLEM, (result.status, messages)
        assert result.plan is None
        assert any("not support" in m or "only" in m for m in messages), messages
        if isinstance(problem, up.model.Problem):
            missing = epicycle.up.engine.unsupported_features(problem)
            assert missing and all(any(f in m for m in messages) for f in missing)
        return
    if result.status == Status.UNSOLVABLE_PROVEN:
        assert not solvable, f"{name} is solvable in UP's corpus"
        return
    assert result.status == Status.SOLVED_SATISFICING, (result.status, messages)
    if isinstance(problem, up.model.ContingentProblem):
        assert isinstance(result.plan, ContingentPlan)
        assert epicycle.verify(result.native_task, result.native_plan).ok
        with ups.PlanValidator(name="epicycle") as validator:
            checked = validator.validate(problem, result.plan)
        assert checked.status.name == "VALID", checked.log_messages
    else:
        assert isinstance(result.plan, SequentialPlan)
        with ups.PlanValidator(name="sequential_plan_validator") as validator:
            assert validator.validate(problem, result.plan).status.name == "VALID"
