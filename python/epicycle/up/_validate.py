"""Checking a UP plan by running it in every initial world of the problem.

A `ContingentPlan` (or a `SequentialPlan`) becomes a plan graph in epicycle's JSON format
(docs/plan-format.md) over the ground task of the problem: one node per UP plan node (shared
nodes stay shared), and after each step one edge per combination of the values the step's
action observes, to the child whose observation matches it, or to a goal node where no
child matches (UP ends execution there). `run_in_every_world` then runs that graph in every
initial world the problem allows, checking each precondition on the way and the goal at the
end; a failure names the world and the step.
"""

from __future__ import annotations

import itertools
import json
import re
from collections.abc import Callable, Iterator
from dataclasses import dataclass
from typing import Any

import unified_planning as up
from unified_planning.exceptions import UPException
from unified_planning.model import FNode
from unified_planning.plans import ActionInstance, ContingentPlan, SequentialPlan

import epicycle

from ._compat import SensingAction
from ._translate import Translation

#: A step observing more fluents than this is not checked (2^k edges per step).
MAX_OBSERVED = 16


class NotCheckable(Exception):
    """The plan cannot be checked (the validator answers UNKNOWN)."""


class Invalid(Exception):
    """The plan is invalid for a reason found before running it."""

    def __init__(self, message: str, action: ActionInstance | None = None):
        super().__init__(message)
        self.action = action


@dataclass
class Step:
    """One plan node: its action, and how many steps from the start it first comes.

    For the node where execution ends after a step (`end`), the step before it.
    """

    action: ActionInstance
    depth: int
    end: bool = False


@dataclass
class Verdict:
    """What running the plan found: valid, or the first failure."""

    valid: bool
    message: str
    #: The UP action whose precondition failed, if that is the failure.
    inapplicable: ActionInstance | None = None
    #: Whether the failure is the goal not holding where the plan ends.
    goal_failed: bool = False


def run_in_every_world(task: epicycle.Task, plan_json: str) -> epicycle.Verification:
    """Runs the plan graph in every initial world of `task` (the one place that does).

    Today the graph is marked `"reasoning": "cases"`, for which `epicycle.verify` runs the
    plan in every initial world (docs/plan-format.md). When `epicycle.verify(task, plan,
    worlds=True)` is available, call it here instead; nothing else changes.
    """
    plan = epicycle.Plan.from_json(task, plan_json)
    return epicycle.verify(task, plan)


def check(
    problem: up.model.Problem,
    translation: Translation,
    task: epicycle.Task,
    plan: up.plans.Plan,
) -> Verdict:
    """Returns whether `plan` reaches the goal of `problem` in every initial world.

    Raises `NotCheckable` when it cannot tell.
    """
    try:
        graph, steps = to_graph(problem, translation, task, plan)
    except Invalid as error:
        return Verdict(False, str(error), inapplicable=error.action)
    verification = run_in_every_world(task, json.dumps(graph))
    if verification.ok:
        return Verdict(True, "the plan reaches the goal in every initial world")
    first = verification.errors[0] if verification.errors else "invalid"
    if "reasons by cases, which this task does not allow" in first:
        raise NotCheckable(first)
    return _explain(first, steps)


def _explain(error: str, steps: dict[int, Step]) -> Verdict:
    """Rewrites the verifier's `node N: …` message in terms of the UP plan's steps."""
    match = re.match(r"node (\d+): (.*)$", error, re.S)
    if match is None:
        return Verdict(False, error)
    step = steps.get(int(match.group(1)))
    rest = match.group(2).replace(
        "marked goal, but the goal does not hold", "the goal does not hold"
    )
    if step is None:
        where = "where the plan ends"
    elif step.end:
        where = f"where the plan ends, after step {step.depth + 1} ({step.action})"
    else:
        where = f"at step {step.depth + 1} ({step.action})"
    world = re.match(r"in the initial world (\{.*?\}): (.*)$", rest, re.S)
    if world is not None:
        message = f"in the initial world {world.group(1)}, {where}: {world.group(2)}"
    else:
        message = f"{where}: {rest}"
    failed_precondition = step is not None and "precondition" in rest
    return Verdict(
        False,
        message,
        inapplicable=step.action if failed_precondition and step else None,
        goal_failed="the goal does not hold" in rest,
    )


class _Node:
    """A plan node as UP's `ContingentPlanNode` has it: an action and observed children."""

    def __init__(self, action_instance: ActionInstance):
        self.action_instance = action_instance
        self.children: list[tuple[dict[FNode, FNode], Any]] = []


def _root(plan: up.plans.Plan) -> Any:
    """Returns the first node of the plan (None for the empty plan)."""
    if isinstance(plan, ContingentPlan):
        return plan.root_node
    if isinstance(plan, SequentialPlan):
        nodes = [_Node(a) for a in plan.actions]
        for first, second in zip(nodes, nodes[1:]):
            first.children.append(({}, second))
        return nodes[0] if nodes else None
    raise NotCheckable(f"epicycle checks sequential and contingent plans, not {plan.kind}")


def _breadth_first(root: Any) -> Iterator[tuple[Any, int]]:
    """Yields every node once (shared nodes too), with its depth where first seen."""
    seen = {id(root)}
    layer = [root]
    depth = 0
    while layer:
        following = []
        for node in layer:
            yield node, depth
            for _, child in node.children:
                if id(child) not in seen:
                    seen.add(id(child))
                    following.append(child)
        layer, depth = following, depth + 1


