"""Problems and a plan simulator shared by the Unified Planning engine's tests (test_up*.py).

Every ContingentPlan the tests get is executed with UP's own sequential simulator from every
initial state consistent with the problem's initial constraints: each action must be
applicable, each sensing node must have exactly the branch the world's observation selects (or
none when that branch ends the plan), and the state where the plan ends must satisfy the goal.
"""

from __future__ import annotations

import itertools
import os
import warnings
from collections.abc import Iterator
from pathlib import Path

import unified_planning.shortcuts as ups
from epicycle.up import _translate
from epicycle.up._compat import ContingentProblem, SensingAction
from unified_planning.model import FNode
from unified_planning.plans import ContingentPlan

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


# A classical problem read with UP's PDDL reader (test_up_pddl.py, test_up_validator.py).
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
