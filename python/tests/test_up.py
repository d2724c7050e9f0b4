"""The Unified Planning engine: found by the factory, contingent plans checked by simulation
(up_problems.py: every plan is executed with UP's simulator in every initial world)."""

from __future__ import annotations

import pytest

up = pytest.importorskip("unified_planning")
import epicycle.up
import unified_planning.shortcuts as ups
from epicycle.up import _translate
from unified_planning.engines import PlanGenerationResultStatus as Status
from epicycle.up._compat import ContingentProblem, SensingAction
from unified_planning.plans import ContingentPlan
from up_problems import (
    BENCHMARKS,
    CONTINGENT,
    assert_plan_solves_every_world,
    diagnosis,
    errand,
    lamp,
    simulator,
    worlds,
)

ups.get_environment().credits_stream = None
epicycle.up.register()


# --- the engine ---------------------------------------------------------------------------


def test_oneshot_planner_finds_the_engine_by_problem_kind():
    problem = errand()
    assert "CONTINGENT" in problem.kind.features
    with ups.OneshotPlanner(problem_kind=problem.kind) as planner:
        assert planner.name == "epicycle"
        assert isinstance(planner, epicycle.up.EpicycleEngine)


def test_register_is_idempotent_and_names_the_engine():
    epicycle.up.register()
    epicycle.up.register()
    factory = ups.get_environment().factory
    assert factory.engines.count("epicycle") == 1
    assert factory.engine("epicycle") is epicycle.up.EpicycleEngine


def test_up_ini_registers_the_engine_in_a_fresh_environment(tmp_path):
    config = tmp_path / "up.ini"
    config.write_text(
        "[engine epicycle]\nmodule_name: epicycle.up\nclass_name: EpicycleEngine\n"
    )
    environment = up.environment.Environment()
    environment.credits_stream = None
    environment.factory.configure_from_file(str(config))
    assert environment.factory.engine("epicycle") is epicycle.up.EpicycleEngine


def test_supported_kind_covers_the_hand_built_problems_and_not_numbers():
    kind = epicycle.up.EpicycleEngine.supported_kind()
    assert epicycle.up.EpicycleEngine.supports(errand().kind)
    assert epicycle.up.EpicycleEngine.supports(lamp().kind)
    for feature in (
        "CONTINGENT",
        "ACTION_BASED",
        "UNDEFINED_INITIAL_SYMBOLIC",
        "CONDITIONAL_EFFECTS",
    ):
        assert feature in kind.features
    for feature in (
        "INT_FLUENTS",
        "REAL_FLUENTS",
        "CONTINUOUS_TIME",
        "ACTIONS_COST",
        "HIERARCHICAL",
    ):
        assert feature not in kind.features


def test_errand_contingent_plan_branches_on_both_sensed_fluents():
    problem = errand()
    with ups.OneshotPlanner(problem_kind=problem.kind) as planner:
        result = planner.solve(problem)
    assert result.status == Status.SOLVED_SATISFICING
    assert isinstance(result.plan, ContingentPlan)
    assert result.metrics["guarantee"] == "strong"
    # The verifier is the oracle for the native plan the UP plan was read from.
    assert epicycle.verify(result.native_task, result.native_plan).ok

    # Every sensing node branches on exactly the fluent its action observes, and on both
    # values when the fluent was unknown there; here every sensing node senses an unknown.
    sensing_nodes = 0
    stack = [result.plan.root_node]
    seen = set()
    while stack:
        node = stack.pop()
        if id(node) in seen:
            continue
        seen.add(id(node))
        action = node.action_instance
        if isinstance(action.action, SensingAction):
            sensing_nodes += 1
            observed = {
                problem.environment.substituter.substitute(
                    f,
                    dict(
                        zip(
                            (ups.ParameterExp(p) for p in action.action.parameters),
                            action.actual_parameters,
                        )
                    ),
                )
                for f in action.action.observed_fluents
            }
            keys = [set(obs) for obs, _ in node.children]
            assert all(k == observed for k in keys), (action, keys, observed)
            values = {
                next(iter(obs.values())).bool_constant_value()
                for obs, _ in node.children
            }
            assert len(node.children) <= 2 and values <= {True, False}
        else:
            assert len(node.children) <= 1
            assert all(obs == {} for obs, _ in node.children)
        stack.extend(child for _, child in node.children)
    assert sensing_nodes >= 2  # the weather and at least one door

    assert assert_plan_solves_every_world(problem, result.plan) == 4