def to_graph(
    problem: up.model.Problem,
    translation: Translation,
    task: epicycle.Task,
    plan: up.plans.Plan,
) -> tuple[dict[str, Any], dict[int, Step]]:
    """Returns the plan as an epicycle plan graph by cases, and its steps by node id."""
    root = _root(plan)
    actions = set(task.actions)
    observes = dict(task.observations)
    fluents = set(task.fluents)
    nodes: list[dict[str, Any]] = []
    steps: dict[int, Step] = {}
    ids: dict[int, int] = {}
    order = [] if root is None else list(_breadth_first(root))
    for node, depth in order:
        instance = node.action_instance
        name = _ground_name(instance, translation)
        if name is None or name not in actions:
            # The grounder keeps every action that can apply in some reachable state (relaxed
            # reachability from everything possibly true initially); PDDLWriter drops only
            # actions whose precondition is false.
            raise Invalid(
                f"at step {depth + 1}, {instance} is never applicable: no reachable state "
                "of the problem allows it",
                instance,
            )
        ids[id(node)] = len(nodes)
        steps[len(nodes)] = Step(instance, depth)
        nodes.append({"id": len(nodes), "known": [], "actions": [name], "goal": False})

    def end(step: Step) -> int:
        """Adds a goal node where execution ends after `step`."""
        steps[len(nodes)] = step
        nodes.append(
            {"id": len(nodes), "known": [], "actions": [], "goal": True, "edges": []}
        )
        return len(nodes) - 1

    initial = 0 if root is not None else len(nodes)
    if root is None:
        nodes.append({"id": 0, "known": [], "actions": [], "goal": True, "edges": []})
    for node, depth in order:
        index = ids[id(node)]
        observed = _observed(problem, translation, node.action_instance, observes, depth)
        ending = Step(node.action_instance, depth, end=True)
        nodes[index]["edges"] = list(
            _edges(problem, node, observed, fluents, ids, lambda: end(ending), depth)
        )
    graph = {
        "format": "epicycle-plan/1",
        "task": task.name,
        "guarantee": "strong",
        "reasoning": "cases",
        "initial": initial,
        "nodes": nodes,
    }
    return graph, steps


def _ground_name(instance: ActionInstance, translation: Translation) -> str | None:
    """Returns the ground action as epicycle names it, None if PDDLWriter dropped it."""
    writer = translation.writer
    try:
        parts = [str(writer.get_pddl_name(instance.action))]
        for argument in instance.actual_parameters:
            if not argument.is_object_exp():
                raise NotCheckable(f"{instance} has an argument that is not an object")
            parts.append(str(writer.get_pddl_name(argument.object())))
    except UPException:
        return None
    return "(" + " ".join(parts) + ")"


def _observed(
    problem: up.model.Problem,
    translation: Translation,
    instance: ActionInstance,
    observes: dict[str, list[str]],
    depth: int,
) -> dict[FNode, str]:
    """Returns the ground fluents the step's UP action observes, with their PDDL text."""
    action = instance.action
    if not isinstance(action, SensingAction):
        return {}
    env = problem.environment
    mapping = {
        env.expression_manager.ParameterExp(p): v
        for p, v in zip(action.parameters, instance.actual_parameters)
    }
    found = {}
    for fluent in action.observed_fluents:
        ground = env.substituter.substitute(fluent, mapping)
        found[ground] = translation.atom_text(ground)
    if len(found) > MAX_OBSERVED:
        raise NotCheckable(
            f"at step {depth + 1}, {instance} observes {len(found)} fluents, more than "
            f"{MAX_OBSERVED}"
        )
    return found


def _edges(
    problem: up.model.Problem,
    node: Any,
    observed: dict[FNode, str],
    fluents: set[str],
    ids: dict[int, int],
    end: Callable[[], int],
    depth: int,
) -> Iterator[dict[str, Any]]:
    """Yields one edge per combination of observed values, to each child it matches.

    A fluent the ground task does not have was evaluated away by the grounder (it never
    changes): its value is its initial one. No matching child: the plan ends there.
    """
    instance = node.action_instance
    constant: dict[FNode, bool] = {}
    varying: list[FNode] = []
    for atom, text in observed.items():
        if text in fluents:
            varying.append(atom)
        else:
            value = problem.initial_value(atom)
            if value is None or not value.is_bool_constant():
                raise NotCheckable(f"{atom} is observed but has no fixed value")
            constant[atom] = value.bool_constant_value()
    children = []
    for observation, child in node.children:
        values: dict[FNode, bool] = {}
        for key, value in observation.items():
            ground = key
            if ground not in observed:
                raise Invalid(
                    f"at step {depth + 1}, the plan branches on {key}, which {instance} "
                    "does not observe"
                )
            if not value.is_bool_constant():
                raise NotCheckable(f"the observed value {value} is not true or false")
            values[ground] = value.bool_constant_value()
        if all(constant.get(k, v) == v for k, v in values.items()):
            children.append((values, ids[id(child)]))
    ended: int | None = None
    for bits in itertools.product([True, False], repeat=len(varying)):
        combination = dict(zip(varying, bits))
        literals = [
            observed[a] if v else f"(not {observed[a]})" for a, v in combination.items()
        ]
        targets = [
            target
            for values, target in children
            if all(combination.get(k, constant.get(k)) == v for k, v in values.items())
        ]
        if not targets:
            ended = end() if ended is None else ended
            targets = [ended]
        for target in targets:
            yield {"to": target, "observed": literals}
