"""Every feature the engine declares in `supported_kind` is solved on a problem that has it.

Classical problems are validated by UP's own plan validator; the contingent one is run
with UP's simulator in both initial states. The last test checks that these problems,
together, have every declared feature.
"""

from __future__ import annotations

import warnings
from typing import Callable

import pytest

up = pytest.importorskip("unified_planning")
import epicycle.up
import unified_planning.shortcuts as ups
from unified_planning.engines import PlanGenerationResultStatus as Status
from epicycle.up._compat import ContingentProblem, SensingAction
from unified_planning.model import Problem
from unified_planning.plans import ContingentPlan, SequentialPlan

ups.get_environment().credits_stream = None
epicycle.up.register()


def typed_moves() -> Problem:
    """Hierarchical typing, equality and negative conditions."""
    Location = ups.UserType("Location")
    Vehicle = ups.UserType("Vehicle")
    Robot = ups.UserType("Robot", Vehicle)
    at = ups.Fluent("at", ups.BoolType(), v=Vehicle, l=Location)
    blocked = ups.Fluent("blocked", ups.BoolType(), l=Location)
    road = ups.Fluent("road", ups.BoolType(), a=Location, b=Location)
    move = ups.InstantaneousAction("move", v=Vehicle, a=Location, b=Location)
    move.add_precondition(at(move.v, move.a))
    move.add_precondition(road(move.a, move.b))
    move.add_precondition(ups.Not(ups.Equals(move.a, move.b)))
    move.add_precondition(ups.Not(blocked(move.b)))
    move.add_effect(at(move.v, move.a), False)
    move.add_effect(at(move.v, move.b), True)
    problem = Problem("typed_moves")
    for f in (at, blocked, road):
        problem.add_fluent(f, default_initial_value=False)
    problem.add_action(move)
    l1, l2, l3, l4 = (ups.Object(f"l{i}", Location) for i in range(1, 5))
    r1 = ups.Object("r1", Robot)
    problem.add_objects([l1, l2, l3, l4, r1])
    for a, b in [(l1, l2), (l2, l3), (l1, l4), (l4, l3), (l1, l1)]:
        problem.set_initial_value(road(a, b), True)
    problem.set_initial_value(blocked(l2), True)
    problem.set_initial_value(at(r1, l1), True)
    problem.add_goal(at(r1, l3))
    return problem


def quantified_conditions() -> Problem:
    """Disjunctive, existential and universal conditions."""
    Room = ups.UserType("Room")
    visited = ups.Fluent("visited", ups.BoolType(), r=Room)
    at = ups.Fluent("at", ups.BoolType(), r=Room)
    exit_room = ups.Fluent("exit_room", ups.BoolType(), r=Room)
    key = ups.Fluent("key")
    card = ups.Fluent("card")
    done = ups.Fluent("done")
    visit = ups.InstantaneousAction("visit", r=Room)
    visit.add_precondition(ups.Or(key, card))
    visit.add_effect(visited(visit.r), True)
    visit.add_effect(at(visit.r), True)
    leave = ups.InstantaneousAction("leave")
    r = ups.Variable("r", Room)
    leave.add_precondition(ups.Forall(visited(r), r))
    leave.add_precondition(ups.Exists(ups.And(at(r), exit_room(r)), r))
    leave.add_effect(done, True)
    problem = Problem("quantified_conditions")
    for f in (visited, at, exit_room, key, card, done):
        problem.add_fluent(f, default_initial_value=False)
    problem.add_actions([visit, leave])
    rooms = [ups.Object(f"room{i}", Room) for i in range(3)]
    problem.add_objects(rooms)
    problem.set_initial_value(card, True)
    problem.set_initial_value(exit_room(rooms[2]), True)
    problem.add_goal(done)
    return problem


def effects() -> Problem:
    """Conditional effects and universally quantified (forall) effects."""
    Tile = ups.UserType("Tile")
    painted = ups.Fluent("painted", ups.BoolType(), t=Tile)
    light = ups.Fluent("light")
    paint_all = ups.InstantaneousAction("paint_all")
    t = ups.Variable("t", Tile)
    paint_all.add_precondition(light)
    paint_all.add_effect(painted(t), True, forall=[t])
    toggle = ups.InstantaneousAction("toggle")
    toggle.add_effect(light, False, condition=light)
    toggle.add_effect(light, True, condition=ups.Not(light))
    problem = Problem("effects")
    problem.add_fluent(painted, default_initial_value=False)
    problem.add_fluent(light, default_initial_value=False)
    problem.add_actions([paint_all, toggle])
    problem.add_objects([ups.Object(f"t{i}", Tile) for i in range(3)])
    for tile in problem.all_objects:
        problem.add_goal(painted(tile))
    problem.add_goal(ups.Not(light))
    return problem


