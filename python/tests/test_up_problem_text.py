"""The engine's own writer of the PDDL problem says what PDDLWriter says, without asking for
the value of every ground atom (on doors15: 0.1 s instead of 6 s).

For every problem the engine supports (UP's corpus, contingent PDDL files, the test
problems), the `:objects`, `:init` (as a set of facts) and `:goal` of both texts are equal.
"""

from __future__ import annotations

import pytest

up = pytest.importorskip("unified_planning")
import epicycle.up
from epicycle.up import _sexpr, _translate
from up_problems import CONTINGENT, diagnosis, errand, lamp
from test_up_corpus import CORPUS, SUPPORTED
from test_up_features import CLASSICAL, sensed_toggle
from unified_planning.io import PDDLWriter


def sections(text: str) -> dict[str, object]:
    (define,) = [n for n in _sexpr.parse(text) if isinstance(n, _sexpr.SList)]
    found: dict[str, object] = {}
    for item in define.items[1:]:
        if not isinstance(item, _sexpr.SList):
            continue
        head = item.head()
        parts = [tuple(_sexpr.tokens(_sexpr.to_text(i, text))) for i in item.items[1:]]
        found[head] = sorted(parts) if head == ":init" else parts
    return found


def defaults():
    """A fluent true by default but for one atom, and a constrained atom set true."""
    import unified_planning.shortcuts as ups
    from epicycle.up._compat import ContingentProblem

    Room = ups.UserType("Room")
    free = ups.Fluent("free", ups.BoolType(), r=Room)
    lit = ups.Fluent("lit", ups.BoolType(), r=Room)
    problem = ContingentProblem("defaults")
    problem.add_fluent(free, default_initial_value=True)
    problem.add_fluent(lit, default_initial_value=False)
    rooms = [ups.Object(f"r{i}", Room) for i in range(3)]
    problem.add_objects(rooms)
    problem.set_initial_value(free(rooms[1]), False)
    problem.set_initial_value(lit(rooms[0]), True)
    problem.add_oneof_initial_constraint([lit(rooms[0]), lit(rooms[2])])
    problem.add_goal(free(rooms[0]))
    return problem


def problems():
    named = {name: CORPUS[name][0] for name in SUPPORTED}
    for make in [errand, lamp, diagnosis, sensed_toggle, defaults, *CLASSICAL.values()]:
        named[make.__name__] = make()
    for folder in ("doors/clg-kreplanner/doors5", "unix/clg-kreplanner/unix1"):
        path = CONTINGENT / folder
        if path.exists():
            named[folder] = epicycle.up.read_contingent(
                str(path / "d.pddl"), str(path / "p.pddl")
            )
    return named


PROBLEMS = problems()


@pytest.mark.parametrize("name", sorted(PROBLEMS))
def test_the_fast_problem_text_equals_pddlwriters(name):
    problem = PROBLEMS[name]
    translation = _translate.translate(problem)
    # The same edits on PDDLWriter's own problem text.
    reference = PDDLWriter(problem, needs_requirements=True, rewrite_bool_assignments=True)
    reference.get_domain()
    drop = translation.unknown_atoms
    text = translation.problem_text
    init = next(
        n
        for n in _sexpr.parse(text)[0].items
        if isinstance(n, _sexpr.SList) and n.head() == ":init"
    )
    add = [
        _sexpr.to_text(item, text)
        for item in init.items[1:]
        if isinstance(item, _sexpr.SList) and item.head() in ("unknown", "oneof", "or")
    ]
    expected = _translate._edit_init(reference.get_problem(), drop=drop, add=add)
    assert sections(translation.problem_text) == sections(expected)
