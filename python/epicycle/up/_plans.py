"""epicycle plan graphs (docs/plan-format.md) → UP plans, and a policy for cyclic plans.

* A plan whose reachable graph has no cycle becomes a `ContingentPlan`: one
  `ContingentPlanNode` per action; a sensing action's children are keyed by the values of
  the fluents it observes; a branch that reaches the goal has no child. Plan nodes reached
  along several paths are shared (the tree is stored as a DAG).
* For a classical `Problem` the chain of actions becomes a `SequentialPlan`.
* A plan with a loop (strong cyclic) cannot be a UP plan in unified-planning 1.3.0, which
  has neither cyclic plans nor an action-selector interface: `PlanPolicy` walks it instead.
"""

from __future__ import annotations

import json
from collections.abc import Mapping
from typing import Any

import unified_planning as up
from unified_planning.exceptions import UPUsageError
from unified_planning.model import FNode
from unified_planning.plans import (
    ActionInstance,
    ContingentPlan,
    ContingentPlanNode,
    SequentialPlan,
)

from ._compat import SensingAction
from ._translate import Translation


class PlanGraph:
    """The JSON plan with its names resolved to UP objects."""

    def __init__(self, plan_json: str, translation: Translation):
        data = json.loads(plan_json)
        self.json = plan_json
        self.guarantee: str = data["guarantee"]
        self.initial: int = data["initial"]
        self.nodes: list[dict[str, Any]] = data["nodes"]
        self.translation = translation
        self._actions: dict[str, ActionInstance] = {}
        self._literals: dict[str, tuple[FNode, bool] | None] = {}
        self._observations: dict[str, list[tuple[FNode, str]]] = {}

    def actions(self, node_id: int) -> list[ActionInstance]:
        """Returns the UP action instances of a node's step."""
        return [self.actions_of(text) for text in self.nodes[node_id]["actions"]]

    def actions_of(self, text: str) -> ActionInstance:
        """Returns the UP action instance of a ground action as the plan prints it."""
        if text not in self._actions:
            self._actions[text] = self.translation.action_instance(text)
        return self._actions[text]

    def reachable(self) -> list[int]:
        """Returns the node ids reachable from the initial node, in discovery order."""
        seen = {self.initial}
        order = [self.initial]
        stack = [self.initial]
        while stack:
            for edge in self.nodes[stack.pop()]["edges"]:
                if edge["to"] not in seen:
                    seen.add(edge["to"])
                    order.append(edge["to"])
                    stack.append(edge["to"])
        return order

    def has_cycle(self) -> bool:
        """Returns whether a cycle is reachable from the initial node."""
        colour: dict[int, int] = {}  # 1 on the stack, 2 done
        stack: list[tuple[int, int]] = [(self.initial, 0)]
        colour[self.initial] = 1
        while stack:
            node, index = stack.pop()
            edges = self.nodes[node]["edges"]
            if index < len(edges):
                stack.append((node, index + 1))
                target = edges[index]["to"]
                state = colour.get(target)
                if state == 1:
                    return True
                if state is None:
                    colour[target] = 1
                    stack.append((target, 0))
            else:
                colour[node] = 2
        return False

    def observation(self, node_id: int, edge: dict[str, Any]) -> dict[FNode, FNode]:
        """Returns the values of the fluents observed by the step of `node_id` along `edge`.

        Fluents epicycle observed (the edge's `observed` literals) come first; a fluent the
        step observes that was already known at the node has that known value.
        """
        em = self.translation.problem.environment.expression_manager
        values: dict[FNode, FNode] = {}
        for text in edge.get("observed", []):
            literal = self._literal(text)
            if literal is not None:
                values[literal[0]] = em.Bool(literal[1])
        known: set[str] | None = None
        for text in self.nodes[node_id]["actions"]:
            for ground, atom in self._observed_atoms(text):
                if ground in values:
                    continue
                if known is None:
                    known = set(self.nodes[node_id]["known"])
                if atom in known:
                    values[ground] = em.TRUE()
                elif f"(not {atom})" in known:
                    values[ground] = em.FALSE()
        return values

    def _literal(self, text: str) -> tuple[FNode, bool] | None:
        if text not in self._literals:
            self._literals[text] = self.translation.literal(text)
        return self._literals[text]

    def _observed_atoms(self, action_text: str) -> list[tuple[FNode, str]]:
        """Returns the ground fluents (and their PDDL text) a ground action observes."""
        if action_text not in self._observations:
            atoms: list[tuple[FNode, str]] = []
            instance = self.actions_of(action_text)
            action = instance.action
            if isinstance(action, SensingAction):
                env = self.translation.problem.environment
                mapping = {
                    env.expression_manager.ParameterExp(p): v
                    for p, v in zip(action.parameters, instance.actual_parameters)
                }
                for fluent in action.observed_fluents:
                    ground = env.substituter.substitute(fluent, mapping)
                    atoms.append((ground, self.translation.atom_text(ground)))
            self._observations[action_text] = atoms
        return self._observations[action_text]


class SharedPlanNode(ContingentPlanNode):  # type: ignore[misc]
    """A `ContingentPlanNode` that may be the child of several nodes (the plan is a DAG).

    UP hashes a node by summing its children's hashes recursively, which costs one visit
    per path of a DAG; this subclass computes the same value once per node (iteratively,
    so deep plans do not hit the recursion limit) and caches it. Build the whole plan before
    hashing: `add_child` after the first hash is not seen.
    """

    _cached_hash: int | None = None

    def __hash__(self) -> int:
        if self._cached_hash is None:
            _fill_hashes(self)
        assert self._cached_hash is not None
        return self._cached_hash

    def __eq__(self, other: object) -> bool:
        if self is other:
            return True
        return bool(ContingentPlanNode.__eq__(self, other))


