"""Translation of a UP problem into the PDDL text epicycle reads, and of names back.

UP's `PDDLWriter` writes the classical part (types, constants, predicates, actions with
their preconditions and effects, Boolean assignments of non-constant values as conditional
effects, objects, the known initial facts, the goal). On top of
its output this module adds what PDDLWriter does not write for a `ContingentProblem`:

* `:observe (and …)` in every sensing action (`SensingAction.observed_fluents`);
* in `:init`, `(oneof …)` and `(or …)` for the problem's initial constraints, and
  `(unknown f)` for `add_unknown_initial_constraint(f)` and for every Boolean fluent that
  has no initial value at all (UP's `UNDEFINED_INITIAL_SYMBOLIC`).

Atoms named in an initial constraint are unknown, whatever initial value they were given
(PDDLReader gives them the default `false`): their known facts are removed from `:init`.

The writer's renaming tables map every PDDL name in an epicycle plan back to the UP
action, object or fluent it came from (`Translation.action_instance`, `.literal`).
"""

from __future__ import annotations

import re
from collections.abc import Iterable
from dataclasses import dataclass, field
from typing import Any, Callable

import unified_planning as up
from unified_planning.exceptions import UPException, UPUnsupportedProblemTypeError
from unified_planning.io import PDDLWriter
from unified_planning.model import FNode
from unified_planning.model.fluent import get_all_fluent_exp
from unified_planning.plans import ActionInstance

from ._compat import ContingentProblem, SensingAction
from . import _sexpr


@dataclass
class Translation:
    """The PDDL text of one UP problem and the names to read a plan back with."""

    problem: up.model.Problem
    domain_text: str
    problem_text: str
    writer: PDDLWriter
    #: True when the initial state is not fully known (constraints or undefined values).
    uncertain: bool
    #: Ground atoms (as PDDL text) that start unknown.
    unknown_atoms: set[str] = field(default_factory=set)

    def action_instance(self, text: str) -> ActionInstance:
        """Returns the UP action instance of a ground action printed like `(move r1 l1 l2)`."""
        toks = [t for t in _sexpr.tokens(text) if t not in ("(", ")")]
        if not toks:
            raise UPException(f"epicycle printed an empty action name: {text!r}")
        action = self.writer.get_item_named(toks[0])
        if not isinstance(action, up.model.Action):
            raise UPException(
                f"{toks[0]!r} in the plan is not an action of the problem"
            )
        objects = [self._object(name) for name in toks[1:]]
        return ActionInstance(action, tuple(objects))

    def literal(self, text: str) -> tuple[FNode, bool] | None:
        """Returns (ground fluent, value) for a literal printed like `(not (at p1))`.

        Returns None for epicycle's bookkeeping fluents, such as `(clause-holds 0)`, which
        have no UP counterpart.
        """
        toks = [t for t in _sexpr.tokens(text) if t not in ("(", ")")]
        value = True
        if toks and toks[0] == "not":
            value = False
            toks = toks[1:]
        if not toks:
            return None
        try:
            fluent = self.writer.get_item_named(toks[0])
            if not isinstance(fluent, up.model.Fluent):
                return None
            objects = [self._object(name) for name in toks[1:]]
        except UPException:
            return None
        em = self.problem.environment.expression_manager
        return em.FluentExp(fluent, [em.ObjectExp(o) for o in objects]), value

    def atom_text(self, atom: FNode) -> str:
        """Returns the PDDL text of a ground (or lifted) fluent expression, as written."""
        return _formula(atom, self.writer)

    def _object(self, name: str) -> up.model.Object:
        item = self.writer.get_item_named(name)
        if not isinstance(item, up.model.Object):
            raise UPException(f"{name!r} in the plan is not an object of the problem")
        return item


def translate(
    problem: up.model.Problem, kind: up.model.ProblemKind | None = None
) -> Translation:
    """Returns the epicycle PDDL domain and problem text of `problem`.

    `kind` is `problem.kind` when the caller has it (UP computes it anew on each access).
    Raises `UPUnsupportedProblemTypeError` for constructs the translation does not handle.
    """
    # A Boolean assignment of a non-constant value, f := g, becomes
    # (when g f) (when (not g) (not f)); with g unknown both may fire and f becomes unknown.
    writer = PDDLWriter(problem, needs_requirements=True, rewrite_bool_assignments=True)
    domain_text = writer.get_domain()

    hidden: set[FNode] = set()
    constraints: list[str] = []
    unknown: set[str] = set()
    if isinstance(problem, ContingentProblem):
        for clause in problem.oneof_constraints:
            for item in clause:
                _check_oneof_alternative(item)
                hidden.update(_atoms(item))
            constraints.append(
                "(oneof " + " ".join(_formula(i, writer) for i in clause) + ")"
            )
        for clause in problem.or_constraints:
            hidden.update(a for i in clause for a in _atoms(i))
            tautology = _unknown_pattern(clause)
            if tautology is not None:
                unknown.add(_formula(tautology, writer))
            else:
                constraints.append(
                    "(or " + " ".join(_formula(i, writer) for i in clause) + ")"
                )
    for atom in _undefined_atoms(problem):
        if atom not in hidden:
            unknown.add(_formula(atom, writer))

    hidden_texts = {_formula(a, writer) for a in hidden}
    drop = hidden_texts | unknown
    add = [f"(unknown {u})" for u in sorted(unknown)] + constraints
    fast = _problem_text(problem, kind or problem.kind, writer, domain_text, drop, add)
    problem_text = (
        fast
        if fast is not None
        else _edit_init(writer.get_problem(), drop=drop, add=add)
    )
    domain_text = _add_observations(domain_text, problem, writer)
    return Translation(
        problem=problem,
        domain_text=domain_text,
        problem_text=problem_text,
        writer=writer,
        uncertain=bool(hidden or unknown),
        unknown_atoms=hidden_texts | unknown,
    )


