"""`PlanValidator(name="epicycle")`: a plan is run in every initial world of the problem.

The oracles are independent of the engine: UP's own `sequential_plan_validator` and the
corpus's own valid and invalid plans for classical problems, and test_up's world-by-world
simulation with UP's simulator for contingent ones.
"""

from __future__ import annotations

import warnings

import pytest

up = pytest.importorskip("unified_planning")
import epicycle.up
import unified_planning.shortcuts as ups
from epicycle.up._compat import ContingentProblem, SensingAction
from up_problems import GRIPPER_DOMAIN, GRIPPER_PROBLEM, diagnosis, errand, execute, lamp, worlds
from unified_planning.engines import FailedValidationReason
from unified_planning.engines import ValidationResultStatus as Valid
from unified_planning.io import PDDLReader
from unified_planning.plans import (
    ActionInstance,
    ContingentPlan,
    ContingentPlanNode,
    PlanKind,
    SequentialPlan,
)
from unified_planning.test.examples import get_example_problems

ups.get_environment().credits_stream = None
epicycle.up.register()


def solve(problem):
    with ups.OneshotPlanner(name="epicycle") as planner:
        result = planner.solve(problem)
    assert result.plan is not None
    return result.plan


def validate(problem, plan):
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")  # UP: "cannot establish whether …" by name
        with ups.PlanValidator(name="epicycle") as validator:
            return validator.validate(problem, plan)


def messages(result) -> str:
    return " | ".join(m.message for m in result.log_messages or [])


def copy_tree(node: ContingentPlanNode, drop=None, replace=None) -> ContingentPlanNode:
    """Copies a plan tree; `drop` is a node left out (with what follows it), `replace` maps a
    node to the action instance it gets instead."""
    replace = replace or {}
    copy = ContingentPlanNode(replace.get(id(node), node.action_instance))
    for observation, child in node.children:
        if child is not drop:
            copy.add_child(observation, copy_tree(child, drop, replace))
    return copy


def nodes_of(plan: ContingentPlan) -> list[ContingentPlanNode]:
    found, stack, seen = [], [plan.root_node], set()
    while stack:
        node = stack.pop()
        if id(node) not in seen:
            seen.add(id(node))
            found.append(node)
            stack.extend(child for _, child in node.children)
    return found


def runs_in_every_world(problem, plan) -> bool:
    """test_up's simulation with UP's sequential simulator: the independent oracle."""
    try:
        for world in worlds(problem):
            execute(problem, plan, world)
    except AssertionError:
        return False
    return True


def test_the_factory_finds_the_validator_by_name_and_by_plan_kind():
    with ups.PlanValidator(name="epicycle") as validator:
        assert isinstance(validator, epicycle.up.EpicycleEngine)
    problem = errand()
    with ups.PlanValidator(
        problem_kind=problem.kind, plan_kind=PlanKind.CONTINGENT_PLAN
    ) as validator:
        assert validator.name == "epicycle"


@pytest.mark.parametrize("make", [errand, lamp, diagnosis])
def test_a_contingent_plan_is_valid_and_a_mutated_one_is_not(make):
    problem = make()
    plan = solve(problem)
    result = validate(problem, plan)
    assert result.status == Valid.VALID, messages(result)

    # Cut the plan short at its deepest last step: some world no longer reaches the goal.
    leaves = [n for n in nodes_of(plan) if not n.children]
    parents = [n for n in nodes_of(plan) if any(c in leaves for _, c in n.children)]
    parent = parents[0]
    leaf = next(c for _, c in parent.children if c in leaves)
    mutated = ContingentPlan(copy_tree(plan.root_node, drop=leaf), problem.environment)
    assert not runs_in_every_world(problem, mutated)
    result = validate(problem, mutated)
    assert result.status == Valid.INVALID
    assert result.reason == FailedValidationReason.UNSATISFIED_GOALS
    text = messages(result)
    assert "in the initial world {" in text and "after step" in text, text
    assert str(parent.action_instance) in text


def test_every_cut_of_the_errand_plan_agrees_with_the_simulation():
    problem = errand()
    plan = solve(problem)
    checked = 0
    for node in nodes_of(plan):
        if node is plan.root_node:
            continue
        mutated = ContingentPlan(copy_tree(plan.root_node, drop=node), problem.environment)
        expected = runs_in_every_world(problem, mutated)
        assert bool(validate(problem, mutated)) == expected, str(mutated)
        checked += 1
    assert checked >= 4