def test_undefined_initial_value_is_unknown_and_sensed():
    problem = lamp()
    assert "UNDEFINED_INITIAL_SYMBOLIC" in problem.kind.features
    translation = _translate.translate(problem)
    assert "(unknown (lamp_on))" in translation.problem_text
    with ups.OneshotPlanner(problem_kind=problem.kind) as planner:
        result = planner.solve(problem)
    assert result.status == Status.SOLVED_SATISFICING
    root = result.plan.root_node
    assert root.action_instance.action.name == "look"
    # lamp on: the plan ends after looking; lamp off: one branch, switching it on.
    assert len(root.children) == 1
    ((observation, child),) = root.children
    assert [v.is_false() for v in observation.values()] == [True]
    assert child.action_instance.action.name == "switch_on"
    assert assert_plan_solves_every_world(problem, result.plan) == 2


def test_policy_walks_the_plan_in_every_world():
    problem = errand()
    with ups.OneshotPlanner(name="epicycle") as planner:
        result = planner.solve(problem)
    for world in worlds(problem):
        policy = result.policy
        policy.reset()
        with simulator(problem, world) as sim:
            state = sim.get_initial_state()
            for _ in range(50):
                if policy.is_goal():
                    break
                action = policy.get_action()
                state = sim.apply(state, action)
                observed = {}
                if isinstance(action.action, SensingAction):
                    mapping = dict(
                        zip(
                            (ups.ParameterExp(p) for p in action.action.parameters),
                            action.actual_parameters,
                        )
                    )
                    for f in action.action.observed_fluents:
                        ground = problem.environment.substituter.substitute(f, mapping)
                        observed[ground] = state.get_value(ground)
                policy.update(observed)
            assert policy.is_goal()
            assert sim.is_goal(state)


def test_translation_writes_observe_oneof_and_unknown():
    translation = _translate.translate(errand())
    assert ":observe (and (opened ?d))" in translation.domain_text
    assert ":observe (and (raining))" in translation.domain_text
    assert "(oneof (opened front) (opened back))" in translation.problem_text
    assert "(unknown (raining))" in translation.problem_text
    assert translation.uncertain


def test_names_are_mapped_back_through_pddl_renaming():
    """Upper-case names, two objects whose PDDL names collide, and a constrained atom that
    was also given an initial value (it is unknown: its fact is dropped)."""
    Door = ups.UserType("Door")
    Open = ups.Fluent("Open", ups.BoolType(), d=Door)
    Out = ups.Fluent("Out")
    problem = ContingentProblem(
        "Case Test", initial_defaults={ups.BoolType(): ups.FALSE()}
    )
    problem.add_fluent(Open)
    problem.add_fluent(Out)
    upper, lower = ups.Object("FrontDoor", Door), ups.Object("frontdoor", Door)
    problem.add_objects([upper, lower])
    look = SensingAction("Look", d=Door)
    look.add_observed_fluent(Open(look.d))
    cross = ups.InstantaneousAction("Cross", d=Door)
    cross.add_precondition(Open(cross.d))
    cross.add_effect(Out, True)
    problem.add_actions([look, cross])
    problem.set_initial_value(Open(upper), True)
    problem.add_oneof_initial_constraint([Open(upper), Open(lower)])
    problem.add_goal(Out)

    translation = _translate.translate(problem)
    init = translation.problem_text[translation.problem_text.index("(:init") :]
    assert "(oneof " in init and init.count("(open ") == 2  # only inside the oneof
    with ups.OneshotPlanner(problem_kind=problem.kind) as planner:
        result = planner.solve(problem)
    assert result.status == Status.SOLVED_SATISFICING
    crossed = set()
    stack = [result.plan.root_node]
    while stack:
        node = stack.pop()
        if node.action_instance.action is cross:
            crossed.add(node.action_instance.actual_parameters[0].object())
        stack.extend(child for _, child in node.children)
    assert crossed == {upper, lower}
    assert assert_plan_solves_every_world(problem, result.plan) == 2


