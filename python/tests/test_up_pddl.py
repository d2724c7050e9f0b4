"""The Unified Planning engine on problems read with UP's PDDL reader, on plans with loops, and
with its parameters (plans checked by simulation, up_problems.py)."""

from __future__ import annotations

import json
import warnings
from pathlib import Path

import pytest

up = pytest.importorskip("unified_planning")
import epicycle.up
import unified_planning.shortcuts as ups
from epicycle.up import _translate
from unified_planning.engines import PlanGenerationResultStatus as Status
from unified_planning.io import PDDLReader
from epicycle.up._compat import ContingentProblem
from unified_planning.plans import ContingentPlan, SequentialPlan
from up_problems import (
    GRIPPER_DOMAIN,
    GRIPPER_PROBLEM,
    BENCHMARKS,
    CONTINGENT,
    assert_plan_solves_every_world,
    errand,
    execute,
    lamp,
    uncertain_atoms,
    worlds,
)

ups.get_environment().credits_stream = None
epicycle.up.register()


# --- problems read with UP's PDDL reader --------------------------------------------------


def validate(problem, plan):
    with ups.PlanValidator(name="sequential_plan_validator") as validator:
        return validator.validate(problem, plan)


def test_classical_problem_read_with_pddl_reader_solves_and_validates():
    problem = PDDLReader().parse_problem_string(GRIPPER_DOMAIN, GRIPPER_PROBLEM)
    with ups.OneshotPlanner(name="epicycle") as planner:
        result = planner.solve(problem)
    assert result.status == Status.SOLVED_SATISFICING
    assert isinstance(result.plan, SequentialPlan)
    assert len(result.plan.actions) >= 7
    assert validate(problem, result.plan)


def test_upstream_depot_pddl_solves_and_validates():
    import unified_planning.test.pddl as upstream

    folder = Path(upstream.__file__).parent / "depot"
    problem = PDDLReader().parse_problem(
        str(folder / "domain.pddl"), str(folder / "problem.pddl")
    )
    with ups.OneshotPlanner(problem_kind=problem.kind) as planner:
        result = planner.solve(problem, timeout=60)
    assert result.status == Status.SOLVED_SATISFICING
    assert validate(problem, result.plan)


@pytest.mark.parametrize(
    "folder, domain, problem_file, worlds_expected",
    [
        ("doors/clg-kreplanner/doors5", "d.pddl", "p.pddl", 25),
        ("ebtcs/clg-kreplanner/ebtcs-10", "d.pddl", "p.pddl", None),
        ("unix/clg-kreplanner/unix1", "d.pddl", "p.pddl", None),
    ],
)
def test_benchmark_contingent_problem_read_with_pddl_reader_solves(
    folder, domain, problem_file, worlds_expected
):
    path = CONTINGENT / folder
    assert path.exists(), f"benchmarks not found at {BENCHMARKS}"
    problem = epicycle.up.read_contingent(str(path / domain), str(path / problem_file))
    assert isinstance(problem, ContingentProblem)
    with ups.OneshotPlanner(problem_kind=problem.kind) as planner:
        assert planner.name == "epicycle"
        result = planner.solve(problem, timeout=60)
    assert result.status == Status.SOLVED_SATISFICING, result.log_messages
    assert isinstance(result.plan, ContingentPlan)
    assert epicycle.verify(result.native_task, result.native_plan).ok
    assert str(result.plan).startswith(
        "ContingentPlan:"
    )  # UP's own walk over the shared nodes
    if len(uncertain_atoms(problem)) <= 16:
        count = assert_plan_solves_every_world(problem, result.plan)
        if worlds_expected is not None:
            assert count == worlds_expected


# --- cyclic plans -------------------------------------------------------------------------


def test_a_plan_with_a_loop_is_reported_and_walked_by_the_policy():
    """UP 1.3.0 models cannot make epicycle loop (no oneof effects, no non-inertial
    fluents), so the loop comes from a plan graph in epicycle's JSON format: the robot
    senses the front door until it is open, as the office example does."""
    problem = errand()
    translation = _translate.translate(problem)
    plan = {
        "format": "epicycle-plan/1",
        "task": "errand",
        "guarantee": "strong-cyclic",
        "initial": 0,
        "nodes": [
            {
                "id": 0,
                "known": ["(at hall)"],
                "actions": ["(sense_door front hall)"],
                "goal": False,
                "edges": [
                    {"to": 0, "observed": ["(not (opened front))"]},
                    {"to": 1, "observed": ["(opened front)"]},
                ],
            },
            {
                "id": 1,
                "known": ["(at hall)", "(opened front)"],
                "actions": ["(go front hall street)"],
                "goal": False,
                "edges": [{"to": 2, "observed": []}],
            },
            {
                "id": 2,
                "known": ["(at street)"],
                "actions": [],
                "goal": True,
                "edges": [],
            },
        ],
    }

    class Native:
        guarantee = "strong-cyclic"

        def to_json(self):
            return json.dumps(plan)

    engine = epicycle.up.EpicycleEngine()
    result = engine._with_plan(problem, Native(), translation, [], {})
    assert result.status == Status.SOLVED_SATISFICING
    assert result.plan is None
    assert any("loop" in m.message for m in result.log_messages)
    assert (
        json.loads(result.metrics["epicycle_plan_json"])["guarantee"] == "strong-cyclic"
    )

    policy = result.policy
    em = problem.environment.expression_manager
    opened_front = problem.fluent("opened")(problem.object("front"))
    assert str(policy.get_action()) == "sense_door(front, hall)"
    policy.update({opened_front: em.FALSE()})
    assert policy.node == 0
    policy.update({opened_front: em.TRUE()})
    assert str(policy.get_action()) == "go(front, hall, street)"
    policy.update({})
    assert policy.is_goal()
    with pytest.raises(up.exceptions.UPUsageError):
        policy.get_action()
    policy.reset()
    with pytest.raises(up.exceptions.UPUsageError):
        policy.update({})  # the observation does not decide between the two branches