def test_an_inapplicable_action_is_named_with_its_world_and_step():
    problem = errand()
    plan = solve(problem)
    go = problem.action("go")
    street, hall = problem.object("street"), problem.object("hall")
    front = problem.object("front")
    target = next(n for n in nodes_of(plan) if n.action_instance.action is go)
    # From the street back to the hall: the robot is never in the street there.
    wrong = ActionInstance(go, (front, street, hall))
    mutated = ContingentPlan(
        copy_tree(plan.root_node, replace={id(target): wrong}), problem.environment
    )
    result = validate(problem, mutated)
    assert result.status == Valid.INVALID
    assert result.reason == FailedValidationReason.INAPPLICABLE_ACTION
    assert str(result.inapplicable_action) == str(wrong)
    text = messages(result)
    assert "go(front, street, hall)" in text and "step" in text, text


def test_a_branch_on_a_fluent_the_action_does_not_observe_is_invalid():
    problem = errand()
    em = problem.environment.expression_manager
    raining = problem.fluent("raining")()
    take = problem.action("take_umbrella")
    sense = problem.action("sense_door")
    root = ContingentPlanNode(ActionInstance(sense, (problem.object("front"), problem.object("hall"))))
    root.add_child({raining: em.TRUE()}, ContingentPlanNode(ActionInstance(take)))
    result = validate(problem, ContingentPlan(root, problem.environment))
    assert result.status == Valid.INVALID
    assert "does not observe" in messages(result)


def test_a_sequential_plan_agrees_with_ups_validator():
    problem = PDDLReader().parse_problem_string(GRIPPER_DOMAIN, GRIPPER_PROBLEM)
    plan = solve(problem)
    assert validate(problem, plan).status == Valid.VALID
    for cut in range(len(plan.actions)):
        mutated = SequentialPlan(plan.actions[:cut] + plan.actions[cut + 1 :])
        with ups.PlanValidator(name="sequential_plan_validator") as theirs:
            expected = theirs.validate(problem, mutated).status
        assert validate(problem, mutated).status == expected, cut


def test_the_corpus_plans_get_the_corpus_verdict():
    """UP's corpus ships valid and invalid plans; epicycle agrees on every supported one."""
    checked = 0
    for name, case in sorted(get_example_problems().items()):
        problem = case.problem
        if not isinstance(problem, up.model.Problem):
            continue
        if not epicycle.up.EpicycleEngine.supports(problem.kind):
            continue
        for plan in case.valid_plans:
            if epicycle.up.EpicycleEngine.supports_plan(plan.kind):
                assert validate(problem, plan).status == Valid.VALID, name
                checked += 1
        for plan in case.invalid_plans:
            if epicycle.up.EpicycleEngine.supports_plan(plan.kind):
                assert validate(problem, plan).status == Valid.INVALID, name
                checked += 1
    assert checked >= 20


def test_a_problem_outside_the_kind_is_unknown():
    case = get_example_problems()["basic_with_costs"]
    result = validate(case.problem, case.valid_plans[0])
    assert result.status == Valid.UNKNOWN
    assert "ACTIONS_COST" in messages(result)


def test_an_observed_fluent_the_grounder_evaluated_away_keeps_its_initial_value():
    """`white` never changes, so the ground task has no such fluent: the branch for its
    initial value is the one every world takes, the other is never taken."""
    white, done = ups.Fluent("white"), ups.Fluent("done")
    problem = ContingentProblem("static", initial_defaults={ups.BoolType(): ups.FALSE()})
    problem.add_fluent(white)
    problem.add_fluent(done)
    problem.set_initial_value(white, True)
    look = SensingAction("look")
    look.add_observed_fluent(white())
    finish = ups.InstantaneousAction("finish")
    finish.add_effect(done, True)
    problem.add_actions([look, finish])
    problem.add_goal(done)
    em = problem.environment.expression_manager

    def plan(value: bool) -> ContingentPlan:
        root = ContingentPlanNode(ActionInstance(look))
        root.add_child({white(): em.Bool(value)}, ContingentPlanNode(ActionInstance(finish)))
        return ContingentPlan(root, problem.environment)

    assert validate(problem, plan(True)).status == Valid.VALID
    result = validate(problem, plan(False))
    assert result.status == Valid.INVALID
    assert "after step 1 (look)" in messages(result)


def test_every_one_action_cut_of_the_corpus_plans_agrees_with_ups_validator():
    checked = 0
    for name, case in sorted(get_example_problems().items()):
        problem = case.problem
        if not isinstance(problem, up.model.Problem) or isinstance(
            problem, ContingentProblem
        ):
            continue
        if not epicycle.up.EpicycleEngine.supports(problem.kind):
            continue
        actions = solve(problem).actions
        for cut in range(len(actions)):
            mutated = SequentialPlan(actions[:cut] + actions[cut + 1 :])
            with warnings.catch_warnings():
                warnings.simplefilter("ignore")
                with ups.PlanValidator(name="sequential_plan_validator") as theirs:
                    expected = theirs.validate(problem, mutated).status
            assert validate(problem, mutated).status == expected, (name, cut)
            checked += 1
    assert checked >= 40, checked