def test_or_constraint_is_written_and_respected():
    problem = errand()
    # Replace the door oneof by an "at least one" constraint: both may be open.
    problem._oneof_initial_constraints.clear()
    opened = problem.fluent("opened")
    front, back = problem.object("front"), problem.object("back")
    problem.add_or_initial_constraint([opened(front), opened(back)])
    translation = _translate.translate(problem)
    assert "(or (opened front) (opened back))" in translation.problem_text
    with ups.OneshotPlanner(name="epicycle") as planner:
        result = planner.solve(problem)
    assert result.status == Status.SOLVED_SATISFICING
    assert (
        assert_plan_solves_every_world(problem, result.plan) == 6
    )  # 3 door states x 2


def test_a_problem_needing_reasoning_by_cases_is_solved_in_every_world():
    problem = diagnosis()
    with ups.OneshotPlanner(name="epicycle") as planner:
        result = planner.solve(problem)
    assert result.status == Status.SOLVED_SATISFICING, result.log_messages
    assert result.native_plan.reasoning == "cases"
    assert epicycle.verify(result.native_task, result.native_plan).ok
    assert assert_plan_solves_every_world(problem, result.plan) == 3


def test_unsolvable_contingent_problem_is_a_status_not_an_exception():
    problem = errand()
    # Without sensing the door cannot be known open: no plan.
    blind = ContingentProblem("blind", initial_defaults={ups.BoolType(): ups.FALSE()})
    for f in problem.fluents:
        blind.add_fluent(f)
    blind.add_objects(problem.all_objects)
    blind.add_actions([a for a in problem.actions if not isinstance(a, SensingAction)])
    for k, v in problem.explicit_initial_values.items():
        blind.set_initial_value(k, v)
    for c in problem.oneof_constraints:
        blind.add_oneof_initial_constraint(c)
    for g in problem.goals:
        blind.add_goal(g)
    with ups.OneshotPlanner(name="epicycle") as planner:
        result = planner.solve(blind)
    # Proven by cases: in none of the four initial worlds can the robot know a door is open.
    assert result.status == Status.UNSOLVABLE_PROVEN
    assert result.plan is None


def test_contradictory_initial_constraints_are_proven_unsolvable():
    problem = errand()
    opened = problem.fluent("opened")
    # oneof(front, back) with neither open: no initial state at all (epicycle's E0302).
    problem.add_or_initial_constraint([ups.Not(opened(problem.object("front")))])
    problem.add_or_initial_constraint([ups.Not(opened(problem.object("back")))])
    with ups.OneshotPlanner(name="epicycle") as planner:
        result = planner.solve(problem)
    assert result.status == Status.UNSOLVABLE_PROVEN
    assert any("no initial state" in m.message for m in result.log_messages)


def test_unsolvable_classical_problem_is_proven():
    x = ups.Fluent("x")
    y = ups.Fluent("y")
    problem = ups.Problem("stuck")
    problem.add_fluent(x, default_initial_value=False)
    problem.add_fluent(y, default_initial_value=False)
    make_y = ups.InstantaneousAction("make_y")
    make_y.add_precondition(x)
    make_y.add_effect(y, True)
    problem.add_action(make_y)
    problem.add_goal(y)
    with ups.OneshotPlanner(name="epicycle") as planner:
        result = planner.solve(problem)
    assert result.status == Status.UNSOLVABLE_PROVEN
    assert result.plan is None


def test_timeout_is_a_status():
    path = CONTINGENT / "ebtcs" / "clg-kreplanner" / "ebtcs-70"
    assert path.exists(), f"benchmarks not found at {BENCHMARKS}"
    problem = epicycle.up.read_contingent(str(path / "d.pddl"), str(path / "p.pddl"))
    with ups.OneshotPlanner(name="epicycle") as planner:
        result = planner.solve(problem, timeout=0.0)
    # A zero time limit stops the search before its first expansion.
    assert result.status == Status.TIMEOUT
    assert result.plan is None


def test_unsupported_numeric_problem_is_refused_by_kind():
    counter = ups.Fluent("n", ups.IntType(0, 5))
    problem = ups.Problem("numbers")
    problem.add_fluent(counter, default_initial_value=0)
    problem.add_goal(ups.Equals(counter, 3))
    assert not epicycle.up.EpicycleEngine.supports(problem.kind)
    with pytest.raises(up.exceptions.UPNoSuitableEngineAvailableException):
        ups.OneshotPlanner(problem_kind=problem.kind)