# --- parameters ---------------------------------------------------------------------------


@pytest.mark.parametrize("guarantee", ["strong", "strong-cyclic", "weak"])
def test_guarantee_parameter_reaches_the_planner(guarantee):
    problem = errand()
    with ups.OneshotPlanner(
        name="epicycle", params={"guarantee": guarantee}
    ) as planner:
        result = planner.solve(problem)
    assert result.status == Status.SOLVED_SATISFICING
    assert isinstance(result.plan, ContingentPlan)
    assert epicycle.verify(result.native_task, result.native_plan).ok
    if (
        result.metrics["guarantee"] == "weak"
    ):  # the weak search may also find a strong plan
        assert guarantee == "weak"
        assert any("weak plan" in m.message for m in result.log_messages)
        # A weak plan reaches the goal in at least one initial state.
        reached = 0
        for world in worlds(problem):
            try:
                execute(problem, result.plan, world)
                reached += 1
            except AssertionError:
                pass
        assert reached >= 1
    else:
        assert assert_plan_solves_every_world(problem, result.plan) == 4


def test_unknown_parameters_are_refused():
    with pytest.raises(up.exceptions.UPValueError):
        epicycle.up.EpicycleEngine(guarantee="sometimes")
    with pytest.raises(up.exceptions.UPValueError):
        epicycle.up.EpicycleEngine(heuristic_weight=2)


def test_a_weak_plan_keeps_only_its_branches():
    """A weak plan graph (one observation has no edge) becomes a ContingentPlan with the
    other branch only, and says so in the log."""
    problem = errand()
    translation = _translate.translate(problem)
    plan = {
        "format": "epicycle-plan/1",
        "task": "errand",
        "guarantee": "weak",
        "initial": 0,
        "nodes": [
            {
                "id": 0,
                "known": ["(at hall)", "(not (raining))"],
                "actions": ["(sense_door front hall)"],
                "goal": False,
                "edges": [{"to": 1, "observed": ["(opened front)"]}],
            },
            {
                "id": 1,
                "known": ["(at hall)", "(opened front)", "(not (raining))"],
                "actions": ["(go front hall street)"],
                "goal": False,
                "edges": [{"to": 2, "observed": []}],
            },
            {
                "id": 2,
                "known": ["(at street)"],
                "actions": [],
                "goal": True,
                "edges": [],
            },
        ],
    }

    class Native:
        def to_json(self):
            return json.dumps(plan)

    result = epicycle.up.EpicycleEngine()._with_plan(
        problem, Native(), translation, [], {}
    )
    assert result.status == Status.SOLVED_SATISFICING
    assert any("weak plan" in m.message for m in result.log_messages)
    root = result.plan.root_node
    assert str(root.action_instance) == "sense_door(front, hall)"
    ((observation, child),) = root.children
    opened_front = problem.fluent("opened")(problem.object("front"))
    assert observation == {opened_front: problem.environment.expression_manager.TRUE()}
    assert str(child.action_instance) == "go(front, hall, street)"
    assert child.children == []


def test_an_unexpected_failure_is_an_internal_error_not_an_exception(monkeypatch):
    def broken(*args, **kwargs):
        raise RuntimeError("a bug in the translation")

    monkeypatch.setattr(_translate, "translate", broken)
    with ups.OneshotPlanner(name="epicycle") as planner:
        result = planner.solve(errand())
    assert result.status == Status.INTERNAL_ERROR
    assert any("a bug in the translation" in m.message for m in result.log_messages)


def test_a_problem_outside_the_kind_asked_by_name_is_refused_with_its_features():
    """By name UP only warns about the kind; the engine itself refuses (it solved this
    problem with the action costs dropped before)."""
    problem = ups.Problem("costly")
    x = ups.Fluent("x")
    problem.add_fluent(x, default_initial_value=False)
    make = ups.InstantaneousAction("make")
    make.add_effect(x, True)
    problem.add_action(make)
    problem.add_goal(x)
    problem.add_quality_metric(ups.MinimizeActionCosts({make: 2}))
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        with ups.OneshotPlanner(name="epicycle") as planner:
            result = planner.solve(problem)
    assert result.status == Status.UNSUPPORTED_PROBLEM
    assert result.plan is None
    assert any("ACTIONS_COST" in m.message for m in result.log_messages)


def test_the_documented_one_line_registration_and_credits():
    import io

    environment = up.environment.Environment()
    stream = io.StringIO()
    environment.credits_stream = stream
    environment.factory.add_engine("epicycle", "epicycle.up", "EpicycleEngine")
    with environment.factory.OneshotPlanner(name="epicycle") as planner:
        result = planner.solve(lamp())
    assert result.status == Status.SOLVED_SATISFICING
    credits = epicycle.up.EpicycleEngine.get_credits()
    assert credits.name == "epicycle" and credits.license == "MIT OR Apache-2.0"
    printed = stream.getvalue()
    assert "Engine name: epicycle" in printed and credits.short_description in printed
