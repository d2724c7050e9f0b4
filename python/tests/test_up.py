"""The Unified Planning engine: found by the factory, contingent plans checked by simulation.

Every ContingentPlan here is executed with UP's own sequential simulator from every initial
state consistent with the problem's initial constraints: each action must be applicable,
each sensing node must have exactly the branch the world's observation selects (or none
when that branch ends the plan), and the state where the plan ends must satisfy the goal.
"""

from __future__ import annotations

import itertools
import json
import os
import warnings
from collections.abc import Iterator
from pathlib import Path

import pytest

up = pytest.importorskip("unified_planning")
import epicycle.up
import unified_planning.shortcuts as ups
from epicycle.up import _translate
from unified_planning.engines import PlanGenerationResultStatus as Status
from unified_planning.io import PDDLReader
from epicycle.up._compat import ContingentProblem, SensingAction
from unified_planning.model import FNode
from unified_planning.plans import ContingentPlan, SequentialPlan

ups.get_environment().credits_stream = None
epicycle.up.register()

REPO = Path(__file__).resolve().parents[2]
# The reference instances vendored as plain files (benchmarks/suites/SOURCES.md).
BENCHMARKS = Path(
    os.environ.get("EPICYCLE_BENCHMARKS", REPO / "benchmarks" / "suites" / "ref")
)
CONTINGENT = BENCHMARKS / "contingent"


# --- problems -----------------------------------------------------------------------------


def errand() -> ContingentProblem:
    """A robot in the hall must reach the street through the one open door (oneof), with
    an umbrella if it rains (unknown): two sensing actions, four initial states."""
    Location = ups.UserType("Location")
    Door = ups.UserType("Door")
    at = ups.Fluent("at", ups.BoolType(), l=Location)
    opened = ups.Fluent("opened", ups.BoolType(), d=Door)
    leads = ups.Fluent("leads", ups.BoolType(), d=Door, a=Location, b=Location)
    raining = ups.Fluent("raining")
    umbrella = ups.Fluent("has_umbrella")

    problem = ContingentProblem(
        "errand", initial_defaults={ups.BoolType(): ups.FALSE()}
    )
    for fluent in (at, opened, leads, raining, umbrella):
        problem.add_fluent(fluent)
    hall, street = ups.Object("hall", Location), ups.Object("street", Location)
    front, back = ups.Object("front", Door), ups.Object("back", Door)
    problem.add_objects([hall, street, front, back])

    sense_door = SensingAction("sense_door", d=Door, l=Location)
    sense_door.add_precondition(at(sense_door.l))
    sense_door.add_observed_fluent(opened(sense_door.d))
    check_weather = SensingAction("check_weather")
    check_weather.add_observed_fluent(raining())
    take_umbrella = ups.InstantaneousAction("take_umbrella")
    take_umbrella.add_precondition(raining())
    take_umbrella.add_precondition(at(hall))
    take_umbrella.add_effect(umbrella(), True)
    go = ups.InstantaneousAction("go", d=Door, a=Location, b=Location)
    go.add_precondition(at(go.a))
    go.add_precondition(leads(go.d, go.a, go.b))
    go.add_precondition(opened(go.d))
    go.add_effect(at(go.a), False)
    go.add_effect(at(go.b), True)
    problem.add_actions([sense_door, check_weather, take_umbrella, go])

    problem.set_initial_value(at(hall), True)
    problem.set_initial_value(leads(front, hall, street), True)
    problem.set_initial_value(leads(back, hall, street), True)
    problem.add_oneof_initial_constraint([opened(front), opened(back)])
    problem.add_unknown_initial_constraint(raining())
    problem.add_goal(at(street))
    problem.add_goal(ups.Or(ups.Not(raining()), umbrella()))
    return problem


def lamp() -> ContingentProblem:
    """A lamp whose state has no initial value at all (UNDEFINED_INITIAL_SYMBOLIC)."""
    lamp_on = ups.Fluent("lamp_on")
    problem = ContingentProblem("lamp")
    problem.add_fluent(lamp_on)
    look = SensingAction("look")
    look.add_observed_fluent(lamp_on())
    switch_on = ups.InstantaneousAction("switch_on")
    switch_on.add_precondition(ups.Not(lamp_on()))
    switch_on.add_effect(lamp_on(), True)
    problem.add_actions([look, switch_on])
    problem.add_goal(lamp_on())
    return problem


# --- checking a plan by simulation --------------------------------------------------------


def uncertain_atoms(problem: ContingentProblem) -> list[FNode]:
    """Returns the ground atoms whose initial value is not given or constrained."""
    atoms = set()
    for clause in problem.oneof_constraints + problem.or_constraints:
        for item in clause:
            atoms |= _translate._atoms(item)
    atoms |= set(_translate._undefined_atoms(problem))
    return sorted(atoms, key=str)


def holds(expr: FNode, world: dict[FNode, bool]) -> bool:
    if expr.is_fluent_exp():
        return world[expr]
    if expr.is_not():
        return not holds(expr.arg(0), world)
    if expr.is_and():
        return all(holds(a, world) for a in expr.args)
    if expr.is_or():
        return any(holds(a, world) for a in expr.args)
    raise AssertionError(f"unexpected constraint {expr}")