def assignments() -> Problem:
    """Boolean assignments of fluent values: `lamp := wired` (static) and
    `alarm := not lamp` (a fluent an action changes)."""
    wired = ups.Fluent("wired")
    lamp = ups.Fluent("lamp")
    alarm = ups.Fluent("alarm")
    sync = ups.InstantaneousAction("sync")
    sync.add_effect(lamp, wired)
    arm = ups.InstantaneousAction("arm")
    arm.add_precondition(lamp)
    arm.add_effect(alarm, ups.Not(lamp))
    finish = ups.InstantaneousAction("finish")
    finish.add_precondition(lamp)
    finish.add_precondition(ups.Not(alarm))
    done = ups.Fluent("done")
    finish.add_effect(done, True)
    problem = Problem("assignments")
    for f in (wired, lamp, alarm, done):
        problem.add_fluent(f, default_initial_value=False)
    problem.set_initial_value(wired, True)
    problem.set_initial_value(alarm, True)
    problem.add_actions([sync, arm, finish])
    problem.add_goal(done)
    return problem


def shortest() -> Problem:
    """A plan-length metric: any plan is valid, and the status says satisficing."""
    problem = Problem("shortest")
    step = ups.InstantaneousAction("step")
    here = ups.Fluent("here")
    problem.add_fluent(here, default_initial_value=False)
    step.add_effect(here, True)
    problem.add_action(step)
    problem.add_goal(here)
    problem.add_quality_metric(ups.MinimizeSequentialPlanLength())
    return problem


def sensed_toggle() -> ContingentProblem:
    """Conditional effects in a contingent problem: sense, then toggle if needed."""
    lamp_on = ups.Fluent("lamp_on")
    problem = ContingentProblem("sensed_toggle")
    problem.add_fluent(lamp_on, default_initial_value=False)
    look = SensingAction("look")
    look.add_observed_fluent(lamp_on())
    toggle = ups.InstantaneousAction("toggle")
    toggle.add_effect(lamp_on, False, condition=lamp_on)
    toggle.add_effect(lamp_on, True, condition=ups.Not(lamp_on))
    problem.add_actions([look, toggle])
    problem.add_unknown_initial_constraint(lamp_on())
    problem.add_goal(lamp_on)
    return problem


CLASSICAL: dict[str, Callable[[], Problem]] = {
    "typed_moves": typed_moves,
    "quantified_conditions": quantified_conditions,
    "effects": effects,
    "assignments": assignments,
    "shortest": shortest,
}

EXPECTED_FEATURES = {
    "typed_moves": {"HIERARCHICAL_TYPING", "EQUALITIES", "NEGATIVE_CONDITIONS"},
    "quantified_conditions": {
        "DISJUNCTIVE_CONDITIONS",
        "EXISTENTIAL_CONDITIONS",
        "UNIVERSAL_CONDITIONS",
    },
    "effects": {"CONDITIONAL_EFFECTS", "FORALL_EFFECTS"},
    "assignments": {"FLUENTS_IN_BOOLEAN_ASSIGNMENTS"},
    "shortest": {"PLAN_LENGTH"},
}


@pytest.mark.parametrize("name", sorted(CLASSICAL))
def test_classical_feature_problem_solves_and_validates(name: str) -> None:
    problem = CLASSICAL[name]()
    assert EXPECTED_FEATURES[name] <= set(problem.kind.features), problem.kind.features
    with ups.OneshotPlanner(problem_kind=problem.kind) as planner:
        assert planner.name == "epicycle"
        result = planner.solve(problem)
    assert result.status == Status.SOLVED_SATISFICING, result.log_messages
    assert isinstance(result.plan, SequentialPlan)
    with ups.PlanValidator(name="sequential_plan_validator") as validator:
        assert validator.validate(problem, result.plan)


def test_conditional_effects_after_sensing_reach_the_goal_in_both_worlds() -> None:
    problem = sensed_toggle()
    assert "CONDITIONAL_EFFECTS" in problem.kind.features
    with ups.OneshotPlanner(problem_kind=problem.kind) as planner:
        result = planner.solve(problem)
    assert result.status == Status.SOLVED_SATISFICING
    assert isinstance(result.plan, ContingentPlan)
    lamp_on = problem.fluent("lamp_on")()
    for value in (False, True):
        world = problem.clone()
        world.set_initial_value(lamp_on, value)
        with warnings.catch_warnings():
            warnings.simplefilter("ignore")
            sim = ups.SequentialSimulator(problem=world, name="sequential_simulator")
        state = sim.get_initial_state()
        node = result.plan.root_node
        trace: list[str] = []
        while node is not None:
            assert sim.is_applicable(state, node.action_instance)
            state = sim.apply(state, node.action_instance)
            trace.append(str(node.action_instance))
            matching = [
                c
                for obs, c in node.children
                if all(state.get_value(f) == v for f, v in obs.items())
            ]
            node = matching[0] if matching else None
        assert sim.is_goal(state), (value, trace)
        assert trace[0] == "look"
        assert ("toggle" in trace) == (not value)


def test_the_feature_problems_cover_every_declared_feature() -> None:
    from up_problems import errand, lamp

    covered = set()
    for make in [*CLASSICAL.values(), sensed_toggle, errand, lamp]:
        covered |= set(make().kind.features)
    declared = set(epicycle.up.EpicycleEngine.supported_kind().features)
    assert declared <= covered, declared - covered