def _problem_text(
    problem: up.model.Problem,
    kind: up.model.ProblemKind,
    writer: PDDLWriter,
    domain_text: str,
    drop: set[str],
    add: list[str],
) -> str | None:
    """Returns the problem text PDDLWriter would write, minus `drop`, plus `add` in `:init`.

    PDDLWriter lists the initial state by asking for the value of every ground atom of every
    fluent (51 000 on doors15: 6 s); this writes the explicitly set true atoms, and
    enumerates only fluents whose default is true. It uses PDDLWriter's naming and
    expression printer, so names match the domain it wrote; None (use PDDLWriter itself) if
    this unified_planning lacks them.
    """
    try:
        from unified_planning.io.pddl_writer import ConverterToPDDLString

        mangle = writer._get_mangled_name
        constants = writer.domain_objects or {}
    except (ImportError, AttributeError):
        return None
    match = re.search(r"\(\s*define\s*\(\s*domain\s+([^\s()]+)\s*\)", domain_text, re.I)
    if match is None:
        return None
    domain = match.group(1)
    name = domain[: -len("-domain")] if domain.endswith("-domain") else domain
    convert = ConverterToPDDLString(problem.environment, mangle).convert
    out = [f"(define (problem {name}-problem)", f" (:domain {domain})"]
    if problem.user_types:
        out.append(" (:objects")
        for t in problem.user_types:
            skip = constants.get(t, set())
            objects = [o for o in problem.all_objects if o.type == t and o not in skip]
            if objects:
                out.append(f"   {' '.join(mangle(o) for o in objects)} - {mangle(t)}")
        out.append(" )")
    drop_tokens = {tuple(_sexpr.tokens(d)) for d in drop}
    facts = []
    explicit = problem.explicit_initial_values
    for atom, value in explicit.items():
        if not value.is_bool_constant():
            return None  # only Boolean fluents are supported; leave the rest to PDDLWriter
        if value.is_true():
            facts.append(convert(atom))
    for fluent, default in problem.fluents_defaults.items():
        if fluent.type.is_bool_type() and default.is_true():
            for atom in get_all_fluent_exp(problem, fluent):
                if atom not in explicit:
                    facts.append(convert(atom))
    init = [f for f in facts if tuple(_sexpr.tokens(f)) not in drop_tokens]
    if kind.has_actions_cost() or kind.has_plan_length():
        init.append("(= (total-cost) 0)")
    out.append(" (:init")
    out.extend(f"              {f}" for f in init + add)
    out.append(" )")
    goals: list[str] = []
    for goal in (g.simplify() for g in problem.goals):
        goals.extend(map(convert, goal.args) if goal.is_and() else [convert(goal)])
    out.append(" (:goal (and")
    out.extend(f"           {g}" for g in goals)
    out.append(" ))")
    if problem.quality_metrics:
        out.append(" (:metric minimize (total-cost))")
    out.append(")")
    return "\n".join(out) + "\n"


def _undefined_atoms(problem: up.model.Problem) -> Iterable[FNode]:
    """Yields the ground Boolean fluents that have no initial value."""
    for fluent in problem.fluents:
        if not fluent.type.is_bool_type():
            continue
        if fluent in problem.fluents_defaults:
            continue
        for atom in get_all_fluent_exp(problem, fluent):
            if problem.initial_value(atom) is None:
                yield atom


def _unknown_pattern(clause: list[FNode]) -> FNode | None:
    """Returns f when `clause` is `[not f, f]` (UP's `add_unknown_initial_constraint`)."""
    if len(clause) != 2:
        return None
    a, b = clause
    if a.is_not() and a.arg(0) == b and b.is_fluent_exp():
        return b
    if b.is_not() and b.arg(0) == a and a.is_fluent_exp():
        return a
    return None