def _fill_hashes(root: SharedPlanNode) -> None:
    """Caches UP's hash of every node under `root`, children first."""
    stack: list[tuple[SharedPlanNode, bool]] = [(root, False)]
    while stack:
        node, children_done = stack.pop()
        if node._cached_hash is not None:
            continue
        if not children_done:
            stack.append((node, True))
            stack.extend((c, False) for _, c in node.children if c._cached_hash is None)
            continue
        action = node.action_instance
        value = hash(action.action) + hash(action.actual_parameters)
        for observation, child in node.children:
            value += hash(child)
            for key, observed in observation.items():
                value += hash(key) + hash(observed)
        node._cached_hash = value


def to_contingent_plan(graph: PlanGraph) -> ContingentPlan:
    """Returns the acyclic plan graph as a UP `ContingentPlan`."""
    env = graph.translation.problem.environment
    heads: dict[int, SharedPlanNode | None] = {}
    tails: dict[int, SharedPlanNode] = {}
    order = graph.reachable()
    for node_id in order:
        instances = graph.actions(node_id)
        if graph.nodes[node_id]["goal"] or not instances:
            heads[node_id] = None
            continue
        chain = [SharedPlanNode(i) for i in instances]
        for first, second in zip(chain, chain[1:]):
            first.add_child({}, second)
        heads[node_id], tails[node_id] = chain[0], chain[-1]
    for node_id in order:
        if heads[node_id] is None:
            continue
        for edge in graph.nodes[node_id]["edges"]:
            child = heads[edge["to"]]
            if child is not None:
                tails[node_id].add_child(graph.observation(node_id, edge), child)
    return ContingentPlan(heads[graph.initial], env)


def to_sequential_plan(graph: PlanGraph) -> SequentialPlan:
    """Returns a plan graph without branches as a UP `SequentialPlan`."""
    actions: list[ActionInstance] = []
    node_id: int | None = graph.initial
    seen = set()
    while node_id is not None and not graph.nodes[node_id]["goal"]:
        if node_id in seen:
            raise UPUsageError("the plan of a classical problem has a loop")
        seen.add(node_id)
        actions.extend(graph.actions(node_id))
        edges = graph.nodes[node_id]["edges"]
        if len(edges) != 1:
            raise UPUsageError("the plan of a classical problem branches")
        node_id = edges[0]["to"]
    return SequentialPlan(actions, graph.translation.problem.environment)


class PlanPolicy:
    """Executes an epicycle plan graph, loops included, one step at a time.

    unified-planning 1.3.0 has no action-selector interface; this class offers the same
    loop by hand (its method names follow the `ActionSelectorMixin` of later UP versions):

    ```python
    policy = result.policy
    while not policy.is_goal():
        action = policy.get_action()          # a UP ActionInstance
        observation = execute(action)         # {fluent: TRUE/FALSE} for sensing actions
        policy.update(observation)
    ```

    IMPORTANT: `update` needs the values of the fluents the sensing action observed that
    were unknown; an observation matching no edge raises `UPUsageError`.
    """

    def __init__(self, graph: PlanGraph):
        self._graph = graph
        self._node = graph.initial

    @property
    def guarantee(self) -> str:
        """Returns what epicycle claims for the plan: strong, strong-cyclic or weak."""
        return self._graph.guarantee

    @property
    def node(self) -> int:
        """Returns the id of the plan node execution is at (ids as in the JSON plan)."""
        return self._node

    @property
    def plan_json(self) -> str:
        """Returns the native plan in epicycle's JSON format."""
        return self._graph.json

    def reset(self) -> None:
        """Goes back to the initial node."""
        self._node = self._graph.initial

    def is_goal(self) -> bool:
        """Returns whether the goal is known at the current node (execution ends)."""
        return bool(self._graph.nodes[self._node]["goal"])

    def get_actions(self) -> list[ActionInstance]:
        """Returns the actions of the current node's step (one unless parallel steps)."""
        return self._graph.actions(self._node)

    def get_action(self) -> ActionInstance:
        """Returns the action to execute now; raises `UPUsageError` at the goal."""
        actions = self.get_actions()
        if len(actions) != 1:
            raise UPUsageError(
                "the goal is reached"
                if not actions
                else "this step runs several actions"
            )
        return actions[0]

    def update(self, observation: Mapping[FNode, FNode] | None = None) -> None:
        """Moves to the next node given the observed fluent values (empty if no sensing)."""
        observation = dict(observation or {})
        edges = self._graph.nodes[self._node]["edges"]
        matching = []
        for edge in edges:
            expected = self._graph.observation(self._node, edge)
            if all(
                observation.get(fluent, value) == value
                for fluent, value in expected.items()
            ):
                matching.append(edge)
        if len(edges) == 1 and not matching:
            matching = edges
        if len(matching) != 1:
            what = (
                "matches no branch"
                if not matching
                else "does not decide between the branches"
            )
            raise UPUsageError(
                f"observation {observation} {what} of plan node {self._node}"
            )
        self._node = matching[0]["to"]