def worlds(problem: ContingentProblem) -> Iterator[dict[FNode, bool]]:
    """Yields every assignment of the uncertain atoms the initial constraints allow."""
    atoms = uncertain_atoms(problem)
    assert len(atoms) <= 16, "too many uncertain atoms to enumerate in a test"
    for bits in itertools.product([False, True], repeat=len(atoms)):
        world = dict(zip(atoms, bits))
        if all(
            sum(holds(i, world) for i in c) == 1 for c in problem.oneof_constraints
        ) and all(any(holds(i, world) for i in c) for c in problem.or_constraints):
            yield world


def simulator(problem: ContingentProblem, world: dict[FNode, bool]):
    """UP's sequential simulator over a copy whose uncertain atoms have the world's values.

    One simulator per world: its grounder treats fluents no action changes as static.
    """
    copy = problem.clone()
    for atom, value in world.items():
        copy.set_initial_value(atom, value)
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")  # it does not declare the CONTINGENT class
        return ups.SequentialSimulator(problem=copy, name="sequential_simulator")


def execute(
    problem: ContingentProblem, plan: ContingentPlan, world: dict[FNode, bool]
) -> list[str]:
    """Runs the plan tree in one world; asserts applicability, branching and the goal."""
    with simulator(problem, world) as sim:
        state = sim.get_initial_state()
        trace = []
        node = plan.root_node
        while node is not None:
            action = node.action_instance
            assert sim.is_applicable(state, action), (
                f"{action} not applicable after {trace}"
            )
            state = sim.apply(state, action)
            trace.append(str(action))
            matching = [
                child
                for observation, child in node.children
                if all(state.get_value(f) == v for f, v in observation.items())
            ]
            assert len(matching) <= 1, f"two branches match after {trace}"
            node = matching[0] if matching else None
        assert sim.is_goal(state), f"goal not reached in {world} by {trace}"
        return trace


def assert_plan_solves_every_world(
    problem: ContingentProblem, plan: ContingentPlan
) -> int:
    count = 0
    for world in worlds(problem):
        execute(problem, plan, world)
        count += 1
    assert count > 0
    return count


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


def diagnosis() -> ContingentProblem:
    """One of three illnesses (oneof); staining colours the stain of the illness the patient
    has (conditional effects), inspecting a stain senses it, medicating needs the illness known:
    only reasoning by cases ties a stain to its illness."""
    Illness = ups.UserType("Illness")
    ill = ups.Fluent("ill", ups.BoolType(), i=Illness)
    stained = ups.Fluent("stained", ups.BoolType(), i=Illness)
    cured = ups.Fluent("cured")
    problem = ContingentProblem(
        "diagnosis", initial_defaults={ups.BoolType(): ups.FALSE()}
    )
    for fluent in (ill, stained, cured):
        problem.add_fluent(fluent)
    illnesses = [ups.Object(f"i{k}", Illness) for k in range(1, 4)]
    problem.add_objects(illnesses)
    stain = ups.InstantaneousAction("stain")
    for i in illnesses:
        stain.add_effect(stained(i), True, condition=ill(i))
    inspect = SensingAction("inspect", i=Illness)
    inspect.add_observed_fluent(stained(inspect.i))
    medicate = ups.InstantaneousAction("medicate", i=Illness)
    medicate.add_precondition(ill(medicate.i))
    medicate.add_effect(cured(), True)
    problem.add_actions([stain, inspect, medicate])
    problem.add_oneof_initial_constraint([ill(i) for i in illnesses])
    problem.add_goal(cured())
    return problem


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


# --- problems read with UP's PDDL reader --------------------------------------------------


GRIPPER_DOMAIN = """
(define (domain gripper)
  (:requirements :strips :typing :negative-preconditions)
  (:types room ball gripper)
  (:predicates (at-robby ?r - room) (at ?b - ball ?r - room) (free ?g - gripper)
               (carry ?b - ball ?g - gripper))
  (:action move :parameters (?from ?to - room)
    :precondition (and (at-robby ?from) (not (at-robby ?to)))
    :effect (and (at-robby ?to) (not (at-robby ?from))))
  (:action pick :parameters (?b - ball ?r - room ?g - gripper)
    :precondition (and (at ?b ?r) (at-robby ?r) (free ?g))
    :effect (and (carry ?b ?g) (not (at ?b ?r)) (not (free ?g))))
  (:action drop :parameters (?b - ball ?r - room ?g - gripper)
    :precondition (and (carry ?b ?g) (at-robby ?r))
    :effect (and (at ?b ?r) (free ?g) (not (carry ?b ?g)))))
"""

GRIPPER_PROBLEM = """
(define (problem gripper-3)
  (:domain gripper)
  (:objects rooma roomb - room b1 b2 b3 - ball left right - gripper)
  (:init (at-robby rooma) (free left) (free right) (at b1 rooma) (at b2 rooma) (at b3 rooma))
  (:goal (and (at b1 roomb) (at b2 roomb) (at b3 roomb))))
"""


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