def _check_oneof_alternative(item: FNode) -> None:
    """epicycle's `oneof` alternatives are literals or conjunctions of literals."""
    parts = item.args if item.is_and() else [item]
    for part in parts:
        literal = part.arg(0) if part.is_not() else part
        if not literal.is_fluent_exp():
            raise UPUnsupportedProblemTypeError(
                f"oneof alternative {item} is not a literal or a conjunction of literals"
            )


def _atoms(expr: FNode) -> set[FNode]:
    """Returns the fluent expressions occurring in `expr`."""
    found: set[FNode] = set()
    stack = [expr]
    while stack:
        node = stack.pop()
        if node.is_fluent_exp():
            found.add(node)
        else:
            stack.extend(node.args)
    return found


def _formula(expr: FNode, writer: PDDLWriter) -> str:
    """Returns PDDL text for a propositional formula over fluents, as PDDLWriter names them."""
    if expr.is_fluent_exp():
        fluent = expr.fluent()
        if not fluent.type.is_bool_type():
            raise UPUnsupportedProblemTypeError(f"non-Boolean fluent {fluent.name}")
        args = [_argument(a, writer) for a in expr.args]
        return "(" + " ".join([_name(fluent, writer)] + args) + ")"
    if expr.is_not():
        return f"(not {_formula(expr.arg(0), writer)})"
    if expr.is_and() or expr.is_or():
        op = "and" if expr.is_and() else "or"
        return f"({op} " + " ".join(_formula(a, writer) for a in expr.args) + ")"
    if expr.is_implies():
        return (
            f"(imply {_formula(expr.arg(0), writer)} {_formula(expr.arg(1), writer)})"
        )
    if expr.is_bool_constant():
        return "(and)" if expr.is_true() else "(or)"
    raise UPUnsupportedProblemTypeError(
        f"cannot translate {expr} in an initial constraint or observation"
    )


def _argument(expr: FNode, writer: PDDLWriter) -> str:
    if expr.is_object_exp():
        return _name(expr.object(), writer)
    if expr.is_parameter_exp():
        return _name(expr.parameter(), writer)
    raise UPUnsupportedProblemTypeError(
        f"fluent argument {expr} is not an object or a parameter"
    )


def _name(item: Any, writer: PDDLWriter) -> str:
    try:
        return str(writer.get_pddl_name(item))
    except UPException:
        # Not written by PDDLWriter (for instance an object only named in an observation):
        # ask for its mangled name now so the map back knows it too.
        return str(writer._get_mangled_name(item))


def _edit_init(text: str, drop: set[str], add: list[str]) -> str:
    """Removes the atoms in `drop` from the problem's `:init` and appends `add`."""
    drop_tokens = {tuple(_sexpr.tokens(d)) for d in drop}
    init = _find(text, lambda node: node.head() == ":init")
    if init is None:
        raise UPException("PDDLWriter wrote no (:init …) section")
    pieces = []
    cursor = init.start
    for item in init.items[1:]:
        if (
            isinstance(item, _sexpr.SList)
            and tuple(_sexpr.tokens(_sexpr.to_text(item, text))) in drop_tokens
        ):
            pieces.append(text[cursor : item.start])
            cursor = item.end
    pieces.append(text[cursor : init.end - 1])
    kept = re.sub(r"\n[ \t]*(?=\n)", "", "".join(pieces)).rstrip()
    extra = "".join(f"\n              {a}" for a in add)
    return text[: init.start] + kept + extra + text[init.end - 1 :]


def _add_observations(text: str, problem: up.model.Problem, writer: PDDLWriter) -> str:
    """Adds `:observe (and …)` to every sensing action of the domain text."""
    inserts: list[tuple[int, str]] = []
    for action in problem.actions:
        if (
            not isinstance(action, SensingAction)
            or not action.observed_fluents
        ):
            continue
        try:
            name = str(writer.get_pddl_name(action))
        except UPException:
            continue  # PDDLWriter drops actions whose precondition is false

        def is_action(node: _sexpr.SList, name: str = name) -> bool:
            return node.head() == ":action" and node.atom(1) == name

        node = _find(text, is_action)
        if node is None:
            continue
        for fluent in action.observed_fluents:
            if not fluent.is_fluent_exp():
                raise UPUnsupportedProblemTypeError(
                    f"sensing action {action.name} observes {fluent}, not a fluent"
                )
        observed = " ".join(_formula(f, writer) for f in action.observed_fluents)
        inserts.append((node.end - 1, f"\n  :observe (and {observed})"))
    for offset, insert in sorted(inserts, reverse=True):
        text = text[:offset] + insert + text[offset:]
    return text


def _find(text: str, wanted: Callable[[_sexpr.SList], bool]) -> _sexpr.SList | None:
    """Returns the first list (depth-first) for which `wanted(list)` holds."""
    stack = list(reversed(_sexpr.parse(text)))
    while stack:
        node = stack.pop()
        if isinstance(node, _sexpr.SList):
            if wanted(node):
                return node
            stack.extend(reversed(node.items))
    return None
